#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trimo/formats/bvh.h"
#include "trimo/formats/export.h"
#include "trimo/skeleton/motion_clip.h"
#include "trimo/util/status.h"

namespace trimo {

// C3D, the biomechanics labs' exchange format for marker trajectories
// (Vicon Nexus, Qualisys, Visual3D, Mokka, OpenSim and Pose2Sim read and
// write it). No C3D library is packaged for Debian, so this one is written
// here from the format's published description (c3d.org, "The C3D File
// Format User Guide"): a 512-byte header block, a parameter section of
// groups and parameters, then the 3D point data (and analog data) frame
// by frame, in 512-byte blocks, 16-bit words little-endian on Intel.
//
// The writer writes Intel byte order and floating-point point data (a
// negative POINT:SCALE), no analog data (ANALOG:USED 0), and the groups
// POINT, ANALOG and TRIAL. The reader takes Intel files of either the
// integer or the floating-point format and names anything else.

// What a C3D file holds of its 3D points. Positions in the file's units
// (POINT:UNITS, normally "mm"); a point the file marks invalid (residual
// -1) is absent.
struct C3dPoints {
  double rate_hz = 0;
  int first_frame = 1;
  std::string units;
  // POINT:X_SCREEN and POINT:Y_SCREEN ("+X", "+Z", ...): the axes a viewer
  // shows to the right and up; labs that record with z up write "+Z" as
  // Y_SCREEN. Empty where the file has none.
  std::string x_screen;
  std::string y_screen;
  std::vector<std::string> labels;
  bool float_format = false;
  double scale = 0;  // POINT:SCALE as written
  int analog_per_frame = 0;
  // [frame][point]: the position, and the residual (file units) where the
  // file gives one (0: the point was interpolated or filtered).
  std::vector<std::vector<std::optional<Eigen::Vector3d>>> frames;
  std::vector<std::vector<double>> residuals;
};

// Reads a C3D file; errors name the file and what was wrong ("not a C3D
// file: the header's second byte is 0x12, not 0x50", "DEC byte order is
// not supported").
StatusOr<C3dPoints> ReadC3d(const std::filesystem::path& path);
StatusOr<C3dPoints> ParseC3d(const std::string& bytes, const std::string& name);
// True if the file starts like a C3D header (its second byte 0x50).
bool LooksLikeC3d(const std::filesystem::path& path);

// A C3D file of joint centres as a motion for the simulator: its points
// mapped to the 25 Kinect joints by the built-in profiles
// (io/kinect_mapping.h; the Kinect SDK's names, as trimo's own export
// writes them, with or without a "Subject:" prefix), in metres (POINT:UNITS
// mm, cm or m), turned so that the file's up axis (Y_SCREEN, +Y where it is
// missing) is +y. A point missing in some frames is interpolated between
// the frames that have it (held at the ends); a joint missing in every
// frame is an error, as is a file of markers no profile maps.
// `options.metres_per_unit`, if set, overrides POINT:UNITS.
StatusOr<MotionClip> ReadC3dMotion(const std::filesystem::path& path,
                                   const MotionReadOptions& options = {});
StatusOr<MotionClip> C3dToMotion(const C3dPoints& c3d, std::string name,
                                 const MotionReadOptions& options = {});

// One person's track as C3D: the 25 Kinect joints as points labelled with
// their SDK names, in millimetres in trimo's world frame (+y up:
// POINT:X_SCREEN +X, POINT:Y_SCREEN +Y), the frame range 1..n at the
// track's rate, and each present joint's residual its fused sigma in mm
// (in whole mm, at most 255; the camera mask has a bit per view used, at
// most 7). A missing joint is written invalid. At most 65535 frames (the
// header's limit).
Status WriteC3d(const UniformTrack& track, const std::filesystem::path& path);
std::string FormatC3d(const UniformTrack& track);

}  // namespace trimo
