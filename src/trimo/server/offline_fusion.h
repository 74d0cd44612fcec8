#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "trimo/calib/calibration.h"
#include "trimo/pipeline/fusion_pipeline.h"
#include "trimo/util/status.h"

namespace trimo {

struct OfflineFusionOptions {
  std::string method = "trimo";  // trimo, nls, linear, geometric
  // Fused frames per second of server time (0: on arrival), the
  // look-ahead and the alignment; unset: as the live session that made
  // the recording fused (recorded), else 30 Hz, none, aligned.
  std::optional<double> rate_hz;
  std::optional<double> lag_s;
  std::optional<bool> align;
  bool overwrite = false;
  std::function<void(double)> progress;  // fraction of the input done
  // Sensor poses; without one, those the live session used (server
  // recordings) or the recording's simulator truth.
  std::optional<Calibration> calibration;

  // OK, or an error naming the first option out of its range (the method
  // among the names ParseFusionMethod knows).
  Status Check() const;
};

// Accuracy of one fused recording against its ground truth, where it has
// one (simulated recordings).
struct OfflineFusionSummary {
  uint64_t body_frames = 0;
  uint64_t fused_frames = 0;
  uint64_t people = 0;  // distinct fused ids
  bool has_ground_truth = false;
  double mae_m = 0;  // all joints, against the nearest true person
  std::map<std::string, double> mae_by_joint_m;
  std::string tail_problem;  // of the input
  // Frames the pipeline left out (not newer than their sensor's last, or
  // too late for any instant).
  std::map<uint32_t, uint64_t> dropped_by_sensor;
  // A server recording: what the live session fused (frames of the same
  // method), how many of them this fusion gave again at the same instant
  // with the same people, and the largest distance between the two.
  bool live_session = false;
  uint64_t live_frames = 0;
  uint64_t live_frames_matched = 0;
  double live_max_difference_m = 0;
};

// Fuses a recording offline with the pipeline the live server uses. A
// server recording is fused from what its live session gave the pipeline,
// in the same order: each body frame's capture time in server time as the
// client's clock was known then, and each sensor's pose as it was set;
// with the same settings this gives the live session's fused frames
// again, and the summary says how closely. A simulated recording's frames
// are mapped to server time with its simulator clocks and fused with its
// true poses. A calibration file replaces the poses of the sensors it
// lists. Writes a recording of the input's ground truth and the fused
// frames; scores each fused frame against the truth at its instant.
StatusOr<OfflineFusionSummary> FuseRecordingOffline(
    const std::filesystem::path& in, const std::filesystem::path& out,
    const OfflineFusionOptions& options);

}  // namespace trimo
