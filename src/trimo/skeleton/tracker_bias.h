#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "trimo/geometry/rigid3.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/skeleton/motion_clip.h"

namespace trimo {

// Measures of a body tracker's systematic errors against a reference, with
// fixed definitions so that two implementations agree (docs/simulator.md,
// "Side views and hard poses"): what a side view's skeleton turn, a torso
// rotation's gain and a tracker's slow and sustained errors come to on real
// recordings and on the simulator.

// (a) How far two sensors' skeletons disagree on their relative rotation.
// Each frame of `a` is paired with the frame of `b` nearest in time (their
// t_client_ns on one clock) if within `max_gap_s`; of each pair's first
// bodies, the joints Tracked in both and not extremities (trunk and limbs)
// give point pairs; one rigid (Kabsch) fit of all of them takes a's
// skeletons onto b's. Its rotation angle is compared with the true
// b_from_a's.
struct ViewTurn {
  double fitted_deg = 0;  // the angle of the fitted rotation
  double true_deg = 0;    // the angle of the true rotation
  double short_deg = 0;   // true - fitted
  double error_deg = 0;   // the angle of fitted * true^-1
  int64_t frames = 0;     // pairs of frames used
  int64_t points = 0;     // point pairs used
};
std::optional<ViewTurn> MeasureViewTurn(const std::vector<BodyFrame>& a,
                                        const std::vector<BodyFrame>& b,
                                        const Eigen::Matrix3d& b_from_a_true,
                                        double max_gap_s = 1.0 / 60);

// The horizontal angle (radians) of a line from `right` to `left` in a
// frame with +y up: atan2 of its x and z parts.
double HorizontalLineAngle(const Eigen::Vector3d& left,
                           const Eigen::Vector3d& right);

// (b) The gain of a tracker's line turning against a reference's: the
// least-squares slope of the tracker's unwrapped angle on the reference's
// (paired samples, radians), their correlation, and the range each sweeps.
struct TurnGain {
  double gain = 0;
  double correlation = 0;
  double tracker_range_deg = 0, reference_range_deg = 0;
  int64_t samples = 0;
};
std::optional<TurnGain> MeasureTurnGain(std::span<const double> tracker_rad,
                                        std::span<const double> reference_rad);

// (c) A tracker's error left after the best rigid transform and a constant
// offset per joint: the part a calibration and a per-joint bias cannot take
// out. `tracker[k][j]` is joint j at instant k in the tracker's frame (empty
// when not Tracked), `reference[k][j]` the same joint's reference point in
// the reference's frame, at `rate_hz`. The fit minimises the squared
// residual over the samples within 100 mm (all at first, then those of the
// previous round; 20 rounds). Per joint class (ClassOf):
//  - rms_m: the root mean square of the residual's length over the samples
//    within 100 mm;
//  - fast_rms_m: the same of the residual minus its centred moving average
//    over 1 s (rate_hz rounded up to an odd count of samples, every one of
//    them within 100 mm);
//  - autocorrelation_s: per joint, the first lag at which the normalised
//    autocorrelation of the residual vector (within 100 mm, its mean
//    removed: the sum of e(k) . e(k + lag) over that of |e|^2) falls below
//    1/e, linearly interpolated (lags up to 5 s or a third of the record;
//    joints with samples for at least twice that); the median over the
//    class's joints;
//  - over_100mm_share: the share of samples over 100 mm off.
struct ResidualClass {
  double rms_m = 0;
  double fast_rms_m = 0;
  double autocorrelation_s = 0;
  double over_100mm_share = 0;
  int64_t samples = 0;
};
struct FitResidual {
  std::array<ResidualClass, 3> classes;  // by JointClass
  int64_t frames = 0;
  // The fit: the transform, and each joint's offset (in its reference
  // body's frame).
  Rigid3 tracker_from_reference;
  JointArray<Eigen::Vector3d> offsets;
};
using OptionalJoints = JointArray<std::optional<Eigen::Vector3d>>;
FitResidual MeasureFitResidual(const std::vector<OptionalJoints>& tracker,
                               const std::vector<JointPositions>& reference,
                               double rate_hz);
// The same where each joint's reference is a point on a moving rigid body
// (a marker cluster on the segment): the constant offset is fitted in that
// body's frame, `reference_rotation[k][j]` rotating it into the
// reference's frame at instant k (the fit above: every rotation the
// identity).
using JointRotations = JointArray<Eigen::Quaterniond>;
FitResidual MeasureFitResidual(
    const std::vector<OptionalJoints>& tracker,
    const std::vector<JointPositions>& reference,
    const std::vector<JointRotations>& reference_rotation, double rate_hz);

// The rejection threshold of (c).
inline constexpr double kFitOutlierM = 0.1;

}  // namespace trimo
