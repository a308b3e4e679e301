#pragma once

// What every fuzz target shares (docs/operations.md, "Fuzzing"): the input as a file, for the
// readers that take a path, and the rule for exceptions.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace textile::fuzz {

// The input written to one file per process under /dev/shm (or the temp dir), named `name` so a
// reader that looks at the extension or the file name sees what it expects; rewritten per input.
inline std::filesystem::path InputFile(const uint8_t* data, size_t size, const std::string& name) {
  static const std::filesystem::path dir = [] {
    std::filesystem::path base = std::filesystem::exists("/dev/shm")
                                     ? std::filesystem::path("/dev/shm")
                                     : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("textile_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path path = dir / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

inline std::string AsString(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace textile::fuzz

// Each target catches the exceptions its decoder documents for bad input (a refusal with a
// message) and nothing else: any other exception escapes, and libFuzzer reports it as a crash
// (an unchecked conversion, a bad_alloc from a size taken on trust, a logic_error).
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
