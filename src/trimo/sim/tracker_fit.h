#pragma once

#include <Eigen/Core>

#include "trimo/sim/error_model.h"
#include "trimo/skeleton/facing.h"
#include "trimo/skeleton/motion_clip.h"

namespace trimo {

// How a body tracker trained on people who face it fits a skeleton to a
// person who does not (docs/simulator.md, "Side views and hard poses"):
// the pure geometry behind SensorSimulator's trunk turn and its sustained
// failures, kept apart so that each is tested against hand-computed values.
// The facing geometry itself is skeleton/facing.h, which fusion shares.

// How the tracker turns a pose about the vertical through SpineBase.
struct TrackerTurn {
  // The facing bias toward the sensor plus the twists of shoulders against
  // hips and hips against feet shrunk by their gains.
  TrunkTurn trunk;
  // The arms' turn (the bones that end at a joint IsArmBelowShoulder,
  // skeleton/joints.h): the trunk's less the shoulder twist's shrink. A tracker
  // finds the arms where their pixels are; the shoulder line alone falls
  // short of a twist (KERAAL's torso rotation: the shoulders' gain is
  // 0.6-0.7, yet the elbows are off by no more than in other exercises).
  double arms_rad = 0;
};
TrackerTurn TrackerTrunkTurn(const JointPositions& pose,
                             const Eigen::Vector3d& sensor_position,
                             const SkeletonErrorParams& params);

// How hard a pose is for a tracker (0 easy, 1 hardest) and the part whose
// fit fails in it: an arm raised over the head (its elbow), the torso
// twisted (the upper trunk, SpineShoulder), a wrist or an ankle across the
// body's midline (the forearm, the leg from the knee), a side view (the arm
// on the far side). The part is the first joint of what turns away.
struct HardPose {
  double difficulty = 0;
  JointType part = JointType::kSpineShoulder;
};
HardPose HardestPart(const JointPositions& pose,
                     const Eigen::Vector3d& sensor_position);

}  // namespace trimo
