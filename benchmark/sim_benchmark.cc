// Simulator speed: how much faster than real time a session simulates, and
// what one rendered depth frame costs. Targets (docs/simulator.md): 4
// sensors x 1 person at 100x real time or more; a depth frame in 5 ms or
// less on one core. And what looking for the wand in one depth frame
// costs a client, trimo's detector against the thesis's.

#include <benchmark/benchmark.h>

#include "trimo/calib/wand_detect.h"
#include "trimo/sim/depth_render.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/util/data_dir.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

Scene WalkScene() {
  Scenario s;
  s.people = {PersonScenario{(DataDir() / "mocap/cmu/35_01.amc").string()}};
  WandSpec wand;
  wand.waved = true;
  s.wand = wand;
  auto scene = BuildScene(s);
  if (!scene.ok()) throw std::runtime_error(scene.status().ToString());
  return *scene;
}

void BM_SimulateSkeletons(benchmark::State& state) {
  const Scene scene = WalkScene();
  const Rig rig = *MakeRigPreset(state.range(0) == 4 ? "thesis4" : "ring8");
  const double seconds = 10;
  for (auto _ : state) {
    std::vector<SimulatedBodyFrame> frames;
    for (const VirtualSensor& s : rig.sensors) {
      SensorSimulator sim(s, SimulationParams(), 1);
      sim.RunUntil(scene, SecondsToNanos(seconds), &frames);
    }
    benchmark::DoNotOptimize(frames.data());
  }
  // Session seconds simulated per wall second.
  state.counters["x_realtime"] =
      benchmark::Counter(seconds * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateSkeletons)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_RenderDepthFrame(benchmark::State& state) {
  const Scene scene = WalkScene();
  const Rig rig = *MakeRigPreset("thesis4");
  RoomSpec room = RoomSpec::WithClutter();
  room.people = state.range(0) != 0;
  DepthRenderer renderer(rig.sensors[0], room, DepthNoiseParams());
  std::mt19937_64 rng(1);
  double t = 0;
  for (auto _ : state) {
    DepthImage img = renderer.Render(scene, t, rng);
    benchmark::DoNotOptimize(img.depth_mm.data());
    t += 1.0 / 30;
  }
}
BENCHMARK(BM_RenderDepthFrame)
    ->ArgName("people")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

// The ray casting alone, without the noise model.
void BM_RenderCleanDepth(benchmark::State& state) {
  const Scene scene = WalkScene();
  const Rig rig = *MakeRigPreset("thesis4");
  RoomSpec room = RoomSpec::WithClutter();
  DepthRenderer renderer(rig.sensors[0], room, DepthNoiseParams());
  double t = 0;
  for (auto _ : state) {
    auto img = renderer.RenderClean(scene, t);
    benchmark::DoNotOptimize(img.data());
    t += 1.0 / 30;
  }
}
BENCHMARK(BM_RenderCleanDepth)->Unit(benchmark::kMillisecond);

// One depth frame of the calibration session (clutter, the walker, the
// wand waved through the room) searched for the wand. method 0: trimo's
// (background model, components, sphere fit); 1: the thesis's (algorithm
// 6 and the field-of-view model).
void BM_DetectWand(benchmark::State& state) {
  const Scene scene = WalkScene();
  const Rig rig = *MakeRigPreset("thesis4");
  const VirtualSensor& sensor = rig.sensors[0];
  DepthRenderer renderer(sensor, RoomSpec::WithClutter(), DepthNoiseParams());
  std::mt19937_64 rng(1);
  WandDetector detector(sensor.camera, WandGeometry());
  Scene empty;
  for (int i = 0; i < 10; ++i) {
    const DepthImage bg = renderer.Render(empty, 0.1 * i, rng);
    detector.AddBackground({bg.width, bg.height, bg.depth_mm});
  }
  std::vector<DepthImage> frames;
  frames.reserve(30);
  for (int i = 0; i < 30; ++i)
    frames.push_back(renderer.Render(scene, 2.0 + 0.2 * i, rng));
  size_t k = 0;
  int found = 0;
  for (auto _ : state) {
    const DepthImage& img = frames[k++ % frames.size()];
    const DepthMapView view{img.width, img.height, img.depth_mm};
    const WandDetection d =
        state.range(0) == 0 ? detector.Detect(view) : DetectWandThesis(view);
    found += d.found;
    benchmark::DoNotOptimize(d.tip_in_sensor.data());
  }
  state.counters["found"] =
      static_cast<double>(found) / static_cast<double>(state.iterations());
  state.SetLabel(state.range(0) == 0 ? "trimo" : "thesis");
}
BENCHMARK(BM_DetectWand)
    ->ArgName("method")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace trimo

BENCHMARK_MAIN();
