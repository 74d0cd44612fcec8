#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "trimo/formats/text_file.h"
#include "trimo/skeleton/motion_clip.h"
#include "trimo/util/status.h"

namespace trimo {

enum class BvhChannel {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation
};

// One JOINT, ROOT or End Site of a BVH hierarchy.
struct BvhJoint {
  std::string name;  // End Sites are named "<parent>_end"
  int parent = -1;   // index into BvhFile::joints, -1 for a root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // file units
  std::vector<BvhChannel> channels;                  // in file order
  int first_channel = 0;  // index of channels[0] in a MOTION row
  bool end_site = false;
};

// A parsed BVH file: the hierarchy, in file order (parents before their
// children), and the MOTION block.
struct BvhFile {
  std::vector<BvhJoint> joints;
  int channel_count = 0;
  double frame_time_s = 0;
  // Every frame's channel values, frame after frame (channel_count each):
  // one allocation, 8 bytes a value.
  std::vector<double> values;

  size_t frame_count() const {
    return channel_count > 0
               ? values.size() / static_cast<size_t>(channel_count)
               : 0;
  }

  std::vector<std::string> PointNames() const;
  // World positions of every joint and end site in frame `frame`, in file
  // units: each joint's transform is its parent's, then a translation by
  // its OFFSET (plus any position channels), then its rotation channels
  // applied in file order (the first listed is the outermost).
  std::vector<Eigen::Vector3d> PointPositions(size_t frame) const;
  // Height of the hierarchy with every rotation zero, in file units.
  double RestHeight() const;
};

StatusOr<BvhFile> ParseBvh(const TextFile& file);
StatusOr<BvhFile> ReadBvh(const std::filesystem::path& path);

struct MotionReadOptions {
  // Metres per file unit; 0 picks it from the rest-pose height (see
  // GuessMetresPerUnit).
  double metres_per_unit = 0;

  // OK, or an error naming the option out of its range.
  Status Check() const;
};

// BVH has no units field. Picks the unit that puts a standing height of
// `rest_height` units between 1.0 and 2.3 m, trying in turn metres,
// CMU's ASF units (1/0.45 inch), inches, centimetres and millimetres.
// Returns 0 if none does.
double GuessMetresPerUnit(double rest_height);

// Reads a BVH file into the 25 Kinect joints (metres, the file's axes,
// which for y-up files is trimo's world convention).
StatusOr<MotionClip> ReadBvhMotion(const std::filesystem::path& path,
                                   const MotionReadOptions& options = {});
StatusOr<MotionClip> BvhToMotion(const BvhFile& bvh, std::string name,
                                 const MotionReadOptions& options = {});

}  // namespace trimo
