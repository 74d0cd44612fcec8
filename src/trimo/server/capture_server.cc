#include "trimo/server/capture_server.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "trimo/calib/calibration_file.h"
#include "trimo/net/token.h"
#include "trimo/protocol/convert.h"
#include "trimo/util/logging.h"
#include "trimo/util/option_check.h"
#include "trimo/util/time.h"

namespace trimo {
CaptureServer::CaptureServer(boost::asio::io_context& io,
                             CaptureServerOptions options)
    : io_(io),
      options_(std::move(options)),
      acceptor_(io),
      heartbeat_timer_(io),
      accept_retry_timer_(io),
      fusion_(options_.pipeline),
      kinematics_(options_.kinematics) {}

Status CaptureServerOptions::Check() const {
  TRIMO_RETURN_IF_ERROR(CheckOptions({
      {"sync_interval_s", sync_interval_s, {0, 10, true, false}},
      {"sync_burst_interval_s", sync_burst_interval_s, {0, 10, true, false}},
      {"sync_burst_s", sync_burst_s, OptionRange::NotNegative()},
      {"handshake_timeout_s", handshake_timeout_s, OptionRange::Positive()},
      {"heartbeat_s", heartbeat_s, OptionRange::Positive()},
      {"timeout_s", timeout_s, {heartbeat_s, OptionRange::kInf, true, false}},
      {"max_sync_bound_s", max_sync_bound_s, OptionRange::Positive()},
      {"max_frame_ahead_s", max_frame_ahead_s, OptionRange::NotNegative()},
      {"max_frame_age_s", max_frame_age_s, OptionRange::Positive()},
      {"max_pending_connections", static_cast<double>(max_pending_connections),
       OptionRange::AtLeast(1)},
      {"max_handshake_bytes", static_cast<double>(max_handshake_bytes),
       OptionRange::AtLeast(1024)},
      {"max_sensors", static_cast<double>(max_sensors),
       OptionRange::Within(1, 1024)},
      {"wrong_token_delay_s", wrong_token_delay_s, OptionRange::Within(0, 60)},
      {"stale_after_s", stale_after_s, OptionRange::Positive()},
      {"max_body_rate_hz", max_body_rate_hz, OptionRange::Positive()},
      {"max_depth_rate_hz", max_depth_rate_hz, OptionRange::Positive()},
      {"rate_burst_s", rate_burst_s, OptionRange::Positive()},
      {"depth_rate_hz", depth_rate_hz, {0, 30, true, false}},
      {"background_s", background_s, OptionRange::Within(0, 10)},
  }));
  TRIMO_RETURN_IF_ERROR(pipeline.Check());
  TRIMO_RETURN_IF_ERROR(kinematics.Check());
  TRIMO_RETURN_IF_ERROR(wand_finder.Check());
  return calibration_options.Check();
}

wire::WandInput ChooseWandInput(WandDetectionSite site,
                                const wire::Handshake& hello) {
  // A client that says neither comes from before the fields existed: it
  // finds the wand itself.
  const bool detects = hello.detects_wand() || !hello.sends_depth();
  const bool depth = hello.sends_depth();
  switch (site) {
    case WandDetectionSite::kAuto:
      break;
    case WandDetectionSite::kServer:
      if (depth) return wire::DEPTH_FRAMES;
      break;
    case WandDetectionSite::kClient:
      return detects ? wire::WAND_OBSERVATIONS : wire::NO_WAND_INPUT;
  }
  return detects ? wire::WAND_OBSERVATIONS
         : depth ? wire::DEPTH_FRAMES
                 : wire::NO_WAND_INPUT;
}

namespace {
std::string WandInputName(wire::WandInput input) {
  switch (input) {
    case wire::WAND_OBSERVATIONS:
      return "client";
    case wire::DEPTH_FRAMES:
      return "server";
    default:
      return "none";
  }
}
}  // namespace

Status CaptureServer::Start() {
  TRIMO_RETURN_IF_ERROR(options_.Check());
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(options_.bind_address, ec);
  if (ec)
    return InvalidArgumentError(
        fmt::format("bad bind address '{}'", options_.bind_address));
  const boost::asio::ip::tcp::endpoint endpoint(address, options_.port);
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec)
    acceptor_.set_option(boost::asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec)
    acceptor_.listen(boost::asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return UnavailableError(fmt::format("cannot listen on {}:{}: {}",
                                        options_.bind_address, options_.port,
                                        ec.message()));
  }
  port_ = acceptor_.local_endpoint().port();
  session_start_ns_ = SteadyNowNanos();
  if (!options_.record_path.empty()) {
    TRIMO_ASSIGN_OR_RETURN(recording_,
                           RecordingWriter::Create(options_.record_path,
                                                   "captured by trimo server",
                                                   options_.overwrite));
    wire::RecordEntry e;
    wire::FusionSettings* f = e.mutable_fusion_settings();
    f->set_method(std::string(FusionMethodName(options_.pipeline.method)));
    f->set_rate_hz(options_.pipeline.rate_hz);
    f->set_lag_s(options_.pipeline.lag_s);
    f->set_align(options_.pipeline.align);
    RecordEntry(&e);
    if (options_.calibration) RecordWorldFrame(*options_.calibration);
  }
  Accept();
  Heartbeat();
  return Status::Ok();
}

void CaptureServer::Stop() {
  if (depth_wand_finder_) depth_wand_finder_->End();
  boost::system::error_code ec;
  acceptor_.close(ec);
  heartbeat_timer_.cancel();
  accept_retry_timer_.cancel();
  // What the summarised log has not said yet.
  peer_log_at_ns_ = 0;
  LogPeerProblems(SteadyNowNanos());
  // Instants still waiting for a look-ahead are fused and recorded.
  instants_.clear();
  fusion_.Flush(&instants_);
  Publish(instants_, SteadyNowNanos());
  std::vector<uint64_t> keys;
  for (auto& [key, c] : clients_) keys.push_back(key);
  for (uint64_t key : keys) {
    auto it = clients_.find(key);
    if (it != clients_.end())
      it->second->connection->Fail(wire::Error::SERVER_SHUTDOWN,
                                   "server shutting down");
  }
  if (recording_) (void)recording_->Close();
}

uint64_t CaptureServer::DroppedSince(uint32_t sensor_id,
                                     uint64_t before) const {
  const auto d = fusion_.dropped().find(sensor_id);
  const uint64_t now = d == fusion_.dropped().end() ? 0 : d->second;
  return now >= before ? now - before : 0;
}

std::map<uint64_t, ClientReport> CaptureServer::Reports() const {
  std::map<uint64_t, ClientReport> all = closed_;
  for (const auto& [key, c] : clients_) {
    if (!c->handshaken) continue;
    ClientReport r = c->report;
    r.connected = true;
    r.clock_offset_s = NanosToSeconds(
        static_cast<int64_t>(c->sync.OffsetAt(SteadyNowNanos())));
    r.clock_drift = c->sync.drift();
    r.sync_bound_s = NanosToSeconds(c->sync.ErrorBoundNs());
    r.dropped_frames = DroppedSince(r.sensor_id, c->dropped_before);
    all[key] = r;
  }
  return all;
}

bool CaptureServer::EvictOldestPending(const std::string& why) {
  // Keys grow with time: the first one not handshaken is the oldest.
  for (auto& [key, c] : clients_) {
    if (c->handshaken || !c->connection->open()) continue;
    ++peers_.pending_evicted;
    c->connection->Fail(wire::Error::TIMEOUT, why);
    return true;
  }
  return false;
}

void CaptureServer::Accept() {
  acceptor_.async_accept([this](boost::system::error_code ec,
                                boost::asio::ip::tcp::socket socket) {
    if (ec == boost::asio::error::operation_aborted || !acceptor_.is_open())
      return;  // closed
    if (ec) {
      // Out of file descriptors (EMFILE, ENFILE) or memory: the waiting
      // connection stays in the kernel's queue. A peer that never showed
      // the token gives its descriptor up, and accepting goes on after a
      // pause (backing off to 1 s) instead of spinning or stopping.
      ++peers_.accept_errors;
      last_accept_error_ = ec.message();
      EvictOldestPending("the server is out of connections");
      accept_retry_timer_.expires_after(std::chrono::milliseconds(
          static_cast<int64_t>(accept_backoff_s_ * 1000)));
      accept_backoff_s_ = std::min(accept_backoff_s_ * 2, 1.0);
      accept_retry_timer_.async_wait([this](boost::system::error_code wait_ec) {
        if (!wait_ec) Accept();
      });
      LogPeerProblems(SteadyNowNanos());
      return;
    }
    accept_backoff_s_ = 0.05;
    ++peers_.connections;
    int pending = 0;
    for (const auto& [k, other] : clients_)
      pending += !other->handshaken && other->connection->open() ? 1 : 0;
    if (pending >= options_.max_pending_connections)
      EvictOldestPending(fmt::format(
          "closed to make room: more than {} connections without a handshake",
          options_.max_pending_connections));
    const uint64_t key = next_key_++;
    auto client = std::make_unique<Client>();
    client->key = key;
    client->connection = std::make_shared<Connection>(std::move(socket));
    client->connection->set_max_message_bytes(options_.max_handshake_bytes);
    client->report.peer = client->connection->peer();
    client->timer = std::make_unique<boost::asio::steady_timer>(io_);
    client->last_heard_ns = SteadyNowNanos();
    spdlog::debug("client {} connected from {}", key, client->report.peer);
    Client& c = *client;
    clients_[key] = std::move(client);
    c.connection->Start(
        [this, key](const wire::Envelope& m) { OnMessage(key, m); },
        [this, key](const Status& why) {
          auto it = clients_.find(key);
          if (it == clients_.end()) return;
          ClientReport r = it->second->report;
          r.closed_because = why.ok() ? "closed" : why.message();
          r.clock_offset_s = NanosToSeconds(static_cast<int64_t>(
              it->second->sync.OffsetAt(SteadyNowNanos())));
          r.clock_drift = it->second->sync.drift();
          r.sync_bound_s = NanosToSeconds(it->second->sync.ErrorBoundNs());
          it->second->timer->cancel();
          // Only sensors are reported: a peer that never showed the token
          // is counted (PeerCounters), not kept.
          if (it->second->handshaken) {
            r.dropped_frames =
                DroppedSince(r.sensor_id, it->second->dropped_before);
            spdlog::info("client {} ({}) disconnected: {}", key, r.peer,
                         r.closed_because);
            closed_[key] = r;
          } else {
            spdlog::debug("client {} ({}) closed before its handshake: {}", key,
                          r.peer, r.closed_because);
            refused_.push_back(r);
            if (refused_.size() > kRefusedKept) refused_.pop_front();
          }
          // Destroy after this callback returns.
          boost::asio::post(io_, [this, key]() { clients_.erase(key); });
        });
    // A client that never says hello is dropped.
    c.timer->expires_after(
        std::chrono::nanoseconds(SecondsToNanos(options_.handshake_timeout_s)));
    c.timer->async_wait([this, key](boost::system::error_code wait_ec) {
      if (wait_ec) return;
      auto it = clients_.find(key);
      if (it != clients_.end() && !it->second->handshaken) {
        it->second->connection->Fail(wire::Error::TIMEOUT,
                                     "no handshake within the timeout");
      }
    });
    Accept();
  });
}

void CaptureServer::Record(const Client& c, const wire::Envelope& m,
                           int64_t t_capture_ns) {
  if (!recording_) return;
  wire::RecordEntry e;
  e.set_sensor_id(c.report.sensor_id);
  *e.mutable_message() = m;
  e.set_t_capture_server_ns(t_capture_ns);
  RecordEntry(&e);
}

void CaptureServer::RecordEntry(wire::RecordEntry* e) {
  if (!recording_) return;
  e->set_t_server_ns(SteadyNowNanos());
  const Status s = recording_->AppendEntry(*e);
  if (!s.ok()) spdlog::error("recording: {}", s.message());
}

void CaptureServer::OnHandshake(Client& c, const wire::Handshake& h) {
  if (h.protocol_version() != kProtocolVersion) {
    c.connection->Fail(
        wire::Error::WRONG_PROTOCOL_VERSION,
        fmt::format("protocol version {} refused: this server speaks {}",
                    h.protocol_version(), kProtocolVersion));
    return;
  }
  if (!TokensMatch(options_.token, h.token())) {
    // Answered late, logged in summary (LogPeerProblems): guessing is
    // slow and cannot flood the log.
    ++peers_.wrong_tokens;
    last_wrong_token_peer_ = c.report.peer;
    c.refused = true;
    LogPeerProblems(SteadyNowNanos());
    c.timer->expires_after(
        std::chrono::nanoseconds(SecondsToNanos(options_.wrong_token_delay_s)));
    c.timer->async_wait([this, key = c.key](boost::system::error_code ec) {
      if (ec) return;
      auto it = clients_.find(key);
      if (it != clients_.end())
        it->second->connection->Fail(
            wire::Error::BAD_TOKEN,
            "wrong token: this server wants another one");
    });
    return;
  }
  const int64_t now = SteadyNowNanos();
  int sensors = 0;
  for (const auto& [key, other] : clients_) {
    if (other.get() == &c || !other->handshaken) continue;
    ++sensors;
    if (other->report.sensor_id != h.sensor_id()) continue;
    const double silent_s = NanosToSeconds(now - other->last_heard_ns);
    if (silent_s < options_.stale_after_s) {
      c.connection->Fail(
          wire::Error::ALREADY_CONNECTED,
          fmt::format("sensor id {} is already connected ({}, heard {:.2f} s "
                      "ago)",
                      h.sensor_id(), other->report.peer, silent_s));
      return;
    }
    // The old connection's client is gone (or its network): the new one,
    // which has the token, takes its place.
    ++peers_.replaced;
    spdlog::warn(
        "sensor {}: a new connection from {} replaces the one from {}, "
        "silent for {:.1f} s",
        h.sensor_id(), c.report.peer, other->report.peer, silent_s);
    other->connection->Fail(
        wire::Error::REPLACED,
        fmt::format("replaced by a new connection of sensor {} from {}",
                    h.sensor_id(), c.report.peer));
    --sensors;
  }
  if (sensors >= options_.max_sensors) {
    c.connection->Fail(wire::Error::INVALID_DATA,
                       fmt::format("the server takes at most {} sensors",
                                   options_.max_sensors));
    return;
  }
  c.handshaken = true;
  c.connection->set_max_message_bytes(kDefaultMaxMessageBytes);
  c.body_allowance = options_.max_body_rate_hz * options_.rate_burst_s;
  c.depth_allowance = options_.max_depth_rate_hz * options_.rate_burst_s;
  c.allowance_at_ns = now;
  c.dropped_before = DroppedSince(h.sensor_id(), 0);
  c.handshake_ns = SteadyNowNanos();
  c.sync_burst_from_ns = c.handshake_ns;
  c.report.sensor_id = h.sensor_id();
  c.report.name = h.client_name();
  c.sensor = h.sensor();
  c.wand_input = ChooseWandInput(options_.wand_detection, h);
  c.report.wand_input = WandInputName(c.wand_input);
  PlaceSensor(c);
  wire::Envelope reply;
  wire::HandshakeReply* r = reply.mutable_handshake_reply();
  r->set_accepted(true);
  r->set_protocol_version(kProtocolVersion);
  r->set_sensor_id(h.sensor_id());
  r->set_session_start_server_ns(session_start_ns_);
  r->set_wand_input(c.wand_input);
  if (c.wand_input == wire::DEPTH_FRAMES)
    r->set_depth_rate_hz(options_.depth_rate_hz);
  c.connection->Send(reply);
  wire::Envelope hello;
  *hello.mutable_handshake() = h;
  hello.mutable_handshake()->clear_token();  // not stored
  Record(c, hello);
  spdlog::info("client {} from {} is sensor {} ({})", c.key, c.report.peer,
               h.sensor_id(), PrintableText(h.client_name()));
  if (c.wand_input == wire::DEPTH_FRAMES) {
    spdlog::info(
        "sensor {}: the server finds the wand in its depth frames ({:g} a "
        "second while calibrating)",
        h.sensor_id(), options_.depth_rate_hz);
    if (!h.sensor().has_depth_intrinsics() ||
        !(h.sensor().depth_intrinsics().fx() > 0) ||
        h.sensor().depth_width() == 0 || h.sensor().depth_height() == 0)
      spdlog::warn(
          "sensor {}: its handshake gives no depth intrinsics or image size; "
          "Kinect v2's are assumed, and its wand positions are only as good "
          "as that guess",
          h.sensor_id());
  } else if (c.wand_input == wire::NO_WAND_INPUT) {
    spdlog::warn(
        "sensor {}: its client neither finds the wand nor sends depth "
        "frames{}; a wand calibration cannot place it",
        h.sensor_id(),
        options_.wand_detection == WandDetectionSite::kClient
            ? " the server wants (--wand-detection client)"
            : "");
  }
  c.timer->cancel();
  ScheduleSync(c.key);
}

namespace {
constexpr size_t kMaxPendingSyncs = 8;  // unanswered time-sync requests
// Body landmarks kept while calibrating: about 12 a body and frame, so
// several minutes of several sensors seeing a person.
constexpr size_t kMaxPersonSamples = 500000;
}  // namespace

double SyncIntervalS(const CaptureServerOptions& o, double since_start_s) {
  return since_start_s < o.sync_burst_s ? o.sync_burst_interval_s
                                        : o.sync_interval_s;
}

void CaptureServer::ScheduleSync(uint64_t key) {
  auto it = clients_.find(key);
  if (it == clients_.end()) return;
  Client& c = *it->second;
  // A client that has not answered the last few requests is busy: more
  // would only queue behind them (and their replies would be slow ones,
  // which the estimate ignores anyway).
  if (c.pending.size() < kMaxPendingSyncs) {
    wire::Envelope m;
    m.mutable_time_sync_request()->set_sequence(c.next_sequence);
    const int64_t t1 = SteadyNowNanos();
    m.mutable_time_sync_request()->set_t1_server_ns(t1);
    c.pending[c.next_sequence++] = t1;
    if (!c.connection->Send(m)) return;
  } else if (SteadyNowNanos() - c.pending.begin()->second >
             SecondsToNanos(options_.timeout_s)) {
    // Never answered: given up on, so that the client gets new ones.
    c.pending.erase(c.pending.begin());
  }
  const int64_t now = SteadyNowNanos();
  c.timer->expires_after(std::chrono::nanoseconds(SecondsToNanos(
      SyncIntervalS(options_, NanosToSeconds(now - c.sync_burst_from_ns)))));
  c.timer->async_wait([this, key](boost::system::error_code ec) {
    if (!ec) ScheduleSync(key);
  });
}

void CaptureServer::OnMessage(uint64_t key, const wire::Envelope& m) {
  auto it = clients_.find(key);
  if (it == clients_.end()) return;
  Client& c = *it->second;
  if (c.refused) return;  // its refusal is on its way
  c.last_heard_ns = SteadyNowNanos();
  if (!c.handshaken) {
    if (!m.has_handshake()) {
      c.connection->Fail(wire::Error::OUT_OF_ORDER,
                         fmt::format("expected a handshake first, got {}",
                                     MessageKindName(m)));
      return;
    }
    OnHandshake(c, m.handshake());
    return;
  }
  switch (m.kind_case()) {
    case wire::Envelope::kTimeSyncReply: {
      const int64_t t4 = SteadyNowNanos();
      const wire::TimeSyncReply& r = m.time_sync_reply();
      auto p = c.pending.find(r.sequence());
      if (p == c.pending.end() || p->second != r.t1_server_ns()) {
        // A reply to a request given up on is late, not wrong.
        if (r.sequence() < c.next_sequence && p == c.pending.end()) return;
        c.connection->Fail(
            wire::Error::OUT_OF_ORDER,
            fmt::format("time sync reply {} answers no request", r.sequence()));
        return;
      }
      c.pending.erase(p);
      const int jumps = c.sync.jumps_detected();
      c.sync.Add({r.t1_server_ns(), r.t2_client_ns(), r.t3_client_ns(), t4});
      if (c.sync.jumps_detected() != jumps) {
        spdlog::warn("client {}: its clock jumped; re-synchronizing", c.key);
        c.sync_burst_from_ns = t4;
        // Its stamps start again from the new reading: a jump back is not
        // time going backwards.
        c.last_t_client_ns = std::numeric_limits<int64_t>::min();
      }
      Record(c, m);
      return;
    }
    case wire::Envelope::kBodyFrame: {
      auto frame = FromWire(m.body_frame());
      if (!frame.ok()) {
        c.connection->Fail(wire::Error::INVALID_DATA, frame.status().message());
        return;
      }
      if (frame->sensor_id.value != c.report.sensor_id) {
        c.connection->Fail(
            wire::Error::INVALID_DATA,
            fmt::format("body frame of sensor {} from the client of sensor {}",
                        frame->sensor_id.value, c.report.sensor_id));
        return;
      }
      if (!TakeAllowance(c, false, c.last_heard_ns)) return;
      ++c.report.body_frames;
      const uint64_t untimely_before = c.report.untimely_frames;
      std::optional<int64_t> t_capture = FusionTime(c, *frame, c.last_heard_ns);
      // Time going backwards on one client (its own clock, synced or not):
      // recorded as sent, but not fused (out of order for every other
      // view). A frame stamped far ahead (untimely) does not move the mark,
      // or every later one would go "backwards".
      // Judged only once the client's clock is known: before, nothing is
      // fused, and a bad first stamp must not mark every later frame.
      if (ClockKnown(c) && c.report.untimely_frames == untimely_before) {
        if (frame->t_client_ns < c.last_t_client_ns) {
          t_capture.reset();
          ++c.report.backwards_frames;
          if (WorthLogging(c.report.backwards_frames, 100))
            spdlog::warn(
                "sensor {}: a body frame stamped {:.3f} s before the one "
                "before it is not fused ({} so far)",
                c.report.sensor_id,
                NanosToSeconds(c.last_t_client_ns - frame->t_client_ns),
                c.report.backwards_frames);
        } else {
          c.last_t_client_ns = frame->t_client_ns;
        }
      }
      Record(c, m, t_capture.value_or(0));
      if (calibrating_ && c.wand_input == wire::DEPTH_FRAMES)
        c.last_bodies = frame->bodies;
      OnBodyFrame(c, std::move(*frame), c.last_heard_ns, t_capture);
      return;
    }
    case wire::Envelope::kDepthFrame: {
      const Status s = ValidateDepthFrame(m.depth_frame());
      if (!s.ok()) {
        c.connection->Fail(wire::Error::INVALID_DATA, s.message());
        return;
      }
      if (!TakeAllowance(c, true, c.last_heard_ns)) return;
      ++c.report.depth_frames;
      Record(c, m);
      FindWandInDepth(c, m.depth_frame());
      latency_.depth_io_s.Add(
          NanosToSeconds(SteadyNowNanos() - c.last_heard_ns));
      return;
    }
    case wire::Envelope::kWandObservation: {
      const wire::WandObservation& w = m.wand_observation();
      ++c.report.wand_observations;
      Record(c, m);
      if (w.found())
        AddWandPosition(c, w.t_client_ns(), ToEigen(w.tip_in_sensor()),
                        w.quality());
      if (w.has_floor()) {
        if (const std::optional<FloorPlane> floor = FromWire(w.floor()))
          AddFloorPlane(c, *floor);
        else
          spdlog::warn(
              "sensor {}: its floor plane is not a plane (normal not a unit "
              "vector, or not finite); left out",
              c.report.sensor_id);
      }
      return;
    }
    case wire::Envelope::kClientStatus:
      Record(c, m);
      return;
    case wire::Envelope::kHeartbeat:
      return;
    default:
      c.connection->Fail(wire::Error::OUT_OF_ORDER,
                         fmt::format("a client does not send {} messages",
                                     MessageKindName(m)));
  }
}

void CaptureServer::Heartbeat() {
  heartbeat_timer_.expires_after(
      std::chrono::nanoseconds(SecondsToNanos(options_.heartbeat_s)));
  heartbeat_timer_.async_wait([this](boost::system::error_code ec) {
    if (ec) return;
    const int64_t now = SteadyNowNanos();
    LogPeerProblems(now);
    wire::Envelope hb;
    hb.mutable_heartbeat()->set_t_sender_ns(now);
    std::vector<uint64_t> silent;
    for (auto& [key, c] : clients_) {
      if (!c->handshaken) continue;
      if (now - c->last_heard_ns > SecondsToNanos(options_.timeout_s)) {
        silent.push_back(key);
        continue;
      }
      c->connection->Send(hb);
    }
    for (uint64_t key : silent) {
      auto it = clients_.find(key);
      if (it == clients_.end()) continue;
      it->second->connection->Fail(
          wire::Error::TIMEOUT,
          fmt::format("nothing heard for {:.1f} s", options_.timeout_s));
    }
    Heartbeat();
  });
}

bool CaptureServer::TakeAllowance(Client& c, bool depth, int64_t now_ns) {
  const double since_s = NanosToSeconds(now_ns - c.allowance_at_ns);
  c.allowance_at_ns = now_ns;
  c.body_allowance =
      std::min(c.body_allowance + since_s * options_.max_body_rate_hz,
               options_.max_body_rate_hz * options_.rate_burst_s);
  c.depth_allowance =
      std::min(c.depth_allowance + since_s * options_.max_depth_rate_hz,
               options_.max_depth_rate_hz * options_.rate_burst_s);
  double& allowance = depth ? c.depth_allowance : c.body_allowance;
  if (allowance >= 1) {
    allowance -= 1;
    return true;
  }
  ++c.report.rate_limited_frames;
  if (WorthLogging(c.report.rate_limited_frames, 1000))
    spdlog::warn(
        "sensor {}: sends more than {:.0f} {} frames a second; those beyond "
        "are dropped ({} so far)",
        c.report.sensor_id,
        depth ? options_.max_depth_rate_hz : options_.max_body_rate_hz,
        depth ? "depth" : "body", c.report.rate_limited_frames);
  return false;
}

void CaptureServer::LogPeerProblems(int64_t now_ns) {
  // The first of each is said at once; then what came since, at most once
  // every 10 s.
  const bool first_token =
      peers_.wrong_tokens == 1 && logged_wrong_tokens_ == 0;
  const bool first_accept =
      peers_.accept_errors == 1 && logged_accept_errors_ == 0;
  if (!first_token && !first_accept &&
      now_ns - peer_log_at_ns_ < SecondsToNanos(10))
    return;
  if (peers_.wrong_tokens > logged_wrong_tokens_) {
    const uint64_t n = peers_.wrong_tokens - logged_wrong_tokens_;
    spdlog::warn(
        "{} refused for a wrong token{}",
        n == 1 ? fmt::format("a client from {} is", last_wrong_token_peer_)
               : fmt::format("{} handshakes (the last from {}) were", n,
                             last_wrong_token_peer_),
        peers_.wrong_tokens > n
            ? fmt::format(" ({} so far)", peers_.wrong_tokens)
            : "");
    logged_wrong_tokens_ = peers_.wrong_tokens;
    peer_log_at_ns_ = now_ns;
  }
  if (peers_.accept_errors > logged_accept_errors_) {
    spdlog::warn(
        "cannot accept connections: {} ({} times so far); retrying, and "
        "closing peers that have not shown the token",
        last_accept_error_, peers_.accept_errors);
    logged_accept_errors_ = peers_.accept_errors;
    peer_log_at_ns_ = now_ns;
  }
}

void CaptureServer::PlaceSensor(Client& c) {
  const uint32_t id = c.report.sensor_id;
  const PinholeCamera camera = CameraFromWire(c.sensor);
  if (options_.calibration) {
    if (const SensorCalibration* sc = options_.calibration->Find(id)) {
      SetFusionPose(id, sc->world_from_sensor, camera);
      c.report.pose_source = "calibration";
      return;
    }
  }
  if (c.sensor.has_simulated_truth()) {
    if (!options_.calibration)
      RecordWorldFrame(kSimulatorWorldFrame, kSimulatorWorldFrameDescription);
    SetFusionPose(id, FromWire(c.sensor.simulated_truth().world_from_sensor()),
                  camera);
    c.report.pose_source = "simulated truth";
    return;
  }
  SetFusionPose(id, std::nullopt, camera);
  c.report.pose_source = "none";
  spdlog::warn(
      "sensor {} has no pose yet: its frames are recorded, not fused, until "
      "it is calibrated",
      id);
}

void CaptureServer::SetFusionPose(uint32_t sensor_id,
                                  const std::optional<Rigid3>& pose,
                                  const PinholeCamera& camera) {
  if (pose)
    fusion_.SetSensor(sensor_id, *pose, camera);
  else
    fusion_.RemoveSensor(sensor_id);
  wire::RecordEntry e;
  e.set_sensor_id(sensor_id);
  wire::SensorPose* p = e.mutable_sensor_pose();
  p->set_sensor_id(sensor_id);
  if (pose)
    ToWire(*pose, p->mutable_world_from_sensor());
  else
    p->set_removed(true);
  RecordEntry(&e);
}

void CaptureServer::RecordWorldFrame(std::string_view frame,
                                     std::string_view description) {
  if (frame == recorded_world_frame_ &&
      description == recorded_world_frame_description_)
    return;
  recorded_world_frame_ = frame;
  recorded_world_frame_description_ = description;
  wire::RecordEntry e;
  e.mutable_world_frame()->set_frame(std::string(frame));
  e.mutable_world_frame()->set_description(std::string(description));
  RecordEntry(&e);
}

void CaptureServer::RecordWorldFrame(const Calibration& c) {
  RecordWorldFrame(WorldFrameName(c.world_frame), c.world_frame_description);
}

std::optional<int64_t> CaptureServer::FusionTime(Client& c,
                                                 const BodyFrame& frame,
                                                 int64_t arrival_ns) {
  // No clock yet, or not yet a good one: recorded only.
  if (!ClockKnown(c)) return std::nullopt;
  const int64_t t = c.sync.ClientToServer(frame.t_client_ns);
  // A frame is captured before it arrives, and not long before: one
  // stamped later than its arrival (beyond the clock's bound) or long
  // before it has a wrong time stamp, and would move the fusion's clock
  // for every sensor (one from the future would leave every other frame
  // behind). Recorded, not fused, counted.
  const int64_t ahead = t - arrival_ns;
  if (ahead > SecondsToNanos(options_.max_frame_ahead_s) ||
      -ahead > SecondsToNanos(options_.max_frame_age_s)) {
    ++c.report.untimely_frames;
    if (WorthLogging(c.report.untimely_frames, 100)) {
      spdlog::warn(
          "sensor {}: a body frame stamped {:+.3f} s from its arrival is not "
          "fused ({} so far)",
          c.report.sensor_id, NanosToSeconds(ahead), c.report.untimely_frames);
    }
    return std::nullopt;
  }
  // Judged (above) whether or not it is fused: fusion off, or a sensor
  // not yet placed, records only.
  if (!options_.fuse || !fusion_.HasSensor(c.report.sensor_id))
    return std::nullopt;
  return t;
}

bool CaptureServer::ClockKnown(const Client& c) const {
  return c.sync.ready() &&
         c.sync.ErrorBoundNs() <= SecondsToNanos(options_.max_sync_bound_s);
}

void CaptureServer::OnBodyFrame(Client& c, BodyFrame frame, int64_t arrival_ns,
                                std::optional<int64_t> t_capture_ns) {
  // No clock yet, or not yet a good one: recorded only.
  if (!c.sync.ready() ||
      c.sync.ErrorBoundNs() > SecondsToNanos(options_.max_sync_bound_s))
    return;
  // Mapped once: by FusionTime when the frame goes to fusion.
  const int64_t t_capture =
      t_capture_ns ? *t_capture_ns : c.sync.ClientToServer(frame.t_client_ns);
  latency_.capture_to_arrival_s.Add(
      std::max(0.0, NanosToSeconds(arrival_ns - t_capture)));
  if (c.first_frame_ns == 0) c.first_frame_ns = arrival_ns;
  if (arrival_ns > c.first_frame_ns) {
    c.report.frame_rate_hz = static_cast<double>(c.report.body_frames - 1) /
                             NanosToSeconds(arrival_ns - c.first_frame_ns);
  }
  if (c.sensor.has_simulated_truth()) {
    const wire::SensorTruth& t = c.sensor.simulated_truth();
    const double error_s =
        NanosToSeconds(t_capture - session_start_ns_ -
                       TrueTimeOfSimulatedStamp(t, frame.t_client_ns));
    const double since_s = NanosToSeconds(arrival_ns - c.handshake_ns);
    if (c.report.sync_errors_s.size() < ClientReport::kSyncErrorWindow) {
      c.report.sync_errors_s.push_back(error_s);
      c.report.sync_error_times_s.push_back(since_s);
    }
    if (since_s >= 2.0) c.report.sync_error_steady_abs_s.Add(std::abs(error_s));
  }
  if (calibrating_ && person_samples_.size() < kMaxPersonSamples) {
    const double t_s = NanosToSeconds(t_capture - session_start_ns_);
    for (const Body& body : frame.bodies)
      AppendSkeletonLandmarks(c.report.sensor_id, t_s, body, &person_samples_);
  }
  if (!t_capture_ns) return;  // not fused
  instants_.clear();
  if (!fusion_.Push(std::move(frame), t_capture, &instants_)) return;
  latency_.arrival_to_handoff_s.Add(
      NanosToSeconds(SteadyNowNanos() - arrival_ns));
  Publish(instants_, arrival_ns);
}

void CaptureServer::Publish(const std::vector<FusedInstant>& instants,
                            int64_t arrival_ns) {
  for (const FusedInstant& instant : instants) {
    ToWire(instant, options_.pipeline.method, &fused_);
    if (options_.angles) {
      for (size_t i = 0; i < instant.people.size(); ++i) {
        const FusedPerson& person = instant.people[i];
        const auto q =
            kinematics_.Update(person.id, SkeletonSampleOf(person.body));
        if (!q) continue;
        wire::FusedPersonMsg* m = fused_.mutable_people(static_cast<int>(i));
        for (int c = 0; c < kCoordinateCount; ++c)
          m->add_coordinates(DisplayValue(CoordinateAt(c), (*q)[c]));
      }
      kinematics_.EndInstant();
    }
    const int64_t done = SteadyNowNanos();
    latency_.arrival_to_fused_s.Add(NanosToSeconds(done - arrival_ns));
    latency_.capture_to_fused_s.Add(
        NanosToSeconds(done - instant.newest_capture_ns));
    if (recording_) {
      wire::RecordEntry e;
      *e.mutable_fused() = fused_;
      RecordEntry(&e);
    }
    for (const auto& h : on_fused_) h(fused_);
  }
}

int CaptureServer::connected_sensors() const {
  int n = 0;
  for (const auto& [key, c] : clients_) n += c->handshaken ? 1 : 0;
  return n;
}

std::map<uint32_t, PinholeCamera> CaptureServer::Cameras() const {
  std::map<uint32_t, PinholeCamera> out;
  for (const auto& [key, c] : clients_)
    if (c->handshaken) out[c->report.sensor_id] = CameraFromWire(c->sensor);
  return out;
}

std::map<uint32_t, Rigid3> CaptureServer::SimulatedPoses() const {
  std::map<uint32_t, Rigid3> out;
  for (const auto& [key, c] : clients_) {
    if (c->handshaken && c->sensor.has_simulated_truth())
      out[c->report.sensor_id] =
          FromWire(c->sensor.simulated_truth().world_from_sensor());
  }
  return out;
}

void CaptureServer::AddWandPosition(Client& c, int64_t t_client_ns,
                                    const Eigen::Vector3d& tip,
                                    double quality) {
  if (!tip.allFinite() || !ClockKnown(c)) return;
  ++c.report.wand_found;
  if (calibrating_) {
    wand_samples_.push_back(
        {c.report.sensor_id,
         NanosToSeconds(c.sync.ClientToServer(t_client_ns) - session_start_ns_),
         0, tip,
         std::clamp(std::isfinite(quality) ? quality : 0.0, 0.05, 1.0)});
  }
}

void CaptureServer::AddFloorPlane(Client& c, const FloorPlane& plane) {
  if (calibrating_) floor_planes_[c.report.sensor_id] = plane;
}

void CaptureServer::FindWandInDepth(Client& c, const wire::DepthFrame& frame) {
  if (!calibrating_ || c.wand_input != wire::DEPTH_FRAMES ||
      !depth_wand_finder_ || !ClockKnown(c))
    return;
  DepthWandJob job;
  job.sensor_id = c.report.sensor_id;
  job.camera = CameraFromWire(c.sensor);
  job.t_client_ns = frame.t_client_ns();
  job.t_server_ns = c.sync.ClientToServer(frame.t_client_ns());
  job.sequence = frame.sequence();
  job.width = static_cast<int>(frame.width());
  job.height = static_cast<int>(frame.height());
  job.depth_mm = frame.depth_mm();
  job.people = c.last_bodies;
  depth_wand_finder_->Submit(std::move(job));
}

void CaptureServer::OnDepthWandResult(const DepthWandResult& r) {
  if (!calibrating_ || r.calibration != depth_wand_calibration_) return;
  const int64_t start = SteadyNowNanos();
  struct Timed {
    LogHistogram& h;
    int64_t start;
    ~Timed() { h.Add(NanosToSeconds(SteadyNowNanos() - start)); }
  } timed{latency_.depth_io_s, start};
  Client* c = nullptr;
  for (auto& [key, client] : clients_)
    if (client->handshaken && client->report.sensor_id == r.sensor_id)
      c = client.get();
  if (c == nullptr) return;  // gone meanwhile
  if (!r.unusable.empty()) {
    if (!c->said_unusable_depth)
      spdlog::warn("sensor {}: {}; its depth frames are not searched",
                   r.sensor_id, r.unusable);
    c->said_unusable_depth = true;
    return;
  }
  if (r.background) {
    if (!r.floor) return;
    // Recorded as a client's would be: `trimo calibrate` on the recording
    // levels by it too.
    wire::Envelope m;
    wire::WandObservation* w = m.mutable_wand_observation();
    w->set_sensor_id(r.sensor_id);
    w->set_t_client_ns(r.t_client_ns);
    w->set_sequence(r.sequence);
    w->set_found(false);
    ToWire(*r.floor, w->mutable_floor());
    Record(*c, m);
    AddFloorPlane(*c, *r.floor);
    return;
  }
  // Recorded as the client's would be, so that `trimo calibrate` on the
  // recording solves again from the same positions.
  wire::Envelope m;
  wire::WandObservation* w = m.mutable_wand_observation();
  w->set_sensor_id(r.sensor_id);
  w->set_t_client_ns(r.t_client_ns);
  w->set_sequence(r.sequence);
  ToWire(r.detection, w);
  ++c->report.wand_observations;
  Record(*c, m);
  if (r.detection.found)
    AddWandPosition(*c, r.t_client_ns, r.detection.tip_in_sensor,
                    r.detection.quality);
}

DepthWandFinder::Stats CaptureServer::depth_wand_stats() const {
  return depth_wand_finder_ ? depth_wand_finder_->stats()
                            : DepthWandFinder::Stats{};
}

void CaptureServer::SendToAll(const wire::Envelope& m) {
  for (auto& [key, c] : clients_)
    if (c->handshaken) c->connection->Send(m);
}

void CaptureServer::StartCalibration(double planned_s) {
  calibrating_ = true;
  wand_samples_.clear();
  person_samples_.clear();
  floor_planes_.clear();
  const int64_t now = SteadyNowNanos();
  bool depth = false;
  for (auto& [key, c] : clients_) {
    c->said_unusable_depth = false;
    c->last_bodies.clear();
    depth = depth || (c->handshaken && c->wand_input == wire::DEPTH_FRAMES);
  }
  if (depth && !depth_wand_finder_) {
    std::weak_ptr<int> alive = alive_;
    depth_wand_finder_ = std::make_unique<DepthWandFinder>(
        options_.wand_finder, [this, alive](const DepthWandResult& r) {
          // On the finder's thread: the server is touched on its own.
          boost::asio::post(io_, [this, alive, r]() {
            if (alive.lock()) OnDepthWandResult(r);
          });
        });
  }
  if (depth_wand_finder_)
    depth_wand_calibration_ =
        depth_wand_finder_->Begin(now + SecondsToNanos(options_.background_s));
  wire::Envelope m;
  wire::Command* command = m.mutable_command();
  command->set_kind(wire::Command::START_CALIBRATION);
  command->set_command_id(next_command_++);
  command->set_t_session_ns(now - session_start_ns_);
  command->set_duration_s(planned_s);
  command->set_background_s(options_.background_s);
  for (auto& [key, c] : clients_) {
    if (!c->handshaken) continue;
    command->set_wand_input(c->wand_input);
    const bool depth_client = c->wand_input == wire::DEPTH_FRAMES;
    command->set_depth_rate_hz(depth_client ? options_.depth_rate_hz : 0);
    // The same server instants for every client, on its own clock (as
    // well as it is known by now: the calibration waits for it).
    command->set_depth_grid_client_ns(
        depth_client && c->sync.ready() ? c->sync.ServerToClient(now) : 0);
    c->connection->Send(m);
  }
  spdlog::info("calibration started with {} sensors (for at most {:.0f} s)",
               connected_sensors(), planned_s);
}

std::map<uint32_t, CaptureServer::SensorProgress>
CaptureServer::CalibrationProgress() const {
  std::map<uint32_t, std::vector<Eigen::Vector3d>> tips;
  for (const PointSample& p : wand_samples_)
    tips[p.sensor_id].push_back(p.in_sensor);
  const std::map<uint32_t, PinholeCamera> cameras = Cameras();
  std::map<uint32_t, SensorProgress> out;
  for (const auto& [id, camera] : cameras) out[id] = {};
  for (const auto& [id, points] : tips) {
    SensorProgress& p = out[id];
    p.wand_positions = static_cast<int>(points.size());
    if (auto c = cameras.find(id); c != cameras.end())
      p.view_coverage = ViewCoverage(c->second, points);
  }
  return out;
}

CalibrationOptions CaptureServer::WandSolveOptions() const {
  CalibrationOptions o = options_.calibration_options;
  // Depth frames a few a second, at the same instants for every sensor:
  // a tip is interpolated from one to the next (the sensors' views of the
  // chord between two instants are the same world chord).
  const double depth_gap_s =
      std::max(o.max_gap_s, 1.5 / options_.depth_rate_hz);
  for (const auto& [key, c] : clients_)
    if (c->handshaken && c->wand_input == wire::DEPTH_FRAMES)
      o.sensor_max_gap_s.emplace(c->report.sensor_id, depth_gap_s);
  return o;
}

Status CaptureServer::CheckCalibrationPlacement() const {
  return CheckWandPlacement(wand_samples_, Cameras(), WandSolveOptions());
}

Status CaptureServer::CheckCalibrationFloorMarks() const {
  return CheckFloorMarks(wand_samples_, Cameras(), WandSolveOptions());
}

void CaptureServer::AskForFloorMarks(double lead_s) {
  const int64_t now = SteadyNowNanos() - session_start_ns_;
  wire::Envelope m;
  wire::Command* command = m.mutable_command();
  command->set_kind(wire::Command::FLOOR_MARKS);
  command->set_command_id(next_command_++);
  command->set_t_session_ns(now);
  command->set_marks_from_session_ns(now + SecondsToNanos(lead_s));
  SendToAll(m);
}

StatusOr<Calibration> CaptureServer::FinishCalibration() {
  calibrating_ = false;
  if (depth_wand_finder_) depth_wand_finder_->End();
  wire::Envelope m;
  m.mutable_command()->set_kind(wire::Command::STOP_CALIBRATION);
  m.mutable_command()->set_command_id(next_command_++);
  m.mutable_command()->set_t_session_ns(SteadyNowNanos() - session_start_ns_);
  SendToAll(m);
  TRIMO_ASSIGN_OR_RETURN(
      Calibration c,
      CalibrateWithWand(wand_samples_, Cameras(), WandSolveOptions()));
  if (options_.require_floor_marks) TRIMO_RETURN_IF_ERROR(RequireFloorMarks(c));
  // Never a camera's own frame: the floor the depth images show gives up
  // and the floor; without it, the people in view.
  LevelWithoutFloorMarks(floor_planes_, person_samples_, &c);
  person_samples_.clear();
  floor_planes_.clear();
  if (!options_.calibration_out.empty())
    TRIMO_RETURN_IF_ERROR(WriteCalibrationFile(c, options_.calibration_out));
  options_.calibration = c;
  RecordWorldFrame(c);
  for (auto& [key, client] : clients_)
    if (client->handshaken) PlaceSensor(*client);
  spdlog::info("calibration solve: {}", c.solver_report);
  for (const SensorCalibration& s : c.sensors) {
    spdlog::info("sensor {}: residual {:.1f} mm over {} observations",
                 s.sensor_id, s.residual_rms_m * 1000, s.observations);
  }
  // Poses relative to one sensor are right, but "up" and the origin are
  // that sensor's: the user has to know.
  if (c.world_frame != WorldFrame::kFloorMarks)
    spdlog::warn("calibration world frame: {}", c.world_frame_description);
  else
    spdlog::info("calibration world frame: {}", c.world_frame_description);
  return c;
}

}  // namespace trimo
