#include "trimo/viz/viewer_server.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

// Boost 1.74's Beast (through Asio) needs <utility> first, as connection.h.
#include <utility>
// clang-format off
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
// clang-format on
#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "trimo/kinematics/body_model.h"
#include "trimo/net/http_admission.h"
#include "trimo/protocol/convert.h"
#include "trimo/util/data_dir.h"
#include "trimo/util/option_check.h"
#include "trimo/util/time.h"

namespace trimo {

namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace websocket = boost::beast::websocket;

// One browser connection: an HTTP request, then either a file and close,
// or an upgrade to the WebSocket that carries the updates.
class ViewerSession : public std::enable_shared_from_this<ViewerSession> {
 public:
  ViewerSession(ViewerServer& owner, boost::asio::ip::tcp::socket socket)
      : owner_(owner), stream_(std::move(socket)) {
    ++owner_.connections_;
  }
  ~ViewerSession() { --owner_.connections_; }
  ViewerSession(const ViewerSession&) = delete;
  ViewerSession& operator=(const ViewerSession&) = delete;

  void Start() {
    parser_.header_limit(
        static_cast<uint32_t>(owner_.options_.max_request_bytes));
    parser_.body_limit(owner_.options_.max_request_bytes);
    ReadRequest();
  }

  // Queues an update; a viewer more than two behind loses the oldest.
  void Send(std::shared_ptr<const std::string> message) {
    if (!ws_ || closed_) return;
    queue_.push_back(std::move(message));
    while (queue_.size() > 2) queue_.pop_front();
    Write();
  }

  void Close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    if (ws_) {
      ws_->next_layer().socket().shutdown(
          boost::asio::ip::tcp::socket::shutdown_both, ec);
      ws_->next_layer().socket().close(ec);
    } else {
      stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both,
                                ec);
      stream_.socket().close(ec);
    }
  }

 private:
  void ReadRequest() {
    auto self = shared_from_this();
    stream_.expires_after(std::chrono::seconds(10));
    http::async_read(stream_, buffer_, parser_,
                     [this, self](beast::error_code ec, size_t) {
                       if (ec) return Finish();
                       request_ = parser_.release();
                       OnRequest();
                     });
  }

  void OnRequest() {
    HttpRequestFacts facts;
    facts.target = std::string(request_.target());
    facts.host = std::string(request_[http::field::host]);
    facts.origin = std::string(request_[http::field::origin]);
    facts.websocket_upgrade = websocket::is_upgrade(request_);
    const std::string target = SplitRequestTarget(facts.target).path;
    if (const std::string why =
            HttpRefusal(facts, {owner_.loopback_, owner_.options_.token});
        !why.empty()) {
      Respond(http::status::forbidden, "text/plain", why + "\n");
      return;
    }
    if (websocket::is_upgrade(request_) && target == "/ws") {
      stream_.expires_never();
      ws_ = std::make_unique<websocket::stream<beast::tcp_stream>>(
          std::move(stream_));
      ws_->read_message_max(owner_.options_.max_ws_message_bytes);
      websocket::stream_base::timeout timeouts{};
      timeouts.handshake_timeout = std::chrono::seconds(10);
      timeouts.idle_timeout = std::chrono::milliseconds(
          static_cast<int64_t>(owner_.options_.ws_idle_timeout_s * 1000));
      timeouts.keep_alive_pings = true;
      ws_->set_option(timeouts);
      auto self = shared_from_this();
      ws_->async_accept(request_, [this, self](beast::error_code ec) {
        if (ec) return Finish();
        owner_.sessions_.insert(self);
        // The current state at once, then every tick.
        Send(std::make_shared<const std::string>(owner_.StateJson()));
        ReadWs();
      });
      return;
    }
    if (target == "/state.json") {
      Respond(http::status::ok, "application/json", owner_.StateJson());
    } else {
      static const std::map<std::string, std::pair<std::string, std::string>>
          kFiles = {
              {"/", {"index.html", "text/html; charset=utf-8"}},
              {"/index.html", {"index.html", "text/html; charset=utf-8"}},
              {"/viewer.js", {"viewer.js", "text/javascript"}},
              {"/three.module.js",
               {"node_modules/three/build/three.module.js", "text/javascript"}},
              {"/three.core.js",
               {"node_modules/three/build/three.core.js", "text/javascript"}},
              {"/OrbitControls.js",
               {"node_modules/three/examples/jsm/controls/OrbitControls.js",
                "text/javascript"}},
          };
      auto it = kFiles.find(target);
      std::string body;
      bool found = false;
      if (it != kFiles.end()) {
        std::ifstream in(owner_.options_.web_dir / it->second.first,
                         std::ios::binary);
        if (in) {
          std::ostringstream s;
          s << in.rdbuf();
          body = s.str();
          found = true;
        }
      }
      if (found) {
        Respond(http::status::ok, it->second.second, std::move(body));
      } else {
        Respond(http::status::not_found, "text/plain",
                it == kFiles.end()
                    ? "not found\n"
                    : fmt::format("{} is missing from {}: run "
                                  "scripts/install-deps.sh\n",
                                  it->second.first,
                                  owner_.options_.web_dir.string()));
      }
    }
  }

  void Respond(http::status status, const std::string& content_type,
               std::string body) {
    http::response<http::string_body> res;
    res.version(request_.version());
    res.keep_alive(false);
    res.set(http::field::server, "trimo");
    res.set(http::field::cache_control, "no-store");
    res.result(status);
    res.set(http::field::content_type, content_type);
    res.body() = std::move(body);
    res.prepare_payload();
    auto self = shared_from_this();
    auto shared_res =
        std::make_shared<http::response<http::string_body>>(std::move(res));
    http::async_write(
        stream_, *shared_res,
        [this, self, shared_res](beast::error_code, size_t) { Finish(); });
  }

  void ReadWs() {
    auto self = shared_from_this();
    ws_->async_read(ws_buffer_, [this, self](beast::error_code ec, size_t) {
      if (ec) return Finish();
      ws_buffer_.consume(ws_buffer_.size());  // the page sends nothing we use
      ReadWs();
    });
  }

  void Write() {
    if (writing_ || queue_.empty() || closed_) return;
    writing_ = true;
    auto self = shared_from_this();
    auto message = queue_.front();
    queue_.pop_front();
    ws_->text(true);
    ws_->async_write(boost::asio::buffer(*message),
                     [this, self, message](beast::error_code ec, size_t) {
                       writing_ = false;
                       if (ec) return Finish();
                       Write();
                     });
  }

  void Finish() {
    Close();
    owner_.sessions_.erase(shared_from_this());
  }

  ViewerServer& owner_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request_parser<http::string_body> parser_;
  http::request<http::string_body> request_;
  std::unique_ptr<websocket::stream<beast::tcp_stream>> ws_;
  beast::flat_buffer ws_buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  bool writing_ = false;
  bool closed_ = false;
};

ViewerServer::ViewerServer(boost::asio::io_context& io, CaptureServer& server,
                           ViewerOptions options)
    : io_(io),
      server_(server),
      options_(std::move(options)),
      acceptor_(io),
      timer_(io) {
  if (options_.web_dir.empty()) options_.web_dir = WebDir();
  server_.OnFused([this](const wire::FusedFrame& f) { latest_ = f; });
}

ViewerServer::~ViewerServer() {
  // Stop only closes sockets and cancels timers; one that fails to close
  // while the viewer goes away leaves nothing to act on.
  try {
    Stop();
  } catch (...) {
  }
}

Status ViewerOptions::Check() const {
  return CheckOptions({
      {"rate_hz", rate_hz, {0, 120, true, false}},
      {"max_connections", static_cast<double>(max_connections),
       OptionRange::AtLeast(1)},
      {"max_request_bytes", static_cast<double>(max_request_bytes),
       OptionRange::AtLeast(256)},
      {"max_ws_message_bytes", static_cast<double>(max_ws_message_bytes),
       OptionRange::AtLeast(16)},
      {"ws_idle_timeout_s", ws_idle_timeout_s, OptionRange::Positive()},
  });
}

Status ViewerServer::Start(const std::string& address, uint16_t port) {
  TRIMO_RETURN_IF_ERROR(options_.Check());
  boost::system::error_code ec;
  const auto addr = boost::asio::ip::make_address(address, ec);
  if (ec) return InvalidArgumentError("bad viewer address '" + address + "'");
  const boost::asio::ip::tcp::endpoint endpoint(addr, port);
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec)
    acceptor_.set_option(boost::asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec)
    acceptor_.listen(boost::asio::socket_base::max_listen_connections, ec);
  if (ec)
    return UnavailableError(
        fmt::format("cannot listen on {}:{}: {}", address, port, ec.message()));
  port_ = acceptor_.local_endpoint().port();
  loopback_ = addr.is_loopback();
  if (!std::filesystem::exists(options_.web_dir /
                               "node_modules/three/build/three.module.js"))
    spdlog::warn(
        "viewer: three.js is not installed in {} (run "
        "scripts/install-deps.sh); the page will not draw",
        options_.web_dir.string());
  Accept();
  Tick();
  return Status::Ok();
}

void ViewerServer::Stop() {
  if (stopped_) return;
  stopped_ = true;
  boost::system::error_code ec;
  acceptor_.close(ec);
  timer_.cancel();
  auto sessions = sessions_;
  for (const auto& s : sessions) s->Close();
  sessions_.clear();
}

void ViewerServer::Accept() {
  acceptor_.async_accept([this](boost::system::error_code ec,
                                boost::asio::ip::tcp::socket socket) {
    if (stopped_ || ec == boost::asio::error::operation_aborted) return;
    if (ec) {
      // Out of descriptors: tried again shortly rather than never.
      spdlog::warn("viewer: cannot accept: {}", ec.message());
      auto retry = std::make_shared<boost::asio::steady_timer>(
          io_, std::chrono::milliseconds(200));
      retry->async_wait([this, retry](boost::system::error_code wait_ec) {
        if (!wait_ec && !stopped_) Accept();
      });
      return;
    }
    if (connections_ >= options_.max_connections) {
      // Closed at once: the viewer holds nothing for it.
      boost::system::error_code ignored;
      socket.close(ignored);
    } else {
      std::make_shared<ViewerSession>(*this, std::move(socket))->Start();
    }
    Accept();
  });
}

void ViewerServer::Tick() {
  timer_.expires_after(
      std::chrono::nanoseconds(SecondsToNanos(1.0 / options_.rate_hz)));
  timer_.async_wait([this](boost::system::error_code ec) {
    if (ec || stopped_) return;
    if (!sessions_.empty()) {
      auto message = std::make_shared<const std::string>(StateJson());
      auto sessions = sessions_;
      for (const auto& s : sessions) s->Send(message);
    }
    Tick();
  });
}

std::string ViewerServer::StateJson() const {
  using nlohmann::json;
  json j;
  j["type"] = "state";
  j["t_s"] = NanosToSeconds(latest_.t_server_ns() - server_.session_start_ns());
  j["people"] = json::array();
  for (const wire::FusedPersonMsg& p : latest_.people()) {
    json jp = {{"id", p.person_id()},
               {"sensors", p.sensors()},
               {"side_confidence", p.side_confidence()},
               {"side_switches", p.side_switches()},
               {"joints", json::array()}};
    for (const wire::FusedJointMsg& jm : p.joints()) {
      if (!jm.valid()) {
        jp["joints"].push_back(nullptr);
        continue;
      }
      jp["joints"].push_back({jm.position().x(), jm.position().y(),
                              jm.position().z(), jm.sigma_m(), jm.views()});
    }
    // Joint angles by name, once the person's body is scaled.
    if (p.coordinates_size() == kCoordinateCount) {
      json angles = json::object();
      for (int c = 0; c < kCoordinateCount; ++c)
        angles[std::string(CoordinateName(CoordinateAt(c)))] = p.coordinates(c);
      jp["angles"] = std::move(angles);
    }
    j["people"].push_back(std::move(jp));
  }
  const auto poses = server_.Poses();
  const auto cameras = server_.Cameras();
  const auto& calibration = server_.calibration();
  const auto progress = server_.CalibrationProgress();
  j["sensors"] = json::array();
  for (const auto& [key, r] : server_.Reports()) {
    if (!r.connected) continue;
    json js = {{"id", r.sensor_id},
               {"name", r.name},
               {"pose_source", r.pose_source},
               {"clock_offset_ms", r.clock_offset_s * 1000},
               {"sync_bound_ms", r.sync_bound_s * 1000},
               {"frame_rate_hz", r.frame_rate_hz},
               {"frames", r.body_frames},
               {"dropped", r.dropped_frames}};
    auto pose = poses.find(r.sensor_id);
    if (pose != poses.end()) {
      const Rigid3& p = pose->second;
      js["position"] = {p.translation.x(), p.translation.y(),
                        p.translation.z()};
      js["rotation_wxyz"] = {p.rotation.w(), p.rotation.x(), p.rotation.y(),
                             p.rotation.z()};
    }
    auto cam = cameras.find(r.sensor_id);
    if (cam != cameras.end()) {
      js["fov_deg"] = {cam->second.HorizontalFovRad() * 180 / M_PI,
                       cam->second.VerticalFovRad() * 180 / M_PI};
    }
    if (calibration) {
      if (const SensorCalibration* sc = calibration->Find(r.sensor_id))
        js["residual_mm"] = sc->residual_rms_m * 1000;
    }
    auto pr = progress.find(r.sensor_id);
    if (pr != progress.end()) {
      js["wand_positions"] = pr->second.wand_positions;
      js["wand_coverage"] = pr->second.view_coverage;
    }
    j["sensors"].push_back(std::move(js));
  }
  j["raw"] = json::array();
  for (const FusionPipeline::RawBody& b : server_.RawBodies()) {
    json joints = json::array();
    for (const auto& p : b.joints) {
      if (p) {
        joints.push_back({p->x(), p->y(), p->z()});
      } else {
        joints.push_back(nullptr);
      }
    }
    j["raw"].push_back(
        {{"sensor", b.sensor_id}, {"joints", std::move(joints)}});
  }
  j["calibrating"] = server_.calibrating();
  if (calibration) j["calibration_rms_mm"] = calibration->residual_rms_m * 1000;
  return j.dump();
}

}  // namespace trimo
