#include "trimo/kinematics/gait.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

namespace trimo {
namespace {

using J = JointType;

// An idealised walk at 30 Hz: the pelvis moves at `speed` along
// `direction`; each foot rests on the floor for 60 % of a stride of
// `stride_s` and swings forward at a constant speed for the rest, the
// right foot half a stride after the left. With the foot still on the
// floor from heel strike to toe-off and moving faster than the pelvis in
// between, the ankle is furthest ahead of the pelvis exactly at heel
// strike and the foot furthest behind exactly at toe-off.
struct Walk {
  double speed = 1.2, stride_s = 1.1, stance = 0.6, seconds = 12;
  Eigen::Vector3d direction = Eigen::Vector3d(std::cos(0.5), 0, std::sin(0.5));
  double noise_m = 0;

  double StrideLength() const { return speed * stride_s; }
  // The foot's distance along the path at time t; it strikes at
  // t = phase * stride_s + k * stride_s.
  double FootAlong(double t, double phase) const {
    const double cycles = t / stride_s - phase;
    const double k = std::floor(cycles);
    const double f = cycles - k;  // 0 at heel strike
    const double planted = (k + phase) * StrideLength() + 0.3;
    if (f < stance) return planted;
    return planted + StrideLength() * (f - stance) / (1 - stance);
  }
  void Make(std::vector<double>* t_s, std::vector<SkeletonSample>* frames,
            uint32_t seed = 1) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0, 1);
    auto noisy = [&](Eigen::Vector3d p) {
      if (noise_m > 0) p += noise_m * Eigen::Vector3d(n(rng), n(rng), n(rng));
      return p;
    };
    // The walker's right: forward x up (x forward, y up, z right).
    const Eigen::Vector3d right =
        direction.cross(Eigen::Vector3d::UnitY()).normalized();
    for (int i = 0; i < static_cast<int>(seconds * 30); ++i) {
      const double t = i / 30.0;
      SkeletonSample s{};
      auto set = [&](J j, const Eigen::Vector3d& p) {
        s[Index(j)].valid = true;
        s[Index(j)].position = noisy(p);
      };
      const Eigen::Vector3d pelvis =
          speed * t * direction + Eigen::Vector3d(0, 0.95, 0);
      set(J::kSpineBase, pelvis + Eigen::Vector3d(0, 0.05, 0));
      set(J::kHipLeft, pelvis - 0.09 * right);
      set(J::kHipRight, pelvis + 0.09 * right);
      for (const auto& [ankle, foot, phase, side] :
           {std::tuple{J::kAnkleLeft, J::kFootLeft, 0.0, -1.0},
            std::tuple{J::kAnkleRight, J::kFootRight, 0.5, 1.0}}) {
        const Eigen::Vector3d a = FootAlong(t, phase) * direction +
                                  0.09 * side * right +
                                  Eigen::Vector3d(0, 0.08, 0);
        set(ankle, a);
        set(foot, a + 0.12 * direction - Eigen::Vector3d(0, 0.05, 0));
      }
      t_s->push_back(t);
      frames->push_back(s);
    }
  }
};

TEST(GaitTest, FindsTheStridesOfAnIdealisedWalk) {
  const Walk walk;
  std::vector<double> t;
  std::vector<SkeletonSample> frames;
  walk.Make(&t, &frames);
  GaitOptions o;
  o.smoothing_s = 0;
  const auto gait = AnalyseGait(t, frames, nullptr, o);
  ASSERT_TRUE(gait.ok()) << gait.status().ToString();
  // Heel strikes at k * 1.1 s (left) and 0.55 + k * 1.1 s (right); strides
  // need a quarter of a second of walking before and after their events.
  EXPECT_GE(gait->parameters.strides, 16);
  for (const GaitEvent& e : gait->events) {
    const double phase = e.side == BodySide::kLeft ? 0 : 0.5;
    const double at = e.heel_strike ? phase : phase + walk.stance;
    const double cycles = e.t_s / walk.stride_s - at;
    EXPECT_NEAR(cycles, std::round(cycles), 0.5 / 30 / walk.stride_s)
        << (e.heel_strike ? "heel strike" : "toe-off") << " at " << e.t_s;
  }
  const GaitParameters& p = gait->parameters;
  EXPECT_NEAR(p.stride_time_s, walk.stride_s, 0.005);
  EXPECT_NEAR(p.cadence_steps_per_min, 120 / walk.stride_s, 0.5);
  EXPECT_NEAR(p.stride_length_m, walk.StrideLength(), 0.01);
  EXPECT_NEAR(p.step_length_m, walk.StrideLength() / 2, 0.01);
  EXPECT_NEAR(p.stance_share, walk.stance, 0.02);
  EXPECT_NEAR(p.walking_speed_mps, walk.speed, 0.01);
}

// With 1 cm of noise on every joint and the default smoothing, the issue's
// targets: cadence within 2 %, step length within 3 cm, stride time within
// 20 ms.
TEST(GaitTest, NoisyJointsStillGiveTheGaitWithinItsTargets) {
  Walk walk;
  walk.noise_m = 0.01;
  std::vector<double> t;
  std::vector<SkeletonSample> frames;
  walk.Make(&t, &frames, 4);
  const auto gait = AnalyseGait(t, frames, nullptr, GaitOptions{});
  ASSERT_TRUE(gait.ok()) << gait.status().ToString();
  const GaitParameters& p = gait->parameters;
  EXPECT_GE(p.strides, 14);
  EXPECT_NEAR(p.cadence_steps_per_min, 120 / walk.stride_s,
              0.02 * 120 / walk.stride_s);
  EXPECT_NEAR(p.step_length_m, walk.StrideLength() / 2, 0.03);
  EXPECT_NEAR(p.stride_time_s, walk.stride_s, 0.02);
}

// The cycle curves are a coordinate sampled from each heel strike to the
// next: a knee that follows the cycle exactly gives its own curve, with no
// spread.
TEST(GaitTest, CycleCurvesFollowTheCycle) {
  const Walk walk;
  std::vector<double> t;
  std::vector<SkeletonSample> frames;
  walk.Make(&t, &frames);
  CoordinateTrack track;
  auto knee = [&](double time) {
    return 30 + 25 * std::sin(2 * std::numbers::pi * time / walk.stride_s);
  };
  for (double time : t) {
    Coordinates q{};
    q[Index(Coordinate::kKneeAngleL)] = knee(time) * std::numbers::pi / 180;
    track.t_s.push_back(time);
    track.q.push_back(q);
  }
  GaitOptions o;
  o.smoothing_s = 0;
  const auto gait = AnalyseGait(t, frames, &track, o);
  ASSERT_TRUE(gait.ok());
  const CycleCurve* left_knee = nullptr;
  for (const CycleCurve& c : gait->curves) {
    if (c.coordinate == Coordinate::kKneeAngleL) left_knee = &c;
  }
  ASSERT_NE(left_knee, nullptr);
  EXPECT_GE(left_knee->strides, 8);
  for (int i = 0; i < kCyclePoints; i += 10) {
    // Left heel strikes at whole strides: the cycle's phase is i %.
    EXPECT_NEAR(left_knee->mean_deg[i], knee(walk.stride_s * i / 100.0), 1.0)
        << i << " %";
    EXPECT_LT(left_knee->std_deg[i], 1.0);
  }
  // Six curves: hip, knee and ankle of both sides.
  EXPECT_EQ(gait->curves.size(), 6u);
}

// Stepping backward (a clip played in reverse) is not walking: its events
// come the other way round.
TEST(GaitTest, WalkingBackwardIsNotWalking) {
  Walk walk;
  walk.direction = -walk.direction;
  std::vector<double> t;
  std::vector<SkeletonSample> frames;
  walk.Make(&t, &frames);
  // The hips as the forward walker's: facing against the travel.
  for (SkeletonSample& s : frames)
    std::swap(s[Index(J::kHipLeft)], s[Index(J::kHipRight)]);
  const auto gait = AnalyseGait(t, frames, nullptr, GaitOptions{});
  EXPECT_FALSE(gait.ok());
}

TEST(GaitTest, StandingStillIsNotWalking) {
  Walk walk;
  walk.speed = 0;
  std::vector<double> t;
  std::vector<SkeletonSample> frames;
  walk.Make(&t, &frames);
  const auto gait = AnalyseGait(t, frames, nullptr, GaitOptions{});
  ASSERT_FALSE(gait.ok());
  EXPECT_NE(gait.status().message().find("0 strides"), std::string::npos);
}

}  // namespace
}  // namespace trimo
