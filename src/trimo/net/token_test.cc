#include "trimo/net/token.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace trimo {
namespace {

TEST(Token, MatchesOnlyTheSameBytes) {
  EXPECT_TRUE(TokensMatch("secret", "secret"));
  EXPECT_FALSE(TokensMatch("secret", "secreT"));
  EXPECT_FALSE(TokensMatch("secret", "secre"));
  EXPECT_FALSE(TokensMatch("secret", "secrets"));
  EXPECT_FALSE(TokensMatch("secret", ""));
  // A prefix of the expected token padded with what stands in past its
  // end must not pass.
  EXPECT_FALSE(TokensMatch("ab", std::string("ab\0", 3)));
  EXPECT_FALSE(TokensMatch(std::string("ab\0", 3), "ab"));
  EXPECT_TRUE(TokensMatch(std::string("a\0b", 3), std::string("a\0b", 3)));
}

class TokenSources : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("TRIMO_TOKEN");
    dir_ = std::filesystem::temp_directory_path() /
           ("trimo_token_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    unsetenv("TRIMO_TOKEN");
    std::filesystem::remove_all(dir_);
  }
  std::string Write(const std::string& name, const std::string& text) {
    std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    chmod(path.c_str(), 0600);
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(TokenSources, FlagThenFileThenEnvironment) {
  setenv("TRIMO_TOKEN", "from-env", 1);
  EXPECT_EQ(*ResolveToken(std::string("from-flag"), std::nullopt), "from-flag");
  const std::string file = Write("token", "from-file\nsecond line\n");
  EXPECT_EQ(*ResolveToken(std::nullopt, file), "from-file");
  EXPECT_EQ(*ResolveToken(std::nullopt, std::nullopt), "from-env");
  // A file written on Windows.
  EXPECT_EQ(*ResolveToken(std::nullopt, Write("crlf", "t0k\r\n")), "t0k");
}

TEST_F(TokenSources, MissingEmptyOrBothAreErrorsThatSaySo) {
  auto none = ResolveToken(std::nullopt, std::nullopt);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("TRIMO_TOKEN"), std::string::npos);

  auto both = ResolveToken(std::string("a"), Write("t", "b\n"));
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.status().message().find("not both"), std::string::npos);

  auto empty = ResolveToken(std::nullopt, Write("empty", "\n"));
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("is empty"), std::string::npos);

  auto missing = ResolveToken(std::nullopt, (dir_ / "nope").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no such file"), std::string::npos);

  auto folder = ResolveToken(std::nullopt, dir_.string());
  ASSERT_FALSE(folder.ok());
  EXPECT_NE(folder.status().message().find("is a folder"), std::string::npos);

  setenv("TRIMO_TOKEN", "", 1);
  auto empty_env = ResolveToken(std::nullopt, std::nullopt);
  ASSERT_FALSE(empty_env.ok());
  EXPECT_NE(empty_env.status().message().find("TRIMO_TOKEN is empty"),
            std::string::npos);
}

}  // namespace
}  // namespace trimo
