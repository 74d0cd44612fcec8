#include "trimo/pipeline/fusion_pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "trimo/sim/body_model.h"
#include "trimo/sim/rig.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using Motion = std::function<JointPositions(double t_s)>;

// What sensor `s` would report of the motion at `t_ns`, without noise.
BodyFrame ViewOf(const VirtualSensor& s, const Motion& motion, int64_t t_ns) {
  BodyFrame f;
  f.sensor_id = SensorId{s.id};
  f.t_client_ns = t_ns;
  Body b;
  b.tracking_id = 1;
  const Rigid3 sensor_from_world = s.world_from_sensor.Inverse();
  const JointPositions pose = motion(NanosToSeconds(t_ns));
  for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j)
    b.joints[j] = {sensor_from_world * pose[j], TrackingState::kTracked};
  f.bodies.push_back(b);
  return f;
}

JointPositions Shifted(const Eigen::Vector3d& by) {
  JointPositions p = StandingPose();
  for (Eigen::Vector3d& q : p) q += by;
  return p;
}

// Noise-free views fuse to the truth exactly once the fusion's model of a
// depth bias is taken out.
FusionPipelineOptions Unbiased() {
  FusionPipelineOptions o;
  o.tracker.fusion.depth_bias_m = {0, 0, 0};
  // The views are the truth: no side view is turned toward its sensor.
  o.tracker.fusion.facing_turn_shoulders_deg = 0;
  o.tracker.fusion.facing_turn_hips_deg = 0;
  // Nor shifted: no view's shift to learn (learning would take in the
  // first period's views, which are not brought to the instant yet).
  o.tracker.view_shift_time_constant_s = 0;
  return o;
}

// thesis4's sensors at 30 Hz, not triggered together: sensor k captures
// `phase_ms[k]` after the others' period boundary.
constexpr double kPeriodS = 1.0 / 30;
const std::array<double, 4> kPhaseMs = {0, 7, 15, 24};

struct Fed {
  std::vector<FusedInstant> out;
  std::vector<int64_t> newest_pushed_at_output;
};

Fed Feed(FusionPipeline* pipeline, const Motion& motion, double seconds,
         const std::array<double, 4>& phase_ms) {
  const Rig rig = *MakeRigPreset("thesis4");
  for (const VirtualSensor& s : rig.sensors)
    pipeline->SetSensor(s.id, s.world_from_sensor, s.camera);
  Fed run;
  int64_t newest = 0;
  for (double frame_start = 1.0; frame_start < 1.0 + seconds;
       frame_start += kPeriodS) {
    for (size_t k = 0; k < rig.sensors.size(); ++k) {
      const int64_t t = SecondsToNanos(frame_start + phase_ms[k] * 1e-3);
      newest = std::max(newest, t);
      pipeline->Push(ViewOf(rig.sensors[k], motion, t), t, &run.out);
      run.newest_pushed_at_output.resize(run.out.size(), newest);
    }
  }
  return run;
}

double WorstError(const FusedInstant& instant, const Motion& motion) {
  const JointPositions truth = motion(NanosToSeconds(instant.t_ns));
  double worst = 0;
  EXPECT_EQ(instant.people.size(), 1u);
  if (instant.people.empty()) return 1e9;
  for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j) {
    const FusedJoint& fj = instant.people[0].body.joints[j];
    EXPECT_TRUE(fj.valid) << JointName(JointAt(static_cast<int>(j)));
    worst = std::max(worst, (fj.position - truth[j]).norm());
  }
  return worst;
}

TEST(FusionPipeline, AlignedViewsOfAUniformMotionGiveTheTruthAtEachTick) {
  const Eigen::Vector3d v(1.2, 0, 0.4);  // a brisk walk, m/s
  const Motion walk = [&](double t) { return Shifted(v * (t - 1)); };
  FusionPipeline aligned(Unbiased());
  const Fed run = Feed(&aligned, walk, 2.0, kPhaseMs);
  ASSERT_GE(run.out.size(), 58u);
  for (const FusedInstant& f : run.out) {
    // On the 30 Hz grid of server time.
    const double k = NanosToSeconds(f.t_ns) * 30;
    EXPECT_NEAR(k, std::round(k), 1e-6);
    // Extrapolation from the last two frames is exact for uniform motion,
    // once every sensor has two (the first period holds its one frame).
    if (f.t_ns < SecondsToNanos(1.0 + kPeriodS + 0.024)) continue;
    EXPECT_LT(WorstError(f, walk), 1e-6) << NanosToSeconds(f.t_ns);
  }

  // Fused as captured, the views are 0-24 ms old: a joint moving at
  // 1.26 m/s is off by about that much motion, 0.9-3 cm.
  FusionPipelineOptions as_captured = Unbiased();
  as_captured.align = false;
  FusionPipeline unaligned(as_captured);
  const Fed old = Feed(&unaligned, walk, 2.0, kPhaseMs);
  double mean = 0;
  for (const FusedInstant& f : old.out)
    mean += WorstError(f, walk) / static_cast<double>(old.out.size());
  EXPECT_GT(mean, v.norm() * 0.007);
  EXPECT_LT(mean, v.norm() * 0.034);
}

TEST(FusionPipeline,
     ALookAheadInterpolatesWithinTheBoundOfLinearInterpolation) {
  // A swaying body: x = A sin(w t), acceleration at most A w^2.
  const double amplitude = 0.3, w = 2 * M_PI;
  const Motion sway = [&](double t) {
    return Shifted({amplitude * std::sin(w * t), 0, 0});
  };
  FusionPipelineOptions o = Unbiased();
  o.lag_s = 0.05;
  FusionPipeline lagged(o);
  const Fed run = Feed(&lagged, sway, 2.0, kPhaseMs);
  ASSERT_GE(run.out.size(), 55u);
  // Linear interpolation over a frame period h errs by at most a h^2 / 8.
  const double bound = amplitude * w * w * kPeriodS * kPeriodS / 8;
  double worst_lagged = 0;
  for (size_t i = 0; i < run.out.size(); ++i) {
    // Fused only once frames 50 ms past the instant were in.
    EXPECT_LE(run.out[i].t_ns,
              run.newest_pushed_at_output[i] - SecondsToNanos(0.05));
    if (run.out[i].t_ns < SecondsToNanos(1.0 + kPeriodS + 0.024)) continue;
    worst_lagged = std::max(worst_lagged, WorstError(run.out[i], sway));
  }
  EXPECT_LE(worst_lagged, bound + 1e-6);

  // In real time the views are carried on from the last two frames, which
  // errs by more (about a h (h + dt) / 2).
  FusionPipeline realtime(Unbiased());
  const Fed now = Feed(&realtime, sway, 2.0, kPhaseMs);
  double worst_now = 0;
  for (const FusedInstant& f : now.out) {
    if (f.t_ns < SecondsToNanos(1.0 + kPeriodS + 0.024)) continue;
    worst_now = std::max(worst_now, WorstError(f, sway));
  }
  EXPECT_GT(worst_now, worst_lagged);
}

TEST(FusionPipeline, OnArrivalEveryFrameIsFusedAtItsCaptureInstant) {
  const Eigen::Vector3d v(0.8, 0, 0);
  const Motion walk = [&](double t) { return Shifted(v * (t - 1)); };
  FusionPipelineOptions o = Unbiased();
  o.rate_hz = 0;
  FusionPipeline pipeline(o);
  const Fed run = Feed(&pipeline, walk, 1.0, kPhaseMs);
  // One instant per frame (120 frames, the very first has no velocity yet
  // but is still fused from what there is).
  ASSERT_EQ(run.out.size(), 120u);
  for (size_t i = 1; i < run.out.size(); ++i) {
    EXPECT_GT(run.out[i].t_ns, run.out[i - 1].t_ns);
    EXPECT_EQ(run.out[i].newest_capture_ns, run.out[i].t_ns);
  }
  // From the second period on every sensor's view is carried to the instant.
  for (size_t i = 8; i < run.out.size(); ++i)
    EXPECT_LT(WorstError(run.out[i], walk), 1e-6);
}

TEST(FusionPipeline, DropsWhatItCannotUseAndLeavesOutASensorThatStopped) {
  const Rig rig = *MakeRigPreset("thesis4");
  FusionPipeline pipeline(Unbiased());
  for (const VirtualSensor& s : rig.sensors)
    pipeline.SetSensor(s.id, s.world_from_sensor, s.camera);
  const Motion still = [](double) { return StandingPose(); };
  std::vector<FusedInstant> out;
  // A sensor without a pose.
  BodyFrame stranger = ViewOf(rig.sensors[0], still, 1'000'000'000);
  stranger.sensor_id = SensorId{99};
  EXPECT_FALSE(pipeline.Push(stranger, 1'000'000'000, &out));
  EXPECT_EQ(pipeline.dropped().at(99), 1u);
  // Sensors 1-3 go on for a second; sensor 4 stops after 0.3 s.
  for (int i = 0; i < 30; ++i) {
    const double t0 = 1.0 + i * kPeriodS;
    for (size_t k = 0; k < 4; ++k) {
      if (k == 3 && t0 > 1.3) continue;
      const int64_t t = SecondsToNanos(t0 + kPhaseMs[k] * 1e-3);
      EXPECT_TRUE(pipeline.Push(ViewOf(rig.sensors[k], still, t), t, &out));
    }
  }
  // A frame not newer than its sensor's last, and one older than any
  // instant still to come could use.
  const int64_t last = SecondsToNanos(1.0 + 29 * kPeriodS);
  EXPECT_FALSE(pipeline.Push(ViewOf(rig.sensors[0], still, last), last, &out));
  EXPECT_FALSE(pipeline.Push(ViewOf(rig.sensors[3], still, last - 500'000'000),
                             last - 500'000'000, &out));
  EXPECT_EQ(pipeline.dropped().at(rig.sensors[0].id), 1u);
  EXPECT_EQ(pipeline.dropped().at(rig.sensors[3].id), 1u);
  ASSERT_FALSE(out.empty());
  for (const FusedInstant& f : out) {
    ASSERT_EQ(f.people.size(), 1u);
    const double t = NanosToSeconds(f.t_ns);
    // Sensor 4's last frame is at 1.3 s + 24 ms at most; 50 ms on it is
    // left out.
    const int want = t > 1.03 && t < 1.30      ? 4
                     : t > 1.33 + 0.024 + 0.05 ? 3
                                               : -1;
    if (want > 0) {
      EXPECT_EQ(f.people[0].sensors, want) << t;
    }
  }
}

TEST(FusionPipeline, ThesisMethodsFuseTheSameAlignedViews) {
  const Eigen::Vector3d v(1.0, 0, 0);
  const Motion walk = [&](double t) { return Shifted(v * (t - 1)); };
  FusionPipelineOptions o = Unbiased();
  o.method = FusionMethod::kLinear;
  FusionPipeline pipeline(o);
  const Fed run = Feed(&pipeline, walk, 1.0, kPhaseMs);
  ASSERT_GE(run.out.size(), 28u);
  wire::FusedFrame frame;
  ToWire(run.out.back(), o.method, &frame);
  EXPECT_EQ(frame.method(), "linear");
  ASSERT_EQ(frame.people_size(), 1);
  // The linear trilateration of exact views is exact too: for a joint the
  // thesis's pipeline keeps, the truth at the instant.
  const JointPositions truth = walk(NanosToSeconds(run.out.back().t_ns));
  int valid = 0;
  for (int j = 0; j < kJointCount; ++j) {
    const wire::FusedJointMsg& m = frame.people(0).joints(j);
    EXPECT_EQ(m.sigma_m(), 0);  // no uncertainty from the thesis's methods
    if (!m.valid()) continue;
    ++valid;
    const Eigen::Vector3d got(m.position().x(), m.position().y(),
                              m.position().z());
    EXPECT_LT((got - truth[j]).norm(), 1e-6) << JointName(JointAt(j));
  }
  EXPECT_GE(valid, 10);
}

TEST(FusionPipeline, OptionsOutOfRangeAreNamed) {
  FusionPipelineOptions o;
  o.rate_hz = -1;
  EXPECT_EQ(o.Check().message(), "option rate_hz is -1, not in [0, 1000]");
  o = {};
  o.lag_s = 5;
  EXPECT_EQ(o.Check().message(), "option lag_s is 5, not in [0, 2]");
  o = {};
  o.tracker.merge_m = 1;  // merging people farther apart than the gate
  EXPECT_EQ(o.Check().message(), "option merge_m is 1, not in [0, 0.6]");
  o = {};
  o.tracker.fusion.max_iterations = 0;
  EXPECT_EQ(o.Check().message(), "option max_iterations is 0, not in [1, 100]");
  o = {};
  EXPECT_TRUE(o.Check().ok());
  EXPECT_FALSE(ParseFusionMethod("kalman").ok());
  EXPECT_EQ(*ParseFusionMethod("nls"), FusionMethod::kNls);
  EXPECT_EQ(FusionMethodName(FusionMethod::kGeometric), "geometric");
}

}  // namespace
}  // namespace trimo
