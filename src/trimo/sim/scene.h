#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "trimo/geometry/shapes.h"
#include "trimo/sim/body_model.h"

namespace trimo {

// One person in the simulated room: a motion placed at a position on the
// floor, turned to a heading and shifted in time, present between two
// instants (people enter and leave).
struct PersonSpec {
  std::shared_ptr<const MotionSource> motion;
  Eigen::Vector2d position_xz = Eigen::Vector2d::Zero();  // metres, world x, z
  double heading_rad = 0;    // about +y; 0 faces world +z
  double time_offset_s = 0;  // the motion's time at session time 0
  double enter_s = 0;
  double leave_s = std::numeric_limits<double>::infinity();
};

// A time the wand is held still with its tip at one place (set down on
// the floor to mark the world frame, or held for the two-position method).
struct WandRest {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  double start_s = 0;
  double end_s = 0;
  Eigen::Vector3d shaft_direction = Eigen::Vector3d::UnitY();
};

// The calibration wand: a cylinder of 3.5 cm diameter (thesis section
// 3.4.1) with a sphere at its tip, held still or waved through the volume
// along a smooth Lissajous path; during a rest it stays at the rest's place.
struct WandSpec {
  bool waved = false;
  Eigen::Vector3d tip_centre = Eigen::Vector3d(0, 1.0, 0);
  Eigen::Vector3d wave_extent = Eigen::Vector3d(0.9, 0.6, 0.9);  // half-ranges
  double shaft_diameter_m = 0.035;
  double shaft_length_m = 0.8;
  double tip_radius_m = 0.04;
  double enter_s = 0;
  double leave_s = std::numeric_limits<double>::infinity();
  std::vector<WandRest> rests;

  // The floor-marking rests of docs/calibration.md: the tip set on the
  // floor at the origin, then 1 m along +x, then 1 m along +z, each for
  // `each_s` seconds from `start_s`, with a short gap between them.
  void AddFloorMarks(double start_s, double each_s = 1.5);
  // Rests at `tips` in turn, each `each_s` long, 0.5 s apart; between
  // them (and from the last one to the waving path) the tip moves
  // smoothly.
  void AddMarks(double start_s, double each_s,
                const std::vector<Eigen::Vector3d>& tips);

  Eigen::Vector3d TipAt(double t_s) const;
  // The path without rests.
  Eigen::Vector3d FreeTipAt(double t_s) const;
  // Unit vector from the tip along the shaft toward the hand.
  Eigen::Vector3d ShaftDirectionAt(double t_s) const;
};

// Everything the virtual sensors can see. Holds no random state: the same
// scene gives the same poses to every sensor and every process.
class Scene {
 public:
  void AddPerson(PersonSpec person) { people_.push_back(std::move(person)); }
  void SetWand(WandSpec wand) { wand_ = std::move(wand); }

  size_t person_count() const { return people_.size(); }
  const PersonSpec& person(size_t i) const { return people_[i]; }
  bool Present(size_t person, double t_s) const;
  // Joint centres of `person` in world coordinates at session time t_s.
  JointPositions PoseInWorld(size_t person, double t_s) const;
  const std::optional<WandSpec>& wand() const { return wand_; }
  bool WandPresent(double t_s) const;

  // The present people at one instant, with joint speeds and capsules.
  struct Snapshot {
    std::vector<size_t> people;
    std::vector<JointPositions> poses;
    std::vector<JointArray<double>> speeds_mps;
    std::vector<std::vector<Capsule>> capsules;
  };
  Snapshot At(double t_s) const;

 private:
  std::vector<PersonSpec> people_;
  std::optional<WandSpec> wand_;
};

}  // namespace trimo
