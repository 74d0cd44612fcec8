// The inverse kinematics of one frame, as the server runs it per person
// and fused frame: the circular walk's joint centres with 3 cm of noise,
// each frame solved from the previous one; and a frame solved from
// nothing (a person's first frame, or the first after a gap).

#include <benchmark/benchmark.h>

#include <random>

#include "trimo/kinematics/inverse_kinematics.h"
#include "trimo/sim/body_model.h"

namespace trimo {
namespace {

std::vector<SkeletonSample> NoisyWalk(int frames) {
  const auto motion = MakeParametricMotion("walk_arm_swing");
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.03);
  std::vector<SkeletonSample> out;
  for (int i = 0; i < frames; ++i) {
    const JointPositions pose = motion->PoseAt(i / 30.0);
    SkeletonSample s{};
    for (int j = 0; j < kJointCount; ++j) {
      s[j].valid = true;
      s[j].position =
          pose[j] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      s[j].sigma_m = 0.03;
    }
    out.push_back(s);
  }
  return out;
}

void SolveWarmStarted(benchmark::State& state) {
  const std::vector<SkeletonSample> frames = NoisyWalk(300);
  const auto body = ScaleBody(frames);
  InverseKinematics ik(*body, InverseKinematicsOptions{});
  size_t i = 0;
  int iterations = 0, solves = 0;
  for (auto _ : state) {
    const auto solved = ik.Solve(frames[i]);
    iterations += solved->iterations;
    ++solves;
    i = (i + 1) % frames.size();
    // The walk loops: a jump back to its first frame is a new start.
    if (i == 0) ik.Reset();
  }
  state.counters["iterations"] = static_cast<double>(iterations) / solves;
}
BENCHMARK(SolveWarmStarted)->Unit(benchmark::kMicrosecond);

void SolveFromNothing(benchmark::State& state) {
  const std::vector<SkeletonSample> frames = NoisyWalk(300);
  const auto body = ScaleBody(frames);
  InverseKinematics ik(*body, InverseKinematicsOptions{});
  size_t i = 0;
  for (auto _ : state) {
    ik.Reset();
    benchmark::DoNotOptimize(ik.Solve(frames[i]));
    i = (i + 7) % frames.size();
  }
}
BENCHMARK(SolveFromNothing)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace trimo

BENCHMARK_MAIN();
