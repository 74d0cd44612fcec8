// Cost of putting body frames on the wire and taking them off again: the
// per-message work every client and the server do at 30 Hz per sensor.

#include <benchmark/benchmark.h>

#include "trimo/protocol/convert.h"
#include "trimo/protocol/framing.h"

namespace trimo {
namespace {

BodyFrame MakeFrame(int bodies) {
  BodyFrame f;
  f.sensor_id = SensorId{1};
  f.bodies.resize(static_cast<size_t>(bodies));
  for (int b = 0; b < bodies; ++b) {
    f.bodies[static_cast<size_t>(b)].tracking_id = static_cast<uint64_t>(b);
    for (int j = 0; j < kJointCount; ++j) {
      f.bodies[static_cast<size_t>(b)].joints[j] = {
          Eigen::Vector3d(0.1 * j, 0.2, 2.0 + 0.01 * b),
          TrackingState::kTracked};
    }
  }
  return f;
}

void BM_EncodeBodyFrame(benchmark::State& state) {
  const BodyFrame frame = MakeFrame(static_cast<int>(state.range(0)));
  wire::Envelope m;
  std::string out;
  for (auto _ : state) {
    ToWire(frame, m.mutable_body_frame());
    out.clear();
    benchmark::DoNotOptimize(EncodeFrame(m, &out));
  }
  state.SetBytesProcessed(state.iterations() *
                          static_cast<int64_t>(out.size()));
}
BENCHMARK(BM_EncodeBodyFrame)->Arg(1)->Arg(6);

void BM_DecodeBodyFrame(benchmark::State& state) {
  wire::Envelope m;
  ToWire(MakeFrame(static_cast<int>(state.range(0))), m.mutable_body_frame());
  std::string bytes;
  (void)EncodeFrame(m, &bytes);
  FrameDecoder decoder;
  wire::Envelope out;
  for (auto _ : state) {
    decoder.Feed(bytes);
    auto next = decoder.Next(&out);
    benchmark::DoNotOptimize(next);
    auto frame = FromWire(out.body_frame());
    benchmark::DoNotOptimize(frame);
  }
  state.SetBytesProcessed(state.iterations() *
                          static_cast<int64_t>(bytes.size()));
}
BENCHMARK(BM_DecodeBodyFrame)->Arg(1)->Arg(6);

}  // namespace
}  // namespace trimo

BENCHMARK_MAIN();
