#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "trimo/sim/error_model.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scene.h"
#include "trimo/sim/tracker_fit.h"
#include "trimo/skeleton/body_frame.h"

namespace trimo {

// Everything the simulator's randomness is drawn from, per session.
struct SimulationParams {
  SkeletonErrorParams skeleton;
  TimingParams timing;
  ClockParams clock;
  NetworkParams network;
  DepthNoiseParams depth;
  // Empty if all are valid, else the first problem, prefixed by its group.
  Status Check() const;
};

// The defaults for one sensor model: Kinect v2's (the defaults above), or
// the Azure Kinect body tracker's (docs/simulator.md, "Azure Kinect"),
// fitted to real Azure Kinect body tracking: more jitter on the trunk,
// far less at the hands and feet, bones that vary more, views that agree
// better.
SimulationParams SimulationParamsFor(SensorModel model);

// A client PC's clock: t_client = offset + (1 + drift) * t_true.
struct ClientClock {
  int64_t offset_ns = 0;
  double drift = 0;  // 20 ppm = 20e-6

  int64_t ToClient(int64_t t_true_ns) const {
    return offset_ns + t_true_ns +
           static_cast<int64_t>(
               std::llround(drift * static_cast<double>(t_true_ns)));
  }
};

// One simulated frame as it leaves the sensor and reaches the server.
struct SimulatedBodyFrame {
  BodyFrame frame;           // stamped in the client's clock
  int64_t t_true_ns = 0;     // when it was captured, true (server) time
  int64_t t_arrival_ns = 0;  // when the server receives it
};

// One virtual Kinect and its client PC: the body tracker's error model,
// the frame timing, the client's clock and the network to the server.
// Its random draws come from its own generator, seeded by the session seed
// and the sensor id, so a sensor simulated alone (one client process)
// produces exactly what it produces in a whole-session simulation.
//
// Not thread-safe; one per sensor.
class SensorSimulator {
 public:
  SensorSimulator(const VirtualSensor& sensor, const SimulationParams& params,
                  uint64_t session_seed);

  const VirtualSensor& sensor() const { return sensor_; }
  const ClientClock& clock() const { return clock_; }
  // True time of the first frame's nominal capture instant.
  int64_t phase_ns() const { return phase_ns_; }

  // Simulates every frame whose nominal capture time is before
  // `t_end_true_ns` and after the last one simulated; appends them in
  // capture order.
  void RunUntil(const Scene& scene, int64_t t_end_true_ns,
                std::vector<SimulatedBodyFrame>* out);

  // What the tracker reports at true time `t_s` (no timing, clock or
  // network effects; the error model applies). Advances the generator.
  BodyFrame Measure(const Scene& scene, double t_s);

  // For tests: whether the sensor would see `person`'s back at `t_s`.
  bool SeesBack(const JointPositions& pose) const;

 private:
  struct JointState {
    bool inferred = false;
    Eigen::Vector3d inferred_offset = Eigen::Vector3d::Zero();
    SmoothDrift drift;
    int glitch_frames_left = 0;
    // A glitch turns the joint, and what hangs off it, about its parent.
    Eigen::Matrix3d glitch_rotation = Eigen::Matrix3d::Identity();
    // The bone that ends here, turned by a smooth random rotation (its
    // rotation vector, radians).
    SmoothNoise wobble;
  };
  // A sustained failure: the part from `part` on turned about its parent,
  // ramped in and out over the episode [start_s, end_s].
  struct Failure {
    int part = -1;  // joint index, -1 = none
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
    double angle_rad = 0;
    double start_s = 0, end_s = 0;
    // The rotation at `t_s` (identity outside the episode).
    Eigen::Matrix3d At(double t_s) const;
  };
  struct PersonState {
    uint64_t tracking_id = 0;  // 0 = not tracked now
    Eigen::Vector3d view_offset = Eigen::Vector3d::Zero();
    // Per joint: the fixed turn of the bone from its parent to it.
    JointArray<Eigen::Matrix3d> bone_bias;
    JointArray<JointState> joints;
    SmoothDrift body_drift;
    Failure failure;
    // The failures' own generator, which draws the same count of numbers
    // every frame: a failure that starts a frame earlier or later (the
    // same motion captured at another phase) changes nothing else.
    std::mt19937_64 failure_rng;
    bool drifting = false;  // the slow processes have been started
    double drift_t_s = 0;   // the time the slow processes stand at
  };
  // Brings the person's slow errors and glitches to time `t_s`, a whole
  // number of frame periods after the last time (restarted after a gap).
  void AdvanceErrors(PersonState& state, double t_s,
                     const JointPositions& pose);
  void StartErrors(PersonState& state, double t_s);
  // Starts a sustained failure at `t_s` with the probability one frame
  // has at the pose's difficulty.
  void MaybeFail(PersonState& state, double t_s, const JointPositions& pose,
                 const HardPose& hard);
  PersonState& StateFor(size_t person);
  Eigen::Vector3d RandomUnit();

  VirtualSensor sensor_;
  Rigid3 sensor_from_world_;
  SimulationParams params_;
  std::mt19937_64 rng_;
  ClientClock clock_;
  int64_t phase_ns_ = 0;
  uint64_t next_frame_ = 0;
  int64_t last_arrival_ns_ = 0;
  uint64_t next_tracking_id_;
  std::map<size_t, PersonState> people_;
};

}  // namespace trimo
