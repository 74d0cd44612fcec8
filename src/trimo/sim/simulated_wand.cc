#include "trimo/sim/simulated_wand.h"

#include <cmath>
#include <random>

namespace trimo {

std::vector<TimedWandDetection> SimulateWandDetections(
    const Scene& scene, const VirtualSensor& sensor, const RoomSpec& room,
    const DepthNoiseParams& noise, const WandGeometry& wand, double t0_s,
    double t1_s, double rate_hz, uint64_t seed, bool thesis_method,
    const SimulationParams& tracker) {
  DepthRenderer renderer(sensor, room, noise);
  WandDetector detector(sensor.camera, wand);
  SensorSimulator body_tracker(sensor, tracker, seed);
  std::mt19937_64 rng(seed * 1000003u + sensor.id);
  std::vector<TimedWandDetection> out;
  const double period = 1.0 / rate_hz;
  // Sensors do not capture in step.
  const double phase = period * std::fmod(0.37 * sensor.id, 1.0);
  for (double t = t0_s + phase; t < t1_s; t += period) {
    const DepthImage img = renderer.Render(scene, t, rng);
    const DepthMapView view{img.width, img.height, img.depth_mm};
    if (!scene.WandPresent(t)) {
      if (!thesis_method) detector.AddBackground(view);
      continue;
    }
    if (thesis_method) {
      out.push_back({t, DetectWandThesis(view)});
      continue;
    }
    if (scene.person_count() > 0) {
      const BodyFrame seen = body_tracker.Measure(scene, t);
      detector.SetPeople(seen.bodies);
    }
    out.push_back({t, detector.Detect(view)});
  }
  return out;
}

}  // namespace trimo
