#include "trimo/formats/text_file.h"

#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <iterator>

#include "trimo/util/file_check.h"

namespace trimo {

StatusOr<TextFile> TextFile::Read(const std::filesystem::path& path) {
  TRIMO_RETURN_IF_ERROR(CheckRegularFile(path));
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(fmt::format("{}: cannot open", path.string()));
  // Read at its size (growing a string as it reads would hold up to twice
  // the file at once).
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxTextFileBytes)
    return InvalidArgumentError(
        fmt::format("{}: {} bytes: more than a text file trimo reads ({} MiB)",
                    path.string(), size, kMaxTextFileBytes >> 20));
  std::string text;
  if (!ec) text.reserve(static_cast<size_t>(size));
  text.assign(std::istreambuf_iterator<char>(in),
              std::istreambuf_iterator<char>());
  if (text.size() > kMaxTextFileBytes)
    return InvalidArgumentError(
        fmt::format("{}: more than a text file trimo reads ({} MiB)",
                    path.string(), kMaxTextFileBytes >> 20));
  return FromText(path.string(), std::move(text));
}

TextFile TextFile::FromString(std::string name, std::string_view text) {
  return FromText(std::move(name), std::string(text));
}

TextFile TextFile::FromText(std::string name, std::string text) {
  TextFile file;
  file.name_ = std::move(name);
  file.text_ = std::move(text);
  const std::string_view all(file.text_);
  size_t start = 0;
  while (start < all.size()) {
    size_t end = all.find('\n', start);
    if (end == std::string_view::npos) end = all.size();
    size_t size = end - start;
    if (size > 0 && all[start + size - 1] == '\r') --size;
    file.lines_.emplace_back(static_cast<uint32_t>(start),
                             static_cast<uint32_t>(size));
    start = end + 1;
  }
  return file;
}

Status TextFile::ErrorAt(size_t index, const std::string& message) const {
  return InvalidArgumentError(
      fmt::format("{}:{}: {}", name_, index + 1, message));
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::vector<std::string_view> SplitOn(std::string_view line, char sep) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t end = line.find(sep, start);
    if (end == std::string_view::npos) {
      out.push_back(line.substr(start));
      return out;
    }
    out.push_back(line.substr(start, end - start));
    start = end + 1;
  }
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

bool ParseDouble(std::string_view token, double* out) {
  if (token.empty()) return false;
  // from_chars rejects a leading '+', which some writers emit.
  if (token.front() == '+') token.remove_prefix(1);
  const auto [ptr, ec] =
      std::from_chars(token.data(), token.data() + token.size(), *out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

bool ParseInt(std::string_view token, long long* out) {
  if (token.empty()) return false;
  if (token.front() == '+') token.remove_prefix(1);
  const auto [ptr, ec] =
      std::from_chars(token.data(), token.data() + token.size(), *out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

}  // namespace trimo
