#include "indexer/core/enum_names.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace textile {
namespace {

enum class Colour { kRed, kGreen, kBlue };

constexpr auto kColourNames = MakeEnumNames<Colour>(
    "colour", {{Colour::kRed, "red"}, {Colour::kGreen, "green"}, {Colour::kBlue, "blue"}},
    {{Colour::kRed, "rouge"}});

// Usable in constant expressions: tables feed constexpr arrays such as kAllMethods.
static_assert(kColourNames.size() == 3);
static_assert(kColourNames.Values()[2] == Colour::kBlue);
static_assert(kColourNames.Name(Colour::kGreen) == "green");
static_assert(*kColourNames.TryParse("rouge") == Colour::kRed);

TEST(EnumNames, ParsesNamesAndAliasesAndPrintsCanonicalNames) {
  for (Colour c : kColourNames.Values()) EXPECT_EQ(kColourNames.Parse(kColourNames.Name(c)), c);
  EXPECT_EQ(kColourNames.Parse("rouge"), Colour::kRed);
  EXPECT_EQ(kColourNames.Name(Colour::kRed), "red");
  EXPECT_EQ(kColourNames.Names(), (std::vector<std::string>{"red", "green", "blue"}));
  EXPECT_EQ(kColourNames.Joined(" | "), "red | green | blue");
  EXPECT_FALSE(kColourNames.TryParse("Red"));  // exact spelling only
  EXPECT_FALSE(kColourNames.TryParse(""));
}

TEST(EnumNames, UnknownNameListsTheKnownOnes) {
  try {
    kColourNames.Parse("purple");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown colour 'purple' (known: red, green, blue)");
  }
}

TEST(EnumNames, ValueOutsideTheTableIsAnError) {
  EXPECT_THROW(kColourNames.Name(static_cast<Colour>(7)), std::invalid_argument);
}

}  // namespace
}  // namespace textile
