#pragma once

#include <array>
#include <cstdint>

namespace trimo {

// A distribution of positive quantities (latencies, clock errors) in a
// fixed amount of memory: log-spaced bins, 40 per decade from 10 ns to
// 1000 s, so that a quantile is known within 3 % of its value however long
// a session runs (values outside the range count in the end bins). Values
// at or below zero count in the first bin.
class LogHistogram {
 public:
  void Add(double x);
  uint64_t count() const { return count_; }
  double max() const { return max_; }
  // The q-quantile (0..1; the value below which a share q of the values
  // lie), at the geometric middle of its bin; 0 when empty.
  double Quantile(double q) const;

  static constexpr double kMin = 1e-8;
  static constexpr int kBinsPerDecade = 40;
  static constexpr int kDecades = 11;
  static constexpr int kBins = kBinsPerDecade * kDecades;

 private:
  std::array<uint64_t, kBins> bins_{};
  uint64_t count_ = 0;
  double max_ = 0;
};

}  // namespace trimo
