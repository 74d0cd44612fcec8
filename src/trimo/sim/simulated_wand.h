#pragma once

#include <cstdint>
#include <vector>

#include "trimo/calib/wand_detect.h"
#include "trimo/sim/depth_render.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scene.h"
#include "trimo/sim/sensor_sim.h"

namespace trimo {

// One detection with the true time of its depth frame.
struct TimedWandDetection {
  double t_true_s = 0;
  WandDetection detection;
};

// What one simulated client's wand detection gives: the sensor's depth
// frames of `scene` rendered from `t0_s` to `t1_s` at `rate_hz` (with a
// per-sensor phase), those taken while the wand is out of the scene fed to
// the background model, the wand searched for in the others by trimo's
// detector (or the thesis's, `thesis_method`). trimo's detector is told
// where the sensor's body tracker (`tracker`, its error model) sees the
// scene's people at each frame, as a client's detector is.
std::vector<TimedWandDetection> SimulateWandDetections(
    const Scene& scene, const VirtualSensor& sensor, const RoomSpec& room,
    const DepthNoiseParams& noise, const WandGeometry& wand, double t0_s,
    double t1_s, double rate_hz, uint64_t seed, bool thesis_method = false,
    const SimulationParams& tracker = SimulationParams());

}  // namespace trimo
