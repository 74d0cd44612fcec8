#include "trimo/util/status.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace trimo {
namespace {

StatusOr<int> ParsePositive(int v) {
  if (v <= 0) return InvalidArgumentError("value " + std::to_string(v));
  return v;
}

Status UsesMacros(int v, int* out) {
  TRIMO_ASSIGN_OR_RETURN(const int parsed, ParsePositive(v));
  *out = parsed * 2;
  return Status::Ok();
}

TEST(Status, OkByDefault) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.ToString(), "OK");
}

TEST(Status, EveryCodeHasItsOwnName) {
  // The names in the enum's order, written out here as the header spells
  // the codes (kFailedPrecondition is "FAILED_PRECONDITION").
  EXPECT_STREQ(StatusCodeName(StatusCode::kOk), "OK");
  EXPECT_STREQ(StatusCodeName(StatusCode::kFailedPrecondition),
               "FAILED_PRECONDITION");
  EXPECT_STREQ(StatusCodeName(StatusCode::kInternal), "INTERNAL");
  std::set<std::string> names;
  for (size_t i = 0; i < kStatusCodeCount; ++i) {
    const std::string name = StatusCodeName(static_cast<StatusCode>(i));
    EXPECT_NE(name, "UNKNOWN") << "code " << i;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), kStatusCodeCount);
  EXPECT_STREQ(StatusCodeName(static_cast<StatusCode>(kStatusCodeCount)),
               "UNKNOWN");
}

TEST(Status, ToStringNamesCodeAndMessage) {
  const Status s = DataLossError("tail cut");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.ToString(), "DATA_LOSS: tail cut");
  EXPECT_EQ(s.WithContext("rec.trec").message(), "rec.trec: tail cut");
}

TEST(StatusOr, HoldsValueOrError) {
  auto good = ParsePositive(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  auto bad = ParsePositive(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
}

TEST(StatusOr, OkStatusIsRejected) {
  StatusOr<int> s{Status::Ok()};
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInternal);
}

TEST(StatusMacros, PropagateErrors) {
  int out = 0;
  EXPECT_TRUE(UsesMacros(4, &out).ok());
  EXPECT_EQ(out, 8);
  EXPECT_EQ(UsesMacros(0, &out).message(), "value 0");
}

}  // namespace
}  // namespace trimo

namespace trimo {
namespace {

TEST(PrintableText, EscapesControlCharactersKeepsTheRest) {
  EXPECT_EQ(PrintableText("a\x1b[31mb"), "a\\x1b[31mb");
  EXPECT_EQ(PrintableText("tab\tnew\nline"), "tab\tnew\nline");
  EXPECT_EQ(PrintableText(std::string("nul\0bell\a del\x7f", 14)),
            "nul\\x00bell\\x07 del\\x7f");
  EXPECT_EQ(PrintableText("Grüße"), "Grüße");
}

}  // namespace
}  // namespace trimo
