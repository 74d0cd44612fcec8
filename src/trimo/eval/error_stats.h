#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace trimo {

// Running mean absolute error, spread and RMSE of error magnitudes.
struct ErrorStats {
  double sum = 0, sum2 = 0;
  int n = 0;
  void Add(double e) {
    sum += e;
    sum2 += e * e;
    ++n;
  }
  double Mae() const { return n ? sum / n : 0; }
  double Std() const {
    return n ? std::sqrt(std::max(0.0, sum2 / n - Mae() * Mae())) : 0;
  }
  double Rmse() const { return n ? std::sqrt(sum2 / n) : 0; }
};

}  // namespace trimo
