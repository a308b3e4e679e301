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

}  // namespace textile::index
