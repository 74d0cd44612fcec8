#include "trimo/util/histogram.h"

#include <algorithm>
#include <cmath>

namespace trimo {

void LogHistogram::Add(double x) {
  int bin = 0;
  if (x > kMin) {
    bin = static_cast<int>(std::floor(std::log10(x / kMin) * kBinsPerDecade));
    bin = std::clamp(bin, 0, kBins - 1);
  }
  ++bins_[static_cast<size_t>(bin)];
  ++count_;
  max_ = std::max(max_, x);
}

double LogHistogram::Quantile(double q) const {
  if (count_ == 0) return 0;
  // The smallest bin whose cumulative count reaches q of all (at least
  // one value).
  const double want = std::max(
      1.0, std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<size_t>(b)];
    if (static_cast<double>(seen) >= want) {
      const double mid = kMin * std::pow(10.0, (b + 0.5) / kBinsPerDecade);
      return std::min(mid, max_);
    }
  }
  return max_;
}

}  // namespace trimo
