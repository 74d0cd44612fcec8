#pragma once

#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "trimo/calib/floor_plane.h"
#include "trimo/calib/wand_detect.h"
#include "trimo/client/sensor_client.h"
#include "trimo/sim/depth_render.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/sensor_sim.h"

namespace trimo {

struct SimSourceOptions {
  std::string rig = "thesis4";
  int sensor_index = 0;  // which sensor of the rig
  std::string motion = "walk_arm_swing";
  uint64_t seed = 1;
  int people = 1;            // more: copies of the motion around a 1.5 m circle
  double seconds = 10;       // how long to stream, from the first connection
  double wand_rate_hz = 15;  // depth frames searched for the wand
  // The client finds the wand itself (else it can only send depth frames,
  // as a bridge from a vendor's SDK does, and the server finds it).
  bool detects_wand = true;
  // When the server calibrates, the simulated user sets the wand on the
  // floor marks (docs/calibration.md): before waving it and again when the
  // server asks (kAtStart), only when asked (kWhenAsked), or never.
  enum class FloorMarking { kAtStart, kWhenAsked, kNever };
  FloorMarking floor_marks = FloorMarking::kAtStart;
  // The simulated client clock's spread (negative: the simulator's
  // defaults, +-3 s and 20 ppm).
  double clock_max_offset_s = -1;
  double clock_drift_sigma_ppm = -1;
  // Every sensor captures at the same instants (TimingParams::triggered).
  bool triggered = false;
  // For testing the server: the client's clock jumps by clock_jump_s at
  // this session time (as a clock set by hand or by NTP would); 0: never.
  double clock_jump_at_s = 0;
  double clock_jump_s = 0;

  // OK, or an error naming the first option out of its range (the sensor
  // index against the rig is checked once the rig is loaded).
  Status Check() const;
};

// One virtual Kinect of a simulated scene: every client given the same
// rig, motion and seed sees the same people (the scene's time is the
// server's session time), each with its own simulated clock. On
// START_CALIBRATION the simulated user waves the wand (docs/calibration.md:
// out of view for 1 s, the three floor marks, then waved until the planned
// duration ends) and the client renders its depth frames, finds the wand
// with trimo's detector and sends a WandObservation per frame, or sends
// the depth frames themselves when the server asks for them
// (DEPTH_FRAMES) at the rate it asks.
class SimSource : public FrameSource {
 public:
  static StatusOr<std::unique_ptr<SimSource>> Create(
      const SimSourceOptions& options);

  uint32_t sensor_id() const override { return sensor_.id; }
  void Describe(wire::Handshake* hello) const override;
  int64_t ClientNow(int64_t steady_ns) const override;
  void OnConnected(int64_t session_start_server_ns,
                   int64_t steady_now_ns) override;
  std::optional<int64_t> NextDue() override;
  void TakeDue(int64_t steady_now_ns,
               std::vector<wire::Envelope>* out) override;
  void OnCommand(const wire::Command& command, int64_t steady_now_ns) override;
  bool Done() const override;

 private:
  SimSource(SimSourceOptions options, Scenario scenario, Scene scene,
            VirtualSensor sensor);
  void Fill();

  SimSourceOptions options_;
  // What the clock jump adds at session time `t_session_ns`.
  int64_t JumpNs(int64_t t_session_ns) const;
  Scenario scenario_;
  Scene scene_;
  VirtualSensor sensor_;
  std::unique_ptr<SensorSimulator> sim_;
  int64_t session_start_ns_ = 0;
  int64_t end_session_ns_ = -1;  // session time the stream ends
  std::deque<SimulatedBodyFrame> frames_;
  std::vector<Body> last_bodies_;  // of the newest frame sent
  int64_t simulated_until_ns_ = 0;
  // Calibration.
  std::unique_ptr<DepthRenderer> renderer_;
  std::unique_ptr<WandDetector> detector_;
  bool calibrating_ = false;
  bool send_depth_ = false;  // this calibration: depth frames, not tips
  bool floor_sent_ = false;  // this calibration's floor plane
  double calibration_rate_hz_ = 15;
  int64_t next_wand_ns_ = 0;  // session time
  uint64_t wand_sequence_ = 0;
  std::mt19937_64 depth_rng_;
};

// Body frames read from a file, sent at their own pace (`speed` times
// faster), re-stamped with this client's clock: a recording's frames of
// one sensor, or an NTU RGB+D .skeleton file.
class FileSource : public FrameSource {
 public:
  static StatusOr<std::unique_ptr<FileSource>> FromRecording(
      const std::filesystem::path& path, uint32_t sensor_id, double speed);
  static StatusOr<std::unique_ptr<FileSource>> FromNtu(
      const std::filesystem::path& path, uint32_t sensor_id, double speed);

  uint32_t sensor_id() const override { return sensor_id_; }
  void Describe(wire::Handshake* hello) const override;
  void OnConnected(int64_t session_start_server_ns,
                   int64_t steady_now_ns) override;
  std::optional<int64_t> NextDue() override;
  void TakeDue(int64_t steady_now_ns,
               std::vector<wire::Envelope>* out) override;
  bool Done() const override { return next_ >= frames_.size(); }

 private:
  uint32_t sensor_id_ = 1;
  std::string name_;
  wire::SensorDescription description_;
  std::vector<BodyFrame> frames_;
  double speed_ = 1;
  size_t next_ = 0;
  int64_t base_steady_ns_ = 0;  // when frame `base_index_` was due
  size_t base_index_ = 0;
};

// One JSON body frame per line on standard input (docs/protocol.md),
// sent as it arrives; a bad line is reported on stderr with its number and
// skipped. Ends at end of input.
class StdinSource : public FrameSource {
 public:
  explicit StdinSource(uint32_t sensor_id);

  uint32_t sensor_id() const override { return sensor_id_; }
  void Describe(wire::Handshake* hello) const override;
  void OnConnected(int64_t, int64_t) override {}
  std::optional<int64_t> NextDue() override;
  void TakeDue(int64_t steady_now_ns,
               std::vector<wire::Envelope>* out) override;
  bool Done() const override;
  void SetWake(const std::function<void()>& wake) override;

  // Parses one line; errors name what is wrong.
  static StatusOr<BodyFrame> ParseLine(const std::string& line,
                                       uint32_t sensor_id);

 private:
  // Shared with the reader thread, which may outlive the source (it can
  // be blocked reading when the client ends).
  struct Shared {
    std::mutex mutex;
    std::deque<BodyFrame> queue;
    bool eof = false;
    std::function<void()> wake;
  };
  uint32_t sensor_id_;
  std::shared_ptr<Shared> shared_;
};

// A bridge's messages on a pipe (standard input): Envelopes in the wire's
// own framing (a 4-byte little-endian length, then the serialized
// Envelope; protocol/framing.h), so that a program in any language that
// reads a vendor's SDK writes messages and this client does the
// connection, clock sync, heartbeats and reconnections (docs/bridges.md).
// The first message must be a Handshake: its client name, its sensor
// description (for depth frames, the intrinsics and image size the server
// finds the wand with) and what it sends (detects_wand, sends_depth);
// the rest are BodyFrame, DepthFrame and WandObservation messages. Their
// sensor ids are this client's; a time stamp of 0 means "now" (stamped on
// arrival), any other must be of this machine's CLOCK_MONOTONIC in
// nanoseconds (Python: time.monotonic_ns()); one off by more than 5 s is
// restamped on arrival, with a warning. Depth frames go to the server
// only while it calibrates and asks for them: for each instant it asks
// for, the first frame within half a frame period of it (the bridge
// sends every frame its sensor captures); wand observations only while
// it calibrates. A bad message is
// reported on stderr with its number and skipped; a broken framing ends
// the pipe (error()). Frames wait for a connection at most 300 body
// frames and 2 depth frames deep (the oldest go first).
class PipeSource : public FrameSource {
 public:
  // Reads the pipe's handshake from `fd` (blocking), then the rest on a
  // thread of its own.
  static StatusOr<std::unique_ptr<PipeSource>> Create(int fd,
                                                      uint32_t sensor_id);

  uint32_t sensor_id() const override { return sensor_id_; }
  void Describe(wire::Handshake* hello) const override;
  void OnConnected(int64_t, int64_t) override {}
  std::optional<int64_t> NextDue() override;
  void TakeDue(int64_t steady_now_ns,
               std::vector<wire::Envelope>* out) override;
  void OnCommand(const wire::Command& command, int64_t steady_now_ns) override;
  bool Done() const override;
  void SetWake(const std::function<void()>& wake) override;

  // Why the pipe ended early (its framing broken, a read error), or ok.
  Status error() const;
  // Messages read; of those, rejected (bad) and not sent because the
  // server did not want them when they came (depth frames outside a
  // calibration, or beyond the rate it asked for).
  uint64_t messages_read() const;
  uint64_t messages_rejected() const;
  uint64_t messages_unwanted() const;

  static constexpr size_t kMaxQueuedBodyFrames = 300;
  static constexpr size_t kMaxQueuedDepthFrames = 2;

 private:
  struct Shared {
    std::mutex mutex;
    std::deque<wire::Envelope> queue;
    size_t body_frames = 0, depth_frames = 0;  // in the queue
    bool eof = false;
    Status error = Status::Ok();
    uint64_t read = 0, rejected = 0, unwanted = 0;
    std::function<void()> wake;
  };
  PipeSource(uint32_t sensor_id, wire::Handshake hello);

  uint32_t sensor_id_;
  wire::Handshake hello_;
  std::shared_ptr<Shared> shared_;
  // The server's last calibration command.
  bool calibrating_ = false;
  wire::WandInput wand_input_ = wire::WAND_OBSERVATIONS;
  double depth_rate_hz_ = 0;
  // The server's instants for depth frames (Command.depth_grid_client_ns
  // + k / depth_rate_hz_, on this client's clock): the next one due, and
  // how far from it a frame may be (half the sensor's frame period).
  int64_t depth_grid_origin_ns_ = 0;
  int64_t next_depth_slot_ns_ = 0;
  int64_t depth_tolerance_ns_ = 0;
};

}  // namespace trimo
