#include "trimo/kinematics/body_model.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "trimo/kinematics/forward_kinematics.h"
#include "trimo/util/quantile.h"

namespace trimo {
namespace {

using J = JointType;
using C = Coordinate;

constexpr double Deg(double d) { return d * std::numbers::pi / 180; }

constexpr std::array<std::string_view, kCoordinateCount> kNames = {
    "pelvis_tilt",      "pelvis_list",    "pelvis_rotation", "pelvis_tx",
    "pelvis_ty",        "pelvis_tz",      "hip_flexion_r",   "hip_adduction_r",
    "hip_rotation_r",   "knee_angle_r",   "ankle_angle_r",   "hip_flexion_l",
    "hip_adduction_l",  "hip_rotation_l", "knee_angle_l",    "ankle_angle_l",
    "lumbar_extension", "lumbar_bending", "lumbar_rotation", "neck_flexion",
    "neck_bending",     "arm_flex_r",     "arm_add_r",       "arm_rot_r",
    "elbow_flex_r",     "arm_flex_l",     "arm_add_l",       "arm_rot_l",
    "elbow_flex_l"};

// The ranges of motion in degrees. A limb's coordinate shares its range with
// the other side's; the trunk's and the neck's stand in both columns.
struct SharedRange {
  Coordinate first, second;
  double low_deg, high_deg;
};
constexpr SharedRange kRanges[] = {
    {C::kHipFlexionR, C::kHipFlexionL, -40, 125},
    {C::kHipAdductionR, C::kHipAdductionL, -45, 35},
    {C::kHipRotationR, C::kHipRotationL, -45, 45},
    {C::kKneeAngleR, C::kKneeAngleL, -10, 145},
    {C::kAnkleAngleR, C::kAnkleAngleL, -50, 40},
    {C::kLumbarExtension, C::kLumbarExtension, -90, 45},
    {C::kLumbarBending, C::kLumbarBending, -45, 45},
    {C::kLumbarRotation, C::kLumbarRotation, -45, 45},
    {C::kNeckFlexion, C::kNeckFlexion, -70, 60},
    {C::kNeckBending, C::kNeckBending, -50, 50},
    {C::kArmFlexR, C::kArmFlexL, -90, 180},
    {C::kArmAddR, C::kArmAddL, -180, 45},
    {C::kArmRotR, C::kArmRotL, -90, 90},
    {C::kElbowFlexR, C::kElbowFlexL, -10, 160}};

const JointSample& At(const SkeletonSample& s, J j) { return s[Index(j)]; }
bool Valid(const SkeletonSample& s, std::initializer_list<J> joints) {
  for (J j : joints) {
    if (!At(s, j).valid) return false;
  }
  return true;
}
Eigen::Vector3d P(const SkeletonSample& s, J j) { return At(s, j).position; }

// A frame from a lateral axis (left to right) and an up direction that
// need not be orthogonal to it: y is `up` without its lateral part, x = y
// x z points forward. Columns are the frame's axes in world.
std::optional<Eigen::Matrix3d> FrameFrom(const Eigen::Vector3d& lateral,
                                         const Eigen::Vector3d& up) {
  if (lateral.norm() < 1e-3 || up.norm() < 1e-3) return std::nullopt;
  const Eigen::Vector3d z = lateral.normalized();
  const Eigen::Vector3d y_raw = up - up.dot(z) * z;
  if (y_raw.norm() < 1e-3) return std::nullopt;
  const Eigen::Vector3d y = y_raw.normalized();
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

struct Samples {
  std::vector<double> x, y, z;
  void Add(const Eigen::Vector3d& v) {
    x.push_back(v.x());
    y.push_back(v.y());
    z.push_back(v.z());
  }
  Eigen::Vector3d Median() const {
    return {trimo::Median(x), trimo::Median(y), trimo::Median(z)};
  }
  bool empty() const { return x.empty(); }
};

}  // namespace

std::string_view CoordinateName(Coordinate c) { return kNames[Index(c)]; }

bool IsTranslation(Coordinate c) {
  return c == C::kPelvisTx || c == C::kPelvisTy || c == C::kPelvisTz;
}

std::optional<CoordinateRange> RangeOf(Coordinate c) {
  for (const SharedRange& r : kRanges) {
    if (r.first == c || r.second == c)
      return CoordinateRange{Deg(r.low_deg), Deg(r.high_deg)};
  }
  return std::nullopt;  // the pelvis
}

const std::vector<JointType>& ModelledJoints() {
  static const std::vector<JointType> joints = {
      J::kSpineBase,     J::kHipLeft,   J::kHipRight,   J::kSpineMid,
      J::kSpineShoulder, J::kNeck,      J::kHead,       J::kShoulderLeft,
      J::kShoulderRight, J::kElbowLeft, J::kElbowRight, J::kWristLeft,
      J::kWristRight,    J::kKneeLeft,  J::kKneeRight,  J::kAnkleLeft,
      J::kAnkleRight,    J::kFootLeft,  J::kFootRight};
  return joints;
}

StatusOr<BodyDimensions> ScaleBody(std::span<const SkeletonSample> frames) {
  Samples spine_base, spine_mid, spine_shoulder, neck, shoulder, head;
  std::vector<double> hip_half, upper_arm, forearm, thigh, shank, foot_length;
  struct FootSample {
    double height, pitch;
  };
  std::vector<FootSample> feet;
  int used = 0;
  for (const SkeletonSample& s : frames) {
    if (!Valid(s, {J::kSpineBase, J::kHipLeft, J::kHipRight, J::kKneeLeft,
                   J::kKneeRight, J::kAnkleLeft, J::kAnkleRight,
                   J::kSpineShoulder, J::kShoulderLeft, J::kShoulderRight}))
      continue;
    ++used;
    const Eigen::Vector3d mid = 0.5 * (P(s, J::kHipLeft) + P(s, J::kHipRight));
    const auto pelvis = FrameFrom(P(s, J::kHipRight) - P(s, J::kHipLeft),
                                  P(s, J::kSpineShoulder) - mid);
    const Eigen::Vector3d base = P(s, J::kSpineBase);
    const auto torso =
        FrameFrom(P(s, J::kShoulderRight) - P(s, J::kShoulderLeft),
                  P(s, J::kSpineShoulder) - base);
    if (!pelvis || !torso) continue;
    hip_half.push_back(0.5 * (P(s, J::kHipRight) - P(s, J::kHipLeft)).norm());
    spine_base.Add(pelvis->transpose() * (base - mid));
    auto in_torso = [&](J j) -> Eigen::Vector3d {
      return torso->transpose() * (P(s, j) - base);
    };
    spine_shoulder.Add(in_torso(J::kSpineShoulder));
    if (Valid(s, {J::kSpineMid})) spine_mid.Add(in_torso(J::kSpineMid));
    // Both shoulders as the right one.
    Eigen::Vector3d right = in_torso(J::kShoulderRight);
    Eigen::Vector3d left = in_torso(J::kShoulderLeft);
    left.z() = -left.z();
    shoulder.Add(right);
    shoulder.Add(left);
    if (Valid(s, {J::kNeck})) {
      neck.Add(in_torso(J::kNeck));
      if (Valid(s, {J::kHead}))
        head.Add(torso->transpose() * (P(s, J::kHead) - P(s, J::kNeck)));
    }
    for (const auto& [hip, knee, ankle, foot, sh, elbow, wrist] :
         {std::array{J::kHipLeft, J::kKneeLeft, J::kAnkleLeft, J::kFootLeft,
                     J::kShoulderLeft, J::kElbowLeft, J::kWristLeft},
          std::array{J::kHipRight, J::kKneeRight, J::kAnkleRight, J::kFootRight,
                     J::kShoulderRight, J::kElbowRight, J::kWristRight}}) {
      thigh.push_back((P(s, knee) - P(s, hip)).norm());
      shank.push_back((P(s, ankle) - P(s, knee)).norm());
      if (Valid(s, {foot})) {
        const Eigen::Vector3d f = P(s, foot) - P(s, ankle);
        foot_length.push_back(f.norm());
        const double horizontal = std::hypot(f.x(), f.z());
        feet.push_back({P(s, ankle).y(), std::atan2(-f.y(), horizontal)});
      }
      if (Valid(s, {elbow})) {
        upper_arm.push_back((P(s, elbow) - P(s, sh)).norm());
        if (Valid(s, {wrist}))
          forearm.push_back((P(s, wrist) - P(s, elbow)).norm());
      }
    }
  }
  if (used < 10) {
    return InvalidArgumentError(fmt::format(
        "cannot scale the body model: {} of {} frames show the trunk and "
        "both legs, at least 10 are needed",
        used, frames.size()));
  }
  BodyDimensions b;
  b.frames_used = used;
  b.hip_half_width = Median(hip_half);
  b.spine_base = spine_base.Median();
  b.spine_base.z() = 0;
  b.spine_shoulder = spine_shoulder.Median();
  b.spine_shoulder.z() = 0;
  b.spine_mid = spine_mid.empty() ? 0.5 * b.spine_shoulder : spine_mid.Median();
  b.spine_mid.z() = 0;
  b.neck = neck.empty() ? b.spine_shoulder + Eigen::Vector3d(0, 0.07, 0)
                        : neck.Median();
  b.neck.z() = 0;
  b.head = head.empty() ? Eigen::Vector3d(0, 0.12, 0) : head.Median();
  b.head.z() = 0;
  b.shoulder_right = shoulder.Median();
  b.thigh = Median(thigh);
  b.shank = Median(shank);
  // Without arms in view, an average adult's proportions of the thigh.
  b.upper_arm = upper_arm.empty() ? 0.7 * b.thigh : Median(upper_arm);
  b.forearm = forearm.empty() ? 0.6 * b.thigh : Median(forearm);
  // The foot's pitch at rest: its median over the frames with the ankle in
  // its lowest quarter of heights (the foot on the floor).
  double length = foot_length.empty() ? 0.12 : Median(foot_length);
  double pitch = 0.3;
  if (!feet.empty()) {
    std::vector<double> heights;
    heights.reserve(feet.size());
    for (const FootSample& f : feet) heights.push_back(f.height);
    const double low = Quantile(heights, 0.25);
    std::vector<double> pitches;
    for (const FootSample& f : feet) {
      if (f.height <= low) pitches.push_back(f.pitch);
    }
    pitch = Median(pitches);
  }
  b.foot = {length * std::cos(pitch), -length * std::sin(pitch)};
  return b;
}

JointArray<std::optional<Eigen::Vector3d>> ModelJoints(const BodyDimensions& b,
                                                       const Coordinates& q) {
  JointArray<std::optional<Eigen::Vector3d>> out;
  const double* c = q.data();
  const auto pelvis =
      fk::Pelvis(c + Index(C::kPelvisTilt), c + Index(C::kPelvisTx));
  const auto torso = fk::Torso(b, pelvis, c + Index(C::kLumbarExtension));
  const auto head = fk::Head(b, torso, c + Index(C::kNeckFlexion));
  out[Index(J::kSpineBase)] = torso.p;
  out[Index(J::kSpineMid)] = torso.Apply(b.spine_mid);
  out[Index(J::kSpineShoulder)] = torso.Apply(b.spine_shoulder);
  out[Index(J::kNeck)] = head.p;
  out[Index(J::kHead)] = head.Apply(b.head);
  struct Side {
    double sign;
    C shoulder, elbow, hip, knee, ankle;
    J j_shoulder, j_elbow, j_wrist, j_hip, j_knee, j_ankle, j_foot;
  };
  for (const Side& s :
       {Side{1, C::kArmFlexR, C::kElbowFlexR, C::kHipFlexionR, C::kKneeAngleR,
             C::kAnkleAngleR, J::kShoulderRight, J::kElbowRight, J::kWristRight,
             J::kHipRight, J::kKneeRight, J::kAnkleRight, J::kFootRight},
        Side{-1, C::kArmFlexL, C::kElbowFlexL, C::kHipFlexionL, C::kKneeAngleL,
             C::kAnkleAngleL, J::kShoulderLeft, J::kElbowLeft, J::kWristLeft,
             J::kHipLeft, J::kKneeLeft, J::kAnkleLeft, J::kFootLeft}}) {
    const auto upper = fk::UpperArm(b, torso, c + Index(s.shoulder), s.sign);
    const auto fore = fk::Forearm(b, upper, c + Index(s.elbow));
    out[Index(s.j_shoulder)] = upper.p;
    out[Index(s.j_elbow)] = fore.p;
    out[Index(s.j_wrist)] = fk::Wrist(b, fore);
    const auto thigh = fk::Thigh(b, pelvis, c + Index(s.hip), s.sign);
    const auto shank = fk::Shank(b, thigh, c + Index(s.knee));
    const auto foot = fk::Foot(b, shank, c + Index(s.ankle));
    out[Index(s.j_hip)] = thigh.p;
    out[Index(s.j_knee)] = shank.p;
    out[Index(s.j_ankle)] = foot.p;
    out[Index(s.j_foot)] = fk::FootJoint(b, foot);
  }
  return out;
}

double HingeAngle(const Eigen::Vector3d& proximal, const Eigen::Vector3d& hinge,
                  const Eigen::Vector3d& distal) {
  const Eigen::Vector3d a = hinge - proximal;
  const Eigen::Vector3d b = distal - hinge;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace trimo
