#pragma once

#include <random>

#include "trimo/sim/error_model.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/sync/clock_sync.h"

namespace trimo {

// One time-sync exchange between the server (whose clock is true time) and
// a simulated client with `clock`, over a network with `net`'s one-way
// delay, jitter and stalls, sent at server time `t1_ns`; the client
// replies 0.1 ms after receiving. For tests and evaluations.
inline SyncSample SimulateSyncExchange(const ClientClock& clock,
                                       const NetworkParams& net, int64_t t1_ns,
                                       std::mt19937_64& rng) {
  std::exponential_distribution<double> jitter(
      net.delay_jitter_s > 0 ? 1.0 / net.delay_jitter_s : 1e12);
  std::uniform_real_distribution<double> u(0, 1);
  auto one_way = [&]() {
    double d = net.delay_s + jitter(rng);
    if (u(rng) < net.stall_probability) d += net.stall_s;
    return static_cast<int64_t>(std::llround(d * 1e9));
  };
  SyncSample s;
  s.t1_server_ns = t1_ns;
  const int64_t arrive = t1_ns + one_way();
  s.t2_client_ns = clock.ToClient(arrive);
  const int64_t reply = arrive + 100'000;
  s.t3_client_ns = clock.ToClient(reply);
  s.t4_server_ns = reply + one_way();
  return s;
}

}  // namespace trimo
