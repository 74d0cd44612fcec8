#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trimo/sim/body_model.h"
#include "trimo/sim/depth_render.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scene.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/util/status.h"

namespace trimo {

// One person of a scenario: which motion, where, facing where, when.
struct PersonScenario {
  std::string motion = "walk_arm_swing";  // parametric name or mocap file
  Eigen::Vector2d position_xz = Eigen::Vector2d::Zero();
  double heading_deg = 0;
  double time_offset_s = 0;
  double enter_s = 0;
  double leave_s = std::numeric_limits<double>::infinity();
};

struct DepthScenario {
  // Render a depth frame with every Nth body frame of each sensor
  // (0 = no depth frames).
  int every_n_frames = 0;
  bool clutter = true;
  bool people = true;
};

// Everything `trimo simulate` needs: a JSON scenario file says all of it
// (docs/simulator.md lists every key); command-line options override it.
struct Scenario {
  double seconds = 10;
  uint64_t seed = 1;
  std::string rig = "thesis4";  // preset name or rig file
  // Every sensor's model: a preset rig's depth cameras and ranges become
  // the model's, and the error model starts from the model's defaults
  // (a scenario's "params" change them from there).
  SensorModel sensor_model = SensorModel::kKinectV2;
  std::vector<PersonScenario> people{PersonScenario()};
  std::optional<WandSpec> wand;
  DepthScenario depth;
  double ground_truth_rate_hz = 120;
  SimulationParams params;

  // Empty if valid, else what is wrong.
  Status Check() const;
};

// Parses a scenario; errors name the file and the key ("s.json: people[1].
// heading_deg: expected a number"). Unknown keys are errors, so a typo is
// not silently ignored.
StatusOr<Scenario> ParseScenario(const std::string& json_text,
                                 const std::string& name);
StatusOr<Scenario> ReadScenario(const std::filesystem::path& path);

// A rig preset (sim/rig.h) or a rig file (.json): {"name": ..., "sensors":
// [{"id": 1, "position": [x, y, z], "look_at": [x, y, z], "roll_deg": 0,
//   "intrinsics": {"fx":, "fy":, "cx":, "cy":, "width":, "height":}}]}.
StatusOr<Rig> LoadRig(const std::string& preset_or_path);

// The scenario's rig (LoadRig), its sensors of the scenario's model; a rig
// file's sensors keep the cameras and ranges it gives.
StatusOr<Rig> RigOf(const Scenario& scenario);

// A parametric motion by name, or a mocap file (.bvh, .amc) played as a
// ClipMotion.
StatusOr<std::shared_ptr<const MotionSource>> LoadMotion(
    const std::string& name_or_path);

// The scene of a scenario, motions loaded.
StatusOr<Scene> BuildScene(const Scenario& scenario);

}  // namespace trimo
