#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "trimo/formats/keraal.h"
#include "trimo/skeleton/tracker_bias.h"
#include "trimo/util/status.h"

namespace trimo {

// Measures (b) and (c) of skeleton/tracker_bias.h on a Kinect stream and
// the marker clusters recorded with it, in KERAAL's layout
// (formats/keraal.h): how a real tracker's trunk turns against the
// markers', and what is left of its error after a rigid fit and a
// constant offset per joint in its cluster's frame.

// The marker frame that goes with Kinect frame k is
// marker_frames_per_kinect_frame * k + offset_marker_frames (the files
// share their first instant; the marker system runs at about twice the
// Kinect's rate). Both are found by correlating the hands' distance apart
// (HandLeft to HandRight, and the hand clusters), which every exercise
// moves: the ratio over 1.9-2.1, the offset within +-1 s, coarse then
// fine, with nine in ten of the Kinect's frames paired.
struct KeraalAlignment {
  double marker_frames_per_kinect_frame = 2;
  double offset_marker_frames = 0;
  double correlation = 0;  // Pearson, of the paired distances
  int64_t frames = 0;      // Kinect frames paired
};
StatusOr<KeraalAlignment> AlignKeraal(
    const std::vector<OptionalJoints>& kinect,
    const std::vector<KeraalMarkerFrame>& markers);

struct KeraalMeasures {
  KeraalAlignment alignment;
  // KERAAL's own files label the left forearm and upper arm clusters the
  // other way round in some exercises: a forearm cluster farther from its
  // hand than the upper arm's is taken as swapped and swapped back.
  bool left_arm_clusters_swapped = false;
  bool right_arm_clusters_swapped = false;
  // (b): the horizontal turn (the lab's z is up; the Kinect's joints
  // brought into the lab by the fit of (c)) of the Kinect's shoulder line
  // against the shoulder clusters' line and against the chest cluster's
  // heading (its most horizontal axis), and of its hip line against the
  // hips cluster's heading.
  std::optional<TurnGain> shoulders_on_shoulder_clusters;
  std::optional<TurnGain> shoulders_on_chest;
  std::optional<TurnGain> hips_on_hips_cluster;
  // (c), every joint the file gives against its cluster
  // (KeraalClusterOf), at the Kinect's 30 Hz. The timing AlignKeraal finds
  // is refined by the fit itself (ratio within 0.03, offset within 4
  // marker frames): the one whose fit leaves the least truncated squared
  // residual (each sample's at most 100 mm's), a Kinect frame left
  // unpaired charged in full. A hand the tracker lost moves the hands'
  // distance; it moves the whole body's residual far less.
  FitResidual residual;
};
StatusOr<KeraalMeasures> MeasureKeraalPair(
    const std::vector<OptionalJoints>& kinect,
    std::vector<KeraalMarkerFrame> markers);

// The frames of the segments KERAAL's clusters sit on, from a true
// skeleton: per joint, the rotation of its cluster's segment
// (KeraalClusterOf), so that a simulated tracker is measured by (c) as a
// real one is against the clusters: a constant offset in the segment's
// frame, not the world's. Each frame has its x along the segment (the
// hips' and the chest's: left to right, the head's: neck to head) and
// its y toward the next segment (the limb's bend), falling back on the
// shoulder line where a limb is straight; every direction is the body's,
// so the frames turn with it. The shoulder clusters move with
// the chest here.
JointRotations KeraalSegmentFrames(const JointPositions& pose);

}  // namespace trimo
