#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "trimo/calib/calibration.h"
#include "trimo/formats/recording.h"
#include "trimo/util/status.h"

namespace trimo {

// How well the sensors of a session agree with each other: the measure of
// a real session's quality that needs no ground truth.
//
// Two sensors' frames are paired when they are nearest in the recording's
// time and within half a frame (1/60 s), and each has exactly one body (so
// both are of the same person); a joint both track is one pair of points.
// After the calibration, a pair is apart by |pose_a p_a - pose_b p_b|. The
// best rigid fit between the two views over the whole session (b's points
// onto a's) leaves what no calibration can remove: the trackers' own
// disagreement (their side-view bias, their errors); the calibration
// should leave little more (within 1.1 times).
struct PairAgreement {
  uint32_t a = 0, b = 0;
  std::string joint;  // a JointName, or "all"
  uint64_t pairs = 0;
  double median_m = 0, p90_m = 0;          // after the calibration
  double fit_median_m = 0, fit_p90_m = 0;  // after the best rigid fit
  // Of the pair's frames, the share in which b's left and right are a's
  // mirrored (one of them saw the person's back): those are compared
  // with b's labels swapped.
  double mirrored_share = 0;
};

struct SensorConsistency {
  uint32_t id = 0;
  uint64_t body_frames = 0;
  // Of the session's frame times at which any sensor saw a body, the share
  // at which this one saw one too.
  double in_view_share = 0;
  // Of the fused people's frames (AddFusedShares), the share this
  // sensor's view was fused into.
  std::optional<double> fused_share;
  std::optional<double> position_uncertainty_m, rotation_uncertainty_deg;
};

struct ViewConsistency {
  std::string poses;  // where the poses came from
  // Per pair of sensors all joints pooled, then per joint all pairs pooled.
  std::vector<PairAgreement> pairs;
  std::vector<PairAgreement> joints;
  std::vector<SensorConsistency> sensors;
  // The largest median after the calibration over the pair's best fit's.
  double worst_ratio = 0;
};

// The same of sensors' body frames already on one clock (each frame's
// t_client_ns in the common time), with these poses; a sensor's
// uncertainty is taken from `calibration` where given.
StatusOr<ViewConsistency> MeasureViewAgreement(
    const std::map<uint32_t, std::vector<BodyFrame>>& frames,
    const std::map<uint32_t, Rigid3>& poses,
    const std::optional<Calibration>& calibration);

// Measures a recording's view agreement with `calibration`'s poses, or
// without one the recording's own (the last a live session set, or a
// simulator's true poses). Fails if no poses are known for two sensors
// that saw the same person, or no frames pair.
StatusOr<ViewConsistency> MeasureViewConsistency(
    const RecordingContents& recording,
    const std::optional<Calibration>& calibration);

// Each sensor's share of the fused people's frames in `fused` (a server's
// recording, or `trimo fuse`'s output; frames of every method counted),
// into `consistency`'s sensors. Nothing if `fused` has no fused frames.
void AddFusedShares(const RecordingContents& fused,
                    ViewConsistency* consistency);

}  // namespace trimo
