#include "indexer/store/sample_records.h"

#include <stdexcept>

#include "indexer/store/byte_codec.h"
#include "indexer/store/schema.h"

namespace textile::store {
namespace {

void PutMessage(ByteWriter* out, const google::protobuf::MessageLite& m) {
  out->PutBytes(m.SerializeAsString());
}

void GetMessage(ByteReader* in, google::protobuf::MessageLite* m) {
  const std::string_view bytes = in->Bytes();
  if (!m->ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    throw std::runtime_error(in->what() + ": malformed " + m->GetTypeName());
}

}  // namespace

std::string SampleRecords::Serialize() const {
  ByteWriter out;
  out.Put<uint32_t>(static_cast<uint32_t>(maps.size()));
  out.Put<uint32_t>(static_cast<uint32_t>(features.size()));
  PutMessage(&out, meta);
  for (const auto& m : maps) PutMessage(&out, m);
  for (const auto& f : features) PutMessage(&out, f);
  return out.Take();
}

SampleRecords SampleRecords::Parse(std::string_view bytes) {
  ByteReader in(bytes, "SampleRecords");
  SampleRecords r;
  const uint32_t n_maps = in.Get<uint32_t>(), n_features = in.Get<uint32_t>();
  GetMessage(&in, &r.meta);
  r.maps.resize(n_maps);
  for (auto& m : r.maps) GetMessage(&in, &m);
  r.features.resize(n_features);
  for (auto& f : r.features) GetMessage(&in, &f);
  if (!in.AtEnd()) throw std::runtime_error("SampleRecords: trailing bytes");
  return r;
}

SampleRows ToRows(SampleRecords records) {
  SampleRows rows;
  rows.id = records.meta.id();
  if (rows.id.empty()) throw std::invalid_argument("sample records without a sample id");
  rows.meta = std::move(records.meta);
  rows.meta.clear_map_keys();
  rows.meta.clear_feature_keys();
  rows.maps.reserve(records.maps.size());
  for (const auto& map : records.maps) {
    rows.maps.emplace_back(MapKey(rows.id, map.kind()), map.SerializeAsString());
    rows.meta.add_map_keys(rows.maps.back().first);
  }
  rows.features.reserve(records.features.size());
  for (const auto& f : records.features) {
    rows.features.emplace_back(FeatureKey(f.method(), f.data(), rows.id), f.SerializeAsString());
    rows.meta.add_feature_keys(rows.features.back().first);
  }
  return rows;
}

}  // namespace textile::store
