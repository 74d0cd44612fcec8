#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <utility>

#include "trimo/sim/body_model.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/scene.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/util/time.h"

namespace trimo::testing {

// A motion that holds one pose forever.
class FixedPose : public MotionSource {
 public:
  explicit FixedPose(JointPositions pose) : pose_(std::move(pose)) {}
  JointPositions PoseAt(double) const override { return pose_; }
  double PeriodSeconds() const override { return 0; }
  std::string Name() const override { return "fixed"; }

 private:
  JointPositions pose_;
};

// One person holding `pose` at the origin, facing +z.
inline Scene OnePersonScene(const JointPositions& pose) {
  Scene scene;
  PersonSpec p;
  p.motion = std::make_shared<FixedPose>(pose);
  scene.AddPerson(p);
  return scene;
}

// A sensor at `position` looking at the person's chest.
inline VirtualSensor SensorAt(const Eigen::Vector3d& position,
                              uint32_t id = 1) {
  VirtualSensor s;
  s.id = id;
  s.world_from_sensor = LookAt(position, Eigen::Vector3d(0, 1.1, 0));
  return s;
}

// Error model with everything but the named effect switched off.
inline SimulationParams QuietParams() {
  SimulationParams p;
  p.skeleton.jitter_sigma_m = {0, 0, 0};
  p.skeleton.jitter_per_speed_s = 0;
  p.skeleton.bias_toward_sensor_m = {0, 0, 0};
  p.skeleton.view_bias_sigma_m = 0;
  p.skeleton.view_bone_angle_sigma_deg = 0;
  p.skeleton.jitter_tail_probability = {0, 0, 0};
  p.skeleton.body_drift_sigma_m = 0;
  p.skeleton.joint_drift_sigma_m = {0, 0, 0};
  p.skeleton.glitch_rate_hz = {0, 0, 0};
  p.skeleton.facing_bias_shoulders_deg = 0;
  p.skeleton.facing_bias_hips_deg = 0;
  p.skeleton.shoulder_twist_gain = 1;
  p.skeleton.hip_twist_gain = 1;
  p.skeleton.bone_wobble_sigma_deg = {0, 0, 0};
  p.skeleton.failure_rate_hz = 0;
  p.skeleton.failure_hard_rate_hz = 0;
  return p;
}

// The frames and clocks of some of a scenario's sensors, each simulated as
// its client would (the same frames as in the whole session).
struct SimulatedSensors {
  std::map<uint32_t, std::vector<SimulatedBodyFrame>> frames;
  std::map<uint32_t, ClientClock> clocks;
};
inline StatusOr<SimulatedSensors> SimulateSensors(
    const Scenario& scenario, const std::vector<uint32_t>& ids) {
  TRIMO_ASSIGN_OR_RETURN(const Scene scene, BuildScene(scenario));
  TRIMO_ASSIGN_OR_RETURN(const Rig rig, LoadRig(scenario.rig));
  SimulatedSensors out;
  for (const VirtualSensor& s : rig.sensors) {
    if (std::find(ids.begin(), ids.end(), s.id) == ids.end()) continue;
    SensorSimulator sim(s, scenario.params, scenario.seed);
    sim.RunUntil(scene, SecondsToNanos(scenario.seconds), &out.frames[s.id]);
    out.clocks[s.id] = sim.clock();
  }
  return out;
}

}  // namespace trimo::testing
