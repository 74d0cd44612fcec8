#include "trimo/net/token.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <cstdlib>
#include <fstream>

#include "trimo/util/file_check.h"

namespace trimo {

bool TokensMatch(std::string_view expected, std::string_view presented) {
  // Every presented byte is compared (against the expected one, or a
  // stand-in past its end), and the differences accumulated without a
  // branch.
  unsigned char difference = expected.size() == presented.size() ? 0 : 1;
  for (size_t i = 0; i < presented.size(); ++i) {
    const unsigned char e =
        i < expected.size() ? static_cast<unsigned char>(expected[i]) : 0;
    difference |= static_cast<unsigned char>(
        e ^ static_cast<unsigned char>(presented[i]));
  }
  return difference == 0;
}

StatusOr<std::string> ResolveToken(const std::optional<std::string>& flag,
                                   const std::optional<std::string>& file) {
  if (flag && file)
    return InvalidArgumentError("give --token or --token-file, not both");
  std::string token;
  if (flag) {
    token = *flag;
  } else if (file) {
    TRIMO_RETURN_IF_ERROR(CheckRegularFile(*file));
    std::ifstream in(*file);
    if (!in || !std::getline(in, token))
      return NotFoundError(fmt::format("cannot read the token from {}", *file));
    if (!token.empty() && token.back() == '\r') token.pop_back();
    struct stat st {};
    if (::stat(file->c_str(), &st) == 0 && (st.st_mode & (S_IRWXG | S_IRWXO)))
      spdlog::warn("token file {} can be read by other users (chmod 600 it)",
                   *file);
  } else if (const char* env = std::getenv("TRIMO_TOKEN")) {
    token = env;
  } else {
    return InvalidArgumentError(
        "no token: give --token-file FILE, set TRIMO_TOKEN, or --token");
  }
  if (token.empty())
    return InvalidArgumentError(
        flag ? "the token is empty"
             : (file ? fmt::format("the token file {} is empty", *file)
                     : std::string("TRIMO_TOKEN is empty")));
  return token;
}

}  // namespace trimo
