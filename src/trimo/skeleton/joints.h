#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace trimo {

// The 25 body joints of the Kinect v2 body tracker, in the SDK's JointType
// order: the integer value of each is its index on the wire and in files.
enum class JointType : uint8_t {
  kSpineBase = 0,
  kSpineMid = 1,
  kNeck = 2,
  kHead = 3,
  kShoulderLeft = 4,
  kElbowLeft = 5,
  kWristLeft = 6,
  kHandLeft = 7,
  kShoulderRight = 8,
  kElbowRight = 9,
  kWristRight = 10,
  kHandRight = 11,
  kHipLeft = 12,
  kKneeLeft = 13,
  kAnkleLeft = 14,
  kFootLeft = 15,
  kHipRight = 16,
  kKneeRight = 17,
  kAnkleRight = 18,
  kFootRight = 19,
  kSpineShoulder = 20,
  kHandTipLeft = 21,
  kThumbLeft = 22,
  kHandTipRight = 23,
  kThumbRight = 24,
};

inline constexpr int kJointCount = 25;
inline constexpr int kBoneCount = 24;
// The Kinect v2 tracker reports at most this many bodies per frame.
inline constexpr int kMaxBodies = 6;

// How the tracker rates a joint: seen, guessed from the rest of the body, or
// not reported at all. The integer values are the SDK's.
enum class TrackingState : uint8_t {
  kNotTracked = 0,
  kInferred = 1,
  kTracked = 2,
};

// Joint groups that differ in how well a depth body tracker finds them;
// the simulator's and the fusion's error models are set per class.
enum class JointClass : uint8_t {
  kTrunk,      // spine, neck, head, shoulders, hips
  kLimb,       // elbows, knees
  kExtremity,  // wrists, hands, hand tips, thumbs, ankles, feet
};

// A bone of the Kinect hierarchy, from parent joint to child joint.
struct Bone {
  JointType parent;
  JointType child;
};

constexpr int Index(JointType j) { return static_cast<int>(j); }
constexpr JointType JointAt(int index) { return static_cast<JointType>(index); }

// One value per Kinect joint, indexed by the joint or by its index 0..24
// (as in a loop over all joints); otherwise a std::array.
template <typename T>
struct JointArray : std::array<T, kJointCount> {
  using Base = std::array<T, kJointCount>;
  using Base::operator[];
  constexpr T& operator[](JointType j) {
    return Base::operator[](static_cast<size_t>(j));
  }
  constexpr const T& operator[](JointType j) const {
    return Base::operator[](static_cast<size_t>(j));
  }
  constexpr T& operator[](int i) {
    return Base::operator[](static_cast<size_t>(i));
  }
  constexpr const T& operator[](int i) const {
    return Base::operator[](static_cast<size_t>(i));
  }
};

// The SDK's name ("SpineBase", "HandTipLeft").
std::string_view JointName(JointType joint);
// The joint called `name` (exact SDK spelling), if there is one.
std::optional<JointType> JointFromName(std::string_view name);

// All joints in index order.
const std::array<JointType, kJointCount>& AllJoints();
// The 24 bones; every joint but SpineBase is the child of exactly one.
const std::array<Bone, kBoneCount>& Bones();
// The parent of `joint`, or nothing for the root (SpineBase).
std::optional<JointType> ParentJoint(JointType joint);
// The same joint on the other side (ElbowLeft <-> ElbowRight); joints on the
// midline map to themselves.
JointType MirrorJoint(JointType joint);
JointClass ClassOf(JointType joint);
// Whether `joint` is on an arm below the shoulder: an elbow, a wrist, a
// hand, a hand tip or a thumb.
bool IsArmBelowShoulder(JointType joint);

std::string_view TrackingStateName(TrackingState state);
// The state for the SDK's integer value 0, 1 or 2.
std::optional<TrackingState> TrackingStateFromInt(int value);

}  // namespace trimo
