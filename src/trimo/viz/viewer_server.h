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
// Runs on the capture server's io_context thread.
class ViewerServer {
 public:
  ViewerServer(boost::asio::io_context& io, CaptureServer& server,
               std::filesystem::path web_dir = {}, double rate_hz = 15);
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
  std::filesystem::path web_dir_;
  double rate_hz_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer timer_;
  uint16_t port_ = 0;
  bool stopped_ = false;
  wire::FusedFrame latest_;
  std::set<std::shared_ptr<ViewerSession>> sessions_;
};

}  // namespace trimo
