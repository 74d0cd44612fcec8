#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <set>
#include <string>

#include "trimo/server/capture_server.h"
#include "trimo/util/status.h"

namespace trimo {

class ViewerSession;

struct ViewerOptions {
  std::filesystem::path web_dir;  // empty: WebDir()
  double rate_hz = 15;            // updates a second
  // If set, the page, /ws and /state.json want `?token=TOKEN` (the page
  // passes its own on to the WebSocket); the page's scripts are served
  // to anyone (they hold no data).
  std::string token;
  // Browsers and scripts at once (one more is refused at once), and what
  // one may send: the page sends nothing, a request is a few hundred
  // bytes.
  int max_connections = 64;
  size_t max_request_bytes = 8192;
  size_t max_ws_message_bytes = 4096;
  // A WebSocket that answers no ping for this long is closed.
  double ws_idle_timeout_s = 30;
  // OK, or an error naming the first option out of its range.
  Status Check() const;
};

// The live viewer: an HTTP server (Boost.Beast) that serves the web page
// of web/ (three.js from its npm package, so the page needs no internet)
// and streams the session over a WebSocket at /ws: fused skeletons with
// each joint's quality, every sensor's pose, field of view, clock offset,
// sync bound, frame rate and drops, and the calibration's progress and
// residuals; one JSON message per update, at most `rate_hz` a second. A
// browser that reads too slowly misses updates rather than holding up the
// server. GET /state.json gives the latest message (for scripts).
//
// Also the fused skeletons for other programs: any WebSocket client may
// connect to /ws (docs/protocol.md describes the messages).
//
// A WebSocket opened by a web page of another origin (its Origin header
// names another host than the request's Host) is refused, as is, on a
// loopback address, a request for a host name other than the machine's
// own (a page that re-binds its DNS name to 127.0.0.1 to read it).
//
// Runs on the capture server's io_context thread.
class ViewerServer {
 public:
  ViewerServer(boost::asio::io_context& io, CaptureServer& server,
               ViewerOptions options = {});
  ~ViewerServer();
  Status Start(const std::string& address, uint16_t port);
  void Stop();
  uint16_t port() const { return port_; }
  // The message the viewers get now.
  std::string StateJson() const;
  size_t viewers() const { return sessions_.size(); }

 private:
  friend class ViewerSession;
  void Accept();
  void Tick();

  boost::asio::io_context& io_;
  CaptureServer& server_;
  ViewerOptions options_;
  bool loopback_ = false;  // listening on a loopback address
  int connections_ = 0;    // sessions alive
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer timer_;
  uint16_t port_ = 0;
  bool stopped_ = false;
  wire::FusedFrame latest_;
  std::set<std::shared_ptr<ViewerSession>> sessions_;
};

}  // namespace trimo
