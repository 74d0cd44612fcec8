#include "trimo/util/data_dir.h"

#include <cstdlib>
#include <system_error>

namespace trimo {
namespace {

// `share/trimo/<name>` beside the running executable's `bin/`, if it is
// there: where `cmake --install` and the Debian package put it.
std::filesystem::path InstalledDir(const char* name) {
  std::error_code ec;
  const std::filesystem::path exe =
      std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const std::filesystem::path dir =
      exe.parent_path().parent_path() / "share" / "trimo" / name;
  return std::filesystem::is_directory(dir, ec) ? dir : std::filesystem::path();
}

}  // namespace

std::filesystem::path DataDir() {
  if (const char* env = std::getenv("TRIMO_DATA_DIR"); env && *env) {
    return env;
  }
  if (auto installed = InstalledDir("data"); !installed.empty()) {
    return installed;
  }
  return TRIMO_DATA_DIR_DEFAULT;
}

std::filesystem::path WebDir() {
  if (const char* env = std::getenv("TRIMO_WEB_DIR"); env && *env) {
    return env;
  }
  if (auto installed = InstalledDir("web"); !installed.empty()) {
    return installed;
  }
  return TRIMO_WEB_DIR_DEFAULT;
}

}  // namespace trimo
