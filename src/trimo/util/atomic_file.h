#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "trimo/util/status.h"

namespace trimo {

// Writes `contents` to `path` through `path`.tmp and a rename, so that a
// reader never sees half a file and a failed write leaves the old one.
inline Status WriteFileAtomically(const std::filesystem::path& path,
                                  const std::string& contents) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) return UnavailableError("cannot write " + tmp.string());
    out << contents;
    out.close();
    if (!out) return UnavailableError("cannot write " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    return UnavailableError("cannot rename " + tmp.string() + " to " +
                            path.string() + ": " + ec.message());
  }
  return Status::Ok();
}

}  // namespace trimo
