// The main of every test executable (cmake/TextileHelpers.cmake, textile_add_test): GoogleTest's
// own, plus one line when tests were skipped and nothing failed, which is what ctest's
// SKIP_REGULAR_EXPRESSION looks for. gtest_discover_tests' default, "[  SKIPPED ]", also matches
// a suite whose SetUpTestSuite failed (GoogleTest 1.12 then skips the suite's tests and exits 1),
// so a fixture that cannot start its server was reported as skipped, not failed.
#include <cstdio>

#include <gtest/gtest.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  const int skipped = ::testing::UnitTest::GetInstance()->skipped_test_count();
  if (result == 0 && skipped > 0) std::printf("textile-tests: %d skipped, none failed\n", skipped);
  return result;
}
