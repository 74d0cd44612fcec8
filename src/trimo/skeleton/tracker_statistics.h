#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "trimo/skeleton/body_frame.h"

namespace trimo {

// How a body tracker's output behaves over time, measured on one sensor's
// stream of frames: what the simulator's error model must match on real
// recordings (docs/simulator.md, "Realism"). The definitions are fixed so
// that two implementations agree:
//  - the first body of each frame; joint classes as ClassOf;
//  - jitter: over every joint and axis where frames t-1, t, t+1 are
//    consecutive (by sequence number) and the joint is Tracked in all three,
//    d = (p(t+1) - 2 p(t) + p(t-1)) / sqrt(6) (for white noise of sigma s,
//    d has sigma s); "std" is d's standard deviation, "robust" 1.4826 times
//    its median absolute deviation from its median; a jump is |d| > 5 cm;
//  - bone-length std: per bone of the Kinect hierarchy, over the frames where
//    both its ends are Tracked, the standard deviation of its length (n - 1
//    in the denominator); the median over bones with at least two frames;
//  - Inferred share: Inferred joint samples over all joint samples of the
//    first bodies.
struct TrackerStatistics {
  struct ClassJitter {
    double robust_m = 0;
    double std_m = 0;
    double jump_share = 0;  // share of d samples with |d| > 5 cm
    int64_t samples = 0;    // d samples (joint-axis triples)
  };
  std::array<ClassJitter, 3> jitter;  // by JointClass
  double bone_length_std_m = 0;       // median over bones
  int bones_measured = 0;
  double inferred_share = 0;
  int64_t frames = 0;         // frames of the stream
  int64_t body_frames = 0;    // frames with at least one body
  int64_t joint_samples = 0;  // joints of the first bodies
};

// A jump is a second difference / sqrt(6) larger than this.
inline constexpr double kTrackerJumpThresholdM = 0.05;

// Measures one sensor's frames, in capture order.
TrackerStatistics MeasureTrackerStream(const std::vector<BodyFrame>& frames);

}  // namespace trimo
