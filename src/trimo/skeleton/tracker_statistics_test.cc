#include "trimo/skeleton/tracker_statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace trimo {
namespace {

using J = JointType;

// A body standing still: joint j at (0.1 j, 0, 3) in sensor space, every
// joint Tracked.
BodyFrame StillFrame(uint64_t sequence) {
  BodyFrame f;
  f.sequence = sequence;
  Body b;
  b.tracking_id = 7;
  for (int j = 0; j < kJointCount; ++j) {
    b.joints[j] = {Eigen::Vector3d(0.1 * j, 0, 3), TrackingState::kTracked};
  }
  f.bodies.push_back(b);
  return f;
}

TEST(TrackerStatistics, WhiteNoiseJitterIsItsSigma) {
  // For white noise of sigma s the second difference over sqrt(6) has
  // sigma s, so both the robust spread and the std come out as s.
  std::mt19937_64 rng(5);
  const std::array<double, 3> sigma = {0.001, 0.002, 0.004};
  std::vector<BodyFrame> frames;
  for (uint64_t k = 0; k < 6000; ++k) {
    BodyFrame f = StillFrame(k);
    for (int j = 0; j < kJointCount; ++j) {
      std::normal_distribution<double> n(
          0.0, sigma[static_cast<size_t>(ClassOf(JointAt(j)))]);
      f.bodies[0].joints[j].position_in_sensor +=
          Eigen::Vector3d(n(rng), n(rng), n(rng));
    }
    frames.push_back(f);
  }
  const TrackerStatistics s = MeasureTrackerStream(frames);
  for (size_t c = 0; c < 3; ++c) {
    EXPECT_NEAR(s.jitter[c].robust_m, sigma[c], 0.03 * sigma[c]) << c;
    EXPECT_NEAR(s.jitter[c].std_m, sigma[c], 0.02 * sigma[c]) << c;
    EXPECT_EQ(s.jitter[c].jump_share, 0.0);
  }
  // 9 trunk, 4 limb, 12 extremity joints; 5998 triples; 3 axes.
  EXPECT_EQ(s.jitter[0].samples, 9 * 5998 * 3);
  EXPECT_EQ(s.jitter[1].samples, 4 * 5998 * 3);
  EXPECT_EQ(s.jitter[2].samples, 12 * 5998 * 3);
  EXPECT_EQ(s.frames, 6000);
  EXPECT_EQ(s.inferred_share, 0.0);
}

TEST(TrackerStatistics, AStepIsTwoJumpsOnItsAxis) {
  // A hand that steps 20 cm along x at frame 50 and stays: d = +-0.2 /
  // sqrt(6) = 8.2 cm at the two triples around the step, zero elsewhere.
  std::vector<BodyFrame> frames;
  for (uint64_t k = 0; k < 100; ++k) {
    BodyFrame f = StillFrame(k);
    if (k >= 50) {
      f.bodies[0].joints[Index(J::kHandLeft)].position_in_sensor.x() += 0.2;
    }
    frames.push_back(f);
  }
  const TrackerStatistics s = MeasureTrackerStream(frames);
  const auto& ext = s.jitter[static_cast<size_t>(JointClass::kExtremity)];
  EXPECT_EQ(ext.samples, 12 * 98 * 3);
  EXPECT_DOUBLE_EQ(ext.jump_share, 2.0 / (12 * 98 * 3));
  EXPECT_EQ(s.jitter[0].jump_share, 0.0);
  // All other samples are 0: the median and its deviation are 0.
  EXPECT_EQ(ext.robust_m, 0.0);
  const double d = 0.2 / std::sqrt(6.0);
  const double n = 12 * 98 * 3;
  const double mean = 0.0;  // +d and -d
  EXPECT_NEAR(ext.std_m, std::sqrt((2 * d * d - n * mean * mean) / (n - 1)),
              1e-12);
}

TEST(TrackerStatistics, GapsAndUntrackedJointsBreakTriples) {
  std::vector<BodyFrame> frames = {StillFrame(0), StillFrame(1), StillFrame(3),
                                   StillFrame(4), StillFrame(5)};
  // One joint Inferred in the middle of the last triple.
  frames[3].bodies[0].joints[Index(J::kHead)].state = TrackingState::kInferred;
  const TrackerStatistics s = MeasureTrackerStream(frames);
  // Triples: (0,1,3) and (1,3,4) cross the gap; only (3,4,5) counts, and
  // without the head.
  EXPECT_EQ(s.jitter[0].samples, 8 * 3);
  EXPECT_EQ(s.jitter[1].samples, 4 * 3);
  EXPECT_DOUBLE_EQ(s.inferred_share, 1.0 / (5 * 25));
}

TEST(TrackerStatistics, BoneLengthStdIsTheMedianOverBones) {
  // Every joint alternates between two places so that each bone's length
  // alternates between L and L + 2 mm (joint j moves by j mm along x,
  // bones run between joints whose index differs): per bone the std of
  // lengths {L, L + 2|dj| mm} alternating.
  std::vector<BodyFrame> frames;
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    BodyFrame f = StillFrame(static_cast<uint64_t>(k));
    for (int j = 0; j < kJointCount; ++j) {
      f.bodies[0].joints[j].position_in_sensor.x() += (k % 2) * 0.001 * j;
    }
    frames.push_back(f);
  }
  const TrackerStatistics s = MeasureTrackerStream(frames);
  // All joints on the x axis at 0.1 j: a bone's length is 0.1 |dj|, and
  // 0.1 |dj| + 0.001 |dj| in odd frames. Two values alternating, each n/2
  // times, have std (a/2) sqrt(n / (n - 1)), a their difference.
  std::vector<double> expected;
  for (const Bone& b : Bones()) {
    const double a = 0.001 * std::abs(Index(b.child) - Index(b.parent));
    expected.push_back(0.5 * a * std::sqrt(double(n) / (n - 1)));
  }
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(s.bones_measured, kBoneCount);
  EXPECT_NEAR(s.bone_length_std_m, 0.5 * (expected[11] + expected[12]), 1e-12);
}

}  // namespace
}  // namespace trimo
