#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "trimo/skeleton/joints.h"
#include "trimo/util/status.h"

namespace trimo {

// The simulator's model of a Kinect v2 body tracker's errors. Every default
// comes from published measurements or from real Kinect v2 recordings
// (docs/simulator.md has the sources and the measured match); all are
// settable from a scenario file. Metres, seconds.
//
// The design decision a reader must know: the Kinect SDK smooths its joints,
// so a real tracker's error is mostly slow. A measured joint is
//   truth + bias toward the sensor
//         + a fixed per-viewpoint offset (of the skeleton and of its bones)
//         + a slowly drifting offset of the whole body
//         + a slowly drifting offset per joint (small: bones keep their length)
//         + white jitter with heavy tails (tiny on the trunk)
//         + glitches (held jumps of 15-30 cm, mostly at hands and feet),
// and a joint hidden behind a body is Inferred with a larger held offset.
// The drifts are second-order Gauss-Markov processes (two first-order
// low-pass stages in series), whose second differences are small: a first-
// order process with centimetres of sigma would put millimetres of white-
// looking jitter on the trunk, which real recordings do not show.
struct SkeletonErrorParams {
  // White jitter (isotropic Gaussian sigma per axis of the core) at the
  // reference distance, by JointClass (trunk, limb, extremity): with the
  // tails below, the robust jitter of real Kinect v2 recordings (NTU
  // RGB+D, 2.7-3.8 m) comes out about 1.1 times these.
  std::array<double, 3> jitter_sigma_m = {0.00025, 0.0005, 0.0039};
  double reference_distance_m = 3.0;
  // Jitter grows by this fraction per metre beyond the reference distance
  // (and shrinks before it, to at most half): depth noise grows as z^2.
  double jitter_per_metre = 0.25;
  // ... and by this many metres per m/s of joint speed (motion blur). Off by
  // default: the real recordings behind the defaults cannot measure it.
  double jitter_per_speed_s = 0.0;
  // Heavy tails: with this probability (by class) a sample's jitter is drawn
  // with jitter_tail_scale times the sigma (real jitter's standard
  // deviation is 2-10 times its robust spread).
  std::array<double, 3> jitter_tail_probability = {0.04, 0.06, 0.04};
  double jitter_tail_scale = 8.0;
  // The joints of one hand (wrist, hand, hand tip, thumb) or one foot
  // (ankle, foot) jitter together: this share of their jitter's variance is
  // one draw for the hand or foot (a tail draw included). Real hands jitter
  // by millimetres while their bones keep their length within a few.
  double end_jitter_shared_share = 0.8;
  // Bias toward the sensor, by class: the tracker sees the body surface, so
  // joint centres come out a few cm too close (Otte et al. 2016).
  std::array<double, 3> bias_toward_sensor_m = {0.025, 0.02, 0.015};
  // The viewpoint's own error, fixed per sensor and person, as a real
  // tracker's skeleton fit is off: the whole skeleton shifted (sigma of each
  // axis) and every bone turned about its parent joint by a small fixed
  // rotation (sigma of each component of the rotation vector, degrees),
  // so that the offsets differ by joint and viewpoint, move with the pose,
  // and leave bone lengths as they are. Wang et al. 2015 find Kinect v2
  // joint offsets from motion capture of several cm, depending on joint and
  // viewpoint; these sizes put the thesis's linear and geometric methods
  // where the thesis measured them (docs/accuracy.md, "Reality check").
  double view_bias_sigma_m = 0.03;
  double view_bone_angle_sigma_deg = 3.0;
  // A slowly drifting offset of the whole body per sensor and person (sigma
  // per axis, time constant): the fit of the body model to the surface
  // wanders with pose over seconds without changing bone lengths.
  double body_drift_sigma_m = 0.010;
  double body_drift_time_constant_s = 1.0;
  // A slowly drifting offset per joint (sigma per axis by class, time
  // constant): small, since real bones vary by only a few mm over time.
  std::array<double, 3> joint_drift_sigma_m = {0.0015, 0.002, 0.0025};
  double joint_drift_time_constant_s = 1.0;
  // Glitches: a joint jumps by a random vector of glitch_min_m..glitch_max_m
  // and stays there for glitch_mean_duration_s on average (geometric in
  // frames) before it comes back: hand tips and thumbs flip, hands and feet
  // jump. Episodes start at this rate per joint by class (per second).
  std::array<double, 3> glitch_rate_hz = {0.0, 0.006, 0.12};
  double glitch_min_m = 0.15;
  double glitch_max_m = 0.30;
  double glitch_mean_duration_s = 0.1;
  // The trunk as a tracker trained on people who face it fits it
  // (docs/simulator.md, "Side views and hard poses"). A body turned away
  // from the sensor is reported turned less: the skeleton turns toward the
  // sensor about the vertical through the pelvis by
  //   amplitude * |sin(theta)|^exponent (signed as theta),
  // theta the angle from the way the hips face to the direction of the
  // sensor; the shoulders (with the head and arms) by the first amplitude,
  // the hips (with the legs) by the second. About 20 degrees at the side
  // (NTU RGB+D's side views), little at 45 degrees.
  double facing_bias_shoulders_deg = 24.0;
  double facing_bias_hips_deg = 14.0;
  double facing_bias_exponent = 4.0;
  // ... and it reports the twist of the shoulders against the hips, and of
  // the hips against the feet, shrunk by these gains (KERAAL's torso
  // rotation seen from the front: shoulder line 0.60-0.71, hips 0.88).
  double shoulder_twist_gain = 0.65;
  double hip_twist_gain = 0.88;
  // The fit's pose-dependent error that changes within a second: every bone
  // turned about its parent by a smooth random rotation (sigma of each
  // component, degrees, by the class of the joint the bone ends at; a
  // SmoothNoise that decorrelates in a time by the
  // class of the joint the bone ends at: KERAAL's residuals decorrelate in
  // 0.5, 0.35 and 0.2 s, and a joint's error sums its bones' and its
  // parents'; at most 10 s).
  std::array<double, 3> bone_wobble_sigma_deg = {4.5, 2.7, 2.5};
  std::array<double, 3> bone_wobble_correlation_s = {0.45, 0.3, 0.12};
  // Sustained failures: a limb (forearm and hand, the arm from the elbow,
  // the leg from the knee) or the upper trunk turned about its parent so
  // that it lies failure_min_m..failure_max_m off, for
  // failure_min_s..failure_max_s, still reported Tracked. Episodes start at
  // failure_rate_hz in any pose, plus failure_hard_rate_hz times how hard
  // the pose is (0-1: arms overhead, the torso twisted, limbs across the
  // body, a side view), on the limb the hard pose concerns.
  double failure_rate_hz = 0.01;
  double failure_hard_rate_hz = 0.07;
  double failure_min_m = 0.10;
  double failure_max_m = 0.50;
  double failure_min_s = 0.5;
  double failure_max_s = 3.0;
  // A joint hidden behind the body is reported Inferred, off by a distance
  // between these two (held for the occlusion episode).
  double inferred_error_min_m = 0.05;
  double inferred_error_max_m = 0.20;
  // A sensor that sees the person's back reports left and right swapped:
  // the tracker assumes the person faces it. Applies when the angle between
  // the person's facing and the direction to the sensor exceeds this.
  bool swap_when_behind = true;
  double behind_angle_rad = 1.745;  // 100 degrees
  // A body is reported only when at least this many joints are in view.
  int min_joints_in_view = 10;
  // A joint this close to a capsule's surface along the line of sight is
  // not hidden by it (joints lie inside the limbs that meet at them).
  double occlusion_margin_m = 0.03;

  // The white jitter's core sigma for `joint` at a distance and speed.
  double JitterSigma(JointType joint, double distance_m,
                     double speed_mps) const;
  // Empty if every value is sensible, else what is wrong.
  Status Check() const;
};

// A second-order Gauss-Markov process per axis: white noise through two
// first-order low-pass stages of time constant tau, stepped at a fixed
// period, scaled so that the output's stationary sigma per axis is `sigma`.
// Unlike a first-order process its second differences are tiny (it is
// smooth from frame to frame) while it wanders by sigma over a few tau.
class SmoothDrift {
 public:
  // Draws the state from the stationary distribution.
  template <typename Rng>
  void Start(double sigma, double tau_s, double period_s, Rng& rng);
  // Advances one period.
  template <typename Rng>
  void Step(Rng& rng);
  const Eigen::Vector3d& value() const { return out_; }

 private:
  double rho_ = 0, inner_sigma_ = 0, innovation_sigma_ = 0;
  Eigen::Vector3d inner_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d out_ = Eigen::Vector3d::Zero();
};

template <typename Rng>
void SmoothDrift::Start(double sigma, double tau_s, double period_s, Rng& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  rho_ = tau_s > 0 ? std::exp(-period_s / tau_s) : 0.0;
  // inner' = rho inner + w; out' = rho out + (1 - rho) inner. Stationary:
  // var(out) = var(inner) (1 + rho^2) / (1 + rho)^2 and
  // cov(inner, out) = rho var(inner) / (1 + rho).
  const double r = rho_;
  const double var_inner = sigma * sigma * (1 + r) * (1 + r) / (1 + r * r);
  inner_sigma_ = std::sqrt(var_inner);
  innovation_sigma_ = std::sqrt(var_inner * (1 - r * r));
  const double cov = r * var_inner / (1 + r);
  const double gain = var_inner > 0 ? cov / var_inner : 0.0;
  const double rest = std::sqrt(std::max(0.0, sigma * sigma - gain * cov));
  for (int a = 0; a < 3; ++a) {
    inner_[a] = inner_sigma_ * n01(rng);
    out_[a] = gain * inner_[a] + rest * n01(rng);
  }
}

template <typename Rng>
void SmoothDrift::Step(Rng& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int a = 0; a < 3; ++a) {
    out_[a] = rho_ * out_[a] + (1 - rho_) * inner_[a];
    inner_[a] = rho_ * inner_[a] + innovation_sigma_ * n01(rng);
  }
}

// White noise through a Gaussian kernel, per axis, stepped at a fixed
// period: a stationary process with stationary sigma `sigma` per axis and
// the autocorrelation exp(-(lag / correlation_s)^2), so it decorrelates
// (falls to 1/e) at `correlation_s`. Every derivative is small: its second
// differences are sqrt(2) sigma (period / correlation_s)^2, where a
// SmoothDrift that decorrelates as fast has several times more. A real
// tracker's fit error changes within a second yet is smooth from frame to
// frame; this is the process that can be both.
class SmoothNoise {
 public:
  // Fills the kernel's window with fresh draws (stationary from the start).
  template <typename Rng>
  void Start(double sigma, double correlation_s, double period_s, Rng& rng);
  // Advances one period: one new draw per axis.
  template <typename Rng>
  void Step(Rng& rng);
  const Eigen::Vector3d& value() const { return out_; }

 private:
  void Sum();
  std::vector<double> weights_;         // the kernel, sum of squares 1
  std::vector<Eigen::Vector3d> white_;  // the window, a ring
  size_t oldest_ = 0;                   // where the next draw goes
  double sigma_ = 0;
  Eigen::Vector3d out_ = Eigen::Vector3d::Zero();
};

template <typename Rng>
void SmoothNoise::Start(double sigma, double correlation_s, double period_s,
                        Rng& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  sigma_ = sigma;
  // Taps exp(-(k period)^2 / (2 s^2)) give the autocorrelation
  // exp(-lag^2 / (4 s^2)): s is half the correlation time. The kernel is
  // cut at 3 s.
  const double s = 0.5 * std::max(correlation_s, 0.0);
  const size_t half =
      period_s > 0 ? static_cast<size_t>(std::ceil(3 * s / period_s)) : 0;
  weights_.assign(2 * half + 1, 0.0);
  double sum_squares = 0;
  for (size_t i = 0; i < weights_.size(); ++i) {
    const double k = static_cast<double>(i) - static_cast<double>(half);
    const double x = s > 0 ? k * period_s / s : 0.0;
    const double w = std::exp(-0.5 * x * x);
    weights_[i] = w;
    sum_squares += w * w;
  }
  for (double& w : weights_) w /= std::sqrt(sum_squares);
  white_.resize(weights_.size());
  for (Eigen::Vector3d& v : white_) v = {n01(rng), n01(rng), n01(rng)};
  oldest_ = 0;
  Sum();
}

template <typename Rng>
void SmoothNoise::Step(Rng& rng) {
  if (white_.empty()) return;
  std::normal_distribution<double> n01(0.0, 1.0);
  white_[oldest_] = {n01(rng), n01(rng), n01(rng)};
  oldest_ = (oldest_ + 1) % white_.size();
  Sum();
}

inline void SmoothNoise::Sum() {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const size_t n = white_.size();
  for (size_t k = 0; k < n; ++k) sum += weights_[k] * white_[(oldest_ + k) % n];
  out_ = sigma_ * sum;
}

// When frames are captured: Kinect v2 runs at 30 Hz on its own crystal.
struct TimingParams {
  double frame_rate_hz = 30.0;
  double capture_jitter_s = 0.001;  // sigma of the capture instant
  double drop_probability = 0.005;  // frames lost before sending
  // Every sensor captures at the same instants (phase 0; as if triggered
  // together): the reference the live fusion's time alignment is
  // measured against.
  bool triggered = false;
  Status Check() const;
};

// Each client PC's clock: t_client = offset + (1 + drift) * t_true. Offsets
// are drawn uniformly within +-max_offset_s, drifts with sigma drift_ppm
// (PC crystals: tens of ppm).
struct ClockParams {
  double max_offset_s = 3.0;
  double drift_sigma_ppm = 20.0;
  Status Check() const;
};

// The LAN between a client and the server: one-way delay, its jitter, and
// occasional stalls (a delayed burst).
struct NetworkParams {
  double delay_s = 0.0015;
  double delay_jitter_s = 0.0005;    // exponential, added to delay_s
  double stall_probability = 0.002;  // per message
  double stall_s = 0.08;
  Status Check() const;
};

// Depth noise of Kinect v2 (Fankhauser et al. 2015): axial sigma(z) =
// a + b z + c z^2 (mm, z in m), lateral sigma in pixels; pixels with no
// return read 0; mixed ("flying") pixels at depth edges.
struct DepthNoiseParams {
  double axial_a_mm = 1.5;
  double axial_b_mm = -0.5;
  double axial_c_mm = 0.3;
  double lateral_sigma_px = 1.6;
  double dropout_probability = 0.002;
  double flying_pixel_edge_m = 0.1;  // depth step that makes an edge
  double flying_pixel_probability = 0.5;
  double AxialSigmaMetres(double z_m) const {
    return 1e-3 * (axial_a_mm + axial_b_mm * z_m + axial_c_mm * z_m * z_m);
  }
  Status Check() const;
};

}  // namespace trimo
