#include "trimo/sim/error_model.h"

#include <fmt/format.h>

#include <algorithm>

namespace trimo {

double SkeletonErrorParams::JitterSigma(JointType joint, double distance_m,
                                        double speed_mps) const {
  const double base = jitter_sigma_m[static_cast<size_t>(ClassOf(joint))];
  const double scale = std::max(
      0.5, 1.0 + jitter_per_metre * (distance_m - reference_distance_m));
  return base * scale + jitter_per_speed_s * speed_mps;
}

std::string SkeletonErrorParams::Check() const {
  for (double s : jitter_sigma_m) {
    if (!(s >= 0 && s < 1))
      return fmt::format("jitter_sigma_m {} is not in [0, 1)", s);
  }
  for (double b : bias_toward_sensor_m) {
    if (!(b >= 0 && b < 1))
      return fmt::format("bias_toward_sensor_m {} is not in [0, 1)", b);
  }
  if (!(reference_distance_m > 0))
    return "reference_distance_m must be positive";
  if (!(jitter_per_metre >= 0)) return "jitter_per_metre must be non-negative";
  if (!(jitter_per_speed_s >= 0))
    return "jitter_per_speed_s must be non-negative";
  if (!(view_bias_sigma_m >= 0))
    return "view_bias_sigma_m must be non-negative";
  if (!(view_bone_angle_sigma_deg >= 0 && view_bone_angle_sigma_deg <= 90))
    return fmt::format("view_bone_angle_sigma_deg {} is not in [0, 90]",
                       view_bone_angle_sigma_deg);
  for (double q : jitter_tail_probability) {
    if (!(q >= 0 && q <= 1))
      return fmt::format("jitter_tail_probability {} is not in [0, 1]", q);
  }
  if (!(jitter_tail_scale >= 1 && jitter_tail_scale < 1e3))
    return fmt::format("jitter_tail_scale {} is not in [1, 1000)",
                       jitter_tail_scale);
  if (!(end_jitter_shared_share >= 0 && end_jitter_shared_share <= 1))
    return fmt::format("end_jitter_shared_share {} is not in [0, 1]",
                       end_jitter_shared_share);
  if (!(body_drift_sigma_m >= 0 && body_drift_sigma_m < 1))
    return fmt::format("body_drift_sigma_m {} is not in [0, 1)",
                       body_drift_sigma_m);
  for (double s : joint_drift_sigma_m) {
    if (!(s >= 0 && s < 1))
      return fmt::format("joint_drift_sigma_m {} is not in [0, 1)", s);
  }
  if (!(body_drift_time_constant_s > 0 && body_drift_time_constant_s < 1e4))
    return "body_drift_time_constant_s must be in (0, 10000)";
  if (!(joint_drift_time_constant_s > 0 && joint_drift_time_constant_s < 1e4))
    return "joint_drift_time_constant_s must be in (0, 10000)";
  for (double r : glitch_rate_hz) {
    if (!(r >= 0 && r < 30))
      return fmt::format("glitch_rate_hz {} is not in [0, 30)", r);
  }
  if (!(glitch_min_m >= 0 && glitch_max_m >= glitch_min_m && glitch_max_m < 10))
    return "need 0 <= glitch_min_m <= glitch_max_m < 10";
  if (!(glitch_mean_duration_s >= 0 && glitch_mean_duration_s < 60))
    return "glitch_mean_duration_s must be in [0, 60)";
  if (!(inferred_error_min_m >= 0 &&
        inferred_error_max_m >= inferred_error_min_m)) {
    return "need 0 <= inferred_error_min_m <= inferred_error_max_m";
  }
  if (min_joints_in_view < 0 || min_joints_in_view > kJointCount) {
    return fmt::format("min_joints_in_view {} is not in [0, 25]",
                       min_joints_in_view);
  }
  return "";
}

std::string TimingParams::Check() const {
  if (!(frame_rate_hz > 0 && frame_rate_hz <= 1000)) {
    return fmt::format("frame_rate_hz {} is not in (0, 1000]", frame_rate_hz);
  }
  if (!(capture_jitter_s >= 0 && capture_jitter_s < 0.25 / frame_rate_hz)) {
    return "capture_jitter_s must be in [0, a quarter of the frame period)";
  }
  if (!(drop_probability >= 0 && drop_probability < 1)) {
    return fmt::format("drop_probability {} is not in [0, 1)",
                       drop_probability);
  }
  return "";
}

std::string ClockParams::Check() const {
  if (!(max_offset_s >= 0 && max_offset_s < 1e6))
    return "max_offset_s must be in [0, 1e6)";
  if (!(drift_sigma_ppm >= 0 && drift_sigma_ppm < 1e4)) {
    return "drift_sigma_ppm must be in [0, 10000)";
  }
  return "";
}

std::string NetworkParams::Check() const {
  if (!(delay_s >= 0 && delay_jitter_s >= 0 && stall_s >= 0)) {
    return "network delays must be non-negative";
  }
  if (!(stall_probability >= 0 && stall_probability <= 1)) {
    return "stall_probability must be in [0, 1]";
  }
  return "";
}

std::string DepthNoiseParams::Check() const {
  for (double z : {0.5, 4.5}) {
    if (!(AxialSigmaMetres(z) >= 0)) {
      return fmt::format("axial noise is negative at {} m", z);
    }
  }
  if (!(lateral_sigma_px >= 0)) return "lateral_sigma_px must be non-negative";
  if (!(dropout_probability >= 0 && dropout_probability <= 1)) {
    return "dropout_probability must be in [0, 1]";
  }
  if (!(flying_pixel_probability >= 0 && flying_pixel_probability <= 1)) {
    return "flying_pixel_probability must be in [0, 1]";
  }
  return "";
}

}  // namespace trimo
