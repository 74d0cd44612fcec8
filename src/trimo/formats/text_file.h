#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "trimo/util/status.h"

namespace trimo {

// A text file split into lines (LF or CRLF), with helpers that make every
// parse error name the file, the line and what was expected. Readers of
// outside formats (BVH, ASF/AMC, NTU, TRC) are built on it.
// The largest text file read (the line offsets are 32-bit): 1 GiB, far
// beyond any motion or calibration file.
inline constexpr size_t kMaxTextFileBytes = size_t{1} << 30;

class TextFile {
 public:
  static StatusOr<TextFile> Read(const std::filesystem::path& path);
  // For tests and in-memory data; `name` stands in for the path in errors.
  static TextFile FromString(std::string name, std::string_view text);

  const std::string& name() const { return name_; }
  size_t line_count() const { return lines_.size(); }
  // Line `index` (0-based) without its line ending; valid as long as the
  // file is.
  std::string_view line(size_t index) const {
    const auto [start, size] = lines_[index];
    return std::string_view(text_).substr(start, size);
  }

  // "file:line: message" as an InvalidArgument error; `index` is 0-based
  // and printed 1-based.
  Status ErrorAt(size_t index, const std::string& message) const;

 private:
  static TextFile FromText(std::string name, std::string text);

  std::string name_;
  // The whole text once, and where each line is in it (offsets, not
  // views: a moved short string moves its characters): about 1.1 bytes
  // per byte of file, where a string per line took 3.5 for short lines.
  std::string text_;
  std::vector<std::pair<uint32_t, uint32_t>> lines_;
};

// Splits on spaces and tabs, dropping empty fields.
std::vector<std::string_view> SplitWhitespace(std::string_view line);
// Splits on one character, keeping empty fields.
std::vector<std::string_view> SplitOn(std::string_view line, char sep);
std::string_view Trim(std::string_view s);

// Whole-token number parsing: "1.5x" and "" fail, "nan" and "inf" parse
// (callers decide whether they are allowed).
bool ParseDouble(std::string_view token, double* out);
bool ParseInt(std::string_view token, long long* out);

}  // namespace trimo
