#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trimo/calib/calibration.h"
#include "trimo/calib/floor_plane.h"
#include "trimo/formats/recording.h"
#include "trimo/kinematics/live_kinematics.h"
#include "trimo/net/connection.h"
#include "trimo/pipeline/fusion_pipeline.h"
#include "trimo/server/depth_wand_finder.h"
#include "trimo/sync/clock_sync.h"
#include "trimo/util/histogram.h"

namespace trimo {

// Who finds the wand in a client's depth frames during a calibration.
enum class WandDetectionSite {
  // The client, if its handshake says it can; else the server, if the
  // client sends depth frames.
  kAuto,
  // The server, for every client that can send depth frames (the others
  // find it themselves, if they can).
  kServer,
  // The clients only: a client that cannot find the wand is not
  // calibrated.
  kClient,
};

// What a client is asked to send while the server calibrates, from what
// its handshake says it can do.
wire::WandInput ChooseWandInput(WandDetectionSite site,
                                const wire::Handshake& hello);

struct CaptureServerOptions {
  std::string bind_address = "0.0.0.0";
  uint16_t port = 7300;     // 0: any free port (see CaptureServer::port)
  std::string token;        // clients must send the same
  std::string record_path;  // empty: record nothing
  bool overwrite = false;
  // One time-sync exchange per client this often, and every 10 ms for the
  // first seconds after a client connects or its clock jumps (the estimate
  // is only as good as its fastest exchanges: a burst of them gets it there
  // soon, as NTP's iburst does).
  double sync_interval_s = 0.05;
  double sync_burst_interval_s = 0.01;
  double sync_burst_s = 5.0;
  double handshake_timeout_s = 5;
  double heartbeat_s = 1.0;  // a heartbeat to every client this often
  double timeout_s = 5.0;    // a client silent this long is disconnected
  bool fuse = true;          // fuse body frames as they arrive
  // The live fusion: its rate (or on arrival), look-ahead and alignment.
  FusionPipelineOptions pipeline;
  // Every fused person's joint angles (inverse kinematics, once their body
  // is scaled), in the fused frames the viewer, OSC and the recording get.
  bool angles = true;
  LiveKinematics::Options kinematics;
  // A client's frames are used (fused, calibrated with) once its clock is
  // known this well (ClockSync::ErrorBoundNs); before, only recorded.
  double max_sync_bound_s = 0.002;
  // A body frame whose capture time is more than this after its arrival,
  // or more than max_frame_age_s before it, is not fused (untimely).
  double max_frame_ahead_s = 0.05;
  double max_frame_age_s = 10;
  // Peers that have not shown the token yet: at most this many at once
  // (one more closes the oldest of them), each message at most this large
  // (a handshake is a few hundred bytes). Sensors: at most max_sensors.
  int max_pending_connections = 64;
  size_t max_handshake_bytes = size_t{64} * 1024;
  int max_sensors = 64;
  // A wrong token is answered this late: a guess costs a second and a
  // connection, of which there are max_pending_connections.
  double wrong_token_delay_s = 1.0;
  // A sensor's connection silent this long is stale: a new connection of
  // the same sensor with the token takes its place (its client or its
  // network died without the server noticing). A live client is heard
  // every 50 ms (its clock-sync replies).
  double stale_after_s = 1.0;
  // Per sensor: body and depth frames a second it may send (sustained),
  // with a burst of rate_burst_s seconds' worth (a client catching up
  // after a stall). Frames beyond are neither recorded nor fused, and
  // counted: one client cannot fill the disk.
  double max_body_rate_hz = 120;
  double max_depth_rate_hz = 30;
  double rate_burst_s = 10;
  // Sensor poses; sensors it does not list use their simulated truth (if
  // they are simulated) until a calibration places them.
  std::optional<Calibration> calibration;
  std::string calibration_out;  // where a new calibration is written
  // A wand calibration whose floor marks were not found fails (nothing
  // written, no sensor placed) instead of falling back to a sensor's
  // camera space.
  bool require_floor_marks = false;
  CalibrationOptions calibration_options;
  // Who finds the wand, and for clients that send depth frames instead:
  // how many a second each is asked for (each 434 kB at 512 x 424), and
  // how long after a calibration starts their frames are the room without
  // the wand (the background).
  WandDetectionSite wand_detection = WandDetectionSite::kAuto;
  double depth_rate_hz = 10;
  double background_s = 1.0;
  DepthWandFinder::Options wand_finder;

  // OK, or an error naming the first option out of its range (the
  // pipeline's, the angles' and the calibration's included).
  Status Check() const;
};

// How long until the next time-sync exchange with a client whose clock
// estimate started (or restarted after a jump) `since_start_s` ago.
double SyncIntervalS(const CaptureServerOptions& o, double since_start_s);

// What the server knows of one client.
struct ClientReport {
  std::string peer;
  std::string name;
  uint32_t sensor_id = 0;
  uint64_t body_frames = 0;
  uint64_t depth_frames = 0;
  uint64_t wand_observations = 0;  // the client's, or the server's
  uint64_t wand_found = 0;
  // Where its wand positions come from: "client", "server" (in its depth
  // frames) or "none".
  std::string wand_input;
  uint64_t dropped_frames = 0;  // by the fusion's time check
  // Body frames stamped after their own arrival or long before it (by
  // the client's clock as known then): recorded, never fused.
  uint64_t untimely_frames = 0;
  // Body frames stamped before the client's previous one: recorded, not
  // fused.
  uint64_t backwards_frames = 0;
  // Frames beyond the rate limits: neither recorded nor fused.
  uint64_t rate_limited_frames = 0;
  double clock_offset_s = 0;  // client minus server
  double clock_drift = 0;
  double sync_bound_s = 0;  // ClockSync::ErrorBoundNs
  double frame_rate_hz = 0;
  std::string pose_source;  // "calibration", "simulated truth" or "none"
  bool connected = false;
  std::string closed_because;
  // Simulated clients: the error of mapped frame time stamps against
  // their true clock (seconds), for the first kSyncErrorWindow frames
  // (the clock filter converging, and a steady state after), and when
  // each of those frames arrived, seconds after the handshake.
  static constexpr size_t kSyncErrorWindow = 1800;  // a minute at 30 Hz
  std::vector<double> sync_errors_s;
  std::vector<double> sync_error_times_s;
  // The size of every frame's error from 2 s after the handshake on, for
  // as long as the session runs.
  LogHistogram sync_error_steady_abs_s;
};

// What the server did about peers that never became sensors, and about
// its own accept loop.
struct PeerCounters {
  uint64_t connections = 0;      // accepted, all
  uint64_t wrong_tokens = 0;     // handshakes refused for their token
  uint64_t pending_evicted = 0;  // closed to make room (connection cap)
  uint64_t replaced = 0;         // stale sensor connections replaced
  uint64_t accept_errors = 0;    // accept() failures (EMFILE...)
};

// Latency of the live path, seconds; bounded whatever the session's length.
struct LatencyStats {
  LogHistogram arrival_to_handoff_s;  // frame arrives -> in fusion
  LogHistogram arrival_to_fused_s;    // frame arrives -> fused frame
  LogHistogram capture_to_fused_s;    // newest capture used -> fused frame
  // A body frame's capture (its client's clock known) -> its arrival: the
  // client, the network, and the io thread's backlog.
  LogHistogram capture_to_arrival_s;
  // The io thread's time on each depth frame (checked, recorded, handed
  // to the wand finder) and on each of the finder's results: what a body
  // frame arriving meanwhile waits at most.
  LogHistogram depth_io_s;
};

// The server side of a capture session over TCP: accepts clients, checks
// each one's handshake (protocol version, token, a free sensor id), keeps
// its clock in step with four-timestamp exchanges for as long as it is
// connected, exchanges heartbeats (a client silent past the timeout is
// dropped), fuses body frames as they arrive (FusionPipeline) with
// each sensor's pose from the calibration, and records every message it
// receives with its arrival time, and every fused frame. It runs the wand
// calibration over the network: StartCalibration tells the clients to
// look for the wand, FinishCalibration solves every pose from their
// observations matched in server time.
//
// A client that sends anything malformed, oversized, out of order or
// invalid is sent an Error naming the problem and disconnected; the others
// carry on.
//
// Runs on the io_context's thread; not thread-safe.
class CaptureServer {
 public:
  using FusedHandler = std::function<void(const wire::FusedFrame&)>;

  CaptureServer(boost::asio::io_context& io, CaptureServerOptions options);
  Status Start();
  // Tells every client to stop (SHUTDOWN) and closes the recording.
  void Stop();
  uint16_t port() const { return port_; }
  int64_t session_start_ns() const { return session_start_ns_; }
  // Every sensor of the session, connected or gone, by connection.
  std::map<uint64_t, ClientReport> Reports() const;
  int connected_sensors() const;
  // Fusion on or off (off: frames are only recorded).
  void set_fuse(bool fuse) { options_.fuse = fuse; }
  void OnFused(FusedHandler handler) {
    on_fused_.push_back(std::move(handler));
  }
  const LatencyStats& latency() const { return latency_; }
  const PeerCounters& peer_counters() const { return peers_; }
  // The last kRefusedKept peers closed before a handshake, and why.
  static constexpr size_t kRefusedKept = 32;
  const std::deque<ClientReport>& refused_peers() const { return refused_; }
  uint64_t fused_frames() const { return fusion_.fused_instants(); }
  // The sensors' poses as fusion uses them now.
  std::map<uint32_t, Rigid3> Poses() const { return fusion_.Poses(); }
  std::vector<FusionPipeline::RawBody> RawBodies() const {
    return fusion_.RawBodies();
  }
  // Intrinsics and (for simulated sensors) true poses of connected sensors.
  std::map<uint32_t, PinholeCamera> Cameras() const;
  std::map<uint32_t, Rigid3> SimulatedPoses() const;

  // Calibration over the network.
  void StartCalibration(double planned_s);
  bool calibrating() const { return calibrating_; }
  // Per sensor, the calibration so far: found wand tips, and how much of
  // the sensor's view they cover (ViewCoverage).
  struct SensorProgress {
    int wand_positions = 0;
    double view_coverage = 0;
  };
  std::map<uint32_t, SensorProgress> CalibrationProgress() const;
  // Whether the wand positions so far place every connected sensor
  // (CheckWandPlacement): ok, or what is missing.
  Status CheckCalibrationPlacement() const;
  // Whether the wand positions so far place every sensor and hold the
  // floor marks (CheckFloorMarks, one closed-form placement for both): ok,
  // the placement's error, or NotFound: what is missing of the marks.
  Status CheckCalibrationFloorMarks() const;
  // Asks every client's user to set the wand on the floor marks again,
  // from `lead_s` from now (a FLOOR_MARKS command).
  void AskForFloorMarks(double lead_s);
  // Stops the clients' wand detection, solves, writes the calibration file
  // (if configured) and gives fusion the new poses.
  StatusOr<Calibration> FinishCalibration();
  const std::optional<Calibration>& calibration() const {
    return options_.calibration;
  }
  // The server's own wand finding (nothing before a calibration asked a
  // client for depth frames).
  DepthWandFinder::Stats depth_wand_stats() const;

 private:
  struct Client {
    uint64_t key;
    std::shared_ptr<Connection> connection;
    ClientReport report;
    bool handshaken = false;
    // The pipeline's count of this sensor's dropped frames when this
    // connection began (a sensor that reconnects keeps its id).
    uint64_t dropped_before = 0;
    wire::SensorDescription sensor;
    ClockSync sync;
    uint64_t next_sequence = 1;
    std::map<uint64_t, int64_t> pending;  // sync sequence -> T1
    std::unique_ptr<boost::asio::steady_timer> timer;
    int64_t last_heard_ns = 0;
    int64_t first_frame_ns = 0;
    int64_t handshake_ns = 0;
    int64_t sync_burst_from_ns = 0;  // exchanges come fast for a while after
    bool refused = false;            // being refused (wrong token)
    int64_t last_t_client_ns = std::numeric_limits<int64_t>::min();
    // Rate limits: frames this client may still send now.
    double body_allowance = 0, depth_allowance = 0;
    int64_t allowance_at_ns = 0;
    wire::WandInput wand_input = wire::WAND_OBSERVATIONS;
    // The newest body frame's bodies: where the wand finder must not look.
    std::vector<Body> last_bodies;
    bool said_unusable_depth = false;  // in this calibration
  };
  // The calibration's options with the gaps of the sensors whose depth
  // frames the server searches.
  CalibrationOptions WandSolveOptions() const;
  // Hands a depth frame to the wand finder, while calibrating.
  void FindWandInDepth(Client& c, const wire::DepthFrame& frame);
  void OnDepthWandResult(const DepthWandResult& r);
  // A wand position found by a client or by the server (wand_found counted
  // and, while calibrating, a calibration sample).
  void AddWandPosition(Client& c, int64_t t_client_ns,
                       const Eigen::Vector3d& tip, double quality);
  // The floor a client's (or the server's finder's) depth frame showed,
  // while calibrating: kept for levelling the world without floor marks.
  void AddFloorPlane(Client& c, const FloorPlane& plane);
  // Takes one frame from a client's allowance (refilled at `rate_hz` since
  // it was last looked at); false if there is none left.
  bool TakeAllowance(Client& c, bool depth, int64_t now_ns);
  // Closes the oldest connection that has not handshaken; false if none.
  bool EvictOldestPending(const std::string& why);
  void LogPeerProblems(int64_t now_ns);
  void Accept();
  void OnMessage(uint64_t key, const wire::Envelope& m);
  void OnHandshake(Client& c, const wire::Handshake& h);
  void ScheduleSync(uint64_t key);
  void Heartbeat();
  // t_capture_ns: a body frame's capture time as fusion takes it (0: not
  // fused).
  void Record(const Client& c, const wire::Envelope& m,
              int64_t t_capture_ns = 0);
  void RecordEntry(wire::RecordEntry* e);  // stamped now
  // The frame's capture time in server time when it goes to fusion (its
  // client's clock known well enough, fusion on, the time plausible for
  // a frame that arrived at `arrival_ns`), else nothing. Counts an
  // untimely frame whenever the clock is known.
  std::optional<int64_t> FusionTime(Client& c, const BodyFrame& frame,
                                    int64_t arrival_ns);
  // The client's clock is known well enough to judge its time stamps.
  bool ClockKnown(const Client& c) const;
  void OnBodyFrame(Client& c, BodyFrame frame, int64_t arrival_ns,
                   std::optional<int64_t> t_capture_ns);
  void Publish(const std::vector<FusedInstant>& instants, int64_t arrival_ns);
  void PlaceSensor(Client& c);
  // Sets (or, without a pose, removes) a sensor in the fusion, and records
  // it so that the recording fuses again the same way.
  // Records the world frame of the poses set from here on, once per
  // change.
  void RecordWorldFrame(std::string_view frame, std::string_view description);
  void RecordWorldFrame(const Calibration& c);
  void SetFusionPose(uint32_t sensor_id, const std::optional<Rigid3>& pose,
                     const PinholeCamera& camera);
  void SendToAll(const wire::Envelope& m);
  // The fusion's dropped frames of `sensor_id` since `before`.
  uint64_t DroppedSince(uint32_t sensor_id, uint64_t before) const;

  boost::asio::io_context& io_;
  CaptureServerOptions options_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer heartbeat_timer_;
  boost::asio::steady_timer accept_retry_timer_;
  double accept_backoff_s_ = 0.05;
  PeerCounters peers_;
  // What the summarised log has said of wrong tokens and accept errors.
  uint64_t logged_wrong_tokens_ = 0, logged_accept_errors_ = 0;
  int64_t peer_log_at_ns_ = 0;
  std::string last_wrong_token_peer_, last_accept_error_;
  wire::FusedFrame fused_;  // the newest fused frame
  uint16_t port_ = 0;
  int64_t session_start_ns_ = 0;
  std::unique_ptr<RecordingWriter> recording_;
  std::map<uint64_t, std::unique_ptr<Client>> clients_;
  std::map<uint64_t, ClientReport> closed_;  // sensors that left
  std::deque<ClientReport> refused_;
  uint64_t next_key_ = 1;
  FusionPipeline fusion_;
  LiveKinematics kinematics_;
  std::vector<FusedInstant> instants_;  // reused for each frame's output
  std::vector<FusedHandler> on_fused_;
  LatencyStats latency_;
  bool calibrating_ = false;
  std::vector<PointSample> wand_samples_;
  // The people's body landmarks while calibrating: what levels the world
  // when the wand's floor marks are not found (LevelWithPeople).
  std::vector<PointSample> person_samples_;
  // Each sensor's floor plane this calibration, in its camera space.
  std::map<uint32_t, FloorPlane> floor_planes_;
  std::unique_ptr<DepthWandFinder> depth_wand_finder_;
  std::string recorded_world_frame_, recorded_world_frame_description_;
  uint64_t depth_wand_calibration_ = 0;  // the finder's, for this one
  // Results the finder posts check it before touching the server.
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
  uint64_t next_command_ = 1;
};

}  // namespace trimo
