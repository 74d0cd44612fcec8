#include "trimo/util/status.h"

#include <iterator>

namespace trimo {

namespace {

// In the enum's order, one name per code.
constexpr const char* kCodeNames[] = {"OK",
                                      "INVALID_ARGUMENT",
                                      "NOT_FOUND",
                                      "ALREADY_EXISTS",
                                      "DATA_LOSS",
                                      "OUT_OF_RANGE",
                                      "FAILED_PRECONDITION",
                                      "PERMISSION_DENIED",
                                      "RESOURCE_EXHAUSTED",
                                      "UNAVAILABLE",
                                      "UNIMPLEMENTED",
                                      "INTERNAL"};
static_assert(std::size(kCodeNames) == kStatusCodeCount,
              "a status code without a name");

}  // namespace

const char* StatusCodeName(StatusCode code) {
  const auto i = static_cast<size_t>(code);
  return i < kStatusCodeCount ? kCodeNames[i] : "UNKNOWN";
}

std::string Status::ToString() const {
  if (ok()) return "OK";
  return std::string(StatusCodeName(code_)) + ": " + message_;
}

Status Status::WithContext(const std::string& context) const {
  if (ok()) return *this;
  return Status(code_, context + ": " + message_);
}

std::string PrintableText(const std::string& text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7f) {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace trimo
