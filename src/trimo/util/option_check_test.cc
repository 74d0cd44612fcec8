#include "trimo/util/option_check.h"

#include <gtest/gtest.h>

#include <cmath>

namespace trimo {
namespace {

TEST(CheckOption, NamesTheOptionItsValueAndItsRange) {
  EXPECT_TRUE(CheckOption("rate_hz", 30, OptionRange::Positive()).ok());
  EXPECT_TRUE(CheckOption("lag_s", 0, OptionRange::NotNegative()).ok());
  EXPECT_TRUE(CheckOption("n", 3, OptionRange::Within(3, 5)).ok());
  EXPECT_TRUE(CheckOption("n", 5, OptionRange::Within(3, 5)).ok());

  const Status zero = CheckOption("rate_hz", 0, OptionRange::Positive());
  EXPECT_EQ(zero.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(zero.message(), "option rate_hz is 0, not in (0, inf)");
  EXPECT_EQ(CheckOption("n", 6, OptionRange::Within(3, 5)).message(),
            "option n is 6, not in [3, 5]");
  EXPECT_EQ(CheckOption("bias_m", 0.5, {0, 0.5, false, true}).message(),
            "option bias_m is 0.5, not in [0, 0.5)");
  EXPECT_EQ(CheckOption("lag_s", -0.25, OptionRange::NotNegative()).message(),
            "option lag_s is -0.25, not in [0, inf)");
}

TEST(CheckOption, NotANumberAndInfinityAreOutOfRange) {
  EXPECT_FALSE(CheckOption("x", NAN, OptionRange()).ok());
  EXPECT_FALSE(CheckOption("x", NAN, OptionRange::NotNegative()).ok());
  EXPECT_FALSE(CheckOption("x", INFINITY, OptionRange::Within(0, 1e9)).ok());
  EXPECT_TRUE(CheckOption("x", INFINITY, OptionRange::Positive()).ok());
}

TEST(CheckOptions, TheFirstOptionOutOfRangeIsTheError) {
  EXPECT_TRUE(CheckOptions({{"a", 1, OptionRange::Positive()},
                            {"b", 2, OptionRange::Within(0, 2)}})
                  .ok());
  EXPECT_EQ(CheckOptions({{"a", 1, OptionRange::Positive()},
                          {"b", -1, OptionRange::NotNegative()},
                          {"c", -1, OptionRange::NotNegative()}})
                .message(),
            "option b is -1, not in [0, inf)");
}

}  // namespace
}  // namespace trimo
