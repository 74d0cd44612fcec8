// Simulator realism: how a body tracker's output behaves over time
// (skeleton/tracker_statistics.h), for recordings, NTU RGB+D files and the
// simulator's own reference sessions, beside real Kinect v2 figures.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <iterator>
#include <map>
#include <optional>
#include <span>

#include "trimo/eval/evals.h"
#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/recording.h"
#include "trimo/protocol/convert.h"
#include "trimo/report/view_consistency.h"
#include "trimo/sim/scenario.h"
#include "trimo/skeleton/tracker_statistics.h"
#include "trimo/util/file_check.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

// Real Kinect v2 body tracking (NTU RGB+D: three sensors recording one
// seated person reading, 2.7-3.8 m away), the lowest and highest over the
// three cameras of one moment, measured with MeasureTrackerStream's
// definitions. The dataset may not be redistributed, so its figures are
// kept, not its files.
struct RealRange {
  const char* key;
  double low, high;
  bool share;  // a jump share: targets by factor 2 (or +0.2 points)
};
constexpr RealRange kRealKinectV2[] = {
    {"trunk_robust_m", 0.0002, 0.0003, false},
    {"trunk_std_m", 0.0004, 0.0008, false},
    {"limb_robust_m", 0.0003, 0.0007, false},
    {"limb_std_m", 0.0008, 0.0067, false},
    {"extremity_robust_m", 0.0035, 0.0053, false},
    {"extremity_std_m", 0.0096, 0.0142, false},
    {"trunk_jumps", 0.0, 0.0, true},
    {"limb_jumps", 0.0, 0.001, true},
    {"extremity_jumps", 0.003, 0.015, true},
    {"bone_length_std_m", 0.0027, 0.0046, false},
};
constexpr double kRealInferredLow = 0.01, kRealInferredHigh = 0.16;

// Real Azure Kinect body tracking (SDK 1.0, two hardware-synchronised
// devices 46 degrees apart, a person squatting 2-2.5 m away; the hands
// are not tracked), the same definitions. Squatting moves the joints fast,
// which raises the second difference: the jitter figures are upper
// bounds.
constexpr RealRange kRealAzureKinect[] = {
    {"trunk_robust_m", 0.0012, 0.0019, false},
    {"trunk_std_m", 0.0015, 0.0045, false},
    {"limb_robust_m", 0.0013, 0.0017, false},
    {"limb_std_m", 0.0018, 0.0055, false},
    {"extremity_robust_m", 0.0017, 0.0024, false},
    {"extremity_std_m", 0.0022, 0.0064, false},
    {"trunk_jumps", 0.0, 0.0009, true},
    {"limb_jumps", 0.0, 0.0021, true},
    {"extremity_jumps", 0.0, 0.0017, true},
    {"bone_length_std_m", 0.0043, 0.0129, false},
};

// The same joint seen by two sensors after the best rigid fit between
// their views, median (and p90 where known): Kinect v2 from NTU RGB+D's
// three views of a seated person, the Azure Kinect from the pair above.
struct PairRange {
  double median_low, median_high, p90_low, p90_high;
};
constexpr PairRange kRealPairKinectV2 = {0.033, 0.044, 0, 0};
constexpr PairRange kRealPairAzureKinect = {0.0175, 0.028, 0.031, 0.072};

std::span<const RealRange> RealRangesOf(SensorModel model) {
  if (model == SensorModel::kAzureKinect) return kRealAzureKinect;
  return kRealKinectV2;
}

// The joint classes of TrackerStatistics::jitter, in its order: their
// names in the rows' keys and in the columns' headers.
struct ClassNames {
  const char* key;
  const char* header;
};
constexpr ClassNames kClasses[] = {
    {"trunk", "trunk"}, {"limb", "limb"}, {"extremity", "extr."}};

}  // namespace

RealismTarget RealismTargetFor(const std::string& key, SensorModel model) {
  for (const RealRange& r : RealRangesOf(model)) {
    if (key != r.key) continue;
    if (!r.share) return {r.low / 1.5, r.high * 1.5};
    // Shares: within a factor 2, or 0.2 percentage points where the real
    // share is under 0.1 %.
    const double low = r.low < 0.001 ? 0.0 : r.low / 2;
    const double high =
        r.high < 0.001 ? r.high + 0.002 : std::max(r.high * 2, r.high + 0.002);
    return {low, high};
  }
  return {0, 0};
}

nlohmann::json RealismRow(const std::string& source, const std::string& sensor,
                          const TrackerStatistics& s, SensorModel model) {
  nlohmann::json row;
  row["source"] = source;
  row["sensor"] = sensor;
  static_assert(std::size(kClasses) == std::tuple_size_v<decltype(s.jitter)>);
  for (size_t c = 0; c < std::size(kClasses); ++c) {
    const std::string k = kClasses[c].key;
    row[k + "_robust_m"] = s.jitter[c].robust_m;
    row[k + "_std_m"] = s.jitter[c].std_m;
    row[k + "_jumps"] = s.jitter[c].jump_share;
  }
  row["bone_length_std_m"] = s.bone_length_std_m;
  row["inferred_share"] = s.inferred_share;
  row["frames"] = s.frames;
  std::vector<std::string> off;
  for (const RealRange& r : RealRangesOf(model)) {
    const RealismTarget t = RealismTargetFor(r.key, model);
    const double v = row[r.key].get<double>();
    if (v < t.low || v > t.high) off.push_back(r.key);
  }
  std::string verdict =
      model == SensorModel::kAzureKinect ? "ok (Azure Kinect)" : "ok";
  if (s.body_frames < 3) {
    verdict = "too few frames";
  } else if (!off.empty()) {
    verdict =
        model == SensorModel::kAzureKinect ? "off (Azure Kinect):" : "off:";
    for (const std::string& k : off) verdict += " " + k;
  }
  row["verdict"] = verdict;
  return row;
}

namespace {

// Every sensor's body frames of a recording, in sequence order.
StatusOr<std::map<uint32_t, std::vector<BodyFrame>>> RecordingStreams(
    const std::filesystem::path& path) {
  TRIMO_ASSIGN_OR_RETURN(const RecordingContents contents, ReadRecording(path));
  std::map<uint32_t, std::vector<BodyFrame>> streams;
  for (const wire::RecordEntry& e : contents.entries) {
    if (!e.has_message() || !e.message().has_body_frame()) continue;
    auto frame = FromWire(e.message().body_frame());
    if (!frame.ok()) continue;  // refused at the server as well
    streams[frame->sensor_id.value].push_back(std::move(*frame));
  }
  for (auto& [id, frames] : streams) {
    std::stable_sort(frames.begin(), frames.end(),
                     [](const BodyFrame& a, const BodyFrame& b) {
                       return a.sequence < b.sequence;
                     });
  }
  return streams;
}

struct ReferenceSession {
  std::string name;
  std::string motion;
  int sensors;  // thesis3's layout or thesis4's; 2: the Azure Kinect pair
  SensorModel model = SensorModel::kKinectV2;
};

}  // namespace

namespace {

// Every sensor's frames of one person playing `motion` at the origin.
StatusOr<std::vector<std::vector<SimulatedBodyFrame>>> SimulateOn(
    const Rig& rig, const std::string& motion, double seconds, uint64_t seed,
    const SimulationParams& params) {
  Scenario scenario;
  scenario.seconds = seconds;
  scenario.seed = seed;
  scenario.people = {PersonScenario{motion}};
  scenario.params = params;
  TRIMO_ASSIGN_OR_RETURN(const Scene scene, BuildScene(scenario));
  std::vector<std::vector<SimulatedBodyFrame>> out;
  for (const VirtualSensor& v : rig.sensors) {
    SensorSimulator sim(v, params, seed);
    out.emplace_back();
    sim.RunUntil(scene, SecondsToNanos(seconds), &out.back());
  }
  return out;
}

// The thesis's layouts (thesis3: 0 degrees first, thesis4: 45), on a ring
// of `radius_m` at 1 m height.
Rig RealismRing(int sensors, double radius_m) {
  return RingRig("realism", sensors, radius_m, 1.0, sensors == 4 ? 45 : 0,
                 Eigen::Vector3d(0, 1.0, 0));
}

// Two sensors `separation_deg` apart at `distance_m` from the person, 1 m
// high, of `model`: the real Azure Kinect pair's layout.
Rig RealismPair(double separation_deg, double distance_m, SensorModel model) {
  Rig rig;
  rig.name = "pair";
  for (int k = 0; k < 2; ++k) {
    const double az = (k == 0 ? -0.5 : 0.5) * separation_deg * M_PI / 180;
    VirtualSensor v;
    v.id = static_cast<uint32_t>(k + 1);
    v.world_from_sensor =
        LookAt({distance_m * std::sin(az), 1.0, distance_m * std::cos(az)},
               Eigen::Vector3d(0, 1.0, 0));
    SetSensorModel(model, &v);
    rig.sensors.push_back(v);
  }
  return rig;
}

// Each pair of the session's sensors: the same joint seen by both after
// the best rigid fit between their views.
std::vector<PairAgreement> PairsOf(
    const Rig& rig, const std::vector<std::vector<SimulatedBodyFrame>>& s) {
  std::map<uint32_t, std::vector<BodyFrame>> frames;
  std::map<uint32_t, Rigid3> poses;
  for (size_t k = 0; k < rig.sensors.size(); ++k) {
    poses[rig.sensors[k].id] = rig.sensors[k].world_from_sensor;
    for (const SimulatedBodyFrame& f : s[k]) {
      frames[rig.sensors[k].id].push_back(f.frame);
      frames[rig.sensors[k].id].back().t_client_ns = f.t_true_ns;
    }
  }
  auto v = MeasureViewAgreement(frames, poses, std::nullopt);
  return v.ok() ? v->pairs : std::vector<PairAgreement>{};
}

nlohmann::json PairRow(const std::string& source, const PairAgreement& p,
                       SensorModel model) {
  const PairRange real = model == SensorModel::kAzureKinect
                             ? kRealPairAzureKinect
                             : kRealPairKinectV2;
  const bool ok = p.fit_median_m >= real.median_low / 1.5 &&
                  p.fit_median_m <= real.median_high * 1.5;
  return {{"source", source},
          {"sensor", fmt::format("pair {}-{}", p.a, p.b)},
          {"pair_median_m", p.fit_median_m},
          {"pair_p90_m", p.fit_p90_m},
          {"verdict",
           fmt::format(
               "{}{}", ok ? "ok" : "off: pair_median_m",
               model == SensorModel::kAzureKinect ? " (Azure Kinect)" : "")}};
}

}  // namespace

StatusOr<std::vector<std::vector<BodyFrame>>> SimulateRealismSession(
    const std::string& motion, int sensors, double radius_m, double seconds,
    uint64_t seed, const SimulationParams& params) {
  TRIMO_ASSIGN_OR_RETURN(
      auto frames, SimulateOn(RealismRing(sensors, radius_m), motion, seconds,
                              seed, params));
  std::vector<std::vector<BodyFrame>> out;
  for (auto& list : frames) {
    out.emplace_back();
    for (SimulatedBodyFrame& f : list) out.back().push_back(std::move(f.frame));
  }
  return out;
}

StatusOr<EvalTable> EvalRealism(const EvalOptions& options) {
  EvalTable table;
  table.name = "realism";
  table.columns = {{"source", "source"}, {"sensor", "sensor"}};
  for (const ClassNames& c : kClasses) {
    const std::string k = c.key, h = c.header;
    table.columns.push_back({k + "_robust_m", h + " robust mm", 1000, 2});
    table.columns.push_back({k + "_std_m", h + " std mm", 1000, 2});
  }
  for (const ClassNames& c : kClasses) {
    table.columns.push_back({std::string(c.key) + "_jumps",
                             std::string(c.header) + " jumps %", 100, 2});
  }
  table.columns.push_back({"bone_length_std_m", "bone std mm", 1000, 2});
  table.columns.push_back({"inferred_share", "inferred %", 100, 1});
  table.columns.push_back({"pair_median_m", "pair fit median mm", 1000, 1});
  table.columns.push_back({"pair_p90_m", "pair fit p90 mm", 1000, 1});
  table.columns.push_back({"verdict", "against the real sensor"});
  if (!options.files.empty()) {
    table.title =
        "Tracker realism: jitter (second difference / sqrt 6), jumps over "
        "5 cm, bone-length std and Inferred share, per sensor stream";
    for (size_t i = 0; i < options.files.size(); ++i) {
      const std::filesystem::path path = options.files[i];
      const std::string name = path.filename().string();
      TRIMO_RETURN_IF_ERROR(CheckRegularFile(path));
      if (LooksLikeRecording(path)) {
        TRIMO_ASSIGN_OR_RETURN(auto streams, RecordingStreams(path));
        if (streams.empty()) {
          return InvalidArgumentError(path.string() +
                                      ": the recording holds no body frames");
        }
        for (const auto& [id, frames] : streams) {
          table.rows.push_back(RealismRow(name, std::to_string(id),
                                          MeasureTrackerStream(frames)));
        }
      } else if (path.extension() == ".skeleton") {
        TRIMO_ASSIGN_OR_RETURN(const NtuRecording rec, ReadNtuSkeleton(path));
        table.rows.push_back(RealismRow(
            name,
            std::to_string(rec.frames.empty() ? 0
                                              : rec.frames[0].sensor_id.value),
            MeasureTrackerStream(rec.frames)));
      } else if (!std::filesystem::exists(path)) {
        return NotFoundError(path.string() + ": no such file");
      } else {
        return InvalidArgumentError(
            path.string() +
            ": neither a trimo recording nor an NTU RGB+D .skeleton file");
      }
      if (options.progress)
        options.progress(static_cast<double>(i + 1) /
                         static_cast<double>(options.files.size()));
    }
  } else {
    const double seconds = options.seconds > 0 ? options.seconds : 60;
    table.title = fmt::format(
        "Tracker realism: the simulator's reference sessions ({} s, seed {}, "
        "sensors on a 3 m ring at 1 m height: the person 2.9-3.2 m away) "
        "beside real Kinect v2 recordings",
        seconds, options.seed);
    std::optional<SimulationParams> scenario_params;
    if (!options.scenario.empty()) {
      TRIMO_ASSIGN_OR_RETURN(const Scenario s, ReadScenario(options.scenario));
      scenario_params = s.params;
    }
    const ReferenceSession sessions[] = {
        {"static, thesis3", "static", 3},
        {"static, thesis4", "static", 4},
        {"arm_swing, thesis3", "arm_swing", 3},
        {"arm_swing, thesis4", "arm_swing", 4},
        {"static, Kinect v2 pair", "static", 2},
        {"static, Azure pair", "static", 2, SensorModel::kAzureKinect},
        {"arm_swing, Azure pair", "arm_swing", 2, SensorModel::kAzureKinect}};
    size_t done = 0;
    for (const ReferenceSession& r : sessions) {
      const std::string motion =
          options.motion.empty() ? r.motion : options.motion;
      // The pairs are the real ones' layouts: the Azure Kinects 46
      // degrees apart with the person 2.25 m away, NTU RGB+D's Kinect v2
      // neighbours 45 degrees apart at 3 m.
      const Rig rig = r.sensors != 2 ? RealismRing(r.sensors, 3.0)
                      : r.model == SensorModel::kAzureKinect
                          ? RealismPair(46, 2.25, r.model)
                          : RealismPair(45, 3.0, r.model);
      const SimulationParams params =
          scenario_params && r.model == SensorModel::kKinectV2
              ? *scenario_params
              : SimulationParamsFor(r.model);
      TRIMO_ASSIGN_OR_RETURN(
          const auto streams,
          SimulateOn(rig, motion, seconds, options.seed, params));
      const std::string source =
          options.motion.empty()
              ? r.name
              : fmt::format("{}, {}", motion,
                            r.sensors == 2
                                ? std::string("Azure pair")
                                : fmt::format("thesis{}", r.sensors));
      for (size_t k = 0; k < streams.size(); ++k) {
        std::vector<BodyFrame> frames;
        for (const SimulatedBodyFrame& f : streams[k])
          frames.push_back(f.frame);
        table.rows.push_back(RealismRow(source, std::to_string(k + 1),
                                        MeasureTrackerStream(frames), r.model));
      }
      if (r.sensors == 2) {
        for (const PairAgreement& p : PairsOf(rig, streams))
          table.rows.push_back(PairRow(source, p, r.model));
      }
      if (options.progress)
        options.progress(static_cast<double>(++done) / std::size(sessions));
    }
  }
  for (int side = 0; side < 2; ++side) {
    nlohmann::json row;
    row["source"] = side == 0 ? "real Kinect v2, lowest of 3 cameras"
                              : "real Kinect v2, highest of 3 cameras";
    row["sensor"] = "-";
    for (const RealRange& r : kRealKinectV2)
      row[r.key] = side == 0 ? r.low : r.high;
    row["inferred_share"] = side == 0 ? kRealInferredLow : kRealInferredHigh;
    row["pair_median_m"] = side == 0 ? kRealPairKinectV2.median_low
                                     : kRealPairKinectV2.median_high;
    row["verdict"] = "-";
    table.rows.push_back(row);
  }
  for (int side = 0; side < 2; ++side) {
    nlohmann::json row;
    row["source"] = side == 0 ? "real Azure Kinect, lowest of the pair"
                              : "real Azure Kinect, highest of the pair";
    row["sensor"] = "-";
    for (const RealRange& r : kRealAzureKinect)
      row[r.key] = side == 0 ? r.low : r.high;
    row["pair_median_m"] = side == 0 ? kRealPairAzureKinect.median_low
                                     : kRealPairAzureKinect.median_high;
    row["pair_p90_m"] = side == 0 ? kRealPairAzureKinect.p90_low
                                  : kRealPairAzureKinect.p90_high;
    row["verdict"] = "-";
    table.rows.push_back(row);
  }
  table.notes.push_back(
      "Real: NTU RGB+D, three Kinect v2 recording one seated person reading "
      "at 2.7-3.8 m (the three cameras of one moment). Jitter: over every "
      "joint and axis Tracked in three consecutive frames, d = (p(t+1) - "
      "2p(t) + p(t-1)) / sqrt 6; robust = 1.4826 x its median absolute "
      "deviation; a jump is |d| > 5 cm. Bone std: the median over bones of "
      "each bone's length std over time. Targets: robust, std and bone std "
      "within a factor 1.5 of the real range, jump shares within a factor 2 "
      "(or 0.2 percentage points where the real share is under 0.1 %).");
  return table;
}

}  // namespace trimo
