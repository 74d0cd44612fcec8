#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "trimo/fusion/people_tracker.h"
#include "trimo/geometry/camera.h"
#include "trimo/geometry/rigid3.h"
#include "trimo/protocol/trimo.pb.h"
#include "trimo/skeleton/body_frame.h"

namespace trimo {

// Fusion as frames arrive: each sensor's newest frame is kept with its
// capture time in server time; a frame's arrival fuses it at once with
// the other sensors' newest frames captured within one window of it (the
// thesis's buffer check, algorithm 5, without waiting for a tick), so no
// frame waits for the slowest sensor's next one. People are followed
// across frames with stable ids. A frame older than its sensor's previous
// one, or older than a window behind the newest capture seen, is dropped
// and counted for its sensor.
//
// Not thread-safe; the server's io thread owns one.
class LiveFusion {
 public:
  struct Options {
    double window_s = 1.0 / 30;
    PeopleTracker::Options tracker;
  };
  LiveFusion() : LiveFusion(Options()) {}
  explicit LiveFusion(Options options);

  void SetSensor(uint32_t sensor_id, const Rigid3& world_from_sensor,
                 const PinholeCamera& camera);
  void RemoveSensor(uint32_t sensor_id);
  bool HasSensor(uint32_t sensor_id) const { return sensors_.count(sensor_id); }
  const std::map<uint32_t, Rigid3> Poses() const;

  // Keeps `frame` as its sensor's newest; false when it was dropped or
  // its sensor has no pose.
  bool Add(BodyFrame frame, int64_t t_capture_server_ns);
  // Fuses every sensor's newest frame captured within one window of t into
  // `out`, stamped t.
  void Fuse(int64_t t_capture_server_ns, wire::FusedFrame* out);
  // Add, then the fused frame that includes `frame`, stamped with its
  // capture time; nothing when it was dropped or its sensor has no pose.
  std::optional<wire::FusedFrame> Push(BodyFrame frame,
                                       int64_t t_capture_server_ns);

  // Each sensor's newest bodies as it saw them, in world coordinates
  // (NotTracked joints left out), for the viewer.
  struct RawBody {
    uint32_t sensor_id;
    std::array<std::optional<Eigen::Vector3d>, kJointCount> joints;
  };
  std::vector<RawBody> RawBodies() const;

  const std::map<uint32_t, uint64_t>& dropped() const { return dropped_; }
  uint64_t fused_frames() const { return fused_frames_; }

 private:
  struct Sensor {
    Rigid3 world_from_sensor;
    PinholeCamera camera;
    std::optional<BodyFrame> latest;
    int64_t latest_t_ns = 0;
  };
  Options options_;
  PeopleTracker tracker_;
  std::map<uint32_t, Sensor> sensors_;
  std::map<uint32_t, uint64_t> dropped_;
  int64_t newest_t_ns_ = 0;
  uint64_t fused_frames_ = 0;
};

// One fused person as the wire and recordings carry it.
void ToWire(const FusedPerson& person, wire::FusedPersonMsg* out);

}  // namespace trimo
