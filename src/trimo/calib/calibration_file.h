#pragma once

#include <filesystem>

#include "trimo/calib/calibration.h"
#include "trimo/util/status.h"

namespace trimo {

// The calibration file (JSON, docs/calibration.md): the method, how the
// world frame was fixed, and per sensor `world_from_sensor` (a unit
// quaternion w, x, y, z and a translation in metres, plus the same as a
// row-major 4x4 matrix for other programs), the depth intrinsics, the
// residual RMS in millimetres and the observation counts. Written to a
// temporary file and renamed, so a crash never leaves half a file.
Status WriteCalibrationFile(const Calibration& calibration,
                            const std::filesystem::path& path);
// Errors name the file and the field that is missing or wrong.
StatusOr<Calibration> ReadCalibrationFile(const std::filesystem::path& path);

}  // namespace trimo
