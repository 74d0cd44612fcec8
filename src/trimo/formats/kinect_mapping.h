#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "trimo/skeleton/motion_clip.h"
#include "trimo/util/status.h"

namespace trimo {

// How one Kinect joint is made from a mocap skeleton's points: the point
// (1 - t) * a + t * b. `a` and `b` name points of the source skeleton
// (joints, or end sites as "<joint>_end"), or, prefixed "kinect:", a Kinect
// joint made by an earlier rule. docs/formats.md lists every profile.
struct MappingRule {
  JointType joint;
  std::string a;
  std::string b;  // empty: the point is `a` itself
  double t = 0.0;
};

// A named set of rules for one family of skeletons (CMU's ASF, the CMU BVH
// conversion, Mixamo-style BVH). The first rules that can be resolved win:
// a profile may list several rules for one joint, best first.
struct MappingProfile {
  std::string name;
  // Source points that must all exist for the profile to apply.
  std::vector<std::string> signature;
  std::vector<MappingRule> rules;
};

// Every built-in profile, in the order they are tried.
const std::vector<MappingProfile>& BuiltInMappingProfiles();

// A profile resolved against one skeleton's point names, ready to map
// frames quickly.
class KinectMapper {
 public:
  // Picks the first built-in profile whose signature `point_names` has
  // (case-insensitive). Fails, listing the profiles tried, if none fits, or
  // if a Kinect joint cannot be made from the points there are.
  static StatusOr<KinectMapper> ForSkeleton(
      const std::vector<std::string>& point_names);
  static StatusOr<KinectMapper> FromProfile(
      const MappingProfile& profile,
      const std::vector<std::string>& point_names);

  // Kinect joints from the source points (in the same order as the names
  // given at construction), in the same units and frame.
  JointPositions Map(std::span<const Eigen::Vector3d> points) const;

  const std::string& profile_name() const { return profile_name_; }

 private:
  struct Ref {
    bool kinect = false;
    int index = -1;
  };
  struct Step {
    JointType joint;
    Ref a, b;
    double t;
  };
  std::string profile_name_;
  std::vector<Step> steps_;
};

}  // namespace trimo
