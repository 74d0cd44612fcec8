#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "trimo/protocol/trimo.pb.h"
#include "trimo/util/status.h"

namespace trimo {

struct ClientOptions {
  std::string host = "127.0.0.1";
  uint16_t port = 7300;
  std::string token;
  double connect_timeout_s = 10;  // keep trying to connect this long
  bool reconnect = true;          // after a lost connection, with backoff
  double heartbeat_s = 1.0;       // a heartbeat this often
  double timeout_s = 5.0;         // the server silent this long: reconnect
  int protocol_version = -1;      // for tests: announce another version
  // OK, or an error naming the first option out of its range.
  Status Check() const;
};

struct ClientSummary {
  uint32_t sensor_id = 0;
  uint64_t frames_sent = 0;
  uint64_t wand_observations = 0;
  uint64_t depth_frames_sent = 0;
  uint64_t sync_replies = 0;
  uint64_t connections = 0;  // 1 + reconnections
  std::string ended_because;
};

// Where a client's messages come from: a simulated sensor, a recording, a
// file, another program. RunClient calls it on its one thread.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual uint32_t sensor_id() const = 0;
  // The handshake's name and sensor description (not version or token).
  virtual void Describe(wire::Handshake* hello) const = 0;
  // This client's clock at local steady time `steady_ns` (a simulated
  // client adds its simulated offset and drift).
  virtual int64_t ClientNow(int64_t steady_ns) const { return steady_ns; }
  // Accepted by a server (again, after a reconnection).
  virtual void OnConnected(int64_t session_start_server_ns,
                           int64_t steady_now_ns) = 0;
  // When its next message is due (local steady ns); nothing while it waits
  // for input or once it is done.
  virtual std::optional<int64_t> NextDue() = 0;
  // Appends the messages due by `steady_now_ns`.
  virtual void TakeDue(int64_t steady_now_ns,
                       std::vector<wire::Envelope>* out) = 0;
  virtual void OnCommand(const wire::Command& command, int64_t steady_now_ns) {
    (void)command;
    (void)steady_now_ns;
  }
  // Nothing more will come.
  virtual bool Done() const = 0;
  // Set by RunClient while it runs (and cleared, empty, when it ends): a
  // source fed from another thread calls it when it has something new.
  virtual void SetWake(const std::function<void()>& wake) { (void)wake; }
};

// A sensor client: connects (retrying until the connect timeout), sends
// the handshake, answers the server's time-sync requests with the
// source's clock, sends a heartbeat every second and streams the source's
// messages when they are due. A lost connection (or a server silent past
// the timeout) is retried with backoff (0.2 s doubling to 5 s) and the
// stream resumes, for up to the connect timeout after it was lost (a
// server that takes connections but never answers the handshake counts
// as lost). A sensor id the server says is already connected is tried
// again every 0.25 s for as long (the other connection is most likely
// this client's own, dead, which the server replaces once it is silent);
// any other refusal or error from the server ends it with that error. Ends when
// the source is done, on the server's SHUTDOWN command or shutdown, or on
// SIGINT/SIGTERM (cleanly).
StatusOr<ClientSummary> RunClient(const ClientOptions& options,
                                  FrameSource& source);

}  // namespace trimo
