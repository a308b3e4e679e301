#include "query/tables/feature_record.h"

#include <bit>
#include <cstdint>
#include <cstring>

namespace textile::query {
namespace {

static_assert(std::endian::native == std::endian::little,
              "packed floats are copied as they are stored (little-endian)");

constexpr uint32_t kSampleIdField = 1;
constexpr uint32_t kValuesField = 4;

bool ReadVarint(const char*& p, const char* end, uint64_t* value) {
  uint64_t v = 0;
  for (int shift = 0; shift < 64 && p < end; shift += 7) {
    const uint8_t byte = uint8_t(*p++);
    v |= uint64_t(byte & 0x7f) << shift;
    if (byte < 0x80) {
      *value = v;
      return true;
    }
  }
  return false;
}

// One field: its number, wire type, payload (length-delimited: the bytes; fixed: the bytes;
// varint: empty) and where it starts (the tag).
struct Field {
  uint32_t number = 0;
  int wire = 0;
  std::string_view payload;
  const char* start = nullptr;
};

bool NextField(const char*& p, const char* end, Field* f) {
  f->start = p;
  uint64_t tag;
  if (!ReadVarint(p, end, &tag) || tag >> 3 == 0 || tag >> 35 != 0) return false;
  f->number = uint32_t(tag >> 3);
  f->wire = int(tag & 7);
  uint64_t size = 0;
  switch (f->wire) {
    case 0: {  // varint
      uint64_t ignored;
      f->payload = {};
      return ReadVarint(p, end, &ignored);
    }
    case 1: size = 8; break;
    case 5: size = 4; break;
    case 2:
      if (!ReadVarint(p, end, &size)) return false;
      break;
    default: return false;  // groups: not in this message
  }
  if (size > uint64_t(end - p)) return false;
  f->payload = {p, size_t(size)};
  p += size;
  return true;
}

}  // namespace

void FeatureRecordReader::SetReference(std::string_view record) {
  layout_.clear();
  const char* p = record.data();
  const char* end = p + record.size();
  Field f;
  while (p < end) {
    if (!NextField(p, end, &f)) {
      layout_.clear();
      has_reference_ = false;
      return;
    }
    if (f.number != kSampleIdField && f.number != kValuesField) layout_.append(f.start, p);
  }
  has_reference_ = true;
}

bool FeatureRecordReader::Read(std::string_view record, std::string_view* id, float* out) const {
  if (!has_reference_) return false;
  const char* p = record.data();
  const char* end = p + record.size();
  size_t layout = 0;  // bytes of layout_ matched so far
  size_t values = 0;
  *id = {};  // proto3 leaves an empty id out
  Field f;
  while (p < end) {
    if (!NextField(p, end, &f)) return false;
    if (f.number == kSampleIdField) {
      if (f.wire != 2) return false;
      *id = f.payload;
    } else if (f.number == kValuesField) {
      // Packed (wire type 2) or one float per field (5): both are valid encodings.
      if ((f.wire != 2 && f.wire != 5) || f.payload.size() % sizeof(float) != 0) return false;
      const size_t count = f.payload.size() / sizeof(float);
      if (values + count > size_t(dims_)) return false;
      std::memcpy(out + values, f.payload.data(), f.payload.size());
      values += count;
    } else {
      const size_t size = size_t(p - f.start);
      if (layout + size > layout_.size() || std::memcmp(layout_.data() + layout, f.start, size) != 0)
        return false;
      layout += size;
    }
  }
  return layout == layout_.size() && values == size_t(dims_);
}

}  // namespace textile::query
