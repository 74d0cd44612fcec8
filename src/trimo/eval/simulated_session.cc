#include "trimo/eval/simulated_session.h"

namespace trimo {

StatusOr<SimulatedSession> SimulateSession(const Scenario& scenario) {
  SimulatedSession s;
  TRIMO_ASSIGN_OR_RETURN(s.rig, RigOf(scenario));
  TRIMO_ASSIGN_OR_RETURN(s.scene, BuildScene(scenario));
  for (const VirtualSensor& v : s.rig.sensors) {
    SensorSimulator sim(v, scenario.params, scenario.seed);
    s.frames.emplace_back();
    sim.RunUntil(s.scene, SecondsToNanos(scenario.seconds), &s.frames.back());
  }
  return s;
}

StatusOr<PeopleCalibration> CalibrateSessionFromPeople(
    const SimulatedSession& session) {
  std::vector<PointSample> samples;
  std::map<uint32_t, PinholeCamera> cameras;
  PeopleCalibration out;
  for (size_t k = 0; k < session.rig.sensors.size(); ++k) {
    const VirtualSensor& v = session.rig.sensors[k];
    cameras[v.id] = v.camera;
    out.true_poses[v.id] = v.world_from_sensor;
    for (const SimulatedBodyFrame& f : session.frames[k]) {
      if (f.frame.bodies.size() != 1) continue;
      AppendSkeletonLandmarks(v.id, NanosToSeconds(f.t_true_ns),
                              f.frame.bodies[0], &samples);
    }
  }
  TRIMO_ASSIGN_OR_RETURN(out.calibration,
                         CalibrateFromSkeletons(samples, cameras));
  return out;
}

}  // namespace trimo
