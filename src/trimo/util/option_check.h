#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <string_view>

#include "trimo/util/status.h"

namespace trimo {

// The range an option's value must lie in; an open end leaves the bound
// itself out.
struct OptionRange {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  bool low_open = false;
  bool high_open = false;

  static OptionRange Positive() { return {0, kInf, true, false}; }
  static OptionRange NotNegative() { return {0, kInf, false, false}; }
  static OptionRange AtLeast(double low) { return {low, kInf, false, false}; }
  static OptionRange Within(double low, double high) {
    return {low, high, false, false};
  }
  static constexpr double kInf = std::numeric_limits<double>::infinity();
};

// One wording for every options struct's Check(): ok, or "NAME is VALUE,
// not in [LOW, HIGH]" (NaN is in no range).
inline Status CheckOption(std::string_view name, double value,
                          const OptionRange& range) {
  const bool above = range.low_open ? value > range.low : value >= range.low;
  const bool below = range.high_open ? value < range.high : value <= range.high;
  if (above && below) return Status::Ok();
  auto end = [](double v) {
    return std::isinf(v) ? std::string(v < 0 ? "-inf" : "inf")
                         : fmt::format("{:g}", v);
  };
  return InvalidArgumentError(fmt::format(
      "option {} is {:g}, not in {}{}, {}{}", name, value,
      range.low_open || std::isinf(range.low) ? "(" : "[", end(range.low),
      end(range.high), range.high_open || std::isinf(range.high) ? ")" : "]"));
}

// Several options at once, in order: the first out of its range is the
// error. Integers and sizes are checked as doubles (exact below 2^53).
struct NamedOption {
  std::string_view name;
  double value;
  OptionRange range;
};
inline Status CheckOptions(std::initializer_list<NamedOption> options) {
  for (const NamedOption& o : options)
    TRIMO_RETURN_IF_ERROR(CheckOption(o.name, o.value, o.range));
  return Status::Ok();
}

// Each element of an array option (one value per joint class, say), named
// NAME[k].
template <typename Array>
Status CheckEach(std::string_view name, const Array& values,
                 const OptionRange& range) {
  for (size_t k = 0; k < values.size(); ++k)
    TRIMO_RETURN_IF_ERROR(
        CheckOption(fmt::format("{}[{}]", name, k), values[k], range));
  return Status::Ok();
}

}  // namespace trimo
