#include "trimo/util/histogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace trimo {
namespace {

// The exact quantile by the same rule: the smallest value with at least
// a share q of all at or below it.
double ExactQuantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(
      std::max(1.0, std::ceil(q * static_cast<double>(v.size()))));
  return v[k - 1];
}

TEST(LogHistogram, QuantilesWithinTheBinWidthOfTheExactOnes) {
  // Latencies: log-normal around 0.3 ms, a tail to tens of ms.
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> latency(std::log(3e-4), 1.0);
  LogHistogram h;
  std::vector<double> all;
  for (int i = 0; i < 200000; ++i) {
    const double x = latency(rng);
    h.Add(x);
    all.push_back(x);
  }
  EXPECT_EQ(h.count(), all.size());
  // One bin is a factor 10^(1/40) = 1.059 wide; its middle is within
  // 3 % of any value in it.
  for (double q : {0.01, 0.5, 0.9, 0.99, 0.999}) {
    const double exact = ExactQuantile(all, q);
    EXPECT_NEAR(h.Quantile(q) / exact, 1.0, 0.03) << q;
  }
  EXPECT_EQ(h.max(), *std::max_element(all.begin(), all.end()));
}

TEST(LogHistogram, EmptyZeroAndOutOfRange) {
  LogHistogram h;
  EXPECT_EQ(h.Quantile(0.5), 0);
  h.Add(0);
  h.Add(-1);
  EXPECT_LE(h.Quantile(0.99), 2 * LogHistogram::kMin);
  h.Add(1e9);  // beyond the last bin: counted there, the max kept
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.max(), 1e9);
  EXPECT_GT(h.Quantile(1.0), 900);
}

}  // namespace
}  // namespace trimo
