#pragma once

#include <array>
#include <optional>
#include <span>

#include "trimo/fusion/fuser.h"
#include "trimo/fusion/trilateration.h"
#include "trimo/geometry/camera.h"
#include "trimo/geometry/rigid3.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/skeleton/facing.h"
#include "trimo/skeleton/motion_clip.h"

namespace trimo {

// One sensor's view of one person, ready to fuse: the body as the sensor
// reported it, and where that sensor stands.
struct BodyView {
  uint32_t sensor_id = 0;
  Rigid3 world_from_sensor;
  PinholeCamera camera;
  const Body* body = nullptr;  // in sensor coordinates; not owned
  double t_s = 0;              // capture time, server clock
  // Added to every joint before it is fused (world): a correction of this
  // view's whole skeleton learned against the other views (PeopleTracker).
  // Zero: the view as reported.
  Eigen::Vector3d world_shift = Eigen::Vector3d::Zero();
};

// The world positions of a view's joints, in the view's own labelling or
// with left and right exchanged.
JointPositions ViewJointsInWorld(const BodyView& view, bool swap_sides);

// A view's joints as FuseBody fuses them, before its world_shift: in
// world, left and right exchanged when `swapped`, turned back by `turn`.
JointPositions ViewJointsAsFused(const BodyView& view, bool swapped,
                                 const TrunkTurn& turn);

// Which views report the person's left and right swapped (a sensor that
// sees a person's back: its tracker assumes the person faces it).
//
// With a `reference` skeleton (the previous fused pose, predicted to now),
// each view is compared with it as reported and swapped. Without one, the
// views are labelled to agree with each other pairwise, and the labelling
// as a whole is chosen so that the views taken as unswapped are the ones
// the fused skeleton faces.
std::array<bool, kMaxViews> DetectSwappedViews(std::span<const BodyView> views,
                                               const JointPositions* reference);

// The fused skeleton of one person.
struct FusedBody {
  JointArray<FusedJoint> joints{};
  std::array<bool, kMaxViews> swapped{};
  // How each view was turned back (FusionOptions::facing_turn_*).
  std::array<TrunkTurn, kMaxViews> turns{};
  int views = 0;
};

// How strongly what does not change with the labels says the fused
// skeleton's left and right are the right way round: positive for the
// labelling, negative for its mirror, 0 when nothing tells. The facing
// direction from the labelled trunk (left minus right, crossed with up) is
// compared with four things a mirror of the labels leaves where they are:
// the feet, which point forward of the ankles (from every view's raw
// joints); the knees, which bend forward of the line from hip to ankle;
// the elbows, which fold the forearm toward the front of a hanging upper
// arm; and the direction of travel (`pelvis_velocity_mps`, world), since
// people walk forward. The feet give at most 1, each knee, and travel,
// 0.5, each elbow 0.25; views are in world. Bone lengths cannot tell: a
// mirror of the labels keeps every bone.
double SideEvidence(std::span<const BodyView> views, const FusedBody& body,
                    const Eigen::Vector3d& pelvis_velocity_mps);

// The fused skeleton with its left and right exchanged: the same points,
// every sided joint given its mirror's label and every view's swap flag
// turned (what fusing with all views swapped the other way gives).
void MirrorLabels(FusedBody* body);

// trimo's fusion of one person's views: swapped views are un-swapped, then
// every joint is fused by FuseJoint.
FusedBody FuseBody(std::span<const BodyView> views,
                   const FusionOptions& options,
                   const JointPositions* reference = nullptr);

// The thesis's fusion of one person's views, as a baseline: ranges from
// each sensor to each joint, the views chosen per joint by the occlusion
// counts and algorithm 8 (when `occlusion_compensation`), then one of the
// three trilateration methods.
enum class ThesisMethod { kGeometric, kLinear, kNls };
struct ThesisOptions {
  ThesisMethod method = ThesisMethod::kNls;
  bool occlusion_compensation = true;
  NlsOptions nls;

  Status Check() const { return nls.Check(); }
};
JointArray<std::optional<Eigen::Vector3d>> FuseBodyThesis(
    std::span<const BodyView> views, const ThesisOptions& options);

}  // namespace trimo
