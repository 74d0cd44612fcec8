#include "trimo/sim/scene.h"

#include <Eigen/Geometry>
#include <cmath>

namespace trimo {

void WandSpec::AddFloorMarks(double start_s, double each_s) {
  const Eigen::Vector3d up(0, tip_radius_m, 0);
  AddMarks(start_s, each_s,
           {up, Eigen::Vector3d(1, 0, 0) + up, Eigen::Vector3d(0, 0, 1) + up});
}

void WandSpec::AddMarks(double start_s, double each_s,
                        const std::vector<Eigen::Vector3d>& tips) {
  double t = start_s;
  for (const Eigen::Vector3d& tip : tips) {
    rests.push_back({tip, t, t + each_s, Eigen::Vector3d::UnitY()});
    t += each_s + 0.5;
  }
}

Eigen::Vector3d WandSpec::FreeTipAt(double t_s) const {
  if (!waved) return tip_centre;
  // Incommensurate periods so the path fills the volume over ~30 s.
  return tip_centre +
         Eigen::Vector3d(
             wave_extent.x() * std::sin(2 * M_PI * t_s / 7.3),
             wave_extent.y() * std::sin(2 * M_PI * t_s / 5.1 + 0.7),
             wave_extent.z() * std::sin(2 * M_PI * t_s / 9.7 + 1.3));
}

Eigen::Vector3d WandSpec::TipAt(double t_s) const {
  constexpr double kMove = 0.5;  // seconds from one place to the next
  for (size_t i = 0; i < rests.size(); ++i) {
    const WandRest& r = rests[i];
    if (t_s >= r.start_s && t_s < r.end_s) return r.tip;
    // The first rest of a group (the floor marks, and the same marks asked
    // for again later) is approached from the waving path.
    const bool first_of_group =
        i == 0 || rests[i - 1].end_s + kMove < r.start_s;
    if (first_of_group && t_s >= r.start_s - kMove && t_s < r.start_s) {
      // Brought from the waving path to the first rest.
      const double f = (t_s - (r.start_s - kMove)) / kMove;
      const double smooth = f * f * (3 - 2 * f);
      return (1 - smooth) * FreeTipAt(r.start_s - kMove) + smooth * r.tip;
    }
    if (t_s >= r.end_s && t_s < r.end_s + kMove) {
      // Carried to the next rest, or back to the waving path.
      const Eigen::Vector3d to =
          i + 1 < rests.size() && rests[i + 1].start_s <= r.end_s + kMove
              ? rests[i + 1].tip
              : FreeTipAt(r.end_s + kMove);
      const double f = (t_s - r.end_s) / kMove;
      const double smooth = f * f * (3 - 2 * f);
      return (1 - smooth) * r.tip + smooth * to;
    }
  }
  return FreeTipAt(t_s);
}

Eigen::Vector3d WandSpec::ShaftDirectionAt(double t_s) const {
  for (const WandRest& r : rests) {
    if (t_s >= r.start_s && t_s < r.end_s)
      return r.shaft_direction.normalized();
  }
  if (!waved) return -Eigen::Vector3d::UnitY();
  // Mostly downward, tilting as it is waved.
  const Eigen::Vector3d d(0.35 * std::sin(2 * M_PI * t_s / 4.3), -1.0,
                          0.35 * std::cos(2 * M_PI * t_s / 6.1));
  return d.normalized();
}

bool Scene::Present(size_t person, double t_s) const {
  const PersonSpec& p = people_[person];
  return t_s >= p.enter_s && t_s < p.leave_s;
}

bool Scene::WandPresent(double t_s) const {
  return wand_ && t_s >= wand_->enter_s && t_s < wand_->leave_s;
}

JointPositions Scene::PoseInWorld(size_t person, double t_s) const {
  const PersonSpec& p = people_[person];
  JointPositions pose = p.motion->PoseAt(t_s + p.time_offset_s);
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(p.heading_rad, Eigen::Vector3d::UnitY())
          .toRotationMatrix();
  const Eigen::Vector3d at(p.position_xz.x(), 0, p.position_xz.y());
  for (auto& q : pose) q = turn * q + at;
  return pose;
}

Scene::Snapshot Scene::At(double t_s) const {
  Snapshot s;
  constexpr double kDt = 0.005;
  for (size_t i = 0; i < people_.size(); ++i) {
    if (!Present(i, t_s)) continue;
    s.people.push_back(i);
    s.poses.push_back(PoseInWorld(i, t_s));
    const JointPositions before = PoseInWorld(i, t_s - kDt);
    const JointPositions after = PoseInWorld(i, t_s + kDt);
    JointArray<double> speed{};
    for (int j = 0; j < kJointCount; ++j) {
      // A loop's wrap-around jumps; cap the apparent speed there.
      speed[j] = std::min(10.0, (after[j] - before[j]).norm() / (2 * kDt));
    }
    s.speeds_mps.push_back(speed);
    s.capsules.push_back(BodyCapsules(s.poses.back()));
  }
  return s;
}

}  // namespace trimo
