#include "indexer/index/work_result.h"

#include "indexer/store/byte_codec.h"

namespace textile::index {

std::string WorkResult::Serialize() const {
  store::ByteWriter out;
  out.Put(index);
  out.Put(static_cast<int32_t>(status));
  out.Put(pixels);
  out.Put(static_cast<int32_t>(rank));
  out.Put(times);
  out.PutBytes(stage);
  out.PutBytes(cause);
  out.PutBytes(content_hash);
  out.PutBytes(records);
  return out.Take();
}

WorkResult WorkResult::Parse(std::string_view bytes) {
  store::ByteReader in(bytes, "WorkResult");
  WorkResult r;
  r.index = in.Get<int64_t>();
  r.status = static_cast<WorkStatus>(in.Get<int32_t>());
  r.pixels = in.Get<int64_t>();
  r.rank = in.Get<int32_t>();
  r.times = in.Get<StageTimes>();
  r.stage = in.Bytes();
  r.cause = in.Bytes();
  r.content_hash = in.Bytes();
  r.records = in.Bytes();
  return r;
}

std::string WorkMessage::Serialize() const {
  store::ByteWriter out;
  out.Put<uint64_t>(results.size());
  for (const auto& r : results) out.PutBytes(r.Serialize());
  out.Put<uint64_t>(batches.size());
  for (const auto& b : batches) out.PutBytes(b.Serialize());
  out.PutBytes(store_fault);
  return out.Take();
}

WorkMessage WorkMessage::Parse(std::string_view bytes) {
  store::ByteReader in(bytes, "WorkMessage");
  WorkMessage m;
  m.results.resize(in.Get<uint64_t>());
  for (auto& r : m.results) r = WorkResult::Parse(in.Bytes());
  m.batches.resize(in.Get<uint64_t>());
  for (auto& b : m.batches) b = store::SstBatch::Parse(in.Bytes());
  m.store_fault = std::string(in.Bytes());
  if (!in.AtEnd()) throw std::runtime_error("WorkMessage: trailing bytes");
  return m;
}

}  // namespace textile::index
