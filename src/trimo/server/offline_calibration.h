#pragma once

#include <map>
#include <string>

#include "trimo/calib/calibration.h"
#include "trimo/formats/recording.h"
#include "trimo/util/status.h"

namespace trimo {

// A calibration solved from a recording, and the simulator's true poses of
// its sensors where the recording has them (to compare against).
struct OfflineCalibration {
  Calibration calibration;
  std::map<uint32_t, Rigid3> truth;
};

// Solves every sensor's pose from a recording by `method`: its wand
// observations (wand, two-position) or its body frames with one person in
// them (skeleton), each in the recording's time by its clocks (recorded
// clock exchanges, an import's offsets, a simulator's clocks). `name`
// names the recording in errors. With `require_floor_marks`, a wand
// calibration that did not find its floor marks fails.
StatusOr<OfflineCalibration> CalibrateRecordingOffline(
    const RecordingContents& recording, const std::string& name,
    CalibrationMethod method, bool require_floor_marks = false);

}  // namespace trimo
