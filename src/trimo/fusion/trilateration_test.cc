#include "trimo/fusion/trilateration.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "trimo/fusion/body_fusion.h"

namespace trimo {
namespace {

std::vector<double> Ranges(const std::vector<Eigen::Vector3d>& s,
                           const Eigen::Vector3d& p) {
  std::vector<double> r;
  r.reserve(s.size());
  for (const auto& x : s) r.push_back((p - x).norm());
  return r;
}

// Sensors at different heights: the equations fix all three axes.
const std::vector<Eigen::Vector3d> kSpread = {
    {2, 0.6, 0}, {0, 1.8, 2}, {-2, 1.0, 0}, {0, 0.4, -2}, {1.4, 2.2, -1.4}};
// The thesis's layout: one height.
const std::vector<Eigen::Vector3d> kCoplanar = {
    {1.41, 1, 1.41}, {-1.41, 1, 1.41}, {-1.41, 1, -1.41}, {1.41, 1, -1.41}};

TEST(Trilateration, ExactRangesGiveThePoint) {
  const Eigen::Vector3d p(0.3, 1.4, -0.2);
  const auto r = Ranges(kSpread, p);
  const Eigen::Vector3d far_reference(5, 5, 5);  // must not matter here
  TrilaterationSummary s;
  EXPECT_LT((TrilaterateLinear(kSpread, r, far_reference, &s) - p).norm(),
            1e-9);
  EXPECT_FALSE(s.rank_deficient);
  EXPECT_LT((TrilaterateGeometric(kSpread, r, far_reference, &s) - p).norm(),
            1e-9);
  EXPECT_LT((TrilaterateNls(kSpread, r, far_reference, {}, &s) - p).norm(),
            1e-9);
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.final_cost, 1e-18);
}

TEST(Trilateration, CoplanarSensorsTakeTheFreeAxisFromTheReference) {
  const Eigen::Vector3d p(0.2, 1.5, 0.1);
  const auto r = Ranges(kCoplanar, p);
  TrilaterationSummary s;
  const Eigen::Vector3d reference = p + Eigen::Vector3d(0.05, 0.1, -0.05);
  const Eigen::Vector3d lin = TrilaterateLinear(kCoplanar, r, reference, &s);
  EXPECT_TRUE(s.rank_deficient);
  // Horizontal from the ranges, vertical from the reference.
  EXPECT_NEAR(lin.x(), p.x(), 1e-9);
  EXPECT_NEAR(lin.z(), p.z(), 1e-9);
  EXPECT_NEAR(lin.y(), reference.y(), 1e-9);
  // Gauss-Newton then finds the point on the reference's side of the plane.
  const Eigen::Vector3d nls =
      TrilaterateNls(kCoplanar, r, reference, {1e-16, 100}, &s);
  EXPECT_LT((nls - p).norm(), 1e-6);
  const Eigen::Vector3d mirror(p.x(), 2 * 1.0 - p.y(), p.z());
  const Eigen::Vector3d other = TrilaterateNls(
      kCoplanar, r, mirror + Eigen::Vector3d(0, -0.1, 0), {1e-16, 100});
  EXPECT_LT((other - mirror).norm(),
            1e-6);  // the ranges cannot tell them apart
}

TEST(Trilateration, GeometricEqualsLinearAtTheLowerLimit) {
  // Thesis section 4.4: with the minimum number of sensors the linear
  // least squares and the geometric method give the same result.
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.02);
  const std::vector<Eigen::Vector3d> four(kSpread.begin(), kSpread.begin() + 4);
  for (int t = 0; t < 50; ++t) {
    auto r = Ranges(four, {0.1, 1.2, 0.3});
    for (double& x : r) x += noise(rng);
    const Eigen::Vector3d ref(0, 1, 0);
    EXPECT_LT(
        (TrilaterateGeometric(four, r, ref) - TrilaterateLinear(four, r, ref))
            .norm(),
        1e-9);
  }
}

TEST(Trilateration, SmallerThresholdMeansMoreIterationsAndNoMoreCost) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> mag(0.05, 0.15);
  int worse = 0;
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d p(0.2, 1.3, -0.1);
    auto r = Ranges(kSpread, p);
    for (double& x : r) x += (rng() % 2 ? 1 : -1) * mag(rng);
    int last_iterations = 0;
    double last_cost = 1e9;
    for (double c : {1.0, 1e-2, 1e-4, 1e-6}) {
      TrilaterationSummary s;
      TrilaterateNls(kSpread, r, p, {c, 100}, &s);
      EXPECT_GE(s.iterations, last_iterations);
      if (s.final_cost > last_cost + 1e-12) ++worse;
      last_iterations = s.iterations;
      last_cost = s.final_cost;
    }
  }
  EXPECT_LT(worse, 10);  // Gauss-Newton may overshoot, but rarely
}

TEST(Trilateration, AdjugateInverseMatchesEigen) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int t = 0; t < 100; ++t) {
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = u(rng);
    Eigen::Matrix3d inv;
    ASSERT_TRUE(InverseByAdjugate(m, &inv));
    EXPECT_LT((inv - m.inverse()).norm(), 1e-8 * m.inverse().norm());
  }
  Eigen::Matrix3d singular;
  singular << 1, 2, 3, 2, 4, 6, 0, 1, 1;
  Eigen::Matrix3d inv;
  EXPECT_FALSE(InverseByAdjugate(singular, &inv));
}

TEST(Trilateration, NlsReachesTheLeastSquaresMinimum) {
  // Noisy ranges: TrilaterateNls must end at a minimum of eq. 3.22, as
  // the cost computed here (not by the code under test) says: a zero
  // gradient by central differences, and no 1 cm step from it that lowers
  // the cost.
  const auto cost = [](const Eigen::Vector3d& x, const std::vector<double>& r) {
    double f = 0;
    for (size_t i = 0; i < kSpread.size(); ++i) {
      const double e = (x - kSpread[i]).norm() - r[i];
      f += e * e;
    }
    return f;
  };
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.03);
  std::uniform_real_distribution<double> unit(-1, 1);
  NlsOptions tight;
  tight.c_threshold = 1e-16;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d p(unit(rng), 1 + 0.5 * unit(rng), unit(rng));
    auto r = Ranges(kSpread, p);
    for (double& ri : r) ri += noise(rng);
    TrilaterationSummary s;
    const Eigen::Vector3d x = TrilaterateNls(kSpread, r, p, tight, &s);
    EXPECT_TRUE(s.converged) << trial;
    EXPECT_NEAR(s.final_cost, cost(x, r), 1e-12) << trial;
    const double h = 1e-6;
    Eigen::Vector3d grad;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d a = x, b = x;
      a[k] += h;
      b[k] -= h;
      grad[k] = (cost(a, r) - cost(b, r)) / (2 * h);
    }
    EXPECT_LT(grad.norm(), 1e-6) << trial;
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d step =
          0.01 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
      EXPECT_GE(cost(x + step, r), cost(x, r)) << trial;
    }
    // Noise of 3 cm per range leaves the point within a few of it.
    EXPECT_LT((x - p).norm(), 0.15) << trial;
  }
}

TEST(Trilateration, NlsOptionsNameTheBadValue) {
  NlsOptions o;
  EXPECT_TRUE(o.Check().ok());
  o.max_iterations = 0;
  EXPECT_EQ(o.Check().message(),
            "option max_iterations is 0, not in [1, 10000]");
  o = NlsOptions();
  o.c_threshold = -1e-4;
  EXPECT_EQ(o.Check().message(),
            "option c_threshold is -0.0001, not in (0, inf)");
  ThesisOptions thesis;
  thesis.nls.c_threshold = 0;
  EXPECT_FALSE(thesis.Check().ok());
}

TEST(Trilateration, DegenerateInputDoesNotAbort) {
  const std::vector<Eigen::Vector3d> one = {{0, 1, 0}};
  const std::vector<double> r = {1.0};
  TrilaterationSummary s;
  EXPECT_EQ(TrilaterateLinear(one, r, {1, 2, 3}, &s), Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(s.rank_deficient);
  const std::vector<Eigen::Vector3d> same = {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}};
  const std::vector<double> r3 = {1, 1, 1};
  const Eigen::Vector3d x = TrilaterateNls(same, r3, {0.5, 1, 0});
  EXPECT_TRUE(x.allFinite());
}

}  // namespace
}  // namespace trimo
