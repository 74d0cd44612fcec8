#include "trimo/client/sensor_client.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "trimo/net/connection.h"
#include "trimo/util/option_check.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

// Ends a connection attempt's life: what happened and what to do next.
enum class After { kReconnect, kFinish };

class ClientRun {
 public:
  ClientRun(const ClientOptions& o, FrameSource& source)
      : o_(o),
        source_(source),
        signals_(io_, SIGINT, SIGTERM),
        pump_timer_(io_),
        heartbeat_timer_(io_),
        retry_timer_(io_),
        drain_timer_(io_) {
    summary_.sensor_id = source.sensor_id();
  }

  StatusOr<ClientSummary> Run() {
    source_.SetWake([this]() { boost::asio::post(io_, [this]() { Pump(); }); });
    signals_.async_wait([this](boost::system::error_code ec, int) {
      if (ec) return;
      summary_.ended_because = "signal";
      Finish(Status::Ok());
    });
    boost::system::error_code ec;
    boost::asio::ip::tcp::resolver resolver(io_);
    endpoints_ = resolver.resolve(o_.host, std::to_string(o_.port), ec);
    if (ec)
      return UnavailableError(
          fmt::format("cannot resolve {}: {}", o_.host, ec.message()));
    give_up_ns_ = SteadyNowNanos() + SecondsToNanos(o_.connect_timeout_s);
    Connect();
    io_.run();
    // The reader of a source fed from another thread may outlive this
    // client (blocked reading): it must not post to it any more.
    source_.SetWake(nullptr);
    if (!result_.ok()) return result_;
    return summary_;
  }

 private:
  void Connect() {
    if (finished_) return;
    auto socket = std::make_shared<boost::asio::ip::tcp::socket>(io_);
    boost::asio::async_connect(
        *socket, endpoints_,
        [this, socket](boost::system::error_code ec,
                       const boost::asio::ip::tcp::endpoint&) {
          if (finished_) return;
          if (ec) {
            if (SteadyNowNanos() > give_up_ns_) {
              Finish(UnavailableError(fmt::format("cannot connect to {}:{}: {}",
                                                  o_.host, o_.port,
                                                  ec.message())));
              return;
            }
            RetryLater();
            return;
          }
          Start(std::move(*socket));
        });
  }

  void RetryLater() {
    retry_timer_.expires_after(
        std::chrono::milliseconds(static_cast<int64_t>(backoff_s_ * 1000)));
    backoff_s_ = std::min(backoff_s_ * 2, 5.0);
    retry_timer_.async_wait([this](boost::system::error_code ec) {
      if (!ec) Connect();
    });
  }

  void Start(boost::asio::ip::tcp::socket socket) {
    connection_ = std::make_shared<Connection>(std::move(socket));
    accepted_ = false;
    last_heard_ns_ = SteadyNowNanos();
    ++summary_.connections;
    connection_->Start([this](const wire::Envelope& m) { OnMessage(m); },
                       [this](const Status& why) { OnClosed(why); });
    wire::Envelope hello;
    wire::Handshake* h = hello.mutable_handshake();
    source_.Describe(h);
    h->set_protocol_version(o_.protocol_version >= 0
                                ? static_cast<uint32_t>(o_.protocol_version)
                                : kProtocolVersion);
    h->set_token(o_.token);
    h->set_sensor_id(source_.sensor_id());
    connection_->Send(hello);
    Heartbeat();
  }

  void OnMessage(const wire::Envelope& m) {
    const int64_t now = SteadyNowNanos();
    last_heard_ns_ = now;
    if (m.has_handshake_reply()) {
      if (!m.handshake_reply().accepted()) {
        refused_ = PermissionDeniedError("server refused: " +
                                         m.handshake_reply().reason());
        connection_->Close(refused_);
        return;
      }
      accepted_ = true;
      said_already_connected_ = false;
      backoff_s_ = 0.2;
      if (summary_.connections > 1)
        spdlog::info("sensor {}: reconnected", source_.sensor_id());
      source_.OnConnected(m.handshake_reply().session_start_server_ns(), now);
      Pump();
    } else if (m.has_time_sync_request()) {
      wire::Envelope reply;
      wire::TimeSyncReply* r = reply.mutable_time_sync_reply();
      r->set_t2_client_ns(source_.ClientNow(now));
      r->set_sequence(m.time_sync_request().sequence());
      r->set_t1_server_ns(m.time_sync_request().t1_server_ns());
      r->set_t3_client_ns(source_.ClientNow(SteadyNowNanos()));
      connection_->Send(reply);
      ++summary_.sync_replies;
    } else if (m.has_command()) {
      if (m.command().kind() == wire::Command::SHUTDOWN) {
        summary_.ended_because = "server asked to shut down";
        Finish(Status::Ok());
        return;
      }
      source_.OnCommand(m.command(), now);
      Pump();
    } else if (m.has_error()) {
      if (m.error().code() == wire::Error::SERVER_SHUTDOWN) {
        summary_.ended_because = "server shut down";
        Finish(Status::Ok());
        return;
      }
      if (m.error().code() == wire::Error::ALREADY_CONNECTED) {
        // Most likely this client's own previous connection, dead without
        // the server knowing yet: it is replaced once it has been silent
        // for a moment. Tried again until the connect timeout.
        already_connected_ = true;
        connection_->Close(UnavailableError(
            "server error (ALREADY_CONNECTED): " + m.error().message()));
        return;
      }
      refused_ = PermissionDeniedError(fmt::format(
          "server error ({}): {}", wire::Error::Code_Name(m.error().code()),
          m.error().message()));
      connection_->Close(refused_);
    }
  }

  void OnClosed(const Status& why) {
    pump_timer_.cancel();
    if (finished_) {
      drain_timer_.cancel();  // drained: nothing left to wait for
      return;
    }
    if (!refused_.ok()) {
      Finish(refused_);
      return;
    }
    const int64_t now = SteadyNowNanos();
    if (already_connected_) {
      already_connected_ = false;
      if (now > give_up_ns_) {
        Finish(why);
        return;
      }
      if (!said_already_connected_)
        spdlog::info("sensor {}: {}; trying again", source_.sensor_id(),
                     why.message());
      said_already_connected_ = true;
      retry_timer_.expires_after(std::chrono::milliseconds(250));
      retry_timer_.async_wait([this](boost::system::error_code ec) {
        if (!ec) Connect();
      });
      return;
    }
    if (source_.Done()) {
      Finish(Status::Ok());
      return;
    }
    if (!accepted_ && summary_.connections == 1 && !o_.reconnect) {
      Finish(UnavailableError("connection closed before the handshake: " +
                              why.message()));
      return;
    }
    if (!o_.reconnect) {
      Finish(why.ok() ? UnavailableError("connection closed") : why);
      return;
    }
    if (accepted_) {
      // Each outage gets the connect timeout again.
      give_up_ns_ = now + SecondsToNanos(o_.connect_timeout_s);
    } else if (now > give_up_ns_) {
      // Connected, but never accepted: a server that takes the connection
      // (the kernel does, for a process that no longer accepts) and never
      // answers the handshake is given up on like one that refuses.
      Finish(UnavailableError(
          fmt::format("no handshake with {}:{} within {:.0f} s ({})", o_.host,
                      o_.port, o_.connect_timeout_s, why.message())));
      return;
    }
    spdlog::warn("sensor {}: connection lost ({}); reconnecting",
                 source_.sensor_id(), why.message());
    RetryLater();
  }

  void Pump() {
    if (finished_ || !connection_ || !connection_->open() || !accepted_) return;
    const int64_t now = SteadyNowNanos();
    std::vector<wire::Envelope> due;
    while (true) {
      const auto next = source_.NextDue();
      if (!next || *next > now) break;
      due.clear();
      source_.TakeDue(now, &due);
      if (due.empty()) break;
      for (const wire::Envelope& m : due) {
        if (!connection_->Send(m)) return;
        if (m.has_body_frame()) ++summary_.frames_sent;
        if (m.has_wand_observation()) ++summary_.wand_observations;
        if (m.has_depth_frame()) ++summary_.depth_frames_sent;
      }
    }
    if (source_.Done()) {
      summary_.ended_because = "source done";
      Finish(Status::Ok());
      return;
    }
    const auto next = source_.NextDue();
    if (!next) return;  // waiting for input (wake) or a command
    pump_timer_.expires_after(
        std::chrono::nanoseconds(std::max<int64_t>(0, *next - now)));
    pump_timer_.async_wait([this](boost::system::error_code ec) {
      if (!ec) Pump();
    });
  }

  void Heartbeat() {
    heartbeat_timer_.expires_after(
        std::chrono::milliseconds(static_cast<int64_t>(o_.heartbeat_s * 1000)));
    heartbeat_timer_.async_wait([this](boost::system::error_code ec) {
      if (ec || finished_ || !connection_ || !connection_->open()) return;
      const int64_t now = SteadyNowNanos();
      if (now - last_heard_ns_ > SecondsToNanos(o_.timeout_s)) {
        connection_->Close(UnavailableError(fmt::format(
            "the server has been silent for {:.1f} s", o_.timeout_s)));
        return;
      }
      wire::Envelope hb;
      hb.mutable_heartbeat()->set_t_sender_ns(source_.ClientNow(now));
      connection_->Send(hb);
      Heartbeat();
    });
  }

  void Finish(const Status& why) {
    if (finished_) return;
    finished_ = true;
    result_ = why;
    boost::system::error_code ignored;
    signals_.cancel(ignored);
    pump_timer_.cancel();
    heartbeat_timer_.cancel();
    retry_timer_.cancel();
    if (!connection_ || !connection_->open()) return;
    if (!why.ok()) {
      connection_->Close(Status::Ok());
      return;
    }
    // Ending cleanly: the frames still queued go out first (the source's
    // last ones, or all that piled up behind a slow network), for at most
    // 5 s.
    connection_->CloseAfterWrites();
    drain_timer_.expires_after(std::chrono::seconds(5));
    drain_timer_.async_wait([this](boost::system::error_code ec) {
      if (!ec && connection_ && connection_->open())
        connection_->Close(Status::Ok());
    });
  }

  const ClientOptions& o_;
  FrameSource& source_;
  boost::asio::io_context io_;
  boost::asio::signal_set signals_;
  boost::asio::steady_timer pump_timer_, heartbeat_timer_, retry_timer_,
      drain_timer_;
  boost::asio::ip::tcp::resolver::results_type endpoints_;
  std::shared_ptr<Connection> connection_;
  ClientSummary summary_;
  Status result_ = Status::Ok();
  Status refused_ = Status::Ok();
  bool accepted_ = false;
  bool already_connected_ = false;       // the last refusal: try again
  bool said_already_connected_ = false;  // logged once per outage
  bool finished_ = false;
  int64_t give_up_ns_ = 0;
  int64_t last_heard_ns_ = 0;
  double backoff_s_ = 0.2;
};

}  // namespace

Status ClientOptions::Check() const {
  if (host.empty()) return InvalidArgumentError("option host is empty");
  return CheckOptions({
      {"port", static_cast<double>(port), OptionRange::AtLeast(1)},
      {"connect_timeout_s", connect_timeout_s, OptionRange::NotNegative()},
      {"heartbeat_s", heartbeat_s, {0, 60, true, false}},
      {"timeout_s", timeout_s, {heartbeat_s, OptionRange::kInf, true, false}},
  });
}

StatusOr<ClientSummary> RunClient(const ClientOptions& options,
                                  FrameSource& source) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  ClientRun run(options, source);
  return run.Run();
}

}  // namespace trimo
