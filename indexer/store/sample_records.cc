#include "indexer/store/sample_records.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace textile::store {
namespace {

void PutU32(std::string* out, uint32_t v) { out->append(reinterpret_cast<const char*>(&v), 4); }

void PutMessage(std::string* out, const google::protobuf::MessageLite& m) {
  const std::string bytes = m.SerializeAsString();
  PutU32(out, static_cast<uint32_t>(bytes.size()));
  out->append(bytes);
}

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  uint32_t U32() {
    Need(4);
    uint32_t v;
    std::memcpy(&v, bytes_.data() + pos_, 4);
    pos_ += 4;
    return v;
  }
  void Message(google::protobuf::MessageLite* m) {
    const uint32_t n = U32();
    Need(n);
    if (!m->ParseFromArray(bytes_.data() + pos_, static_cast<int>(n)))
      throw std::runtime_error("SampleRecords: malformed " + m->GetTypeName());
    pos_ += n;
  }
  bool AtEnd() const { return pos_ == bytes_.size(); }

 private:
  void Need(size_t n) const {
    if (bytes_.size() - pos_ < n) throw std::runtime_error("SampleRecords: truncated");
  }
  std::string_view bytes_;
  size_t pos_ = 0;
};

}  // namespace

std::string SampleRecords::Serialize() const {
  std::string out;
  PutU32(&out, static_cast<uint32_t>(maps.size()));
  PutU32(&out, static_cast<uint32_t>(features.size()));
  PutMessage(&out, meta);
  for (const auto& m : maps) PutMessage(&out, m);
  for (const auto& f : features) PutMessage(&out, f);
  return out;
}

SampleRecords SampleRecords::Parse(std::string_view bytes) {
  Reader in(bytes);
  SampleRecords r;
  const uint32_t n_maps = in.U32(), n_features = in.U32();
  in.Message(&r.meta);
  r.maps.resize(n_maps);
  for (auto& m : r.maps) in.Message(&m);
  r.features.resize(n_features);
  for (auto& f : r.features) in.Message(&f);
  if (!in.AtEnd()) throw std::runtime_error("SampleRecords: trailing bytes");
  return r;
}

}  // namespace textile::store
