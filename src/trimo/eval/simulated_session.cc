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

double FusedMaeWithPoses(const SimulatedSession& session,
                         const std::map<uint32_t, Rigid3>& poses,
                         double seconds) {
  double sum = 0;
  uint64_t n = 0;
  ForEachTick(session, seconds,
              [&](double t, const std::vector<BodyView>& at_tick) {
                std::vector<BodyView> views = at_tick;
                for (BodyView& v : views)
                  v.world_from_sensor = poses.at(v.sensor_id);
                const FusedBody body = FuseBody(views, FusionOptions());
                std::vector<JointPositions> present;
                for (size_t p = 0; p < session.scene.person_count(); ++p)
                  if (session.scene.Present(p, t))
                    present.push_back(session.scene.PoseInWorld(p, t));
                const JointPositions* truth =
                    present.size() == 1 ? &present[0] : nullptr;
                if (present.size() > 1 && body.joints[0].valid) {
                  double nearest = 1e9;
                  for (const JointPositions& q : present) {
                    const double d = (q[0] - body.joints[0].position).norm();
                    if (d < nearest) {
                      nearest = d;
                      truth = &q;
                    }
                  }
                }
                if (!truth) return;
                for (int j = 0; j < kJointCount; ++j) {
                  if (!body.joints[j].valid) continue;
                  sum += (body.joints[j].position - (*truth)[j]).norm();
                  ++n;
                }
              });
  return n ? sum / static_cast<double>(n) : 0;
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
