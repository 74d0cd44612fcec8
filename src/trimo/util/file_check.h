#pragma once

#include <filesystem>
#include <string>

#include "trimo/util/status.h"

namespace trimo {

// OK if `path` is a file that can be read; otherwise an error that says
// what it is instead: missing, a folder, or something else (a device, a
// socket).
inline Status CheckRegularFile(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    return NotFoundError(path.string() + ": no such file");
  if (std::filesystem::is_directory(status))
    return InvalidArgumentError(path.string() +
                                " is a folder, not a file: give a file in it");
  if (!std::filesystem::is_regular_file(status))
    return InvalidArgumentError(path.string() + " is not a regular file");
  return Status::Ok();
}

}  // namespace trimo
