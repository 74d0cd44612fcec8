// Thesis Table 4.5 (clock error): how well each client's clock is mapped
// to the server's, the thesis's way (latest exchange) and trimo's.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "trimo/eval/clock_error_row.h"
#include "trimo/eval/evals.h"
#include "trimo/server/capture_server.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/simulated_exchange.h"
#include "trimo/sync/clock_sync.h"
#include "trimo/util/time.h"

namespace trimo {

// Rows of the same table measured over TCP on loopback
// (sync_loopback_eval.cc).
Status AddLoopbackSyncRows(const EvalOptions& options, EvalTable& table);

StatusOr<EvalTable> EvalSync(const EvalOptions& options) {
  const double seconds =
      options.seconds > 0 ? options.seconds : 600;  // thesis: 600 s
  const int clients = 4;
  // Exchanges come as often as the capture server sends them: faster for a
  // while after connecting (and after a clock jump).
  const CaptureServerOptions server;
  EvalTable t;
  t.name = "sync";
  t.title = fmt::format(
      "Table 4.5: clock error of frame time stamps mapped to server time, {} "
      "clients x {:.0f} s at 30 Hz, one exchange every {:.0f} ms ({:.0f} ms "
      "for {:.0f} s after connecting or a clock jump); share of frames per "
      "error range",
      clients, seconds, 1000 * server.sync_interval_s,
      1000 * server.sync_burst_interval_s, server.sync_burst_s);
  t.columns = {{"network", "network"}, {"method", "method"}};
  for (const EvalColumn& c : ClockErrorColumns()) t.columns.push_back(c);
  t.columns.push_back({"converge_s", "converge s", 1, 1});
  t.columns.push_back({"converge_after_jump_s", "after jump s", 1, 1});
  struct Net {
    const char* name;
    NetworkParams params;
    double max_offset_s = 3;
    double drift_sigma = 20e-6;
    double jump_s = 0;  // the client clock steps by this at half time
  };
  NetworkParams lan;
  NetworkParams busy;
  busy.delay_s = 0.003;
  busy.delay_jitter_s = 0.004;
  busy.stall_probability = 0.02;
  busy.stall_s = 0.15;
  // Symmetric jitter 0-5 ms (no base delay, no stalls), clocks up to
  // +-10 s off and about +-100 ppm, and a 250 ms step of the client clock
  // half way.
  NetworkParams symmetric;
  symmetric.delay_s = 0;
  symmetric.delay_jitter_s = 0.0025;  // mean of uniform 0-5 ms
  symmetric.stall_probability = 0;
  const Net nets[] = {
      {"lan (default)", lan},
      {"busy", busy},
      {"jitter 0-5 ms, +-10 s, 100 ppm, jump", symmetric, 10, 50e-6, 0.25}};
  for (const Net& net : nets) {
    std::vector<double> err_thesis, err_ours;
    // Frames 2 s or more after connecting or after the clock jumped.
    std::vector<double> steady_thesis, steady_ours;
    double converge[2] = {0, 0}, rejump[2] = {0, 0};
    for (int c = 0; c < clients; ++c) {
      std::mt19937_64 rng(options.seed * 31 + static_cast<uint64_t>(c));
      std::uniform_real_distribution<double> off(-net.max_offset_s,
                                                 net.max_offset_s);
      std::normal_distribution<double> drift(0, net.drift_sigma);
      const ClientClock before{SecondsToNanos(off(rng)), drift(rng)};
      ClientClock after = before;
      after.offset_ns += SecondsToNanos(net.jump_s);
      const int64_t end = SecondsToNanos(seconds);
      const int64_t jump_at = net.jump_s != 0 ? end / 2 : end + 1;
      ClockSync ours;
      ThesisClockSync thesis;
      int64_t next_sync = 0;
      int64_t burst_from = 0;  // when the estimate (re)started
      double last_bad[2][2] = {{0, 0}, {0, 0}};  // method x (before, after)
      for (int64_t frame_t = 0; frame_t < end; frame_t += 33'333'333) {
        while (next_sync <= frame_t) {
          const ClientClock& clock = next_sync < jump_at ? before : after;
          const SyncSample s =
              SimulateSyncExchange(clock, net.params, next_sync, rng);
          const int jumps = ours.jumps_detected();
          ours.Add(s);
          thesis.Add(s);
          if (ours.jumps_detected() != jumps) burst_from = next_sync;
          next_sync += SecondsToNanos(
              SyncIntervalS(server, NanosToSeconds(next_sync - burst_from)));
        }
        const bool jumped = frame_t >= jump_at;
        const int64_t stamp = (jumped ? after : before).ToClient(frame_t);
        const double et =
            std::abs(NanosToSeconds(thesis.ClientToServer(stamp) - frame_t));
        const double eo =
            std::abs(NanosToSeconds(ours.ClientToServer(stamp) - frame_t));
        err_thesis.push_back(et);
        err_ours.push_back(eo);
        const double since =
            NanosToSeconds(jumped ? frame_t - jump_at : frame_t);
        if (since >= 2.0) {
          steady_thesis.push_back(et);
          steady_ours.push_back(eo);
        }
        if (et >= 0.001) last_bad[0][jumped] = since;
        if (eo >= 0.001) last_bad[1][jumped] = since;
      }
      for (int m = 0; m < 2; ++m) {
        converge[m] = std::max(converge[m], last_bad[m][0]);
        rejump[m] = std::max(rejump[m], last_bad[m][1]);
      }
    }
    int method = 0;
    for (auto [name, errs, steady] :
         {std::tuple<const char*, std::vector<double>*, std::vector<double>*>{
              "thesis (latest exchange)", &err_thesis, &steady_thesis},
          {"trimo (bounds + drift)", &err_ours, &steady_ours}}) {
      nlohmann::json row = {{"network", net.name}, {"method", name}};
      row.update(ClockErrorFields(*errs, *steady));
      row["converge_s"] = converge[method];
      if (net.jump_s != 0) row["converge_after_jump_s"] = rejump[method];
      ++method;
      t.rows.push_back(row);
    }
  }
  TRIMO_RETURN_IF_ERROR(AddLoopbackSyncRows(options, t));
  t.notes.push_back(
      "Thesis (real LAN, 4 clients, 72000 samples): 99.64 % of clock errors "
      "under 2 ms, all under "
      "4 ms. Network 'lan': 1.5 ms one way + exponential 0.5 ms, 0.2 % stalls "
      "of 80 ms; 'busy': 3 "
      "ms + exponential 4 ms, 2 % stalls of 150 ms. Client clocks: offsets "
      "within +-3 s, drift 20 "
      "ppm sigma. 'jitter 0-5 ms': no base delay, exponential jitter of 2.5 "
      "ms mean each way, clocks within +-10 s and 50 ppm sigma, the client "
      "clock stepped by 250 ms half way. 'loopback proxy': the real server "
      "and four client processes' code over TCP through a proxy that delays "
      "every chunk each way by uniform 0-J ms, clocks within +-10 s, 50 ppm "
      "sigma. converge s: from connecting until the error stays under 1 ms "
      "(over TCP: from the handshake, frames counted once the server uses "
      "the clock).");
  return t;
}

}  // namespace trimo
