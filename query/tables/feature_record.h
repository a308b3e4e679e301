#pragma once

#include <string>
#include <string_view>

namespace textile::query {

// Reads stored FeatureVector records (proto/textile.proto) of one table without building the
// message, for the full load of a million rows: the sample id as a view into the record, the
// values copied straight into the table's row, and every other field (data, method, axis,
// parts) compared byte for byte with a reference record that has the table's layout. Protobuf's
// wire format (protobuf.dev/programming-guides/encoding): each field is a varint tag (number
// << 3 | wire type) then its payload; packed floats are one length-delimited run of
// little-endian IEEE floats. A record this does not take (other layout bytes, another
// encoding of the values, malformed) is left to the full parse, so answers never depend on it.
class FeatureRecordReader {
 public:
  explicit FeatureRecordReader(int dims) : dims_(dims) {}

  // The layout fields of `record`, one the caller checked has the table's layout.
  void SetReference(std::string_view record);
  bool has_reference() const { return has_reference_; }

  // True when `record` has the reference's layout fields and exactly dims() values: *id views
  // its sample id, out[0..dims) its values. False: parse it in full (out may be overwritten).
  bool Read(std::string_view record, std::string_view* id, float* out) const;
  int dims() const { return dims_; }

 private:
  int dims_;
  bool has_reference_ = false;
  std::string layout_;  // the reference's fields other than sample_id (1) and values (4)
};

}  // namespace textile::query
