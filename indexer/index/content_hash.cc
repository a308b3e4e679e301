#include "indexer/index/content_hash.h"

#include <cstdio>
#include <fstream>
#include <vector>

#include "indexer/io/diligent_format.h"
#include "indexer/core/sample_error.h"

namespace textile::index {
namespace fs = std::filesystem;

void Fnv1a64::Update(const void* data, size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  uint64_t h = state_;
  for (size_t i = 0; i < size; ++i) {
    h ^= bytes[i];
    h *= 0x100000001b3ull;
  }
  state_ = h;
}

std::string Fnv1a64::hex() const {
  char buffer[17];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(state_));
  return buffer;
}

namespace {

void HashFile(const fs::path& file, const std::string& id, Fnv1a64* hash) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SampleError(id, "cannot read " + file.filename().string());
  const std::string name = file.filename().string();
  const uint64_t size = fs::file_size(file);
  hash->Update(name);
  hash->Update(&size, sizeof(size));
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash->Update(buffer.data(), static_cast<size_t>(in.gcount()));
  }
}

}  // namespace

std::string SampleContentHash(const fs::path& path, const std::string& id,
                              std::string_view options_fingerprint) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw SampleError(id, "missing sample path " + path.string());
  Fnv1a64 hash;
  if (fs::is_directory(status)) {
    for (const auto& file : io::SampleInputFiles(path, id)) HashFile(file, id, &hash);
  } else {
    HashFile(path, id, &hash);
  }
  hash.Update(options_fingerprint);
  return "fnv1a64:" + hash.hex();
}

}  // namespace textile::index
