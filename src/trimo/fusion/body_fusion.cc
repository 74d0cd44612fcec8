#include "trimo/fusion/body_fusion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <tuple>

#include "trimo/fusion/occlusion.h"
#include "trimo/skeleton/facing.h"

namespace trimo {
namespace {

// Joints whose side matters for swap decisions.
constexpr std::array<JointType, 12> kSided = {
    JointType::kShoulderLeft,  JointType::kElbowLeft,  JointType::kWristLeft,
    JointType::kHipLeft,       JointType::kKneeLeft,   JointType::kAnkleLeft,
    JointType::kShoulderRight, JointType::kElbowRight, JointType::kWristRight,
    JointType::kHipRight,      JointType::kKneeRight,  JointType::kAnkleRight};

bool Reported(const Body& b, JointType j) {
  return b.joints[j].state != TrackingState::kNotTracked;
}

// Robust squared distance: a wild joint cannot outweigh the rest.
double Rho(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::min((a - b).squaredNorm(), 0.3 * 0.3);
}

// Disagreement of view a (swapped or not) with view b (swapped or not).
double PairCost(const BodyView& a, const JointPositions& pa, bool swap_a,
                const BodyView& b, const JointPositions& pb, bool swap_b) {
  double cost = 0;
  for (JointType j : kSided) {
    const JointType ja = swap_a ? MirrorJoint(j) : j;
    const JointType jb = swap_b ? MirrorJoint(j) : j;
    if (!Reported(*a.body, ja) || !Reported(*b.body, jb)) continue;
    cost += Rho(pa[ja], pb[jb]);
  }
  return cost;
}

}  // namespace

JointPositions ViewJointsInWorld(const BodyView& view, bool swap_sides) {
  JointPositions p;
  for (int j = 0; j < kJointCount; ++j) {
    const JointType source = swap_sides ? MirrorJoint(JointAt(j)) : JointAt(j);
    p[j] =
        view.world_from_sensor * view.body->joints[source].position_in_sensor;
  }
  return p;
}

JointPositions ViewJointsAsFused(const BodyView& view, bool swapped,
                                 const TrunkTurn& turn) {
  return TurnedBack(ViewJointsInWorld(view, swapped), turn);
}

std::array<bool, kMaxViews> DetectSwappedViews(
    std::span<const BodyView> views, const JointPositions* reference) {
  std::array<bool, kMaxViews> swapped{};
  const size_t n = std::min<size_t>(views.size(), kMaxViews);
  if (n == 0) return swapped;
  std::array<JointPositions, kMaxViews> world;
  for (size_t i = 0; i < n; ++i) world[i] = ViewJointsInWorld(views[i], false);

  if (reference != nullptr) {
    for (size_t i = 0; i < n; ++i) {
      double same = 0, cross = 0;
      for (JointType j : kSided) {
        const size_t k = static_cast<size_t>(Index(j));
        if (Reported(*views[i].body, j))
          same += Rho(world[i][k], (*reference)[k]);
        const size_t m = static_cast<size_t>(Index(MirrorJoint(j)));
        if (Reported(*views[i].body, MirrorJoint(j)))
          cross += Rho(world[i][m], (*reference)[k]);
      }
      swapped[i] = cross < same;
    }
    return swapped;
  }
  // Pairwise agreement: a view's raw joints against another's, both as
  // labelled or one mirrored. Greedy, then flips while they help.
  auto total_for = [&](size_t i, bool flag) {
    double c = 0;
    for (size_t k = 0; k < n; ++k) {
      if (k == i) continue;
      c += PairCost(views[i], world[i], flag, views[k], world[k], swapped[k]);
    }
    return c;
  };
  for (size_t i = 1; i < n; ++i) {
    double keep = 0, flip = 0;
    for (size_t k = 0; k < i; ++k) {
      keep +=
          PairCost(views[i], world[i], false, views[k], world[k], swapped[k]);
      flip +=
          PairCost(views[i], world[i], true, views[k], world[k], swapped[k]);
    }
    swapped[i] = flip < keep;
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < n; ++i) {
      if (total_for(i, !swapped[i]) < total_for(i, swapped[i]))
        swapped[i] = !swapped[i];
    }
  }
  // The labelling and its mirror agree equally well with each other, and
  // each view's own skeleton faces its sensor whatever it saw. What tells
  // them apart is a feature that does not mirror with the labels: the feet
  // point forward (foot joints sit ahead of the ankles), and the forward
  // direction of the left-to-right axis must agree with them. Without
  // feet, assume most sensors see the person's front.
  Eigen::Vector3d across = Eigen::Vector3d::Zero();
  Eigen::Vector3d feet = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const auto side = [&](JointType j) {
      return swapped[i] ? MirrorJoint(j) : j;
    };
    const auto at = [&](JointType j) {
      return world[i][static_cast<size_t>(Index(side(j)))];
    };
    const auto has = [&](JointType j) {
      return Reported(*views[i].body, side(j));
    };
    for (auto [l, r] :
         {std::pair{JointType::kShoulderLeft, JointType::kShoulderRight},
          {JointType::kHipLeft, JointType::kHipRight}}) {
      if (has(l) && has(r)) across += at(l) - at(r);
    }
    for (auto [foot, ankle] :
         {std::pair{JointType::kFootLeft, JointType::kAnkleLeft},
          {JointType::kFootRight, JointType::kAnkleRight}}) {
      // Feet are not mirrored by the labels: use the view's raw joints.
      if (Reported(*views[i].body, foot) && Reported(*views[i].body, ankle)) {
        feet += world[i][foot] - world[i][ankle];
      }
    }
  }
  Eigen::Vector3d facing = across.cross(Eigen::Vector3d::UnitY());
  facing.y() = 0;
  feet.y() = 0;
  bool flip = false;
  if (feet.norm() > 0.02 && facing.norm() > 1e-6) {
    flip = facing.dot(feet) < 0;
  } else {
    size_t count = 0;
    for (size_t i = 0; i < n; ++i) count += swapped[i] ? 1 : 0;
    flip = 2 * count > n;
  }
  if (flip) {
    for (size_t i = 0; i < n; ++i) swapped[i] = !swapped[i];
  }
  return swapped;
}

double SideEvidence(std::span<const BodyView> views, const FusedBody& body,
                    const Eigen::Vector3d& pelvis_velocity_mps) {
  const auto fused = [&](JointType j) -> const FusedJoint& {
    return body.joints[j];
  };
  const auto horizontal = [](Eigen::Vector3d v) {
    v.y() = 0;
    return v;
  };
  Eigen::Vector3d across = Eigen::Vector3d::Zero();
  for (auto [l, r] :
       {std::pair{JointType::kShoulderLeft, JointType::kShoulderRight},
        {JointType::kHipLeft, JointType::kHipRight}}) {
    if (fused(l).valid && fused(r).valid)
      across += fused(l).position - fused(r).position;
  }
  Eigen::Vector3d facing = horizontal(across.cross(Eigen::Vector3d::UnitY()));
  if (facing.norm() < 0.05) return 0;  // no trunk width to face by
  facing.normalize();
  double evidence = 0;
  // Feet ahead of the ankles, in each view's own joints (a view's labels
  // do not move its points). A foot is about 8 cm ahead of its ankle.
  Eigen::Vector3d feet = Eigen::Vector3d::Zero();
  int feet_n = 0;
  const size_t n = std::min<size_t>(views.size(), kMaxViews);
  for (size_t i = 0; i < n; ++i) {
    const Body& b = *views[i].body;
    for (auto [foot, ankle] :
         {std::pair{JointType::kFootLeft, JointType::kAnkleLeft},
          {JointType::kFootRight, JointType::kAnkleRight}}) {
      if (!Reported(b, foot) || !Reported(b, ankle)) continue;
      feet += views[i].world_from_sensor.rotation *
              (b.joints[foot].position_in_sensor -
               b.joints[ankle].position_in_sensor);
      ++feet_n;
    }
  }
  if (feet_n > 0) {
    evidence +=
        std::clamp(facing.dot(horizontal(feet / feet_n)) / 0.04, -1.0, 1.0);
  }
  // A bent knee sits forward of the hip-ankle line.
  for (auto [hip, knee, ankle] :
       {std::tuple{JointType::kHipLeft, JointType::kKneeLeft,
                   JointType::kAnkleLeft},
        {JointType::kHipRight, JointType::kKneeRight,
         JointType::kAnkleRight}}) {
    if (!fused(hip).valid || !fused(knee).valid || !fused(ankle).valid)
      continue;
    const Eigen::Vector3d bend =
        horizontal(fused(knee).position -
                   0.5 * (fused(hip).position + fused(ankle).position));
    if (bend.norm() < 0.02) continue;  // a straight leg tells nothing
    evidence += 0.5 * std::clamp(facing.dot(bend) / 0.04, -1.0, 1.0);
  }
  // An elbow bends one way only: the forearm folds toward the front of the
  // upper arm. Measured across the upper arm (the forearm less its part
  // along it), so that it holds for an arm swung forward or back; only for
  // an upper arm within 45 degrees of hanging, since a raised, turned arm
  // can fold toward any side.
  for (auto [shoulder, elbow, wrist] :
       {std::tuple{JointType::kShoulderLeft, JointType::kElbowLeft,
                   JointType::kWristLeft},
        {JointType::kShoulderRight, JointType::kElbowRight,
         JointType::kWristRight}}) {
    if (!fused(shoulder).valid || !fused(elbow).valid || !fused(wrist).valid)
      continue;
    const Eigen::Vector3d upper =
        fused(elbow).position - fused(shoulder).position;
    if (upper.norm() < 0.1 || -upper.normalized().y() < std::cos(M_PI / 4))
      continue;
    const Eigen::Vector3d u = upper.normalized();
    const Eigen::Vector3d fore = fused(wrist).position - fused(elbow).position;
    const Eigen::Vector3d fold = horizontal(fore - fore.dot(u) * u);
    if (fold.norm() < 0.05) continue;  // a straight arm tells nothing
    evidence += 0.25 * std::clamp(facing.dot(fold) / 0.08, -1.0, 1.0);
  }
  // Walking forward.
  const Eigen::Vector3d travel = horizontal(pelvis_velocity_mps);
  if (travel.norm() > 0.4) evidence += 0.5 * facing.dot(travel.normalized());
  return evidence;
}

void MirrorLabels(FusedBody* body) {
  for (int j = 0; j < kJointCount; ++j) {
    const int m = Index(MirrorJoint(JointAt(j)));
    if (m > j) {
      std::swap(body->joints[j], body->joints[static_cast<size_t>(m)]);
    }
  }
  for (size_t i = 0; i < static_cast<size_t>(body->views); ++i)
    body->swapped[i] = !body->swapped[i];
}

FusedBody FuseBody(std::span<const BodyView> views,
                   const FusionOptions& options,
                   const JointPositions* reference) {
  FusedBody out;
  const size_t n = std::min<size_t>(views.size(), kMaxViews);
  out.views = static_cast<int>(n);
  out.swapped = DetectSwappedViews(views, reference);
  // Each view's joints in world, un-swapped.
  std::array<JointPositions, kMaxViews> world;
  for (size_t i = 0; i < n; ++i)
    world[i] = ViewJointsInWorld(views[i], out.swapped[i]);
  auto fuse_all = [&] {
    std::array<JointPositions, kMaxViews> turned;
    for (size_t i = 0; i < n; ++i) {
      turned[i] = TurnedBack(world[i], out.turns[i]);
      for (Eigen::Vector3d& p : turned[i]) p += views[i].world_shift;
    }
    std::array<JointView, kMaxViews> joint_views;
    for (int j = 0; j < kJointCount; ++j) {
      for (size_t i = 0; i < n; ++i) {
        const JointType source =
            out.swapped[i] ? MirrorJoint(JointAt(j)) : JointAt(j);
        joint_views[i] = {turned[i][j], views[i].world_from_sensor.translation,
                          views[i].body->joints[source].state};
      }
      out.joints[j] =
          FuseJoint(JointAt(j),
                    std::span<const JointView>(joint_views.data(), n), options);
    }
  };
  fuse_all();
  const bool correct =
      options.facing_turn_shoulders_deg > 0 || options.facing_turn_hips_deg > 0;
  // The facing comes from the fused hips, which the views' own turns pull
  // toward their sensors: a second round starts from the corrected ones.
  for (int round = 0; correct && n >= 2 && round < 2; ++round) {
    const FusedJoint& base = out.joints[JointType::kSpineBase];
    const FusedJoint& left = out.joints[JointType::kHipLeft];
    const FusedJoint& right = out.joints[JointType::kHipRight];
    if (!base.valid || !left.valid || !right.valid) break;
    JointPositions fused;
    for (int j = 0; j < kJointCount; ++j) fused[j] = out.joints[j].position;
    for (size_t i = 0; i < n; ++i) {
      out.turns[i] = FacingTurnToward(
          fused, views[i].world_from_sensor.translation,
          options.facing_turn_shoulders_deg, options.facing_turn_hips_deg,
          options.facing_turn_exponent);
    }
    fuse_all();
  }
  return out;
}

JointArray<std::optional<Eigen::Vector3d>> FuseBodyThesis(
    std::span<const BodyView> views, const ThesisOptions& options) {
  JointArray<std::optional<Eigen::Vector3d>> out;
  const size_t n = std::min<size_t>(views.size(), kMaxViews);
  std::array<JointArray<int>, kMaxViews> shade;
  for (size_t i = 0; i < n; ++i) {
    if (options.occlusion_compensation) {
      shade[i] = OcclusionCounts(*views[i].body, views[i].camera);
    } else {
      for (int j = 0; j < kJointCount; ++j) {
        shade[i][j] =
            views[i].body->joints[j].state == TrackingState::kNotTracked ? 1000
                                                                         : 0;
      }
    }
  }
  for (int j = 0; j < kJointCount; ++j) {
    std::array<int, kMaxViews> joint_shade{};
    for (size_t i = 0; i < n; ++i) joint_shade[i] = shade[i][j];
    std::vector<int> keep =
        SelectViewsByOcclusion(std::span<const int>(joint_shade.data(), n));
    std::array<Eigen::Vector3d, kMaxViews> sensors;
    std::array<double, kMaxViews> ranges{};
    Eigen::Vector3d reference = Eigen::Vector3d::Zero();
    int m = 0;
    for (int i : keep) {
      const BodyView& v = views[static_cast<size_t>(i)];
      const JointObservation& o = v.body->joints[j];
      if (o.state == TrackingState::kNotTracked) continue;
      sensors[static_cast<size_t>(m)] = v.world_from_sensor.translation;
      // The thesis reduces each view to its range (section 3.5.1).
      ranges[static_cast<size_t>(m)] = o.position_in_sensor.norm();
      reference += v.world_from_sensor * o.position_in_sensor;
      ++m;
    }
    if (m == 0) continue;
    reference /= m;
    const std::span<const Eigen::Vector3d> s(sensors.data(),
                                             static_cast<size_t>(m));
    const std::span<const double> r(ranges.data(), static_cast<size_t>(m));
    if (m == 1) {
      out[j] = reference;
      continue;
    }
    switch (options.method) {
      case ThesisMethod::kGeometric:
        out[j] = TrilaterateGeometric(s, r, reference);
        break;
      case ThesisMethod::kLinear:
        out[j] = TrilaterateLinear(s, r, reference);
        break;
      case ThesisMethod::kNls:
        out[j] = TrilaterateNls(s, r, reference, options.nls);
        break;
    }
  }
  return out;
}

}  // namespace trimo
