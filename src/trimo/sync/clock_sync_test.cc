#include "trimo/sync/clock_sync.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "trimo/sim/error_model.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/simulated_exchange.h"
#include "trimo/util/quantile.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

TEST(SyncSample, SymmetricPathGivesTheExactOffset) {
  ClientClock clock{1'234'567'890, 0.0};
  NetworkParams net;
  net.delay_jitter_s = 0;
  net.stall_probability = 0;
  std::mt19937_64 rng(1);
  const SyncSample s =
      SimulateSyncExchange(clock, net, 5 * kNanosPerSecond, rng);
  EXPECT_EQ(s.OffsetNs(), 1'234'567'890);
  EXPECT_EQ(s.RoundTripNs(), 2 * SecondsToNanos(net.delay_s));
}

TEST(ClockSync, OptionsNameTheBadValue) {
  ClockSync::Options o;
  EXPECT_TRUE(o.Check().ok());
  o.jump_count = 0;
  EXPECT_EQ(o.Check().message(), "option jump_count is 0, not in [1, inf)");
  o = ClockSync::Options();
  o.max_drift = 0.5;
  EXPECT_EQ(o.Check().message(), "option max_drift is 0.5, not in [0, 0.1)");
}

TEST(ClockSync, BeatsTheLatestExchangeAndFindsTheDrift) {
  ClientClock clock{-2'500'000'000, 25e-6};
  NetworkParams net;  // 1.5 ms +- exponential 0.5 ms, stalls
  std::mt19937_64 rng(2);
  ClockSync ours;
  ThesisClockSync thesis;
  double ours_sum = 0, thesis_sum = 0, ours_worst = 0;
  int n = 0;
  for (int k = 0; k < 6000; ++k) {  // 10 Hz for 600 s
    const int64_t t1 = k * 100'000'000LL;
    const SyncSample s = SimulateSyncExchange(clock, net, t1, rng);
    ours.Add(s);
    thesis.Add(s);
    if (k < 100) continue;
    // A frame captured now, stamped by the client.
    const int64_t t_true = t1 + 50'000'000;
    const int64_t stamp = clock.ToClient(t_true);
    const double e_ours =
        std::abs(static_cast<double>(ours.ClientToServer(stamp) - t_true));
    const double e_thesis =
        std::abs(static_cast<double>(thesis.ClientToServer(stamp) - t_true));
    ours_sum += e_ours;
    thesis_sum += e_thesis;
    ours_worst = std::max(ours_worst, e_ours);
    ++n;
  }
  EXPECT_LT(ours_sum / n, 0.5 * thesis_sum / n);
  // Path asymmetry is at most the jitter; the filter keeps well under it.
  EXPECT_LT(ours_worst, 0.5e6);
  EXPECT_NEAR(ours.drift(), 25e-6, 1e-6);
  EXPECT_EQ(ours.jumps_detected(), 0);
  // The other way: a server instant on the client's clock, as the clock
  // truly reads then, within the same bound.
  const int64_t t_server = 600 * kNanosPerSecond;
  EXPECT_LT(std::abs(static_cast<double>(ours.ServerToClient(t_server) -
                                         clock.ToClient(t_server))),
            0.5e6);
  EXPECT_LE(
      std::abs(ours.ClientToServer(ours.ServerToClient(t_server)) - t_server),
      1);
}

TEST(ClockSync, NoticesAJumpAndReconverges) {
  ClientClock clock{100'000'000, -10e-6};
  NetworkParams net;
  net.stall_probability = 0;
  std::mt19937_64 rng(3);
  ClockSync sync;
  for (int k = 0; k < 3000; ++k) {
    if (k == 1500) clock.offset_ns += kNanosPerSecond;  // someone set the clock
    const int64_t t1 = k * 100'000'000LL;
    sync.Add(SimulateSyncExchange(clock, net, t1, rng));
  }
  EXPECT_EQ(sync.jumps_detected(), 1);
  const int64_t t_true = 3000 * 100'000'000LL;
  EXPECT_LT(std::abs(static_cast<double>(
                sync.ClientToServer(clock.ToClient(t_true)) - t_true)),
            1e6);
}

// Exchanges over a path whose delay each way is base + uniform(0, jitter),
// on the capture server's schedule: every 10 ms for 5 s, then every 50 ms.
struct UniformPath {
  ClientClock clock;
  double base_s = 50e-6;
  double jitter_s = 0.005;
  double extra_reply_s = 0;  // added to every other reply (a queued uplink)
  int64_t jump_at_ns = -1;   // the client clock steps by jump_ns then
  int64_t jump_ns = 0;
  // Until this time the client is busy (rendering depth frames on an
  // overloaded machine): a request waits up to busy_wait_s before the
  // client reads it, and a reply up to busy_reply_s before the server does.
  int64_t busy_until_ns = -1;
  double busy_wait_s = 0;
  double busy_reply_s = 0;
};

// Mapped-time errors (s) of frames captured every 33 ms, for those
// captured at least `settle_s` after the start.
std::vector<double> RunUniform(const UniformPath& p, double seconds,
                               double settle_s, ClockSync& sync, uint64_t seed,
                               std::vector<double>* bounds = nullptr) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, p.jitter_s);
  std::uniform_real_distribution<double> busy_wait(0, p.busy_wait_s);
  std::uniform_real_distribution<double> busy_reply(0, p.busy_reply_s);
  auto clock_at = [&](int64_t t) {
    ClientClock c = p.clock;
    if (p.jump_at_ns >= 0 && t >= p.jump_at_ns) c.offset_ns += p.jump_ns;
    return c;
  };
  std::vector<double> errors;
  int64_t next_sync = 0;
  int k = 0;
  for (int64_t t = 0; t < SecondsToNanos(seconds); t += 33'333'333) {
    while (next_sync <= t) {
      SyncSample s;
      s.t1_server_ns = next_sync;
      const bool busy = next_sync < p.busy_until_ns;
      const int64_t arrive =
          next_sync +
          SecondsToNanos(p.base_s + u(rng) + (busy ? busy_wait(rng) : 0.0));
      s.t2_client_ns = clock_at(arrive).ToClient(arrive);
      const int64_t reply = arrive + 50'000;
      s.t3_client_ns = clock_at(arrive).ToClient(reply);
      s.t4_server_ns =
          reply +
          SecondsToNanos(p.base_s + u(rng) + (k++ % 2 ? p.extra_reply_s : 0.0) +
                         (busy ? busy_reply(rng) : 0.0));
      sync.Add(s);
      next_sync += next_sync < 5'000'000'000 ? 10'000'000 : 50'000'000;
    }
    if (NanosToSeconds(t) < settle_s) continue;
    errors.push_back(
        NanosToSeconds(sync.ClientToServer(clock_at(t).ToClient(t)) - t));
    if (bounds) bounds->push_back(NanosToSeconds(sync.ErrorBoundNs()));
  }
  return errors;
}

double AbsQuantile(std::vector<double> e, double q) {
  for (double& x : e) x = std::abs(x);
  std::sort(e.begin(), e.end());
  return LowerQuantileOfSorted(e, q);
}

TEST(ClockSync, SymmetricJitterOfFiveMillisecondsMapsWithinTwoTenthsOfOne) {
  // Uniform 0-5 ms each way: the fastest of n messages is late by about
  // 5 ms / n, so after 2 s (about 200 exchanges) the middle of the room is
  // within a few tens of microseconds; 0.2 ms is the target.
  UniformPath p;
  p.clock = {-9'876'543'210, 95e-6};
  ClockSync sync;
  const std::vector<double> e = RunUniform(p, 60, 2, sync, 11);
  EXPECT_LT(AbsQuantile(e, 0.99), 0.2e-3);
  EXPECT_NEAR(sync.drift(), 95e-6, 2e-6);
  EXPECT_EQ(sync.jumps_detected(), 0);
  // The bound it reports holds.
  EXPECT_GT(NanosToSeconds(sync.ErrorBoundNs()), std::abs(e.back()));
}

TEST(ClockSync, RepliesQueuedBehindFramesDoNotBiasIt) {
  // Every other reply waits 20 ms behind other traffic, which puts the
  // middle of those exchanges 10 ms off; only the fastest message each way
  // counts, so trimo's estimate does not move.
  UniformPath p;
  p.clock = {3'000'000'000, -40e-6};
  p.jitter_s = 0.0005;
  p.extra_reply_s = 0.020;
  ClockSync sync;
  EXPECT_LT(AbsQuantile(RunUniform(p, 30, 2, sync, 12), 0.99), 0.05e-3);
}

TEST(ClockSync, NoticesASmallJump) {
  // A 5 ms step is far outside the room (tens of microseconds) long
  // before it would be outside a round trip.
  UniformPath p;
  p.clock = {0, 10e-6};
  p.jitter_s = 0.001;
  p.jump_at_ns = 20'000'000'000;
  p.jump_ns = 5'000'000;
  ClockSync sync;
  const std::vector<double> e = RunUniform(p, 30, 25, sync, 13);
  EXPECT_EQ(sync.jumps_detected(), 1);
  EXPECT_LT(AbsQuantile(e, 1.0), 0.5e-3);
}

TEST(ClockSync, AClientBusyForTheFirstSecondsLeavesItsBoundTrue) {
  // For 15 s the client reads each request up to 30 ms late and its
  // replies wait up to 3 ms (four clients rendering depth on two cores),
  // then the machine is quiet. The busy half's room is lopsided; its
  // middle is milliseconds off, and a drift through it would carry that
  // across the window. The truth stays inside every exchange's bounds, so
  // an estimate that keeps to them errs no more than the bound it reports.
  UniformPath p;
  p.clock = {1'000'000'000, 100e-6};
  p.jitter_s = 0.0005;
  p.busy_until_ns = 15'000'000'000;
  p.busy_wait_s = 0.030;
  p.busy_reply_s = 0.003;
  ClockSync sync;
  std::vector<double> bounds;
  const std::vector<double> e = RunUniform(p, 40, 1, sync, 14, &bounds);
  int outside = 0;
  double worst = 0;
  for (size_t i = 0; i < e.size(); ++i) {
    // The mapping rounds to whole nanoseconds.
    if (std::abs(e[i]) > bounds[i] + 2e-9) ++outside;
    worst = std::max(worst, std::abs(e[i]));
  }
  EXPECT_EQ(outside, 0);
  // 3 ms of uplink jitter, the fastest of hundreds of replies: well under
  // the 2 ms the server asks of a clock before it fuses.
  EXPECT_LT(AbsQuantile(e, 0.99), 0.2e-3) << "worst " << worst;
  EXPECT_EQ(sync.jumps_detected(), 0);
}

}  // namespace
}  // namespace trimo
