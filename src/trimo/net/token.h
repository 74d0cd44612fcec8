#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "trimo/util/status.h"

namespace trimo {

// Whether a presented token is the expected one, in time that depends only
// on the presented token's length: how long the comparison takes tells a
// guesser nothing about how many of its bytes were right.
bool TokensMatch(std::string_view expected, std::string_view presented);

// The session token from, in this order: --token (`flag`), --token-file
// (`file`: its first line; a file that others may read is warned about,
// as ssh does for keys) or the TRIMO_TOKEN environment variable. A command
// line is readable by every user of the machine (ps), a file or the
// environment is not. An error if none is given, if both the flag and the
// file are, or if the token is empty.
StatusOr<std::string> ResolveToken(const std::optional<std::string>& flag,
                                   const std::optional<std::string>& file);

}  // namespace trimo
