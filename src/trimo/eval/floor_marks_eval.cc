// Why a wand calibration misses its floor marks: the same simulated user
// (the wand out of view for 1 s, the three marks, then waved) seen by
// every sensor of a rig with a person walking through, the wand found by
// trimo's detector in each sensor's rendered depth frames, then each cause
// the live sessions meet put in its turn: the walker (against an empty
// room), a loaded client that skips render instants in runs, a sensor
// whose clock is not known yet for the first seconds (its positions are
// not used), a user who holds each mark for less than a second. Per
// condition: in how many runs the marks gave the world frame, whether it
// was right, and for every true mark that no rest of the fused path
// matched, why: hidden (the fused path was near it for less than the rest
// rule's 0.5 s), or unsteady (near it long enough, but never within the
// rest's radius for long enough).

#include <fmt/format.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "trimo/calib/calibration.h"
#include "trimo/calib/world_frame_error.h"
#include "trimo/eval/evals.h"
#include "trimo/eval/parallel.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/simulated_wand.h"
#include "trimo/util/data_dir.h"

namespace trimo {
namespace {

constexpr double kRateHz = 15;      // depth frames searched, as a client
constexpr double kStartS = 2.0;     // the calibration's start, session time
constexpr double kWaveAfterS = 10;  // waving after the last mark

enum class Cause { kNone, kLoaded, kLateClock };

struct Condition {
  std::string name;
  bool walker = true;
  double mark_hold_s = 1.5;
  Cause cause = Cause::kNone;
};

// One rendered session: every sensor's wand positions and the marks'
// true places and times.
struct Rendered {
  std::vector<std::vector<PointSample>> per_sensor;
  std::vector<WandRest> marks;
};

StatusOr<Rendered> Render(const Rig& rig, const std::string& rig_name,
                          const std::string& motion, uint64_t seed, bool walker,
                          double hold_s) {
  Scenario scenario;
  scenario.rig = rig_name;
  scenario.seed = seed;
  if (walker) scenario.people = {PersonScenario{motion}};
  TRIMO_ASSIGN_OR_RETURN(Scene scene, BuildScene(scenario));
  WandSpec wand;
  wand.waved = true;
  wand.tip_centre = {0, 1.1, 0};
  wand.enter_s = kStartS + 1.0;
  wand.AddFloorMarks(kStartS + 1.5, hold_s);
  wand.leave_s = wand.rests.back().end_s + kWaveAfterS;
  scene.SetWand(wand);
  Rendered out;
  out.marks = wand.rests;
  out.per_sensor.resize(rig.sensors.size());
  const RoomSpec room = RoomSpec::WithClutter();
  ParallelFor(rig.sensors.size(), [&](size_t k) {
    const VirtualSensor& s = rig.sensors[k];
    for (const TimedWandDetection& d : SimulateWandDetections(
             scene, s, room, scenario.params.depth, WandGeometry(), kStartS,
             wand.leave_s, kRateHz, seed, false, scenario.params)) {
      if (d.detection.found)
        out.per_sensor[k].push_back({s.id, d.t_true_s, 0,
                                     d.detection.tip_in_sensor,
                                     d.detection.quality});
    }
  });
  return out;
}

// The samples with the condition's cause put in.
std::vector<PointSample> WithCause(const Rendered& r, Cause cause,
                                   uint64_t seed) {
  std::vector<PointSample> out;
  for (size_t k = 0; k < r.per_sensor.size(); ++k) {
    std::mt19937_64 rng(seed * 7919 + k);
    std::uniform_real_distribution<double> u(0, 1);
    std::uniform_int_distribution<int> run(2, 8);
    int skip = 0;
    for (const PointSample& p : r.per_sensor[k]) {
      if (cause == Cause::kLoaded) {
        // A client rendering slower than real time in bursts: 15 % of the
        // instants start a run of 2-8 skipped ones (130-530 ms), about 40
        // % of the frames in all.
        if (skip == 0 && u(rng) < 0.15) skip = run(rng);
        if (skip > 0) {
          --skip;
          continue;
        }
      }
      // The first sensor's clock known only 3 s into the calibration: its
      // positions before are not used (the live server's rule).
      if (cause == Cause::kLateClock && k == 0 && p.t_s < kStartS + 3.0)
        continue;
      out.push_back(p);
    }
  }
  return out;
}

struct RunResult {
  std::string failed;        // the calibration's error, if it failed
  int found = 0, right = 0;  // 0 or 1 for a run; summed over runs
  int hidden = 0, unsteady = 0, not_chosen = 0;
};

RunResult Judge(const Rig& rig, const Rendered& r,
                std::span<const PointSample> samples) {
  RunResult out;
  std::map<uint32_t, PinholeCamera> cameras;
  std::map<uint32_t, Rigid3> truth;
  for (const VirtualSensor& s : rig.sensors) {
    cameras[s.id] = s.camera;
    truth[s.id] = s.world_from_sensor;
  }
  const CalibrationOptions options;
  auto path = FusedWandPath(samples, cameras, options);
  if (!path.ok()) {
    out.failed = path.status().message();
    return out;
  }
  auto c = CalibrateWithWand(samples, cameras, options);
  if (!c.ok()) out.failed = c.status().message();
  if (c.ok() && c->world_frame == WorldFrame::kFloorMarks) {
    out.found = 1;
    const WorldFrameError e = MeasureWorldFrame(*c, truth);
    out.right = e.tilt_deg <= 0.5 && e.origin_m <= 0.05 ? 1 : 0;
  }
  // Each true mark in the path's frame (the reference sensor's, placed in
  // closed form: near enough the truth for a 5 cm test).
  const Rigid3 ref_from_world = truth.at(path->reference_sensor).Inverse();
  const std::vector<Rest> rests =
      FindRests(path->points, options.rest_min_s, options.rest_radius_m);
  for (const WandRest& m : r.marks) {
    const Eigen::Vector3d at = ref_from_world * m.tip;
    bool matched = false;
    for (const Rest& rest : rests)
      matched = matched || ((rest.position - at).norm() < 0.05 &&
                            rest.end_s > m.start_s && rest.start_s < m.end_s);
    if (matched) continue;
    // How long the path was near the mark meanwhile.
    double first = 1e9, last = -1e9;
    for (const auto& [t, p] : path->points) {
      if (t < m.start_s || t > m.end_s || (p - at).norm() > 0.05) continue;
      first = std::min(first, t);
      last = std::max(last, t);
    }
    if (last - first < options.rest_min_s)
      ++out.hidden;
    else
      ++out.unsteady;
  }
  if (!out.found && out.failed.empty() && out.hidden + out.unsteady == 0)
    out.not_chosen = 1;
  return out;
}

}  // namespace

StatusOr<EvalTable> EvalFloorMarks(const EvalOptions& options) {
  EvalTable t;
  t.name = "floor-marks";
  t.title =
      "Wand floor marks against what a live session meets: a walker, a "
      "loaded client, a clock known late, a hurried user";
  t.columns = {{"rig", "rig"},
               {"condition", "condition"},
               {"runs", "runs", 1, 0},
               {"failed", "solve failed", 1, 0},
               {"found", "marks found", 1, 0},
               {"right", "frame right", 1, 0},
               {"hidden", "marks hidden", 1, 0},
               {"unsteady", "marks unsteady", 1, 0},
               {"not_chosen", "rests not chosen", 1, 0}};
  const std::vector<std::string> rigs =
      options.rig.empty() ? std::vector<std::string>{"thesis4", "ring8"}
                          : std::vector<std::string>{options.rig};
  const int runs = options.sets > 0 ? options.sets : 6;
  const std::string motion = options.motion.empty()
                                 ? (DataDir() / "mocap/cmu/35_01.amc").string()
                                 : options.motion;
  const std::vector<Condition> conditions = {
      {"nobody in the room", false, 1.5, Cause::kNone},
      {"a person walking", true, 1.5, Cause::kNone},
      {"walking, a loaded client (40 % of frames skipped in runs)", true, 1.5,
       Cause::kLoaded},
      {"walking, one sensor's clock known 3 s late", true, 1.5,
       Cause::kLateClock},
      {"walking, each mark held 0.7 s", true, 0.7, Cause::kNone}};
  size_t done = 0;
  const size_t total = rigs.size() * static_cast<size_t>(runs);
  for (const std::string& rig_name : rigs) {
    TRIMO_ASSIGN_OR_RETURN(const Rig rig, LoadRig(rig_name));
    std::vector<RunResult> sums(conditions.size());
    std::vector<int> failed(conditions.size(), 0);
    for (int k = 0; k < runs; ++k) {
      if (options.progress)
        options.progress(static_cast<double>(done++) /
                         static_cast<double>(total));
      const uint64_t seed = options.seed + static_cast<uint64_t>(k);
      // One rendering per scene; the causes after rendering share it.
      std::map<std::pair<bool, double>, Rendered> rendered;
      for (size_t c = 0; c < conditions.size(); ++c) {
        const Condition& cond = conditions[c];
        const auto key = std::pair(cond.walker, cond.mark_hold_s);
        if (!rendered.count(key)) {
          TRIMO_ASSIGN_OR_RETURN(
              rendered[key], Render(rig, rig_name, motion, seed, cond.walker,
                                    cond.mark_hold_s));
        }
        const Rendered& r = rendered.at(key);
        const std::vector<PointSample> samples = WithCause(r, cond.cause, seed);
        const RunResult one = Judge(rig, r, samples);
        RunResult& sum = sums[c];
        if (!one.failed.empty()) {
          ++failed[c];
          if (options.progress)
            fmt::print(stderr, "{} seed {}, {}: {}\n", rig_name, seed,
                       cond.name, one.failed);
        }
        sum.found += one.found;
        sum.right += one.right;
        sum.hidden += one.hidden;
        sum.unsteady += one.unsteady;
        sum.not_chosen += one.not_chosen;
      }
    }
    for (size_t c = 0; c < conditions.size(); ++c) {
      t.rows.push_back({{"rig", rig_name},
                        {"condition", conditions[c].name},
                        {"runs", runs},
                        {"failed", failed[c]},
                        {"found", sums[c].found},
                        {"right", sums[c].right},
                        {"hidden", sums[c].hidden},
                        {"unsteady", sums[c].unsteady},
                        {"not_chosen", sums[c].not_chosen}});
    }
  }
  t.notes.push_back(fmt::format(
      "Per run (seeds from --seed, --sets runs, default 6): the wand out of "
      "view for 1 s from {:.0f} s, the three floor marks, waved {:.0f} s "
      "after them; a person walking the motion (default the CMU walk); "
      "depth frames at {:.0f} Hz per sensor with Kinect v2 noise, the wand "
      "found by trimo's detector with the body trackers' people masked.",
      kStartS, kWaveAfterS, kRateHz));
  t.notes.push_back(
      "marks found: runs whose calibration took its world frame from the "
      "floor marks; frame right: of those, within 0.5 deg and 5 cm of the "
      "truth. A true mark no rest of the fused path matched (within 5 cm, "
      "overlapping in time) is hidden when the path came within 5 cm of it "
      "for less than 0.5 s of its hold (the tip unseen by every sensor, or "
      "its frames skipped), unsteady when it was near long enough but "
      "never still within 1.5 cm for 0.5 s. rests not chosen: runs whose "
      "marks all showed as rests but did not make a floor.");
  return t;
}

}  // namespace trimo
