// The normal suite's pass over a fuzz target's corpus (tests/fuzz/corpus/TARGET/: the seeds and
// every input a fuzzing run found crashing, kept as regressions): each file once through
// LLVMFuzzerTestOneInput, built with the suite's compiler (and sanitizers, in a sanitizer build).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "tests/fuzz/fuzz_input.h"

namespace {

TEST(FuzzCorpus, EveryInputDecodesOrIsRefused) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(TEXTILE_FUZZ_CORPUS))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << "no corpus in " << TEXTILE_FUZZ_CORPUS;
  for (const auto& file : files) {
    SCOPED_TRACE(file.filename().string());
    std::ifstream in(file, std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(LLVMFuzzerTestOneInput(bytes.data(), bytes.size()), 0);
  }
  std::printf("%zu inputs of %s\n", files.size(), TEXTILE_FUZZ_CORPUS);
}

}  // namespace
