// The live pipeline's time alignment: the fused error with the sensors'
// own capture phases against the same sessions with every sensor
// captured at the same instants (triggered), over seeds and rigs.

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <filesystem>

#include "trimo/eval/evals.h"
#include "trimo/eval/parallel.h"
#include "trimo/eval/simulated_session.h"
#include "trimo/pipeline/fusion_pipeline.h"
#include "trimo/util/data_dir.h"

namespace trimo {
namespace {

struct Score {
  double sum = 0, fast_sum = 0;
  uint64_t n = 0, fast_n = 0;
  double Mae() const { return n ? sum / static_cast<double>(n) : 0; }
  double FastMae() const {
    return fast_n ? fast_sum / static_cast<double>(fast_n) : 0;
  }
};

bool IsFast(JointType j) {
  return j == JointType::kWristLeft || j == JointType::kWristRight ||
         j == JointType::kAnkleLeft || j == JointType::kAnkleRight;
}

// Every frame of the session, in the order the server receives them,
// through the pipeline; each fused instant's first person against the
// truth at that instant.
Score FuseSession(const SimulatedSession& s, FusionPipelineOptions options) {
  std::vector<const SimulatedBodyFrame*> arrivals;
  for (const auto& frames : s.frames)
    for (const SimulatedBodyFrame& f : frames) arrivals.push_back(&f);
  std::stable_sort(
      arrivals.begin(), arrivals.end(),
      [](const SimulatedBodyFrame* a, const SimulatedBodyFrame* b) {
        return a->t_arrival_ns < b->t_arrival_ns;
      });
  FusionPipeline pipeline(options);
  for (const VirtualSensor& v : s.rig.sensors)
    pipeline.SetSensor(v.id, v.world_from_sensor, v.camera);
  Score score;
  std::vector<FusedInstant> out;
  auto tally = [&]() {
    for (const FusedInstant& f : out) {
      if (f.people.empty()) continue;
      const JointPositions truth =
          s.scene.PoseInWorld(0, NanosToSeconds(f.t_ns));
      for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j) {
        const FusedJoint& fj = f.people.front().body.joints[j];
        if (!fj.valid) continue;
        const double e = (fj.position - truth[j]).norm();
        score.sum += e;
        ++score.n;
        if (IsFast(JointAt(static_cast<int>(j)))) {
          score.fast_sum += e;
          ++score.fast_n;
        }
      }
    }
    out.clear();
  };
  for (const SimulatedBodyFrame* f : arrivals) {
    pipeline.Push(f->frame, f->t_true_ns, &out);
    tally();
  }
  pipeline.Flush(&out);
  tally();
  return score;
}

struct Mode {
  const char* name;
  bool triggered;
  bool align;
  double lag_s;
};

}  // namespace

StatusOr<EvalTable> EvalAlignment(const EvalOptions& options) {
  const std::vector<std::string> rigs =
      options.rig.empty() ? std::vector<std::string>{"thesis4", "ring8"}
                          : std::vector<std::string>{options.rig};
  const std::string motion = options.motion.empty()
                                 ? (DataDir() / "mocap/cmu/35_01.amc").string()
                                 : options.motion;
  const int seeds = options.sets > 0 ? options.sets : 8;
  const double seconds = options.seconds > 0 ? options.seconds : 20;
  const std::vector<Mode> modes = {
      {"triggered, aligned (reference)", true, true, 0},
      {"own phases, aligned (live)", false, true, 0},
      {"own phases, 50 ms look-ahead", false, true, 0.05},
      {"own phases, as captured", false, false, 0},
      {"triggered, as captured", true, false, 0}};
  // Per rig, mode and seed.
  std::vector<Score> scores(rigs.size() * modes.size() *
                            static_cast<size_t>(seeds));
  std::vector<Status> problems(rigs.size() * static_cast<size_t>(seeds) * 2,
                               Status::Ok());
  const size_t jobs = rigs.size() * static_cast<size_t>(seeds) * 2;
  std::atomic<size_t> done{0};
  ParallelFor(jobs, [&](size_t job) {
    const size_t r = job / (static_cast<size_t>(seeds) * 2);
    const size_t seed = (job / 2) % static_cast<size_t>(seeds);
    const bool triggered = job % 2 == 1;
    auto base = BaseScenario(options);
    if (!base.ok()) {
      problems[job] = base.status();
      return;
    }
    Scenario scenario = *base;
    scenario.rig = rigs[r];
    scenario.seed = options.seed + seed;
    scenario.seconds = seconds;
    scenario.people = {PersonScenario{motion}};
    scenario.params.timing.triggered = triggered;
    auto session = SimulateSession(scenario);
    if (!session.ok()) {
      problems[job] = session.status();
      return;
    }
    for (size_t m = 0; m < modes.size(); ++m) {
      if (modes[m].triggered != triggered) continue;
      FusionPipelineOptions po;
      po.align = modes[m].align;
      po.lag_s = modes[m].lag_s;
      scores[(r * modes.size() + m) * static_cast<size_t>(seeds) + seed] =
          FuseSession(*session, po);
    }
    if (options.progress)
      options.progress(static_cast<double>(++done) / static_cast<double>(jobs));
  });
  for (const Status& s : problems) TRIMO_RETURN_IF_ERROR(s);

  EvalTable t;
  t.name = "alignment";
  t.title = fmt::format(
      "Time alignment: fused MAE of {} ({:.0f} s, {} seeds from {}) with "
      "the sensors' own capture phases and triggered together, fused at "
      "30 Hz by the live pipeline",
      std::filesystem::path(motion).filename().string(), seconds, seeds,
      options.seed);
  t.columns = {{"rig", "rig"},
               {"mode", "capture, fusion"},
               {"mae_m", "MAE (cm)", 100, 2},
               {"fast_mae_m", "wrists, ankles (cm)", 100, 2},
               {"vs_reference", "MAE / reference", 1, 3},
               {"fast_vs_reference", "fast / reference", 1, 3},
               {"worst_seed_mae_m", "worst seed (cm)", 100, 2}};
  for (size_t r = 0; r < rigs.size(); ++r) {
    double ref = 0, ref_fast = 0;
    for (size_t m = 0; m < modes.size(); ++m) {
      double mae = 0, fast = 0, worst = 0;
      for (int k = 0; k < seeds; ++k) {
        const Score& s =
            scores[(r * modes.size() + m) * static_cast<size_t>(seeds) +
                   static_cast<size_t>(k)];
        mae += s.Mae() / seeds;
        fast += s.FastMae() / seeds;
        worst = std::max(worst, s.Mae());
      }
      if (m == 0) {
        ref = mae;
        ref_fast = fast;
      }
      t.rows.push_back(
          {{"rig", rigs[r]},
           {"mode", modes[m].name},
           {"mae_m", mae},
           {"fast_mae_m", fast},
           {"vs_reference", ref > 0 ? mae / ref : 0},
           {"fast_vs_reference", ref_fast > 0 ? fast / ref_fast : 0},
           {"worst_seed_mae_m", worst}});
    }
  }
  t.notes.push_back(
      "Each seed draws its own per-view skeleton offsets; the means over "
      "seeds are compared, the same seeds in every mode. Triggered: every "
      "sensor captures at phase 0 (params.timing.triggered), otherwise each "
      "at its own random phase in the 33 ms period. Aligned: every view "
      "brought to the fused instant from its frames up to it (real time); "
      "look-ahead: interpolated between its frames around it (trimo fuse "
      "--smooth); as captured: each sensor's newest frame (algorithm 5).");
  return t;
}

}  // namespace trimo
