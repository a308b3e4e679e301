#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace textile::store {

// Length-prefixed little binary framing for messages between ranks (same machine architecture):
// trivially copyable values as raw bytes, byte strings as a uint64 length then the bytes.
class ByteWriter {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void PutBytes(std::string_view bytes) {
    Put<uint64_t>(bytes.size());
    out_.append(bytes);
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what ByteWriter wrote; throws std::runtime_error naming `what` on truncated input.
class ByteReader {
 public:
  ByteReader(std::string_view bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    Need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string_view Bytes() {
    const uint64_t n = Get<uint64_t>();
    Need(n);
    const std::string_view s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  bool AtEnd() const { return pos_ == bytes_.size(); }
  const std::string& what() const { return what_; }

 private:
  void Need(uint64_t n) const {
    if (bytes_.size() - pos_ < n) throw std::runtime_error(what_ + ": truncated message");
  }
  std::string_view bytes_;
  std::string what_;
  size_t pos_ = 0;
};

}  // namespace textile::store
