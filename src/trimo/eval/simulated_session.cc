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

}  // namespace trimo
