#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trimo/fusion/people_tracker.h"
#include "trimo/geometry/camera.h"
#include "trimo/geometry/rigid3.h"
#include "trimo/kinematics/body_model.h"
#include "trimo/protocol/trimo.pb.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/util/status.h"

namespace trimo {

// How the views of a person are fused into one skeleton: trimo's
// information-weighted fusion, or one of the thesis's trilaterations (the
// baselines of docs/accuracy.md).
enum class FusionMethod { kTrimo, kNls, kLinear, kGeometric };
StatusOr<FusionMethod> ParseFusionMethod(std::string_view name);
std::string_view FusionMethodName(FusionMethod method);

struct FusionPipelineOptions {
  FusionMethod method = FusionMethod::kTrimo;
  // Fused frames per second, at instants k / rate_hz of server time; 0:
  // one at the capture instant of every frame that arrives.
  double rate_hz = 30;
  // An instant is fused once a frame captured this long after it has
  // arrived: 0 in real time; more lets offline fusion interpolate every
  // sensor's views between the frames on either side of the instant.
  double lag_s = 0;
  // Each view is brought to the instant it is fused for by its joints'
  // motion (between the frames around the instant, or on from the last
  // two); off: views are fused as captured (the thesis's way).
  bool align = true;
  // A sensor whose newest frame is older than this at an instant adds no
  // view to it (it has stopped, or fell behind).
  double max_extrapolation_s = 0.05;
  // Carried on from its last frame, a joint moves at most this fast (a
  // glitch between the last two frames is not thrown on at its speed).
  double max_speed_mps = 5;
  PeopleTracker::Options tracker;

  // An error naming the first option out of its range.
  Status Check() const;
};

// Each sensor's recent frames, and its view of the scene at any instant
// near them: sensors are not triggered together, so at an instant a
// joint's position is interpolated between the sensor's frame before and
// its frame after the instant, or carried on from its last two frames at
// their velocity (the same tracking id in both; at most max_speed_mps); a
// joint in only one of them keeps that position. A sensor whose frames
// are all further than max_extrapolation_s from the instant gives no
// view. Without `align`, a sensor's view is its newest frame at or before
// the instant, as captured (the thesis's buffer check, algorithm 5).
//
// Not thread-safe.
class ViewAligner {
 public:
  struct Options {
    bool align = true;
    double max_extrapolation_s = 0.05;
    double max_speed_mps = 5;
  };
  explicit ViewAligner(Options options) : options_(options) {}

  void SetSensor(uint32_t sensor_id, const Rigid3& world_from_sensor,
                 const PinholeCamera& camera);
  void RemoveSensor(uint32_t sensor_id) { sensors_.erase(sensor_id); }
  bool HasSensor(uint32_t sensor_id) const {
    return sensors_.count(sensor_id) != 0;
  }
  std::map<uint32_t, Rigid3> Poses() const;

  // Keeps `frame` as its sensor's newest; false when its sensor has no
  // pose or the frame is not newer than the sensor's last.
  bool Add(BodyFrame frame, int64_t t_ns);
  // Every body every sensor sees at `t_ns`, brought to it (stamped t) or
  // as captured; aligned bodies are kept in `storage`. `newest_used_ns`:
  // the newest capture time among the frames the views came from.
  std::vector<BodyView> ViewsAt(int64_t t_ns, std::deque<Body>* storage,
                                int64_t* newest_used_ns = nullptr) const;
  // Forgets what no instant at or after `t_ns` needs: per sensor, all but
  // the two newest frames at or before it, and the frames after it.
  void ForgetBefore(int64_t t_ns);

  // Each sensor's newest bodies as it saw them, in world coordinates
  // (NotTracked joints left out), for the viewer.
  struct RawBody {
    uint32_t sensor_id;
    JointArray<std::optional<Eigen::Vector3d>> joints;
  };
  std::vector<RawBody> RawBodies() const;

 private:
  struct Stamped {
    int64_t t_ns;
    BodyFrame frame;
  };
  struct Sensor {
    Rigid3 world_from_sensor;
    PinholeCamera camera;
    std::deque<Stamped> frames;  // oldest first
  };
  Options options_;
  std::map<uint32_t, Sensor> sensors_;
};

// One fused instant.
struct FusedInstant {
  int64_t t_ns = 0;  // the instant it represents, server time
  std::vector<FusedPerson> people;
  // The newest capture time among the frames it used (latency is counted
  // from this).
  int64_t newest_capture_ns = 0;
};

// The fusion of every live and offline path: the capture server, `trimo
// fuse`, `trimo demo` and the evaluations all give it their sensors' poses
// and timestamped body frames (capture time in server time, in arrival
// order) and take what it fuses. The output depends on nothing else, so a
// recording of the same inputs fused again gives the same frames.
//
// Each sensor's view is brought to the instant fused (ViewAligner).
//
// Not thread-safe; one caller owns it.
class FusionPipeline {
 public:
  explicit FusionPipeline(FusionPipelineOptions options);

  void SetSensor(uint32_t sensor_id, const Rigid3& world_from_sensor,
                 const PinholeCamera& camera) {
    aligner_.SetSensor(sensor_id, world_from_sensor, camera);
  }
  void RemoveSensor(uint32_t sensor_id) { aligner_.RemoveSensor(sensor_id); }
  bool HasSensor(uint32_t sensor_id) const {
    return aligner_.HasSensor(sensor_id);
  }
  std::map<uint32_t, Rigid3> Poses() const { return aligner_.Poses(); }

  // Takes a frame of a sensor with a pose (false, and counted as dropped,
  // when its sensor has none, when it is not newer than the sensor's last
  // frame, or when it is older than the instants already fused could
  // use) and appends to `out` every instant that is now due.
  bool Push(BodyFrame frame, int64_t t_capture_server_ns,
            std::vector<FusedInstant>* out);
  // The instants still waiting for frames after them (at the end of a
  // recording), as far as the newest frame.
  void Flush(std::vector<FusedInstant>* out);

  using RawBody = ViewAligner::RawBody;
  std::vector<RawBody> RawBodies() const { return aligner_.RawBodies(); }

  const std::map<uint32_t, uint64_t>& dropped() const { return dropped_; }
  uint64_t fused_instants() const { return fused_instants_; }
  const FusionPipelineOptions& options() const { return options_; }

 private:
  void FuseAt(int64_t t_ns, std::vector<FusedInstant>* out);
  void EmitDue(int64_t up_to_ns, std::vector<FusedInstant>* out);

  FusionPipelineOptions options_;
  PeopleTracker tracker_;
  ViewAligner aligner_;
  std::map<uint32_t, uint64_t> dropped_;
  int64_t newest_ns_ = 0;
  bool started_ = false;
  int64_t next_instant_ns_ = 0;        // fixed rate: the next tick
  std::deque<int64_t> pending_;        // on arrival: instants not yet fused
  int64_t last_fused_ns_ = INT64_MIN;  // instants are fused in order
  uint64_t fused_instants_ = 0;
};

// One fused instant as the wire and recordings carry it.
void ToWire(const FusedInstant& instant, FusionMethod method,
            wire::FusedFrame* out);
void ToWire(const FusedPerson& person, FusionMethod method,
            wire::FusedPersonMsg* out);

// A fused skeleton as the kinematics takes it: each valid joint with its
// error estimate, sqrt(trace(covariance) / 3) (as the wire's sigma_m).
SkeletonSample SkeletonSampleOf(const FusedBody& body);

}  // namespace trimo
