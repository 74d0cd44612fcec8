#pragma once

#include <array>
#include <span>
#include <vector>

#include "trimo/kinematics/body_model.h"
#include "trimo/kinematics/inverse_kinematics.h"
#include "trimo/util/status.h"

namespace trimo {

enum class BodySide { kLeft, kRight };
std::string_view BodySideName(BodySide side);  // "left", "right"

// Gait events from joint centres, by the foot's excursion relative to the
// pelvis along the direction of travel (Zeni et al. 2008, with the Kinect's
// ankle for the heel and its foot joint for the toe): a heel strike where
// the ankle is furthest ahead, a toe-off where the foot is furthest
// behind. Works for walking along any path, a circle included, as the
// direction of travel is the pelvis's own at each instant.
struct GaitEvent {
  double t_s = 0;
  BodySide side = BodySide::kLeft;
  bool heel_strike = true;  // false: toe-off
};

// One stride: from a heel strike to the next of the same foot.
struct Stride {
  BodySide side = BodySide::kLeft;
  double start_s = 0, end_s = 0;
  double toe_off_s = -1;  // -1: none found inside the stride
  double length_m = 0;    // the foot's horizontal travel
  // At the stride's heel strike, how far this foot is ahead of the other
  // along the direction of travel.
  double step_length_m = 0;
  double Duration() const { return end_s - start_s; }
};

struct GaitParameters {
  int strides = 0;
  double cadence_steps_per_min = 0;  // 120 / stride time
  double stride_time_s = 0;
  double stride_length_m = 0;
  double step_length_m = 0;
  double stance_share = 0;  // of the stride, 0..1, strides with a toe-off
  double walking_speed_mps = 0;
};

// A coordinate over the gait cycle: 101 points from heel strike (0 %) to
// the next of the same foot (100 %), the mean and standard deviation over
// the strides, in degrees.
inline constexpr int kCyclePoints = 101;
struct CycleCurve {
  Coordinate coordinate = Coordinate::kKneeAngleR;
  BodySide side = BodySide::kRight;
  int strides = 0;
  std::array<double, kCyclePoints> mean_deg{};
  std::array<double, kCyclePoints> std_deg{};
};

struct GaitOptions {
  // Only while the pelvis moves at least this fast, and the way the hips
  // face, is a person walking.
  double min_speed_mps = 0.3;
  // The pelvis's velocity and the feet's excursions are smoothed over this
  // window (the fusion's frame-to-frame noise would make extremes).
  double smoothing_s = 0.1;
  // A stride outside these durations is not one (a pause, a missed event).
  double min_stride_s = 0.6;
  double max_stride_s = 2.0;

  Status Check() const;
};

struct GaitAnalysis {
  std::vector<GaitEvent> events;  // in time order
  std::vector<Stride> strides;    // in time order, both feet
  GaitParameters parameters;
  // Hip flexion, knee and ankle angle of each side, where `coordinates`
  // were given and cover at least one stride.
  std::vector<CycleCurve> curves;
};

// The gait of one person from their joint centres at times `t_s`
// (increasing, near-uniform), and the cycle curves from their coordinates
// (may be null). Fails if the person never walks two strides.
StatusOr<GaitAnalysis> AnalyseGait(std::span<const double> t_s,
                                   std::span<const SkeletonSample> frames,
                                   const CoordinateTrack* coordinates,
                                   const GaitOptions& options);

}  // namespace trimo
