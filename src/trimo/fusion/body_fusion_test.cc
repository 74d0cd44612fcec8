#include "trimo/fusion/body_fusion.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "trimo/sim/body_model.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/test_scenes.h"

namespace trimo {
namespace {

using J = JointType;

struct Views {
  std::vector<BodyFrame> frames;
  std::vector<BodyView> views;
  std::vector<bool> sees_back;
};

// A person standing at the origin turned by `heading_deg`, seen by the
// thesis's four sensors with the default error model.
Views Observe(double heading_deg, uint64_t seed,
              const SimulationParams& params = {}) {
  Scene scene;
  PersonSpec p;
  p.motion = std::make_shared<testing::FixedPose>(StandingPose());
  p.heading_rad = heading_deg * M_PI / 180;
  scene.AddPerson(p);
  const Rig rig = *MakeRigPreset("thesis4");
  Views v;
  v.frames.reserve(rig.sensors.size());
  for (const VirtualSensor& s : rig.sensors) {
    SensorSimulator sim(s, params, seed);
    v.frames.push_back(sim.Measure(scene, 0.0));
    v.sees_back.push_back(sim.SeesBack(scene.PoseInWorld(0, 0.0)));
  }
  for (size_t i = 0; i < rig.sensors.size(); ++i) {
    if (v.frames[i].bodies.empty()) continue;
    v.views.push_back({rig.sensors[i].id, rig.sensors[i].world_from_sensor,
                       rig.sensors[i].camera, &v.frames[i].bodies[0], 0.0});
  }
  return v;
}

JointPositions Truth(double heading_deg) {
  Scene scene;
  PersonSpec p;
  p.motion = std::make_shared<testing::FixedPose>(StandingPose());
  p.heading_rad = heading_deg * M_PI / 180;
  scene.AddPerson(p);
  return scene.PoseInWorld(0, 0.0);
}

TEST(DetectSwappedViews, FindsTheSensorsBehindThePerson) {
  int checked = 0;
  for (double heading : {0.0, 30.0, 100.0, 200.0, 290.0}) {
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      const Views v = Observe(heading, seed);
      ASSERT_EQ(v.views.size(), 4u);
      const auto swapped = DetectSwappedViews(v.views, nullptr);
      for (size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(swapped[i], v.sees_back[i])
            << "heading " << heading << " seed " << seed << " view " << i;
        ++checked;
      }
      // With the true pose as the reference, too.
      const JointPositions truth = Truth(heading);
      const auto with_ref = DetectSwappedViews(v.views, &truth);
      for (size_t i = 0; i < 4; ++i) EXPECT_EQ(with_ref[i], v.sees_back[i]);
    }
  }
  EXPECT_EQ(checked, 100);
}

TEST(FuseBody, UnswapsAndFusesToWithinTheErrorModel) {
  double sum = 0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Views v = Observe(20.0, seed);
    const JointPositions truth = Truth(20.0);
    const FusedBody f = FuseBody(v.views, FusionOptions());
    for (J j : {J::kShoulderLeft, J::kElbowRight, J::kKneeLeft, J::kSpineMid,
                J::kHead}) {
      ASSERT_TRUE(f.joints[Index(j)].valid);
      sum += (f.joints[Index(j)].position - truth[Index(j)]).norm();
      ++n;
    }
  }
  // Four views, each with a 4 cm (per axis) viewpoint bias and ~1 cm of
  // jitter: the mean of four has 2 cm per axis, a mean 3D error of about
  // 3.3 cm; swaps undetected would add 10-30 cm.
  EXPECT_LT(sum / n, 0.045);
}

// The standing pose seen by a sensor at `position`, its shoulders (with
// head and arms) turned by `shoulders_deg` and its hips (with the legs) by
// `hips_deg` about the vertical through SpineBase, SpineMid by the mean.
Body TurnedView(const Rigid3& world_from_sensor, double shoulders_deg,
                double hips_deg) {
  const JointPositions pose = StandingPose();
  const Eigen::Vector3d& base = pose[Index(J::kSpineBase)];
  Body b;
  b.tracking_id = 1;
  for (int j = 0; j < kJointCount; ++j) {
    const J joint = JointAt(j);
    const bool lower = joint == J::kSpineBase || joint == J::kHipLeft ||
                       joint == J::kHipRight || joint == J::kKneeLeft ||
                       joint == J::kKneeRight || joint == J::kAnkleLeft ||
                       joint == J::kAnkleRight || joint == J::kFootLeft ||
                       joint == J::kFootRight;
    const double deg = joint == J::kSpineMid ? 0.5 * (shoulders_deg + hips_deg)
                       : lower               ? hips_deg
                                             : shoulders_deg;
    const Eigen::Vector3d p =
        base + Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
                   (pose[j] - base);
    b.joints[j] = {world_from_sensor.Inverse() * p, TrackingState::kTracked};
  }
  return b;
}

TEST(FuseBody, TurnsSideViewsBackByTheirFacingAngle) {
  // A person facing +z seen from the front (theta 0), from its left
  // (theta +90: turned +24 / +14 degrees, the model's amplitudes), from its
  // right (-90) and from 45 degrees to its left (sin(45)^4 = 1/4 of them:
  // +6 / +3.5). The left and right views' turns cancel in a plain fusion;
  // the 45-degree view's does not.
  struct At {
    Eigen::Vector3d position;
    double shoulders_deg, hips_deg;
  };
  const At at[] = {{{0, 1.1, 3}, 0, 0},
                   {{3, 1.1, 0}, 24, 14},
                   {{-3, 1.1, 0}, -24, -14},
                   {{3 * M_SQRT1_2, 1.1, 3 * M_SQRT1_2}, 6, 3.5}};
  std::vector<Body> bodies;
  std::vector<BodyView> views;
  bodies.reserve(std::size(at));
  for (size_t i = 0; i < std::size(at); ++i) {
    const Rigid3 pose = LookAt(at[i].position, {0, 1.1, 0});
    bodies.push_back(TurnedView(pose, at[i].shoulders_deg, at[i].hips_deg));
    views.push_back({static_cast<uint32_t>(i + 1), pose, PinholeCamera(),
                     &bodies.back(), 0.0});
  }
  FusionOptions options;
  options.depth_bias_m = {0, 0, 0};  // the views hold no depth bias
  options.facing_turn_shoulders_deg = 24;
  options.facing_turn_hips_deg = 14;
  FusionOptions as_reported = options;
  as_reported.facing_turn_shoulders_deg = 0;
  as_reported.facing_turn_hips_deg = 0;
  const JointPositions truth = StandingPose();
  auto worst = [&](const FusedBody& f) {
    double w = 0;
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_TRUE(f.joints[j].valid);
      w = std::max(w, (f.joints[j].position - truth[j]).norm());
    }
    return w;
  };
  const double corrected = worst(FuseBody(views, options));
  const double plain = worst(FuseBody(views, as_reported));
  // The 45-degree view's 6-degree turn moves a hand 45 cm from the spine
  // by 4.7 cm; a quarter of that survives a plain fusion of four views.
  EXPECT_GT(plain, 0.005);
  // Turned back by what the facing predicts, every view is the truth, to
  // what two rounds of re-estimating the facing leave (the first facing is
  // that of the plain fusion, a fraction of a degree off).
  EXPECT_LT(corrected, 1e-4);
}

TEST(FuseBodyThesis, RangesIgnoreSidesSoSwappedViewsHurt) {
  SimulationParams quiet = testing::QuietParams();
  const Views v = Observe(20.0, 1, quiet);
  const JointPositions truth = Truth(20.0);
  ThesisOptions o;
  const auto thesis = FuseBodyThesis(v.views, o);
  // The quiet tracker has no facing bias, so none is turned back.
  FusionOptions no_turn;
  no_turn.facing_turn_shoulders_deg = 0;
  no_turn.facing_turn_hips_deg = 0;
  const FusedBody ours = FuseBody(v.views, no_turn);
  // Without noise: trimo is exact up to its bias correction; the thesis's
  // methods mix the two shoulders' ranges from swapped views.
  const size_t k = static_cast<size_t>(Index(J::kShoulderLeft));
  ASSERT_TRUE(thesis[k].has_value());
  EXPECT_LT((ours.joints[k].position - truth[k]).norm(), 0.03);
  EXPECT_GT((*thesis[k] - truth[k]).norm(), 0.05);
  // On the midline the swap does not matter and with exact data the
  // thesis's methods are exact too.
  const size_t m = static_cast<size_t>(Index(J::kSpineMid));
  for (ThesisMethod method :
       {ThesisMethod::kGeometric, ThesisMethod::kLinear, ThesisMethod::kNls}) {
    o.method = method;
    const auto r = FuseBodyThesis(v.views, o);
    ASSERT_TRUE(r[m].has_value());
    EXPECT_LT((*r[m] - truth[m]).norm(), 0.02) << static_cast<int>(method);
  }
}

// A fused body with every joint valid at `pose`.
FusedBody BodyAt(const JointPositions& pose) {
  FusedBody b;
  for (size_t j = 0; j < kJointCount; ++j) {
    b.joints[j].position = pose[j];
    b.joints[j].valid = true;
  }
  return b;
}

// Each cue alone, on the standing pose with straight legs (facing +z, arms
// hanging, no views' feet): it says the labelling for the labelling and
// the mirror for its mirror, as much as its weight; a straight arm or leg
// and standing still say nothing.
TEST(SideEvidence, EachCueSaysTheLabellingAndItsMirrorTheOpposite) {
  JointPositions standing = StandingPose();
  for (auto [hip, knee, ankle] :
       {std::tuple{J::kHipLeft, J::kKneeLeft, J::kAnkleLeft},
        {J::kHipRight, J::kKneeRight, J::kAnkleRight}}) {
    standing[Index(knee)] =
        0.5 * (standing[Index(hip)] + standing[Index(ankle)]);
  }
  auto evidence = [](const JointPositions& pose,
                     const Eigen::Vector3d& velocity) {
    FusedBody b = BodyAt(pose);
    const double as_is = SideEvidence({}, b, velocity);
    MirrorLabels(&b);
    return std::pair{as_is, SideEvidence({}, b, velocity)};
  };
  const auto still = evidence(standing, Eigen::Vector3d::Zero());
  EXPECT_EQ(still.first, 0);
  EXPECT_EQ(still.second, 0);

  const auto walking = evidence(standing, Eigen::Vector3d(0, 0, 1.2));
  EXPECT_NEAR(walking.first, 0.5, 1e-9);
  EXPECT_NEAR(walking.second, -0.5, 1e-9);

  // Knees 6 cm forward of the hip-ankle line.
  JointPositions knees = standing;
  for (J k : {J::kKneeLeft, J::kKneeRight}) knees[Index(k)].z() += 0.06;
  const auto bent_knees = evidence(knees, Eigen::Vector3d::Zero());
  EXPECT_NEAR(bent_knees.first, 1.0, 1e-9);
  EXPECT_NEAR(bent_knees.second, -1.0, 1e-9);

  // Forearms folded 90 degrees forward of a hanging upper arm, and with
  // the upper arm swung 30 degrees back: the fold is still to the front.
  for (double swing_deg : {0.0, 30.0}) {
    SCOPED_TRACE(swing_deg);
    JointPositions arms = standing;
    const double a = swing_deg * M_PI / 180;
    for (auto [sh, el, wr, ha] :
         {std::tuple{J::kShoulderLeft, J::kElbowLeft, J::kWristLeft,
                     J::kHandLeft},
          {J::kShoulderRight, J::kElbowRight, J::kWristRight, J::kHandRight}}) {
      const Eigen::Vector3d s = arms[Index(sh)];
      const double upper = (standing[Index(el)] - s).norm();
      const Eigen::Vector3d down(0, -std::cos(a), -std::sin(a));
      const Eigen::Vector3d front(0, -std::sin(a), std::cos(a));
      arms[Index(el)] = s + upper * down;
      arms[Index(wr)] = arms[Index(el)] + 0.25 * front;
      arms[Index(ha)] = arms[Index(wr)] + 0.08 * front;
    }
    const auto folded = evidence(arms, Eigen::Vector3d::Zero());
    EXPECT_NEAR(folded.first, 0.5, 1e-9);
    EXPECT_NEAR(folded.second, -0.5, 1e-9);
  }
}

}  // namespace
}  // namespace trimo
