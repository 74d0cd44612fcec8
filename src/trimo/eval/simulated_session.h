#pragma once

#include <deque>
#include <map>
#include <vector>

#include "trimo/calib/calibration.h"
#include "trimo/fusion/body_fusion.h"
#include "trimo/pipeline/fusion_pipeline.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scenario.h"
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

// The mean joint error of the session fused (trimo's fusion of every
// tick's views, ForEachTick) with these sensor poses: each fused joint
// against the person present then (of several, the one nearest by the
// pelvis).
double FusedMaeWithPoses(const SimulatedSession& session,
                         const std::map<uint32_t, Rigid3>& poses,
                         double seconds);

// The session's sensors calibrated from the people in view (every frame
// with one body, at its true capture time), and their true poses.
struct PeopleCalibration {
  Calibration calibration;
  std::map<uint32_t, Rigid3> true_poses;
};
StatusOr<PeopleCalibration> CalibrateSessionFromPeople(
    const SimulatedSession& session);

// Fusion ticks at 30 Hz of true time, each sensor's view brought to the
// tick as the live pipeline brings it (ViewAligner: from its frames up to
// the tick, in real time; `align` false: its newest frame as captured,
// the thesis's algorithm 5), its first body; `fn(t, views)` for every
// tick with at least two views. Scored against the truth at t.
template <typename F>
void ForEachTick(const SimulatedSession& s, double seconds, F&& fn,
                 bool align = true) {
  const double period = 1.0 / 30;
  ViewAligner::Options options;
  options.align = align;
  ViewAligner aligner(options);
  for (const VirtualSensor& v : s.rig.sensors)
    aligner.SetSensor(v.id, v.world_from_sensor, v.camera);
  std::vector<size_t> next(s.frames.size(), 0);
  for (double t = period; t < seconds; t += period) {
    const int64_t t_ns = SecondsToNanos(t);
    for (size_t k = 0; k < s.frames.size(); ++k) {
      const auto& f = s.frames[k];
      for (; next[k] < f.size() && f[next[k]].t_true_ns <= t_ns; ++next[k])
        aligner.Add(f[next[k]].frame, f[next[k]].t_true_ns);
    }
    std::deque<Body> storage;
    std::vector<BodyView> views;
    for (const BodyView& v : aligner.ViewsAt(t_ns, &storage)) {
      if (views.empty() || views.back().sensor_id != v.sensor_id)
        views.push_back(v);
    }
    if (views.size() >= 2) fn(t, views);
    aligner.ForgetBefore(t_ns);
  }
}

}  // namespace trimo
