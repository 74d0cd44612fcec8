#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <map>

#include "trimo/protocol/trimo.pb.h"
#include "trimo/sim/scenario.h"
#include "trimo/util/status.h"

namespace trimo {

struct SimulationSummary {
  std::string rig;
  double seconds = 0;
  std::map<uint32_t, uint64_t> body_frames_by_sensor;
  std::map<uint32_t, uint64_t> depth_frames_by_sensor;
  // Reported joints by tracking state (NotTracked, Inferred, Tracked), per
  // sensor, over all bodies and frames.
  std::map<uint32_t, std::array<uint64_t, 3>> joint_states_by_sensor;
  uint64_t ground_truth_frames = 0;
  uint64_t records = 0;
  uint64_t bytes = 0;
};

// Runs a scenario and writes what a server would have recorded from its
// sensors' clients, in arrival order: a Handshake and the SensorTruth per
// sensor, then body frames (stamped in each client's clock, recorded at
// their server arrival time), depth frames where asked, and ground truth
// at scenario.ground_truth_rate_hz. The same scenario and seed give the
// same bytes. `progress` (may be empty) gets the fraction done.
StatusOr<SimulationSummary> WriteSimulation(
    const Scenario& scenario, const std::filesystem::path& out, bool overwrite,
    const std::function<void(double)>& progress = {});

// The truth of a simulated sensor: its pose, intrinsics and clock.
void DescribeSensorTruth(const VirtualSensor& sensor, const ClientClock& clock,
                         wire::SensorTruth* out);

// The handshake a simulated client sends for `sensor`.
void DescribeSimulatedSensor(const VirtualSensor& sensor, double frame_rate_hz,
                             wire::SensorDescription* out);

}  // namespace trimo
