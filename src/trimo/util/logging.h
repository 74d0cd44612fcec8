#pragma once

#include <cstdint>
#include <string>

#include "trimo/util/status.h"

namespace trimo {

// Sets up spdlog for a command: messages go to stderr (stdout is kept for
// results and --json), at `level` ("trace", "debug", "info", "warn",
// "error", "off").
Status SetUpLogging(const std::string& level);

// A problem that repeats is logged the first time and every `every`th
// (`count` counts it, this time included).
inline bool WorthLogging(uint64_t count, uint64_t every) {
  return count == 1 || (every > 0 && count % every == 0);
}

}  // namespace trimo
