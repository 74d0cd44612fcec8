#include "trimo/fusion/fuser.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace trimo {
namespace {

const std::vector<Eigen::Vector3d> kSensors = {{1.41, 1, 1.41},
                                               {-1.41, 1, 1.41},
                                               {-1.41, 1, -1.41},
                                               {1.41, 1, -1.41},
                                               {0, 2.2, 2}};

// Views drawn from exactly the model the fuser assumes: the depth bias
// toward the sensor and ray-aligned Gaussian noise.
std::vector<JointView> ModelViews(JointType joint, const Eigen::Vector3d& truth,
                                  size_t n, const FusionOptions& o,
                                  std::mt19937& rng) {
  std::normal_distribution<double> n01(0, 1);
  std::vector<JointView> views;
  for (size_t i = 0; i < n; ++i) {
    JointView v;
    v.sensor_in_world = kSensors[i % kSensors.size()];
    v.state = TrackingState::kTracked;
    // The information matrix at the true point defines the noise.
    JointView at_truth = v;
    at_truth.point_in_world = truth;
    const ViewModel m = ModelView(joint, at_truth, o);
    const Eigen::Matrix3d cov = m.information.inverse();
    const Eigen::Matrix3d l = cov.llt().matrixL();
    const Eigen::Vector3d ray = (truth - v.sensor_in_world).normalized();
    const double bias = o.depth_bias_m[static_cast<size_t>(ClassOf(joint))];
    v.point_in_world =
        truth - bias * ray + l * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    views.push_back(v);
  }
  return views;
}

TEST(Fuser, ReachesTheCramerRaoBoundForGaussianErrors) {
  const FusionOptions o;
  std::mt19937 rng(11);
  const Eigen::Vector3d truth(0.1, 1.2, -0.1);
  for (size_t n : {size_t{3}, size_t{4}, size_t{5}}) {
    double sum2 = 0;
    const int trials = 4000;
    std::vector<Eigen::Matrix3d> info;
    for (size_t i = 0; i < n; ++i) {
      JointView v{truth, kSensors[i], TrackingState::kTracked};
      info.push_back(ModelView(JointType::kElbowLeft, v, o).information);
    }
    const double bound = CramerRaoRmse(info);
    for (int t = 0; t < trials; ++t) {
      const auto views = ModelViews(JointType::kElbowLeft, truth, n, o, rng);
      const FusedJoint f = FuseJoint(JointType::kElbowLeft, views, o);
      ASSERT_TRUE(f.valid);
      sum2 += (f.position - truth).squaredNorm();
    }
    const double rmse = std::sqrt(sum2 / trials);
    EXPECT_LT(rmse, 1.10 * bound) << n << " views";
    EXPECT_GT(rmse, 0.90 * bound) << n << " views";
  }
}

TEST(Fuser, CovarianceMatchesTheScatter) {
  const FusionOptions o;
  std::mt19937 rng(12);
  const Eigen::Vector3d truth(0, 1.0, 0);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d reported = Eigen::Matrix3d::Zero();
  const int trials = 4000;
  for (int t = 0; t < trials; ++t) {
    const FusedJoint f =
        FuseJoint(JointType::kSpineMid,
                  ModelViews(JointType::kSpineMid, truth, 4, o, rng), o);
    const Eigen::Vector3d e = f.position - truth;
    scatter += e * e.transpose() / trials;
    reported += f.covariance / trials;
  }
  EXPECT_NEAR(scatter.trace(), reported.trace(), 0.1 * reported.trace());
}

TEST(Fuser, OutlierViewIsRejected) {
  const FusionOptions o;
  std::mt19937 rng(13);
  const Eigen::Vector3d truth(0.2, 1.1, 0.0);
  double worst = 0;
  for (int t = 0; t < 200; ++t) {
    auto views = ModelViews(JointType::kWristLeft, truth, 5, o, rng);
    const size_t bad = static_cast<size_t>(t % 5);
    std::vector<JointView> good;
    for (size_t i = 0; i < views.size(); ++i) {
      if (i != bad) good.push_back(views[i]);
    }
    // Some 25 sigmas off.
    views[bad].point_in_world += Eigen::Vector3d(0.6, -0.7, 0.4);
    const FusedJoint f = FuseJoint(JointType::kWristLeft, views, o);
    EXPECT_EQ(f.views_used, 4);
    // As if the outlier had never been there.
    worst = std::max(
        worst, (f.position - FuseJoint(JointType::kWristLeft, good, o).position)
                   .norm());
  }
  EXPECT_LT(worst, 0.01);
}

TEST(Fuser, InferredViewsCountLess) {
  FusionOptions o;
  const Eigen::Vector3d truth(0, 1.0, 0);
  std::vector<JointView> views = {{truth, kSensors[0], TrackingState::kTracked},
                                  {truth + Eigen::Vector3d(0.15, 0, 0),
                                   kSensors[1], TrackingState::kInferred}};
  const FusedJoint f = FuseJoint(JointType::kSpineMid, views, o);
  // The tracked view dominates: the fused point is within 3.5 cm of it,
  // under a quarter of the way to the Inferred view 15 cm off.
  EXPECT_LT((f.position - views[0].point_in_world).norm(), 0.035);
  o.use_inferred = false;
  EXPECT_EQ(FuseJoint(JointType::kSpineMid, views, o).views_used, 1);
  views[0].state = TrackingState::kNotTracked;
  EXPECT_FALSE(FuseJoint(JointType::kSpineMid, views, o).valid);
}

TEST(Fuser, DepthBiasIsRemovedAlongTheRay) {
  const FusionOptions o;
  const Eigen::Vector3d sensor(0, 1, 3);
  const JointView v{{0, 1, 1}, sensor, TrackingState::kTracked};
  const FusedJoint f =
      FuseJoint(JointType::kSpineMid, std::vector<JointView>{v}, o);
  EXPECT_LT((f.position - Eigen::Vector3d(0, 1, 1 - o.depth_bias_m[0])).norm(),
            1e-9);
}

TEST(Fuser, InnerLoopDoesNotAllocate) {
  const FusionOptions o;
  std::mt19937 rng(14);
  const auto views = ModelViews(JointType::kHead, {0, 1.6, 0}, 16, o, rng);
  Eigen::internal::set_is_malloc_allowed(false);
  const FusedJoint f = FuseJoint(JointType::kHead, views, o);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(f.valid);
  EXPECT_EQ(f.views_used, 16);
}

TEST(Fuser, BadInputGivesNoEstimateNotACrash) {
  const FusionOptions o;
  std::vector<JointView> views = {
      {{NAN, 0, 0}, {0, 1, 2}, TrackingState::kTracked}};
  EXPECT_FALSE(FuseJoint(JointType::kHead, views, o).valid);
  EXPECT_FALSE(FuseJoint(JointType::kHead, {}, o).valid);
  EXPECT_TRUE(o.Check().ok());
  FusionOptions bad;
  bad.huber_k = 3;
  bad.gate = 3;  // the gate must lie beyond the Huber threshold
  EXPECT_EQ(bad.Check().message(), "option gate is 3, not in (3, inf)");
  bad = FusionOptions();
  bad.sigma_along_m[2] = NAN;
  EXPECT_NE(bad.Check().message().find("option sigma_along_m[2] is nan"),
            std::string::npos)
      << bad.Check().message();
}

}  // namespace
}  // namespace trimo
