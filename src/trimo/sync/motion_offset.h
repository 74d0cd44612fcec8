#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "trimo/skeleton/body_frame.h"
#include "trimo/util/status.h"

namespace trimo {

// What a sensor saw its people do, in measures that do not depend on where
// the sensor is, so that two sensors' signals match before either is
// calibrated. At each frame with a body, averaged over its bodies:
//   0: the speed (m/s) of the trunk (the spine's and hips' mean) over the
//      last kMotionBaselineS (a body seen then too);
//   1, 2: the distance between the wrists, and between the ankles;
//   3: the wrists' distances to their hips, summed;
//   4: the head's height above the ankles' midpoint, as a distance;
//   5: how many bodies are in view (at every frame, none too): people
//      coming and going is what tells a looping motion's laps apart.
// NaN where a measure's joints are not tracked (inferred joints count).
inline constexpr double kMotionBaselineS = 0.1;
inline constexpr double kMaxMotionGapS = 0.2;  // gaps longer are not filled
inline constexpr int kMotionChannels = 6;
struct MotionSignal {
  std::vector<double> t_s;  // the sensor's clock, rising
  std::vector<std::array<double, kMotionChannels>> value;
};
MotionSignal MotionSignalOf(const std::vector<BodyFrame>& frames);

struct MotionOffsetOptions {
  double grid_hz = 120;      // the signals are resampled to this grid
  double max_offset_s = 60;  // offsets searched: within +- this
  // The overlap an offset must leave: this long, and this share of the
  // shorter signal.
  double min_overlap_s = 5;
  double min_overlap_share = 0.3;
  // The offset is the one with the most evidence: Fisher's z of the
  // correlation times the square root of the overlap (seconds). Refused: a
  // correlation there below min_correlation, or another peak, more than
  // rival_distance_s away, with evidence within max_rival_ratio of it.
  double min_correlation = 0.6;
  double max_rival_ratio = 0.9;
  double rival_distance_s = 0.5;
  double min_speed_std = 0.02;  // m/s: below this nothing moves enough

  Status Check() const;
};

struct MotionOffset {
  // reference time = other's time + offset_ns.
  int64_t offset_ns = 0;
  // One standard error: from the spread of the offsets the overlap's
  // parts give on their own, at least the grid's.
  int64_t uncertainty_ns = 0;
  double correlation = 0;        // at the offset
  double rival_correlation = 0;  // at the rival peak
  double overlap_s = 0;
};

// The clock offset between two sensors that saw the same motion, by the
// correlation of their motion signals. Fails, saying why, when the motion
// cannot tell: too little of it, too little overlap, no clear peak, or
// motion that repeats so that several offsets fit.
StatusOr<MotionOffset> EstimateMotionOffset(const MotionSignal& reference,
                                            const MotionSignal& other,
                                            const MotionOffsetOptions& options);

}  // namespace trimo
