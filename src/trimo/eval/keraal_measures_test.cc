#include "trimo/eval/keraal_measures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "trimo/sim/body_model.h"

namespace trimo {
namespace {

using C = KeraalCluster;

// A seated person turning the torso (yaw 40 degrees each way, the hips 0.3
// of it) and moving the hands, as marker clusters (lab frame, z up) and as
// a Kinect that sees every joint at a constant offset in its cluster's
// frame plus white noise, through a known camera transform. The marker
// system runs `ratio` frames per Kinect frame, its frame `offset` being
// the Kinect's first; the Kinect's shoulder line turns `shoulder_gain` of
// the shoulder clusters'.
struct Synthetic {
  std::vector<OptionalJoints> kinect;
  std::vector<KeraalMarkerFrame> markers;
};

constexpr double kNoiseM = 0.004;

Eigen::Matrix3d Yaw(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Every cluster's pose at time t, the shoulders' yaw scaled by `gain`.
std::array<std::pair<Eigen::Vector3d, Eigen::Matrix3d>, kKeraalClusters> PoseAt(
    double t, double shoulder_gain) {
  const double pi = std::numbers::pi;
  const double theta = 0.7 * std::sin(2 * pi * t / 2.7);
  const Eigen::Matrix3d torso = Yaw(theta);
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d chest(0, 0, 0.8);
  std::array<std::pair<Eigen::Vector3d, Eigen::Matrix3d>, kKeraalClusters> p;
  auto set = [&](C c, const Eigen::Vector3d& x, const Eigen::Matrix3d& r) {
    p[static_cast<size_t>(c)] = {x, r};
  };
  set(C::kHips, {0, 0, 0.5}, Yaw(0.3 * theta) * tilt);
  set(C::kChest, chest + torso * Eigen::Vector3d(0, 0.1, 0), torso * tilt);
  const Eigen::Matrix3d shoulders = Yaw(shoulder_gain * theta);
  for (int side : {1, -1}) {
    const bool left = side > 0;
    const Eigen::Vector3d shoulder =
        Eigen::Vector3d(0, 0, 0.95) +
        shoulders * Eigen::Vector3d(0.18 * side, 0.02, 0);
    set(left ? C::kLeftShoulder : C::kRightShoulder, shoulder, shoulders);
    const Eigen::Vector3d elbow =
        shoulder + torso * Eigen::Vector3d(0.05 * side, 0.1, -0.25);
    const Eigen::Vector3d hand =
        chest +
        torso *
            Eigen::Vector3d(
                side * (0.2 + 0.15 * std::sin(2 * pi * t / (left ? 1.7 : 2.3))),
                0.3, 0.05);
    set(left ? C::kLeftArm : C::kRightArm, (shoulder + elbow) / 2, torso);
    set(left ? C::kLeftForearm : C::kRightForearm, (elbow + hand) / 2,
        torso * tilt);
    set(left ? C::kLeftHand : C::kRightHand, hand, torso);
    const Eigen::Vector3d knee(0.1 * side, 0.45, 0.5);
    set(left ? C::kLeftThigh : C::kRightThigh, {0.1 * side, 0.25, 0.5}, tilt);
    set(left ? C::kLeftTibia : C::kRightTibia,
        knee + Eigen::Vector3d(0, 0, -0.2), Eigen::Matrix3d::Identity());
    set(left ? C::kLeftFoot : C::kRightFoot, {0.1 * side, 0.5, 0.05},
        Eigen::Matrix3d::Identity());
  }
  set(C::kHead,
      Eigen::Vector3d(0, 0, 1.15) + torso * Eigen::Vector3d(0, 0.05, 0), torso);
  return p;
}

Synthetic MakeSynthetic(int kinect_frames, double ratio, double offset,
                        double shoulder_gain, uint64_t seed) {
  Synthetic s;
  // Lab to camera: the lab's z up is the camera's y, 3 m in front of it.
  Eigen::Matrix3d r;
  r << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  const Eigen::Vector3d t(0.3, -0.5, 3.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> within(-0.04, 0.04);
  std::normal_distribution<double> noise(0, kNoiseM);
  JointArray<Eigen::Vector3d> offsets;
  for (Eigen::Vector3d& o : offsets)
    o = Eigen::Vector3d(within(rng), within(rng), within(rng));
  // The hips sit either side of the hips cluster, as on a pelvis.
  offsets[Index(JointType::kHipLeft)] += Eigen::Vector3d(0.1, 0, 0);
  offsets[Index(JointType::kHipRight)] += Eigen::Vector3d(-0.1, 0, 0);
  for (int k = 0; k < kinect_frames; ++k) {
    const auto pose = PoseAt(k / kKeraalKinectRateHz, shoulder_gain);
    OptionalJoints f;
    for (int j = 0; j < kJointCount; ++j) {
      const auto& [x, rot] =
          pose[static_cast<size_t>(KeraalClusterOf(JointAt(j)))];
      f[j] = r * (x + rot * offsets[j]) + t +
             Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    s.kinect.push_back(f);
  }
  // The markers see the shoulders turn whole.
  const int marker_frames =
      static_cast<int>(std::ceil(ratio * kinect_frames + offset)) + 2;
  for (int i = 0; i < marker_frames; ++i) {
    const double t_s = (i - offset) / ratio / kKeraalKinectRateHz;
    const auto pose = PoseAt(t_s, 1.0);
    KeraalMarkerFrame f;
    for (size_t c = 0; c < f.size(); ++c) {
      f[c].valid = true;
      f[c].position_m = pose[c].first;
      f[c].rotation = Eigen::Quaterniond(pose[c].second);
    }
    s.markers.push_back(f);
  }
  return s;
}

TEST(KeraalMeasuresTest, FindsTheMarkersTimingAndLeavesTheNoise) {
  const Synthetic s = MakeSynthetic(240, 1.996, 3.4, 1.0, 1);
  auto m = MeasureKeraalPair(s.kinect, s.markers);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_NEAR(m->alignment.marker_frames_per_kinect_frame, 1.996, 0.0005);
  EXPECT_NEAR(m->alignment.offset_marker_frames, 3.4, 0.25);
  EXPECT_GT(m->alignment.correlation, 0.99);
  EXPECT_EQ(m->alignment.frames, 240);
  EXPECT_FALSE(m->left_arm_clusters_swapped);
  EXPECT_FALSE(m->right_arm_clusters_swapped);
  // White noise of 4 mm per axis: a residual of 4 * sqrt(3) = 6.9 mm,
  // nearly all of it faster than 1 s, none over 100 mm.
  for (const ResidualClass& c : m->residual.classes) {
    EXPECT_NEAR(c.rms_m, kNoiseM * std::sqrt(3.0), 0.0012);
    EXPECT_GT(c.fast_rms_m, 0.8 * c.rms_m);
    EXPECT_EQ(c.over_100mm_share, 0);
  }
  // The fitted transform is the camera's.
  Eigen::Matrix3d r;
  r << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  EXPECT_LT((m->residual.tracker_from_reference.RotationMatrix() - r).norm(),
            0.01);
  // A tracker that turns with the markers: gains of 1.
  ASSERT_TRUE(m->shoulders_on_shoulder_clusters);
  EXPECT_NEAR(m->shoulders_on_shoulder_clusters->gain, 1.0, 0.02);
  ASSERT_TRUE(m->shoulders_on_chest);
  EXPECT_NEAR(m->shoulders_on_chest->gain, 1.0, 0.02);
  ASSERT_TRUE(m->hips_on_hips_cluster);
  EXPECT_NEAR(m->hips_on_hips_cluster->gain, 1.0, 0.05);
}

TEST(KeraalMeasuresTest, AShoulderLineTurningLessHasItsGain) {
  const Synthetic s = MakeSynthetic(240, 2.0, 0, 0.65, 2);
  auto m = MeasureKeraalPair(s.kinect, s.markers);
  ASSERT_TRUE(m.ok()) << m.status().message();
  ASSERT_TRUE(m->shoulders_on_shoulder_clusters);
  EXPECT_NEAR(m->shoulders_on_shoulder_clusters->gain, 0.65, 0.03);
  ASSERT_TRUE(m->shoulders_on_chest);
  EXPECT_NEAR(m->shoulders_on_chest->gain, 0.65, 0.03);
  // The torso turns 80 degrees, the tracker's shoulders 52.
  EXPECT_NEAR(m->shoulders_on_shoulder_clusters->reference_range_deg, 80, 2);
  EXPECT_NEAR(m->hips_on_hips_cluster->gain, 1.0, 0.05);
}

TEST(KeraalMeasuresTest, SwappedArmClustersAreSwappedBackAndSaid) {
  Synthetic s = MakeSynthetic(240, 1.996, 3.4, 1.0, 1);
  const auto plain = MeasureKeraalPair(s.kinect, s.markers);
  ASSERT_TRUE(plain.ok());
  for (KeraalMarkerFrame& f : s.markers)
    std::swap(f[static_cast<size_t>(C::kLeftForearm)],
              f[static_cast<size_t>(C::kLeftArm)]);
  const auto swapped = MeasureKeraalPair(s.kinect, s.markers);
  ASSERT_TRUE(swapped.ok());
  EXPECT_TRUE(swapped->left_arm_clusters_swapped);
  EXPECT_FALSE(swapped->right_arm_clusters_swapped);
  EXPECT_DOUBLE_EQ(swapped->residual.classes[1].rms_m,
                   plain->residual.classes[1].rms_m);
}

TEST(KeraalMeasuresTest, AJointOffForASecondIsCountedNotFitted) {
  Synthetic s = MakeSynthetic(240, 2.0, 0, 1.0, 3);
  // The left hand 20 cm off for 30 frames, as a tracker that loses it.
  for (int k = 100; k < 130; ++k)
    *s.kinect[static_cast<size_t>(k)][Index(JointType::kHandLeft)] +=
        Eigen::Vector3d(0.2, 0, 0);
  auto m = MeasureKeraalPair(s.kinect, s.markers);
  ASSERT_TRUE(m.ok());
  int extremities = 0;
  for (int j = 0; j < kJointCount; ++j)
    extremities += ClassOf(JointAt(j)) == JointClass::kExtremity ? 1 : 0;
  const ResidualClass& e =
      m->residual.classes[static_cast<size_t>(JointClass::kExtremity)];
  // The timing, refined by the whole body's fit, pairs every Kinect frame
  // within one marker frame (17 ms) of its true instant, first to last
  // (a frame at an end may fall outside the markers' span).
  for (const double k : {0.0, 239.0}) {
    EXPECT_NEAR(m->alignment.marker_frames_per_kinect_frame * k +
                    m->alignment.offset_marker_frames,
                2.0 * k, 1.0)
        << k;
  }
  ASSERT_GE(m->residual.frames, 239);
  EXPECT_NEAR(e.over_100mm_share,
              30.0 / (static_cast<double>(m->residual.frames) * extremities),
              1e-9);
  EXPECT_NEAR(e.rms_m, kNoiseM * std::sqrt(3.0), 0.0012);
}

TEST(KeraalMeasuresTest, FilesThatCannotBePairedAreRefused) {
  const Synthetic s = MakeSynthetic(20, 2.0, 0, 1.0, 4);
  auto m = MeasureKeraalPair(s.kinect, s.markers);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("too short"), std::string::npos);
}

TEST(KeraalMeasuresTest, SegmentFramesTurnWithTheBody) {
  // A standing person (arms hanging straight: the fallback's case), and
  // the same person turned and moved: every segment frame turns with the
  // body, so an offset fixed in it moves with the segment.
  const JointPositions pose = StandingPose();
  const Eigen::Quaterniond turn(
      Eigen::AngleAxisd(0.8, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  JointPositions moved;
  for (int j = 0; j < kJointCount; ++j)
    moved[j] = turn * pose[j] + Eigen::Vector3d(0.5, 0, -1);
  const JointRotations a = KeraalSegmentFrames(pose);
  const JointRotations b = KeraalSegmentFrames(moved);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_NEAR(std::abs(a[j].norm() - 1), 0, 1e-9) << j;
    EXPECT_NEAR((turn * a[j]).angularDistance(b[j]), 0, 1e-9) << j;
  }
  // Each limb frame's x lies along its segment: the left forearm's from
  // the elbow to the wrist.
  const Eigen::Vector3d forearm =
      (pose[Index(JointType::kWristLeft)] - pose[Index(JointType::kElbowLeft)])
          .normalized();
  EXPECT_NEAR(
      (a[Index(JointType::kWristLeft)] * Eigen::Vector3d::UnitX()).dot(forearm),
      1, 1e-9);
}

}  // namespace
}  // namespace trimo
