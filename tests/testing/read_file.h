#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace textile::testing {

// A file's bytes, for tests that compare outputs; empty when it cannot be read (a missing file
// then differs from any written one).
inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace textile::testing
