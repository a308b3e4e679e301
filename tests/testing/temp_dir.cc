#include "tests/testing/temp_dir.h"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include <gtest/gtest.h>

namespace textile::testing {

TempDir::TempDir(const std::string& name) {
  std::string pattern =
      (std::filesystem::temp_directory_path() / ("textile_" + name + "_XXXXXX")).string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
  path_ = pattern;
}

TempDir::~TempDir() {
  // Inside a test: that test's outcome; outside (a suite's directory): whether any test failed.
  const ::testing::UnitTest* unit = ::testing::UnitTest::GetInstance();
  const bool failed = unit->current_test_info() ? ::testing::Test::HasFailure() : unit->Failed();
  if (failed) {
    std::fprintf(stderr, "test failed: keeping %s\n", path_.c_str());
    return;
  }
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

}  // namespace textile::testing
