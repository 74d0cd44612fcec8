#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "trimo/formats/bvh.h"
#include "trimo/formats/text_file.h"
#include "trimo/skeleton/motion_clip.h"
#include "trimo/util/status.h"

namespace trimo {

// One bone of an Acclaim skeleton (ASF).
struct AsfBone {
  std::string name;
  int parent = -1;  // index into AsfSkeleton::bones, -1 = the root
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();  // unit, global rest
  double length = 0;                                     // file units
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();    // C of the bone
  std::vector<int> dof;  // per AMC value: 0..2 = rx, ry, rz; 3..5 = tx..tz
};

// A parsed ASF file. The root is not among the bones; its position and
// orientation channels are in root_order.
struct AsfSkeleton {
  double length_unit = 1;  // the :units "length" value
  bool degrees = true;
  std::vector<int> root_order;  // per AMC root value: 0..2 rx..rz, 3..5 tx..tz
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d root_axis = Eigen::Matrix3d::Identity();
  std::vector<AsfBone> bones;  // parents before children

  // Metres per file length unit: CMU's convention is that lengths times
  // 1/length_unit are inches.
  double MetresPerUnit() const { return 0.0254 / length_unit; }
  // "root" then the bone names; each bone's point is where it ends.
  std::vector<std::string> PointNames() const;
};

// One AMC frame: the root's values then each bone's, by bone index.
struct AmcFrame {
  std::vector<double> root;
  std::vector<std::vector<double>> bones;
};

struct AmcMotion {
  std::vector<AmcFrame> frames;
};

StatusOr<AsfSkeleton> ParseAsf(const TextFile& file);
StatusOr<AsfSkeleton> ReadAsf(const std::filesystem::path& path);
StatusOr<AmcMotion> ParseAmc(const TextFile& file, const AsfSkeleton& asf);

// Root then bone end points of one frame, in file units, by the Acclaim
// forward kinematics: a bone's global rotation is its parent's times
// C * M * C^-1 (C from its axis, M from its AMC values), and its end lies
// `length` along its rotated rest direction from its parent's end.
std::vector<Eigen::Vector3d> AsfPointPositions(const AsfSkeleton& asf,
                                               const AmcFrame& frame);

// CMU captures at 120 Hz; AMC files do not say.
inline constexpr double kCmuFrameRateHz = 120.0;

// Reads an ASF/AMC pair into the 25 Kinect joints, in metres. With no
// `asf_path`, the skeleton is found beside the AMC by CMU naming
// (35_01.amc -> 35.asf).
StatusOr<MotionClip> ReadAsfAmcMotion(const std::filesystem::path& amc_path,
                                      std::filesystem::path asf_path = {},
                                      double frame_rate_hz = kCmuFrameRateHz);

// The ASF beside an AMC by CMU naming, or an error naming what was tried.
StatusOr<std::filesystem::path> FindAsfFor(const std::filesystem::path& amc);

}  // namespace trimo
