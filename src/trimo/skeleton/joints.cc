#include "trimo/skeleton/joints.h"

namespace trimo {
namespace {

using J = JointType;

constexpr std::array<std::string_view, kJointCount> kNames = {
    "SpineBase",     "SpineMid",    "Neck",       "Head",
    "ShoulderLeft",  "ElbowLeft",   "WristLeft",  "HandLeft",
    "ShoulderRight", "ElbowRight",  "WristRight", "HandRight",
    "HipLeft",       "KneeLeft",    "AnkleLeft",  "FootLeft",
    "HipRight",      "KneeRight",   "AnkleRight", "FootRight",
    "SpineShoulder", "HandTipLeft", "ThumbLeft",  "HandTipRight",
    "ThumbRight"};

// The hierarchy the SDK's BodyBasics sample draws: the thumb hangs off the
// wrist, the hand tip off the hand.
constexpr std::array<Bone, kBoneCount> kBones = {{
    {J::kSpineBase, J::kSpineMid},          {J::kSpineMid, J::kSpineShoulder},
    {J::kSpineShoulder, J::kNeck},          {J::kNeck, J::kHead},
    {J::kSpineShoulder, J::kShoulderLeft},  {J::kShoulderLeft, J::kElbowLeft},
    {J::kElbowLeft, J::kWristLeft},         {J::kWristLeft, J::kHandLeft},
    {J::kHandLeft, J::kHandTipLeft},        {J::kWristLeft, J::kThumbLeft},
    {J::kSpineShoulder, J::kShoulderRight}, {J::kShoulderRight, J::kElbowRight},
    {J::kElbowRight, J::kWristRight},       {J::kWristRight, J::kHandRight},
    {J::kHandRight, J::kHandTipRight},      {J::kWristRight, J::kThumbRight},
    {J::kSpineBase, J::kHipLeft},           {J::kHipLeft, J::kKneeLeft},
    {J::kKneeLeft, J::kAnkleLeft},          {J::kAnkleLeft, J::kFootLeft},
    {J::kSpineBase, J::kHipRight},          {J::kHipRight, J::kKneeRight},
    {J::kKneeRight, J::kAnkleRight},        {J::kAnkleRight, J::kFootRight},
}};

constexpr std::array<JointType, kJointCount> MakeAll() {
  std::array<JointType, kJointCount> all{};
  for (int i = 0; i < kJointCount; ++i) all[i] = JointAt(i);
  return all;
}
constexpr std::array<JointType, kJointCount> kAll = MakeAll();

constexpr std::array<JointType, kJointCount> kMirror = {
    J::kSpineBase,     J::kSpineMid,     J::kNeck,       J::kHead,
    J::kShoulderRight, J::kElbowRight,   J::kWristRight, J::kHandRight,
    J::kShoulderLeft,  J::kElbowLeft,    J::kWristLeft,  J::kHandLeft,
    J::kHipRight,      J::kKneeRight,    J::kAnkleRight, J::kFootRight,
    J::kHipLeft,       J::kKneeLeft,     J::kAnkleLeft,  J::kFootLeft,
    J::kSpineShoulder, J::kHandTipRight, J::kThumbRight, J::kHandTipLeft,
    J::kThumbLeft};

}  // namespace

std::string_view JointName(JointType joint) { return kNames[Index(joint)]; }

std::optional<JointType> JointFromName(std::string_view name) {
  for (int i = 0; i < kJointCount; ++i) {
    if (kNames[i] == name) return JointAt(i);
  }
  return std::nullopt;
}

const std::array<JointType, kJointCount>& AllJoints() { return kAll; }
const std::array<Bone, kBoneCount>& Bones() { return kBones; }

std::optional<JointType> ParentJoint(JointType joint) {
  for (const Bone& b : kBones) {
    if (b.child == joint) return b.parent;
  }
  return std::nullopt;
}

JointType MirrorJoint(JointType joint) { return kMirror[Index(joint)]; }

JointClass ClassOf(JointType joint) {
  switch (joint) {
    case J::kSpineBase:
    case J::kSpineMid:
    case J::kSpineShoulder:
    case J::kNeck:
    case J::kHead:
    case J::kShoulderLeft:
    case J::kShoulderRight:
    case J::kHipLeft:
    case J::kHipRight:
      return JointClass::kTrunk;
    case J::kElbowLeft:
    case J::kElbowRight:
    case J::kKneeLeft:
    case J::kKneeRight:
      return JointClass::kLimb;
    default:
      return JointClass::kExtremity;
  }
}

bool IsArmBelowShoulder(JointType joint) {
  switch (joint) {
    case J::kElbowLeft:
    case J::kElbowRight:
    case J::kWristLeft:
    case J::kWristRight:
    case J::kHandLeft:
    case J::kHandRight:
    case J::kHandTipLeft:
    case J::kHandTipRight:
    case J::kThumbLeft:
    case J::kThumbRight:
      return true;
    default:
      return false;
  }
}

std::string_view TrackingStateName(TrackingState state) {
  switch (state) {
    case TrackingState::kNotTracked:
      return "NotTracked";
    case TrackingState::kInferred:
      return "Inferred";
    case TrackingState::kTracked:
      return "Tracked";
  }
  return "Unknown";
}

std::optional<TrackingState> TrackingStateFromInt(int value) {
  if (value < 0 || value > 2) return std::nullopt;
  return static_cast<TrackingState>(value);
}

}  // namespace trimo
