#include "trimo/formats/kinect_mapping.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>

namespace trimo {
namespace {

using J = JointType;

std::string Lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return out;
}

MappingRule Point(J joint, std::string a) {
  return {joint, std::move(a), "", 0};
}
MappingRule Mid(J joint, std::string a, std::string b) {
  return {joint, std::move(a), std::move(b), 0.5};
}
MappingRule Lerp(J joint, std::string a, std::string b, double t) {
  return {joint, std::move(a), std::move(b), t};
}

// Rules that make any Kinect joint a profile lacks from joints it has;
// appended to every profile, so they apply only where the profile's own
// rules could not.
void AppendFallbacks(std::vector<MappingRule>* rules) {
  rules->push_back(
      Mid(J::kSpineShoulder, "kinect:ShoulderLeft", "kinect:ShoulderRight"));
  rules->push_back(
      Mid(J::kSpineMid, "kinect:SpineBase", "kinect:SpineShoulder"));
  rules->push_back(Mid(J::kNeck, "kinect:SpineShoulder", "kinect:Head"));
  for (const char* side : {"Left", "Right"}) {
    const std::string s = side;
    // A hand centre a third of a forearm beyond the wrist, the tip and
    // thumb further along: proportions of an average adult hand.
    rules->push_back(Lerp(*JointFromName("Hand" + s), "kinect:Wrist" + s,
                          "kinect:Elbow" + s, -0.3));
    rules->push_back(Lerp(*JointFromName("HandTip" + s), "kinect:Wrist" + s,
                          "kinect:Elbow" + s, -0.6));
    rules->push_back(Lerp(*JointFromName("Thumb" + s), "kinect:Wrist" + s,
                          "kinect:Elbow" + s, -0.3));
  }
}

std::vector<MappingProfile> MakeProfiles() {
  std::vector<MappingProfile> profiles;
  {
    // CMU ASF/AMC: points are named after the bone that ends there
    // ("lfemur" is the knee), the root is the pelvis centre.
    MappingProfile p{"cmu-asf", {"root", "lfemur", "rfemur", "thorax"}, {}};
    auto& r = p.rules;
    r.push_back(Point(J::kSpineBase, "root"));
    r.push_back(Point(J::kSpineShoulder, "thorax"));
    r.push_back(Point(J::kNeck, "lowerneck"));
    r.push_back(Mid(J::kHead, "upperneck", "head"));
    r.push_back(Mid(J::kSpineMid, "kinect:SpineBase", "kinect:SpineShoulder"));
    for (const char* side : {"l", "r"}) {
      const std::string s = side;
      const std::string k = s == "l" ? "Left" : "Right";
      r.push_back(Point(*JointFromName("Shoulder" + k), s + "clavicle"));
      r.push_back(Point(*JointFromName("Elbow" + k), s + "humerus"));
      r.push_back(Point(*JointFromName("Wrist" + k), s + "radius"));
      r.push_back(Mid(*JointFromName("Hand" + k), s + "wrist", s + "hand"));
      r.push_back(Point(*JointFromName("HandTip" + k), s + "fingers"));
      r.push_back(Point(*JointFromName("Thumb" + k), s + "thumb"));
      r.push_back(Point(*JointFromName("Hip" + k), s + "hipjoint"));
      r.push_back(Point(*JointFromName("Knee" + k), s + "femur"));
      r.push_back(Point(*JointFromName("Ankle" + k), s + "tibia"));
      r.push_back(Point(*JointFromName("Foot" + k), s + "foot"));
    }
    profiles.push_back(std::move(p));
  }
  {
    // The CMU BVH conversion (B. Hahne): a joint is named for the point it
    // sits at ("LeftKnee"); "Neck" sits at the top of the thorax and
    // "Head" halfway up the neck, the head's End Site at the skull base.
    MappingProfile p{
        "cmu-bvh", {"hips", "lefthip", "righthip", "leftknee"}, {}};
    auto& r = p.rules;
    r.push_back(Point(J::kSpineBase, "hips"));
    r.push_back(Point(J::kSpineShoulder, "neck"));
    r.push_back(Point(J::kNeck, "head"));
    r.push_back(Point(J::kHead, "head_end"));
    r.push_back(Mid(J::kSpineMid, "kinect:SpineBase", "kinect:SpineShoulder"));
    for (const char* side : {"Left", "Right"}) {
      const std::string k = side;
      const std::string s = k == "Left" ? "l" : "r";
      r.push_back(Point(*JointFromName("Shoulder" + k), k + "shoulder"));
      r.push_back(Point(*JointFromName("Elbow" + k), k + "elbow"));
      r.push_back(Point(*JointFromName("Wrist" + k), k + "wrist"));
      r.push_back(Mid(*JointFromName("Hand" + k), s + "hand", s + "fingers"));
      r.push_back(Point(*JointFromName("HandTip" + k), s + "fingers_end"));
      r.push_back(Point(*JointFromName("Thumb" + k), s + "thumb_end"));
      r.push_back(Point(*JointFromName("Hip" + k), k + "hip"));
      r.push_back(Point(*JointFromName("Knee" + k), k + "knee"));
      r.push_back(Point(*JointFromName("Ankle" + k), k + "ankle"));
      r.push_back(Point(*JointFromName("Foot" + k), k + "toe"));
    }
    profiles.push_back(std::move(p));
  }
  {
    // Mixamo-style names, common in BVH files from animation tools:
    // LeftArm is the shoulder, LeftForeArm the elbow, LeftHand the wrist.
    MappingProfile p{"mixamo", {"hips", "leftupleg", "leftleg", "leftarm"}, {}};
    auto& r = p.rules;
    r.push_back(Point(J::kSpineBase, "hips"));
    r.push_back(Point(J::kSpineShoulder, "neck"));
    r.push_back(Mid(J::kHead, "head", "head_end"));
    r.push_back(Mid(J::kHead, "head", "headtop_end"));
    r.push_back(Point(J::kHead, "head"));
    r.push_back(Mid(J::kNeck, "kinect:SpineShoulder", "head"));
    for (const char* side : {"Left", "Right"}) {
      const std::string k = side;
      r.push_back(Point(*JointFromName("Shoulder" + k), k + "arm"));
      r.push_back(Point(*JointFromName("Elbow" + k), k + "forearm"));
      r.push_back(Point(*JointFromName("Wrist" + k), k + "hand"));
      r.push_back(Point(*JointFromName("Hand" + k), k + "handmiddle1"));
      r.push_back(Point(*JointFromName("HandTip" + k), k + "handmiddle4"));
      r.push_back(Point(*JointFromName("HandTip" + k), k + "handmiddle3_end"));
      r.push_back(Point(*JointFromName("Thumb" + k), k + "handthumb4"));
      r.push_back(Point(*JointFromName("Thumb" + k), k + "handthumb3_end"));
      r.push_back(Point(*JointFromName("Hip" + k), k + "upleg"));
      r.push_back(Point(*JointFromName("Knee" + k), k + "leg"));
      r.push_back(Point(*JointFromName("Ankle" + k), k + "foot"));
      r.push_back(Point(*JointFromName("Foot" + k), k + "toebase"));
      r.push_back(
          Lerp(*JointFromName("Foot" + k), k + "foot", k + "foot_end", 0.7));
    }
    profiles.push_back(std::move(p));
  }
  {
    // trimo's own BVH export: the Kinect hierarchy under the SDK's names.
    MappingProfile p{
        "kinect", {"spinebase", "hipleft", "hipright", "kneeleft"}, {}};
    for (int j = 0; j < kJointCount; ++j) {
      std::string name(JointName(JointAt(j)));
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char c) { return std::tolower(c); });
      p.rules.push_back(Point(JointAt(j), name));
    }
    profiles.push_back(std::move(p));
  }
  for (MappingProfile& p : profiles) AppendFallbacks(&p.rules);
  return profiles;
}

}  // namespace

const std::vector<MappingProfile>& BuiltInMappingProfiles() {
  static const std::vector<MappingProfile> kProfiles = MakeProfiles();
  return kProfiles;
}

StatusOr<KinectMapper> KinectMapper::ForSkeleton(
    const std::vector<std::string>& point_names) {
  std::vector<std::string> lower;
  lower.reserve(point_names.size());
  for (const auto& n : point_names) lower.push_back(Lower(n));
  std::string tried;
  for (const MappingProfile& p : BuiltInMappingProfiles()) {
    const bool fits = std::all_of(
        p.signature.begin(), p.signature.end(), [&](const std::string& s) {
          return std::find(lower.begin(), lower.end(), s) != lower.end();
        });
    if (fits) return FromProfile(p, point_names);
    tried += (tried.empty() ? "" : ", ") + p.name + " (needs " +
             fmt::format("{}", fmt::join(p.signature, ", ")) + ")";
  }
  return InvalidArgumentError(
      "no Kinect joint mapping fits this skeleton; tried " + tried);
}

StatusOr<KinectMapper> KinectMapper::FromProfile(
    const MappingProfile& profile,
    const std::vector<std::string>& point_names) {
  KinectMapper mapper;
  mapper.profile_name_ = profile.name;
  JointArray<bool> made{};
  auto resolve = [&](const std::string& name, Ref* ref) {
    if (name.rfind("kinect:", 0) == 0) {
      const auto joint = JointFromName(name.substr(7));
      if (!joint || !made[Index(*joint)]) return false;
      *ref = {true, Index(*joint)};
      return true;
    }
    const std::string wanted = Lower(name);
    for (size_t i = 0; i < point_names.size(); ++i) {
      if (Lower(point_names[i]) == wanted) {
        *ref = {false, static_cast<int>(i)};
        return true;
      }
    }
    return false;
  };
  for (const MappingRule& rule : profile.rules) {
    if (made[Index(rule.joint)]) continue;
    Step step{rule.joint, {}, {}, rule.t};
    if (!resolve(rule.a, &step.a)) continue;
    if (rule.b.empty()) {
      step.b = step.a;
    } else if (!resolve(rule.b, &step.b)) {
      continue;
    }
    mapper.steps_.push_back(step);
    made[Index(rule.joint)] = true;
  }
  for (JointType j : AllJoints()) {
    if (!made[Index(j)]) {
      return InvalidArgumentError(fmt::format(
          "profile {}: cannot make Kinect joint {} from this skeleton",
          profile.name, JointName(j)));
    }
  }
  return mapper;
}

JointPositions KinectMapper::Map(
    std::span<const Eigen::Vector3d> points) const {
  JointPositions out;
  for (auto& p : out) p.setZero();
  for (const Step& s : steps_) {
    const Eigen::Vector3d& a = s.a.kinect
                                   ? out[static_cast<size_t>(s.a.index)]
                                   : points[static_cast<size_t>(s.a.index)];
    const Eigen::Vector3d& b = s.b.kinect
                                   ? out[static_cast<size_t>(s.b.index)]
                                   : points[static_cast<size_t>(s.b.index)];
    out[Index(s.joint)] = (1.0 - s.t) * a + s.t * b;
  }
  return out;
}

}  // namespace trimo
