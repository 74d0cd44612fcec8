#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace trimo::testing {

inline void ExpectNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

// The position of the point called `name` in a reader's parallel lists of
// point names and positions; a test failure (and the origin) if it has none.
inline Eigen::Vector3d PointNamed(const std::vector<std::string>& names,
                                  const std::vector<Eigen::Vector3d>& points,
                                  const std::string& name) {
  for (size_t i = 0; i < names.size() && i < points.size(); ++i) {
    if (names[i] == name) return points[i];
  }
  ADD_FAILURE() << "no point " << name;
  return Eigen::Vector3d::Zero();
}

}  // namespace trimo::testing
