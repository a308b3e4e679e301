#include "indexer/io/diligent_format.h"
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace textile::index {

// 64-bit FNV-1a (Fowler, Noll & Vo; http://www.isthe.com/chongo/tech/comp/fnv/): offset basis
// 0xcbf29ce484222325, prime 0x100000001b3. Not cryptographic: it detects edits, not attacks.
class Fnv1a64 {
 public:
  void Update(const void* data, size_t size);
  void Update(std::string_view text) { Update(text.data(), text.size()); }
  uint64_t digest() const { return state_; }
  std::string hex() const;  // 16 lowercase hex digits

 private:
  uint64_t state_ = 0xcbf29ce484222325ull;
};

// The content hash of a sample: its input files (io::SampleInputFiles; the file itself for an
// albedo-only image) as (name, size, bytes), then `options_fingerprint` (the reconstruction and
// feature options that change the output). Throws SampleError(id, ...) when the
// path is missing or unreadable. Returns "fnv1a64:" + 16 hex digits.
std::string SampleContentHash(const std::filesystem::path& path, const std::string& id,
                              std::string_view options_fingerprint);

}  // namespace textile::index
