// Clock sync over real TCP: the capture server and simulated clients (their
// clocks up to +-10 s off and drifting up to about +-100 ppm) talk through a
// proxy on loopback that delays every chunk, each direction on its own, by
// a uniform 0..J ms; the server's mapped frame time stamps against the
// clients' true clocks.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <random>

#include "trimo/client/sources.h"
#include "trimo/eval/clock_error_row.h"
#include "trimo/eval/delay_proxy.h"
#include "trimo/eval/evals.h"
#include "trimo/eval/sim_client_threads.h"
#include "trimo/server/capture_server.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using boost::asio::ip::tcp;

// Seconds from the handshake until the mapped error stays under `limit`.
double ConvergeTime(const ClientReport& r, double limit) {
  double t = 0;
  for (size_t i = 0; i < r.sync_errors_s.size(); ++i) {
    if (std::abs(r.sync_errors_s[i]) >= limit) {
      t = i + 1 < r.sync_error_times_s.size() ? r.sync_error_times_s[i + 1]
                                              : r.sync_error_times_s[i];
    }
  }
  if (t == 0 && !r.sync_error_times_s.empty()) t = r.sync_error_times_s[0];
  return t;
}

}  // namespace

Status AddLoopbackSyncRows(const EvalOptions& options, EvalTable& table) {
  // Over TCP each run takes its length in real time: 12 s by default, at
  // most a minute.
  const double seconds =
      options.seconds > 0 ? std::min(options.seconds, 60.0) : 12.0;
  int run = 0;
  for (double jitter_ms : {0.0, 1.0, 5.0}) {
    if (options.progress) options.progress(0.1 + 0.3 * run++);
    boost::asio::io_context io;
    const CaptureServerOptions so = LoopbackServerOptions("sync-eval");
    CaptureServer server(io, so);
    TRIMO_RETURN_IF_ERROR(server.Start());
    DelayProxy proxy(io, server.port(), jitter_ms / 1000, options.seed);
    std::vector<SimSourceOptions> sources;
    for (int i = 0; i < 4; ++i) {
      SimSourceOptions so_sim;
      so_sim.rig = "thesis4";
      so_sim.sensor_index = i;
      so_sim.seed = options.seed + 17;
      so_sim.seconds = seconds;
      so_sim.clock_max_offset_s = 10;
      so_sim.clock_drift_sigma_ppm = 50;  // most within +-100 ppm
      sources.push_back(so_sim);
    }
    SimClientThreads clients(proxy.port(), so.token, std::move(sources));
    std::map<uint64_t, ClientReport> reports;
    boost::asio::steady_timer done(io);
    std::function<void()> check = [&]() {
      // Once every client has come and gone.
      const auto r = server.Reports();
      int finished = 0;
      for (const auto& [k, c] : r) finished += c.connected ? 0 : 1;
      if (finished >= 4) {
        reports = r;
        server.Stop();
        proxy.Stop();
        boost::asio::post(io, [&]() { io.stop(); });
        return;
      }
      done.expires_after(std::chrono::milliseconds(100));
      done.async_wait([&](boost::system::error_code ec) {
        if (!ec) check();
      });
    };
    check();
    // A client that never ends must not hang the evaluation.
    boost::asio::steady_timer watchdog(io);
    watchdog.expires_after(
        std::chrono::milliseconds(static_cast<int64_t>((seconds + 30) * 1000)));
    watchdog.async_wait([&](boost::system::error_code ec) {
      if (ec) return;
      server.Stop();
      proxy.Stop();
      boost::asio::post(io, [&]() { io.stop(); });
    });
    io.run();
    TRIMO_RETURN_IF_ERROR(clients.Join());
    std::vector<double> e;
    std::vector<double> steady;  // frames 2 s or more after the handshake
    double converge = 0;
    for (const auto& [k, r] : reports) {
      for (size_t i = 0; i < r.sync_errors_s.size(); ++i) {
        if (r.sync_error_times_s[i] >= 2.0)
          steady.push_back(std::abs(r.sync_errors_s[i]));
      }
      for (double x : r.sync_errors_s) e.push_back(std::abs(x));
      converge = std::max(converge, ConvergeTime(r, 0.001));
    }
    if (e.empty()) return InternalError("no frames reached the server");
    nlohmann::json row = {
        {"network", fmt::format("loopback proxy 0-{:.0f} ms", jitter_ms)},
        {"method", "trimo over TCP"}};
    row.update(ClockErrorFields(std::move(e), std::move(steady)));
    row["converge_s"] = converge;
    table.rows.push_back(row);
  }
  return Status::Ok();
}

}  // namespace trimo
