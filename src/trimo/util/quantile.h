#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace trimo {

// The q-quantile (0..1) of `values`, interpolated linearly between the
// order statistics around q * (n - 1); 0 if there are none. Takes the
// values by copy, as it reorders them.
inline double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double at =
      std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto below = static_cast<size_t>(std::floor(at));
  const size_t above = std::min(below + 1, values.size() - 1);
  const double f = at - static_cast<double>(below);
  return values[below] * (1 - f) + values[above] * f;
}

inline double Median(std::vector<double> values) {
  return Quantile(std::move(values), 0.5);
}

// The order statistic at floor(q * (n - 1)) of values already sorted
// ascending, not interpolated; 0 if there are none. The evaluations'
// tables use this rule (their published figures are by it).
inline double LowerQuantileOfSorted(const std::vector<double>& sorted,
                                    double q) {
  if (sorted.empty()) return 0;
  const double at =
      std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  return sorted[static_cast<size_t>(at)];
}

}  // namespace trimo
