#include "trimo/sim/error_model.h"

#include <fmt/format.h>

#include <algorithm>

#include "trimo/util/option_check.h"

namespace trimo {

double SkeletonErrorParams::JitterSigma(JointType joint, double distance_m,
                                        double speed_mps) const {
  const double base = jitter_sigma_m[static_cast<size_t>(ClassOf(joint))];
  const double scale = std::max(
      0.5, 1.0 + jitter_per_metre * (distance_m - reference_distance_m));
  return base * scale + jitter_per_speed_s * speed_mps;
}

Status SkeletonErrorParams::Check() const {
  const OptionRange below_a_metre{0, 1, false, true};
  TRIMO_RETURN_IF_ERROR(
      CheckEach("jitter_sigma_m", jitter_sigma_m, below_a_metre));
  TRIMO_RETURN_IF_ERROR(
      CheckEach("bias_toward_sensor_m", bias_toward_sensor_m, below_a_metre));
  TRIMO_RETURN_IF_ERROR(CheckEach("jitter_tail_probability",
                                  jitter_tail_probability,
                                  OptionRange::Within(0, 1)));
  TRIMO_RETURN_IF_ERROR(
      CheckEach("joint_drift_sigma_m", joint_drift_sigma_m, below_a_metre));
  TRIMO_RETURN_IF_ERROR(
      CheckEach("glitch_rate_hz", glitch_rate_hz, {0, 30, false, true}));
  TRIMO_RETURN_IF_ERROR(CheckEach("bone_wobble_sigma_deg",
                                  bone_wobble_sigma_deg,
                                  OptionRange::Within(0, 45)));
  TRIMO_RETURN_IF_ERROR(CheckEach("bone_wobble_correlation_s",
                                  bone_wobble_correlation_s,
                                  {0, 10, true, true}));
  return CheckOptions({
      {"reference_distance_m", reference_distance_m, OptionRange::Positive()},
      {"jitter_per_metre", jitter_per_metre, OptionRange::NotNegative()},
      {"jitter_per_speed_s", jitter_per_speed_s, OptionRange::NotNegative()},
      {"view_bias_sigma_m", view_bias_sigma_m, OptionRange::NotNegative()},
      {"view_bone_angle_sigma_deg", view_bone_angle_sigma_deg,
       OptionRange::Within(0, 90)},
      {"jitter_tail_scale", jitter_tail_scale, {1, 1e3, false, true}},
      {"end_jitter_shared_share", end_jitter_shared_share,
       OptionRange::Within(0, 1)},
      {"body_drift_sigma_m", body_drift_sigma_m, below_a_metre},
      {"body_drift_time_constant_s",
       body_drift_time_constant_s,
       {0, 1e4, true, true}},
      {"joint_drift_time_constant_s",
       joint_drift_time_constant_s,
       {0, 1e4, true, true}},
      {"glitch_min_m", glitch_min_m, OptionRange::NotNegative()},
      {"glitch_max_m", glitch_max_m, {glitch_min_m, 10, false, true}},
      {"glitch_mean_duration_s", glitch_mean_duration_s, {0, 60, false, true}},
      {"facing_bias_shoulders_deg", facing_bias_shoulders_deg,
       OptionRange::Within(0, 90)},
      {"facing_bias_hips_deg", facing_bias_hips_deg,
       OptionRange::Within(0, 90)},
      {"facing_bias_exponent", facing_bias_exponent,
       OptionRange::Within(0, 100)},
      {"shoulder_twist_gain", shoulder_twist_gain, OptionRange::Within(0, 2)},
      {"hip_twist_gain", hip_twist_gain, OptionRange::Within(0, 2)},
      {"failure_rate_hz", failure_rate_hz, {0, 30, false, true}},
      {"failure_hard_rate_hz", failure_hard_rate_hz, {0, 30, false, true}},
      {"failure_min_m", failure_min_m, OptionRange::Within(0, 2)},
      {"failure_max_m", failure_max_m, {failure_min_m, 2, false, true}},
      {"failure_min_s", failure_min_s, {0, 60, true, true}},
      {"failure_max_s", failure_max_s, {failure_min_s, 60, false, true}},
      {"inferred_error_min_m", inferred_error_min_m,
       OptionRange::NotNegative()},
      {"inferred_error_max_m", inferred_error_max_m,
       OptionRange::AtLeast(inferred_error_min_m)},
      {"min_joints_in_view", static_cast<double>(min_joints_in_view),
       OptionRange::Within(0, kJointCount)},
  });
}

Status TimingParams::Check() const {
  TRIMO_RETURN_IF_ERROR(
      CheckOption("frame_rate_hz", frame_rate_hz, {0, 1000, true, false}));
  // Up to a quarter of the frame period: the frames stay in order.
  TRIMO_RETURN_IF_ERROR(CheckOption("capture_jitter_s", capture_jitter_s,
                                    {0, 0.25 / frame_rate_hz, false, true}));
  return CheckOption("drop_probability", drop_probability, {0, 1, false, true});
}

Status ClockParams::Check() const {
  TRIMO_RETURN_IF_ERROR(
      CheckOption("max_offset_s", max_offset_s, {0, 1e6, false, true}));
  return CheckOption("drift_sigma_ppm", drift_sigma_ppm, {0, 1e4, false, true});
}

Status NetworkParams::Check() const {
  TRIMO_RETURN_IF_ERROR(
      CheckOption("delay_s", delay_s, OptionRange::NotNegative()));
  TRIMO_RETURN_IF_ERROR(CheckOption("delay_jitter_s", delay_jitter_s,
                                    OptionRange::NotNegative()));
  TRIMO_RETURN_IF_ERROR(
      CheckOption("stall_s", stall_s, OptionRange::NotNegative()));
  return CheckOption("stall_probability", stall_probability,
                     OptionRange::Within(0, 1));
}

Status DepthNoiseParams::Check() const {
  // The axial noise model is a polynomial in depth: it must not go
  // negative anywhere in the range.
  for (double z : {0.5, 4.5}) {
    TRIMO_RETURN_IF_ERROR(CheckOption(fmt::format("axial noise at {} m", z),
                                      AxialSigmaMetres(z),
                                      OptionRange::NotNegative()));
  }
  TRIMO_RETURN_IF_ERROR(CheckOption("lateral_sigma_px", lateral_sigma_px,
                                    OptionRange::NotNegative()));
  TRIMO_RETURN_IF_ERROR(CheckOption("dropout_probability", dropout_probability,
                                    OptionRange::Within(0, 1)));
  return CheckOption("flying_pixel_probability", flying_pixel_probability,
                     OptionRange::Within(0, 1));
}

}  // namespace trimo
