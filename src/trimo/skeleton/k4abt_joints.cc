#include "trimo/skeleton/k4abt_joints.h"

#include <algorithm>
#include <cctype>
#include <string>

namespace trimo {

const std::array<std::string_view, kK4abtJointCount>& K4abtJointNames() {
  static const std::array<std::string_view, kK4abtJointCount> names = {
      "PELVIS",         "SPINE_NAVEL",   "SPINE_CHEST", "NECK",
      "CLAVICLE_LEFT",  "SHOULDER_LEFT", "ELBOW_LEFT",  "WRIST_LEFT",
      "HAND_LEFT",      "HANDTIP_LEFT",  "THUMB_LEFT",  "CLAVICLE_RIGHT",
      "SHOULDER_RIGHT", "ELBOW_RIGHT",   "WRIST_RIGHT", "HAND_RIGHT",
      "HANDTIP_RIGHT",  "THUMB_RIGHT",   "HIP_LEFT",    "KNEE_LEFT",
      "ANKLE_LEFT",     "FOOT_LEFT",     "HIP_RIGHT",   "KNEE_RIGHT",
      "ANKLE_RIGHT",    "FOOT_RIGHT",    "HEAD",        "NOSE",
      "EYE_LEFT",       "EAR_LEFT",      "EYE_RIGHT",   "EAR_RIGHT"};
  return names;
}

std::optional<int> K4abtJointFromName(std::string_view name) {
  std::string upper(name);
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return std::toupper(c); });
  if (upper == "SPINE_NAVAL") upper = "SPINE_NAVEL";
  const auto& names = K4abtJointNames();
  for (int i = 0; i < kK4abtJointCount; ++i)
    if (names[static_cast<size_t>(i)] == upper) return i;
  return std::nullopt;
}

int K4abtJointOf(JointType joint) {
  // Kinect v2 JointType order.
  static constexpr std::array<int, kJointCount> kK4abtOf = {
      0,  1,  3,  26,   // SpineBase, SpineMid, Neck, Head
      5,  6,  7,  8,    // left shoulder, elbow, wrist, hand
      12, 13, 14, 15,   // right shoulder, elbow, wrist, hand
      18, 19, 20, 21,   // left hip, knee, ankle, foot
      22, 23, 24, 25,   // right hip, knee, ankle, foot
      2,                // SpineShoulder <- SPINE_CHEST
      9,  10, 16, 17};  // hand tips and thumbs
  return kK4abtOf[static_cast<size_t>(Index(joint))];
}

std::optional<TrackingState> TrackingStateOfK4abtConfidence(int level) {
  switch (level) {
    case 0:
      return TrackingState::kNotTracked;
    case 1:
      return TrackingState::kInferred;
    case 2:
    case 3:
      return TrackingState::kTracked;
    default:
      return std::nullopt;
  }
}

int K4abtConfidenceOf(TrackingState state) {
  switch (state) {
    case TrackingState::kNotTracked:
      return 0;
    case TrackingState::kInferred:
      return 1;
    case TrackingState::kTracked:
      return 2;
  }
  return 0;
}

}  // namespace trimo
