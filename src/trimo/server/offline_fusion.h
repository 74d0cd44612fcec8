#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "trimo/calib/calibration.h"
#include "trimo/util/status.h"

namespace trimo {

struct OfflineFusionOptions {
  std::string method = "trimo";  // trimo, nls, linear, geometric
  double rate_hz = 30;           // fused frames per second of server time
  // How long after a tick its frames are waited for (network delay and
  // jitter); the latency the fusion adds.
  double latency_s = 0.02;
  bool overwrite = false;
  std::function<void(double)> progress;  // fraction of the input done
  // Sensor poses; without one, those of the recording (simulator truth).
  std::optional<Calibration> calibration;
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
  // Frames the time check left out (stale at their tick, or superseded).
  std::map<uint32_t, uint64_t> dropped_by_sensor;
};

// Fuses a recording offline: every body frame, mapped to server time with
// each client's clock, goes through the FrameAligner and is fused at
// `rate_hz` ticks (each sensor's newest frame of the last tick period) by
// the chosen method, with several
// people associated across sensors. Sensor poses come from the calibration
// if one is given, else from the recording's simulator truth; clocks from
// the recorded time-sync exchanges (server recordings) or the simulator's
// truth. Writes a recording of the input's
// ground truth and the FusedFrames.
StatusOr<OfflineFusionSummary> FuseRecordingOffline(
    const std::filesystem::path& in, const std::filesystem::path& out,
    const OfflineFusionOptions& options);

}  // namespace trimo
