#pragma once

#include <vector>

#include "trimo/fusion/body_fusion.h"
#include "trimo/io/scenario.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scene.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/util/time.h"

namespace trimo {

// A session simulated in memory: every sensor's frames with their true
// capture times. The evaluations fuse them with the true poses and clocks;
// calibration and clock sync are measured on their own.
struct SimulatedSession {
  Rig rig;
  Scene scene;
  std::vector<std::vector<SimulatedBodyFrame>> frames;  // per sensor
};

StatusOr<SimulatedSession> SimulateSession(const Scenario& scenario);

// Fusion ticks at 30 Hz of true time: each sensor's newest frame captured
// within the last frame period (the thesis's buffer check, algorithm 5),
// its first body; `fn(t, views)` for every tick with at least two views.
template <typename F>
void ForEachTick(const SimulatedSession& s, double seconds, F&& fn) {
  const double period = 1.0 / 30;
  std::vector<size_t> next(s.frames.size(), 0);
  for (double t = period; t < seconds; t += period) {
    std::vector<BodyView> views;
    for (size_t k = 0; k < s.frames.size(); ++k) {
      const auto& f = s.frames[k];
      while (next[k] < f.size() && NanosToSeconds(f[next[k]].t_true_ns) <= t)
        ++next[k];
      if (next[k] == 0) continue;
      const SimulatedBodyFrame& latest = f[next[k] - 1];
      if (t - NanosToSeconds(latest.t_true_ns) > period ||
          latest.frame.bodies.empty())
        continue;
      views.push_back({s.rig.sensors[k].id, s.rig.sensors[k].world_from_sensor,
                       s.rig.sensors[k].camera, &latest.frame.bodies[0],
                       NanosToSeconds(latest.t_true_ns)});
    }
    if (views.size() >= 2) fn(t, views);
  }
}

// The mean capture time of views: the instant their fusion represents.
double MeanTime(const std::vector<BodyView>& views);

}  // namespace trimo
