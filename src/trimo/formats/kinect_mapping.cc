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

// A rule for a joint on each side, the Kinect joint named without its side
// ("Knee") and the points by patterns in which {k} stands for the side
// ("Left", "Right") and {s} for its letter ("l", "r").
struct SidedRule {
  const char* joint;
  const char* a;
  const char* b = "";
  double t = 0;
};

// The left side's rules, then the right's, in the order given.
void AppendSided(std::vector<MappingRule>* rules,
                 const std::vector<SidedRule>& sided) {
  for (const std::string k : {"Left", "Right"}) {
    const std::string s = k == "Left" ? "l" : "r";
    auto name = [&](const char* pattern) {
      return fmt::format(fmt::runtime(pattern), fmt::arg("k", k),
                         fmt::arg("s", s));
    };
    for (const SidedRule& r : sided)
      rules->push_back(
          {*JointFromName(r.joint + k), name(r.a), name(r.b), r.t});
  }
}

// The CMU skeleton's points on one side under its two namings: the ASF
// names a point after the bone that ends there ("lfemur" is the knee), the
// BVH conversion after the joint it sits at ("LeftKnee"). The hand centre,
// halfway between two points, is each profile's own rule.
struct CmuSidedNames {
  const char* joint;
  const char* asf;
  const char* bvh;
};
constexpr CmuSidedNames kCmuSided[] = {
    {"Shoulder", "{s}clavicle", "{k}shoulder"},
    {"Elbow", "{s}humerus", "{k}elbow"},
    {"Wrist", "{s}radius", "{k}wrist"},
    {"HandTip", "{s}fingers", "{s}fingers_end"},
    {"Thumb", "{s}thumb", "{s}thumb_end"},
    {"Hip", "{s}hipjoint", "{k}hip"},
    {"Knee", "{s}femur", "{k}knee"},
    {"Ankle", "{s}tibia", "{k}ankle"},
    {"Foot", "{s}foot", "{k}toe"}};

// The CMU profiles' sided rules: the ASF's names (`asf`) or the BVH's, and
// the hand centre halfway from `hand_a` to `hand_b`.
std::vector<SidedRule> CmuSidedRules(bool asf, const char* hand_a,
                                     const char* hand_b) {
  std::vector<SidedRule> rules;
  for (const CmuSidedNames& n : kCmuSided)
    rules.push_back({n.joint, asf ? n.asf : n.bvh});
  rules.push_back({"Hand", hand_a, hand_b, 0.5});
  return rules;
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
  // A hand centre a third of a forearm beyond the wrist, the tip and thumb
  // further along: proportions of an average adult hand.
  AppendSided(rules, {{"Hand", "kinect:Wrist{k}", "kinect:Elbow{k}", -0.3},
                      {"HandTip", "kinect:Wrist{k}", "kinect:Elbow{k}", -0.6},
                      {"Thumb", "kinect:Wrist{k}", "kinect:Elbow{k}", -0.3}});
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
    AppendSided(&r, CmuSidedRules(true, "{s}wrist", "{s}hand"));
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
    AppendSided(&r, CmuSidedRules(false, "{s}hand", "{s}fingers"));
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
    AppendSided(&r, {{"Shoulder", "{k}arm"},
                     {"Elbow", "{k}forearm"},
                     {"Wrist", "{k}hand"},
                     {"Hand", "{k}handmiddle1"},
                     {"HandTip", "{k}handmiddle4"},
                     {"HandTip", "{k}handmiddle3_end"},
                     {"Thumb", "{k}handthumb4"},
                     {"Thumb", "{k}handthumb3_end"},
                     {"Hip", "{k}upleg"},
                     {"Knee", "{k}leg"},
                     {"Ankle", "{k}foot"},
                     {"Foot", "{k}toebase"},
                     {"Foot", "{k}foot", "{k}foot_end", 0.7}});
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
