#include "trimo/util/data_dir.h"

#include <cstdlib>

namespace trimo {

std::filesystem::path DataDir() {
  if (const char* env = std::getenv("TRIMO_DATA_DIR"); env && *env) {
    return env;
  }
  return TRIMO_DATA_DIR_DEFAULT;
}

std::filesystem::path WebDir() {
  if (const char* env = std::getenv("TRIMO_WEB_DIR"); env && *env) {
    return env;
  }
  return TRIMO_WEB_DIR_DEFAULT;
}

}  // namespace trimo
