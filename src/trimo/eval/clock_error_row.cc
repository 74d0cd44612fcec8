#include "trimo/eval/clock_error_row.h"

#include <algorithm>
#include <numeric>

#include "trimo/util/quantile.h"

namespace trimo {
namespace {

// The thesis's error ranges, [low, high) seconds.
struct ErrorRange {
  const char* key;
  const char* header;
  double low_s, high_s;
};
constexpr ErrorRange kRanges[] = {{"bin_0_2ms", "(0,2) ms", 0, 0.002},
                                  {"bin_2_4ms", "[2,4)", 0.002, 0.004},
                                  {"bin_4_11ms", "[4,11)", 0.004, 0.011},
                                  {"bin_11ms_up", ">= 11", 0.011, 1e9}};

}  // namespace

std::vector<EvalColumn> ClockErrorColumns() {
  std::vector<EvalColumn> columns = {{"frames", "frames", 1, 0}};
  for (const ErrorRange& r : kRanges)
    columns.push_back({r.key, r.header, 1, 4});
  columns.insert(columns.end(), {{"mae_s", "mean (ms)", 1e3, 3},
                                 {"p99_s", "p99 (ms)", 1e3, 3},
                                 {"p99_steady_ms", "p99 after 2 s", 1, 3},
                                 {"max_s", "max (ms)", 1e3, 3}});
  return columns;
}

nlohmann::json ClockErrorFields(std::vector<double> errors_s,
                                std::vector<double> steady_errors_s) {
  std::sort(errors_s.begin(), errors_s.end());
  std::sort(steady_errors_s.begin(), steady_errors_s.end());
  const double n = static_cast<double>(errors_s.size());
  nlohmann::json fields = {{"frames", errors_s.size()}};
  for (const ErrorRange& r : kRanges) {
    const auto in_range =
        std::count_if(errors_s.begin(), errors_s.end(),
                      [&](double x) { return x >= r.low_s && x < r.high_s; });
    fields[r.key] = n > 0 ? static_cast<double>(in_range) / n : 0.0;
  }
  const double p99_s = LowerQuantileOfSorted(errors_s, 0.99);
  const double max_s = errors_s.empty() ? 0.0 : errors_s.back();
  fields["mae_s"] =
      n > 0 ? std::accumulate(errors_s.begin(), errors_s.end(), 0.0) / n : 0.0;
  fields["p50_ms"] = 1000 * LowerQuantileOfSorted(errors_s, 0.5);
  fields["p99_s"] = p99_s;
  fields["p99_ms"] = 1000 * p99_s;
  fields["p99_steady_ms"] = 1000 * LowerQuantileOfSorted(steady_errors_s, 0.99);
  fields["max_s"] = max_s;
  fields["max_ms"] = 1000 * max_s;
  return fields;
}

}  // namespace trimo
