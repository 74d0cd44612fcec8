#include "trimo/sim/sensor_sim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "trimo/sim/test_scenes.h"
#include "trimo/skeleton/tracker_statistics.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using J = JointType;
using testing::OnePersonScene;
using testing::QuietParams;
using testing::SensorAt;

Eigen::Vector3d InWorld(const VirtualSensor& s, const JointObservation& j) {
  return s.world_from_sensor * j.position_in_sensor;
}

TEST(SensorSimulator, JitterMatchesItsSigma) {
  SimulationParams params = QuietParams();
  params.skeleton.jitter_sigma_m = {0.006, 0.009, 0.013};
  const Scene scene = OnePersonScene(StandingPose());
  const VirtualSensor sensor = SensorAt({0, 1.1, 2.6});
  SensorSimulator sim(sensor, params, 42);
  for (J joint : {J::kSpineMid, J::kElbowLeft, J::kWristRight}) {
    const Eigen::Vector3d truth = StandingPose()[Index(joint)];
    const double expected = params.skeleton.JitterSigma(
        joint, (sensor.position() - truth).norm(), 0);
    double sum2 = 0;
    const int n = 10000;
    for (int i = 0; i < n; ++i) {
      const BodyFrame f = sim.Measure(scene, 0.0);
      ASSERT_EQ(f.bodies.size(), 1u);
      sum2 += (InWorld(sensor, f.bodies[0].joints[Index(joint)]) - truth)
                  .squaredNorm();
    }
    const double sigma = std::sqrt(sum2 / (3.0 * n));
    EXPECT_NEAR(sigma, expected, 0.1 * expected) << JointName(joint);
  }
}

TEST(SensorSimulator, JitterGrowsWithDistanceAndSpeed) {
  SkeletonErrorParams e;
  e.jitter_per_speed_s = 0.01;
  EXPECT_GT(e.JitterSigma(J::kWristLeft, 4.0, 0),
            e.JitterSigma(J::kWristLeft, 2.0, 0));
  EXPECT_GT(e.JitterSigma(J::kWristLeft, 2.0, 2.0),
            e.JitterSigma(J::kWristLeft, 2.0, 0));
  EXPECT_LT(e.JitterSigma(J::kSpineMid, 2.0, 0),
            e.JitterSigma(J::kElbowLeft, 2.0, 0));
  EXPECT_LT(e.JitterSigma(J::kElbowLeft, 2.0, 0),
            e.JitterSigma(J::kHandLeft, 2.0, 0));
}

// A still person seen by one sensor 3 m away for `seconds`, every frame
// kept (no drops), in capture order.
std::vector<BodyFrame> StillStream(const SimulationParams& params,
                                   double seconds, uint64_t seed) {
  SimulationParams p = params;
  p.timing.drop_probability = 0;
  p.timing.capture_jitter_s = 0;
  const Scene scene = OnePersonScene(StandingPose());
  SensorSimulator sim(SensorAt({0, 1.1, 3.0}), p, seed);
  std::vector<SimulatedBodyFrame> frames;
  sim.RunUntil(scene, SecondsToNanos(seconds), &frames);
  std::vector<BodyFrame> out;
  out.reserve(frames.size());
  for (auto& f : frames) out.push_back(std::move(f.frame));
  return out;
}

TEST(SensorSimulator, MeasuredJitterIsTheModelsSigmaAndTail) {
  // The realism measure (skeleton/tracker_statistics.h) and the model agree:
  // for white jitter of sigma s the second difference over sqrt(6) has
  // sigma s; with heavy tails (probability q of k times the sigma) its std
  // is s sqrt(1 - q + q k^2) while the robust spread stays near s.
  SimulationParams params = QuietParams();
  params.skeleton.jitter_sigma_m = {0.0003, 0.0006, 0.004};
  params.skeleton.jitter_per_metre = 0;  // the same sigma at every distance
  const TrackerStatistics white =
      MeasureTrackerStream(StillStream(params, 300, 11));
  for (size_t c = 0; c < 3; ++c) {
    const double s = params.skeleton.jitter_sigma_m[c];
    EXPECT_NEAR(white.jitter[c].robust_m, s, 0.03 * s) << c;
    EXPECT_NEAR(white.jitter[c].std_m, s, 0.03 * s) << c;
  }
  params.skeleton.jitter_tail_probability = {0.05, 0.05, 0.05};
  params.skeleton.jitter_tail_scale = 6;
  params.skeleton.end_jitter_shared_share = 0;  // every joint its own draws
  const TrackerStatistics tailed =
      MeasureTrackerStream(StillStream(params, 300, 12));
  for (size_t c = 0; c < 3; ++c) {
    const double s = params.skeleton.jitter_sigma_m[c];
    const double expected_std = s * std::sqrt(0.95 + 0.05 * 36);
    EXPECT_NEAR(tailed.jitter[c].std_m, expected_std, 0.05 * expected_std) << c;
    // d mixes the three samples' draws: 8 Gaussians of variance
    // s^2 (a1 + 4 a2 + a3) / 6, a_i = 1 or k^2. Its robust spread is 1.4826
    // x the median of |d|, solved here by bisection on the mixture's CDF.
    auto share_within = [&](double m) {
      double p = 0;
      for (int mask = 0; mask < 8; ++mask) {
        double w = 1, var = 0;
        const double weight[3] = {1, 4, 1};
        for (int i = 0; i < 3; ++i) {
          const bool tail = (mask >> i) & 1;
          w *= tail ? 0.05 : 0.95;
          var += weight[i] * (tail ? 36.0 : 1.0) / 6.0;
        }
        p += w * std::erf(m / (s * std::sqrt(2 * var)));
      }
      return p;
    };
    double lo = 0, hi = 10 * s;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (share_within(mid) < 0.5 ? lo : hi) = mid;
    }
    const double expected_robust = 1.4826 * lo;
    EXPECT_NEAR(tailed.jitter[c].robust_m, expected_robust,
                0.03 * expected_robust)
        << c;
  }
}

TEST(SensorSimulator, AHandsJointsShareTheirJitter) {
  // With a share a of the variance one draw per hand, two joints of one
  // hand have jitter correlated by a; of different hands, not at all.
  SimulationParams params = QuietParams();
  params.skeleton.jitter_sigma_m = {0.0003, 0.0006, 0.004};
  params.skeleton.end_jitter_shared_share = 0.8;
  const std::vector<BodyFrame> frames = StillStream(params, 300, 15);
  auto correlation = [&](J a, J b) {
    // Of frame-to-frame differences: for independent frames, each is a
    // difference of two draws, and the correlation stays a.
    double sab = 0, saa = 0, sbb = 0;
    for (size_t t = 1; t < frames.size(); ++t) {
      const auto& now = frames[t].bodies[0].joints;
      const auto& before = frames[t - 1].bodies[0].joints;
      const Eigen::Vector3d da = now[Index(a)].position_in_sensor -
                                 before[Index(a)].position_in_sensor;
      const Eigen::Vector3d db = now[Index(b)].position_in_sensor -
                                 before[Index(b)].position_in_sensor;
      sab += da.dot(db);
      saa += da.squaredNorm();
      sbb += db.squaredNorm();
    }
    return sab / std::sqrt(saa * sbb);
  };
  EXPECT_NEAR(correlation(J::kHandLeft, J::kWristLeft), 0.8, 0.03);
  EXPECT_NEAR(correlation(J::kAnkleRight, J::kFootRight), 0.8, 0.03);
  EXPECT_NEAR(correlation(J::kHandLeft, J::kHandRight), 0.0, 0.05);
}

TEST(SensorSimulator, DriftsHaveTheirSigmaAndAreSmooth) {
  // Only the slow errors: a joint's position wanders with the stationary
  // sigma sqrt(body^2 + joint^2) per axis, while its second differences
  // stay far below the white jitter's level (a first-order process of the
  // same sigma would give (sigma / sqrt 6) sqrt(4 dt / tau), about 2 mm
  // here).
  SimulationParams params = QuietParams();
  params.skeleton.body_drift_sigma_m = 0.02;
  params.skeleton.body_drift_time_constant_s = 2.0;
  params.skeleton.joint_drift_sigma_m = {0.002, 0.003, 0.004};
  params.skeleton.joint_drift_time_constant_s = 1.0;
  const std::vector<BodyFrame> frames = StillStream(params, 2400, 13);
  const Eigen::Vector3d truth_in_sensor =
      SensorAt({0, 1.1, 3.0}).world_from_sensor.Inverse() *
      StandingPose()[Index(J::kSpineMid)];
  double sum2 = 0;
  for (const BodyFrame& f : frames) {
    sum2 += (f.bodies[0].joints[Index(J::kSpineMid)].position_in_sensor -
             truth_in_sensor)
                .squaredNorm();
  }
  const double sigma = std::sqrt(sum2 / (3.0 * frames.size()));
  const double expected = std::hypot(0.02, 0.002);
  EXPECT_NEAR(sigma, expected, 0.06 * expected);
  const TrackerStatistics s = MeasureTrackerStream(frames);
  EXPECT_LT(s.jitter[0].std_m, 0.0001);
  // A bone's length changes only by the joints' own drifts: projected on
  // the bone, the difference of two independent drifts, sigma
  // sqrt(a^2 + b^2). The median bone joins trunk, limb and extremity joints.
  EXPECT_GT(s.bone_length_std_m, 0.8 * std::hypot(0.002, 0.002));
  EXPECT_LT(s.bone_length_std_m, 1.2 * std::hypot(0.004, 0.004));
}

TEST(SensorSimulator, GlitchesComeAtTheirRateAndKeepBoneLengths) {
  SimulationParams params = QuietParams();
  params.skeleton.glitch_rate_hz = {0, 0, 0.5};
  params.skeleton.glitch_min_m = 0.15;
  params.skeleton.glitch_max_m = 0.30;
  params.skeleton.glitch_mean_duration_s = 0.1;
  const double seconds = 1200;
  const std::vector<BodyFrame> frames = StillStream(params, seconds, 14);
  const Rigid3 sensor_from_world =
      SensorAt({0, 1.1, 3.0}).world_from_sensor.Inverse();
  const JointPositions truth = StandingPose();
  auto at = [&](const BodyFrame& f, J j) {
    return f.bodies[0].joints[Index(j)].position_in_sensor;
  };
  auto true_at = [&](J j) { return sensor_from_world * truth[Index(j)]; };
  int episodes = 0, glitched_frames = 0, trunk_glitches = 0;
  bool in_glitch = false;
  double worst_bone_change = 0;
  for (const BodyFrame& f : frames) {
    // The left wrist turns about the elbow (its own glitches) and with the
    // hand and fingers' glitches it stays put; a forearm of 25 cm can move
    // it the drawn 15-30 cm exactly.
    const double off = (at(f, J::kWristLeft) - true_at(J::kWristLeft)).norm();
    const bool glitched = off > 0.1;
    EXPECT_TRUE(!glitched || (off > 0.149 && off < 0.301)) << off;
    episodes += glitched && !in_glitch;
    glitched_frames += glitched;
    in_glitch = glitched;
    trunk_glitches +=
        (at(f, J::kSpineMid) - true_at(J::kSpineMid)).norm() > 0.1;
    for (const Bone& b : Bones()) {
      if (f.bodies[0].joints[Index(b.child)].state != TrackingState::kTracked ||
          f.bodies[0].joints[Index(b.parent)].state != TrackingState::kTracked)
        continue;
      const double measured = (at(f, b.child) - at(f, b.parent)).norm();
      const double real = (true_at(b.child) - true_at(b.parent)).norm();
      worst_bone_change =
          std::max(worst_bone_change, std::abs(measured - real));
    }
  }
  // Episodes start at 0.5 Hz while none is running (a glitched share of
  // 5 %), so about 0.5 x 0.95 x 1200 = 570; Poisson spread 24.
  EXPECT_NEAR(episodes, 0.5 * 0.95 * seconds, 80);
  // Mean duration 0.1 s = 3 frames; an episode always ends with a clean
  // frame, so episodes never merge.
  EXPECT_NEAR(static_cast<double>(glitched_frames) / episodes, 3.0, 0.3);
  EXPECT_EQ(trunk_glitches, 0);
  EXPECT_LT(worst_bone_change, 1e-9);
}

TEST(SmoothNoise, HasItsSigmaCorrelationTimeAndSmallSecondDifferences) {
  // The kernel's process, against its closed forms: per axis sigma, the
  // autocorrelation exp(-(lag / T)^2) (1/e at T), and second differences
  // of sqrt(2) sigma (dt / T)^2 (from the expansion of the
  // autocorrelation to fourth order).
  std::mt19937_64 rng(5);
  const double sigma = 0.02, correlation_s = 0.3, dt = 1.0 / 30;
  SmoothNoise noise;
  noise.Start(sigma, correlation_s, dt, rng);
  std::vector<double> x;
  for (int i = 0; i < 60000; ++i) {
    x.push_back(noise.value().x());
    noise.Step(rng);
  }
  const auto n = static_cast<double>(x.size());
  double sum2 = 0;
  for (double v : x) sum2 += v * v;
  const double variance = sum2 / n;
  EXPECT_NEAR(std::sqrt(variance), sigma, 0.05 * sigma);
  const int lag = static_cast<int>(std::round(correlation_s / dt));
  double at_lag = 0, d2 = 0;
  for (size_t i = 0; i + lag < x.size(); ++i) at_lag += x[i] * x[i + lag];
  for (size_t i = 1; i + 1 < x.size(); ++i) {
    const double d = x[i + 1] - 2 * x[i] + x[i - 1];
    d2 += d * d;
  }
  EXPECT_NEAR(at_lag / (n - lag) / variance, std::exp(-1.0), 0.05);
  const double expected_d2 =
      std::sqrt(2.0) * sigma * std::pow(dt / correlation_s, 2);
  // Per sqrt(6), as the tracker statistics' jitter.
  EXPECT_NEAR(std::sqrt(d2 / (n - 2) / 6), expected_d2, 0.1 * expected_d2);
}

TEST(SensorSimulator, AShrunkTwistMovesTheShouldersNotTheArms) {
  // Shoulders and arms twisted 40 degrees against the hips, seen from the
  // front: the tracker brings the shoulder line back by (1 - 0.65) x 40 =
  // 14 degrees, so each shoulder, 0.18 m from the spine, moves by
  // 2 x 0.18 x sin(7 degrees) = 4.4 cm; the arms are found where they
  // are: the upper arm is aimed from the moved shoulder at the elbow, so
  // the elbow misses it only by the change in distance, under a centimetre.
  SimulationParams params = QuietParams();
  params.skeleton.shoulder_twist_gain = 0.65;
  // A turned arm may hide behind the body: its guess is not what is tested.
  params.skeleton.inferred_error_min_m = 0;
  params.skeleton.inferred_error_max_m = 0;
  JointPositions pose = StandingPose();
  const Eigen::Vector3d base = pose[Index(J::kSpineBase)];
  const Eigen::Matrix3d twist =
      Eigen::AngleAxisd(40 * M_PI / 180, Eigen::Vector3d::UnitY())
          .toRotationMatrix();
  for (int j = 0; j < kJointCount; ++j) {
    const JointType joint = JointAt(j);
    if (ClassOf(joint) == JointClass::kTrunk && joint != J::kShoulderLeft &&
        joint != J::kShoulderRight && joint != J::kSpineShoulder &&
        joint != J::kNeck && joint != J::kHead)
      continue;
    if (joint == J::kKneeLeft || joint == J::kKneeRight ||
        joint == J::kAnkleLeft || joint == J::kAnkleRight ||
        joint == J::kFootLeft || joint == J::kFootRight)
      continue;
    pose[j] = base + twist * (pose[j] - base);
  }
  const VirtualSensor sensor = SensorAt({0, 1.0, 3.0});
  SensorSimulator sim(sensor, params, 1);
  const BodyFrame f = sim.Measure(OnePersonScene(pose), 0.0);
  ASSERT_EQ(f.bodies.size(), 1u);
  auto error = [&](J j) {
    return (InWorld(sensor, f.bodies[0].joints[Index(j)]) - pose[Index(j)])
        .norm();
  };
  for (J shoulder : {J::kShoulderLeft, J::kShoulderRight})
    EXPECT_GT(error(shoulder), 0.03);
  for (J arm : {J::kElbowLeft, J::kElbowRight, J::kWristLeft, J::kWristRight,
                J::kHandLeft, J::kHandRight})
    EXPECT_LT(error(arm), 0.01) << JointName(arm);
}

TEST(SensorSimulator, BiasPointsTowardTheSensor) {
  SimulationParams params = QuietParams();
  params.skeleton.bias_toward_sensor_m = {0.03, 0.02, 0.01};
  const Scene scene = OnePersonScene(StandingPose());
  const VirtualSensor sensor = SensorAt({1.5, 1.0, 2.0});
  SensorSimulator sim(sensor, params, 1);
  const BodyFrame f = sim.Measure(scene, 0.0);
  const Eigen::Vector3d truth = StandingPose()[Index(J::kSpineMid)];
  const Eigen::Vector3d err =
      InWorld(sensor, f.bodies[0].joints[Index(J::kSpineMid)]) - truth;
  EXPECT_LT((err - 0.03 * (sensor.position() - truth).normalized()).norm(),
            1e-9);
}

TEST(SensorSimulator, WristBehindTheTorsoIsInferred) {
  SimulationParams params = QuietParams();
  JointPositions pose = StandingPose();
  // Right hand behind the back.
  pose[Index(J::kWristRight)] = {-0.02, 1.05, -0.22};
  const Scene scene = OnePersonScene(pose);
  const VirtualSensor front = SensorAt({0, 1.1, 2.5});
  SensorSimulator sim(front, params, 3);
  const BodyFrame f = sim.Measure(scene, 0.0);
  ASSERT_EQ(f.bodies.size(), 1u);
  const Body& b = f.bodies[0];
  EXPECT_EQ(b.joints[Index(J::kWristRight)].state, TrackingState::kInferred);
  // Its error is between the configured 5 and 20 cm.
  const double err = (InWorld(front, b.joints[Index(J::kWristRight)]) -
                      pose[Index(J::kWristRight)])
                         .norm();
  EXPECT_GE(err, params.skeleton.inferred_error_min_m - 1e-9);
  EXPECT_LE(err, params.skeleton.inferred_error_max_m + 1e-9);
  EXPECT_EQ(b.joints[Index(J::kHead)].state, TrackingState::kTracked);
  EXPECT_EQ(b.joints[Index(J::kWristLeft)].state, TrackingState::kTracked);
  EXPECT_EQ(b.joints[Index(J::kSpineMid)].state, TrackingState::kTracked);
  // Seen from the side the same wrist is in the open.
  SensorSimulator side(SensorAt({-2.5, 1.1, -0.2}), params, 3);
  EXPECT_EQ(
      side.Measure(scene, 0.0).bodies[0].joints[Index(J::kWristRight)].state,
      TrackingState::kTracked);
}

TEST(SensorSimulator, SensorBehindThePersonSwapsSides) {
  const SimulationParams params = QuietParams();
  const Scene scene = OnePersonScene(StandingPose());
  const VirtualSensor back = SensorAt({0, 1.1, -2.5});
  SensorSimulator sim(back, params, 4);
  const BodyFrame f = sim.Measure(scene, 0.0);
  ASSERT_EQ(f.bodies.size(), 1u);
  const auto& j = f.bodies[0].joints;
  for (auto [reported, actual] : {std::pair{J::kHandLeft, J::kHandRight},
                                  {J::kKneeRight, J::kKneeLeft}}) {
    EXPECT_LT(
        (InWorld(back, j[Index(reported)]) - StandingPose()[Index(actual)])
            .norm(),
        1e-9);
  }
  // From the front, no swap.
  SensorSimulator front(SensorAt({0, 1.1, 2.5}), params, 4);
  const BodyFrame front_frame = front.Measure(scene, 0.0);
  const auto& k = front_frame.bodies[0].joints;
  EXPECT_LT((InWorld(SensorAt({0, 1.1, 2.5}), k[Index(J::kHandLeft)]) -
             StandingPose()[Index(J::kHandLeft)])
                .norm(),
            1e-9);
}

TEST(SensorSimulator, OutOfViewIsNotTrackedAndTooLittleIsNoBody) {
  const SimulationParams params = QuietParams();
  const Scene scene = OnePersonScene(StandingPose());
  // Close and low: the head is above the field of view.
  VirtualSensor s;
  s.world_from_sensor = LookAt({0, 0.6, 1.2}, {0, 0.6, 0});
  SensorSimulator sim(s, params, 5);
  const BodyFrame f = sim.Measure(scene, 0.0);
  ASSERT_EQ(f.bodies.size(), 1u);
  EXPECT_EQ(f.bodies[0].joints[Index(J::kHead)].state,
            TrackingState::kNotTracked);
  EXPECT_EQ(f.bodies[0].joints[Index(J::kKneeLeft)].state,
            TrackingState::kTracked);
  // Beyond 4.5 m nothing is tracked, so no body.
  SensorSimulator far(SensorAt({0, 1.1, 6.0}), params, 5);
  EXPECT_TRUE(far.Measure(scene, 0.0).bodies.empty());
}

TEST(SensorSimulator, TrackingIdsAreStableAndRenewedOnReentry) {
  const SimulationParams params = QuietParams();
  Scene scene;
  PersonSpec p;
  p.motion = std::make_shared<testing::FixedPose>(StandingPose());
  p.enter_s = 0;
  p.leave_s = 1;
  scene.AddPerson(p);
  p.enter_s = 2;
  p.leave_s = 3;
  p.position_xz = {0.0, -0.5};
  scene.AddPerson(p);  // a second visit, as another entry
  SensorSimulator sim(SensorAt({0, 1.1, 2.5}), params, 6);
  const uint64_t a = sim.Measure(scene, 0.2).bodies.at(0).tracking_id;
  EXPECT_EQ(sim.Measure(scene, 0.8).bodies.at(0).tracking_id, a);
  EXPECT_TRUE(sim.Measure(scene, 1.5).bodies.empty());
  const uint64_t b = sim.Measure(scene, 2.5).bodies.at(0).tracking_id;
  EXPECT_NE(a, b);
}

TEST(SensorSimulator, FrameTimingMatchesItsParameters) {
  SimulationParams params = QuietParams();
  params.timing.drop_probability = 0.1;
  params.timing.capture_jitter_s = 0.002;
  const Scene scene = OnePersonScene(StandingPose());
  SensorSimulator sim(SensorAt({0, 1.1, 2.5}), params, 7);
  std::vector<SimulatedBodyFrame> frames;
  const double seconds = 120;
  sim.RunUntil(scene, SecondsToNanos(seconds), &frames);
  const double nominal = seconds * 30;
  // Drops: binomial(3600, 0.1), within 4 sigma.
  const double kept = static_cast<double>(frames.size());
  EXPECT_NEAR(kept, 0.9 * nominal, 4 * std::sqrt(nominal * 0.1 * 0.9));
  // Capture instants: nominal slot (from the sequence) plus N(0, 2 ms).
  double sum = 0, sum2 = 0;
  for (const auto& f : frames) {
    const double slot =
        NanosToSeconds(sim.phase_ns()) + f.frame.sequence / 30.0;
    const double d = NanosToSeconds(f.t_true_ns) - slot;
    sum += d;
    sum2 += d * d;
  }
  const double mean = sum / kept, sd = std::sqrt(sum2 / kept - mean * mean);
  EXPECT_NEAR(mean, 0, 4 * 0.002 / std::sqrt(kept));
  EXPECT_NEAR(sd, 0.002, 0.1 * 0.002);
  // Arrival after capture, in order, by the configured delay.
  for (size_t i = 1; i < frames.size(); ++i) {
    EXPECT_GE(frames[i].t_arrival_ns, frames[i - 1].t_arrival_ns);
    EXPECT_GE(frames[i].t_arrival_ns - frames[i].t_true_ns,
              SecondsToNanos(params.network.delay_s) - 1);
  }
}

TEST(SensorSimulator, ClientClockHasItsOffsetAndDrift) {
  const SimulationParams params;
  const Scene scene = OnePersonScene(StandingPose());
  SensorSimulator sim(SensorAt({0, 1.1, 2.5}), params, 8);
  std::vector<SimulatedBodyFrame> frames;
  sim.RunUntil(scene, SecondsToNanos(60), &frames);
  // Slope of client time against true time is 1 + drift.
  const auto& a = frames.front();
  const auto& b = frames.back();
  const double slope =
      static_cast<double>(b.frame.t_client_ns - a.frame.t_client_ns) /
      static_cast<double>(b.t_true_ns - a.t_true_ns);
  EXPECT_NEAR(slope - 1.0, sim.clock().drift, 1e-9);
  // Across many clients, offsets are uniform within +-3 s and drifts have
  // a sigma of 20 ppm.
  double max_offset = 0, sum2 = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    VirtualSensor s = SensorAt({0, 1.1, 2.5}, static_cast<uint32_t>(i + 1));
    SensorSimulator other(s, params, 99);
    max_offset =
        std::max(max_offset, std::abs(NanosToSeconds(other.clock().offset_ns)));
    sum2 += other.clock().drift * other.clock().drift;
  }
  EXPECT_LE(max_offset, 3.0);
  EXPECT_GT(max_offset, 2.9);
  EXPECT_NEAR(std::sqrt(sum2 / n), 20e-6, 0.1 * 20e-6);
}

TEST(SensorSimulator, SameSeedSameFrames) {
  const SimulationParams params;
  const Scene scene = OnePersonScene(StandingPose());
  SensorSimulator a(SensorAt({0, 1.1, 2.5}), params, 11),
      b(SensorAt({0, 1.1, 2.5}), params, 11);
  std::vector<SimulatedBodyFrame> fa, fb;
  a.RunUntil(scene, SecondsToNanos(2), &fa);
  b.RunUntil(scene, SecondsToNanos(2), &fb);
  ASSERT_EQ(fa.size(), fb.size());
  for (size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa[i].frame.t_client_ns, fb[i].frame.t_client_ns);
    EXPECT_EQ(fa[i].frame.bodies[0].joints[7].position_in_sensor,
              fb[i].frame.bodies[0].joints[7].position_in_sensor);
  }
}

TEST(SimulationParams, ChecksNameTheBadValue) {
  SimulationParams p;
  EXPECT_TRUE(p.Check().ok());
  p.timing.drop_probability = 1.5;
  EXPECT_EQ(p.Check().message(),
            "timing: option drop_probability is 1.5, not in [0, 1)");
  p = SimulationParams();
  p.skeleton.jitter_sigma_m[1] = -1;
  EXPECT_EQ(p.Check().message(),
            "skeleton: option jitter_sigma_m[1] is -1, not in [0, 1)");
  p = SimulationParams();
  p.skeleton.glitch_max_m = p.skeleton.glitch_min_m / 2;
  EXPECT_NE(p.Check().message().find("option glitch_max_m"), std::string::npos)
      << p.Check().message();
}

}  // namespace
}  // namespace trimo
