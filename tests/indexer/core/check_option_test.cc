#include "indexer/core/check_option.h"

#include <string>

#include <gtest/gtest.h>

namespace textile {
namespace {

TEST(CheckOption, NamesTheOptionsTheFieldTheValueAndTheRule) {
  EXPECT_NO_THROW(CheckOption(true, "JobOptions", "chunk", 0, "at least 1"));
  try {
    CheckOption(false, "JobOptions", "chunk", 0, "at least 1");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "JobOptions.chunk = 0: must be at least 1");
  }
  EXPECT_THROW(CheckOption(false, "JobOptions", "write_path", std::string("fast"), "auto"),
               std::invalid_argument);
}

}  // namespace
}  // namespace textile
