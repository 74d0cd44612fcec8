// Simulator realism: how a body tracker's output behaves over time
// (skeleton/tracker_statistics.h), for recordings, NTU RGB+D files and the
// simulator's own reference sessions, beside real Kinect v2 figures.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <iterator>
#include <map>

#include "trimo/eval/evals.h"
#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/recording.h"
#include "trimo/protocol/convert.h"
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
constexpr RealRange kReal[] = {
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

// The joint classes of TrackerStatistics::jitter, in its order: their
// names in the rows' keys and in the columns' headers.
struct ClassNames {
  const char* key;
  const char* header;
};
constexpr ClassNames kClasses[] = {
    {"trunk", "trunk"}, {"limb", "limb"}, {"extremity", "extr."}};

}  // namespace

RealismTarget RealismTargetFor(const std::string& key) {
  for (const RealRange& r : kReal) {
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
                          const TrackerStatistics& s) {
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
  for (const RealRange& r : kReal) {
    const RealismTarget t = RealismTargetFor(r.key);
    const double v = row[r.key].get<double>();
    if (v < t.low || v > t.high) off.push_back(r.key);
  }
  std::string verdict = "ok";
  if (s.body_frames < 3) {
    verdict = "too few frames";
  } else if (!off.empty()) {
    verdict = "off:";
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
  int sensors;  // thesis3's layout or thesis4's
};

}  // namespace

StatusOr<std::vector<std::vector<BodyFrame>>> SimulateRealismSession(
    const std::string& motion, int sensors, double radius_m, double seconds,
    uint64_t seed, const SimulationParams& params) {
  Scenario scenario;
  scenario.seconds = seconds;
  scenario.seed = seed;
  scenario.people = {PersonScenario{motion}};
  scenario.params = params;
  TRIMO_ASSIGN_OR_RETURN(const Scene scene, BuildScene(scenario));
  // The thesis's layouts (thesis3: 0 degrees first, thesis4: 45), on a
  // larger ring so that the person is 2.5-3.5 m away, as in the real
  // recordings.
  const Rig rig = RingRig("realism", sensors, radius_m, 1.0,
                          sensors == 4 ? 45 : 0, Eigen::Vector3d(0, 1.0, 0));
  std::vector<std::vector<BodyFrame>> out;
  for (const VirtualSensor& v : rig.sensors) {
    SensorSimulator sim(v, params, seed);
    std::vector<SimulatedBodyFrame> frames;
    sim.RunUntil(scene, SecondsToNanos(seconds), &frames);
    out.emplace_back();
    for (SimulatedBodyFrame& f : frames)
      out.back().push_back(std::move(f.frame));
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
  table.columns.push_back({"verdict", "against real Kinect v2"});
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
    SimulationParams params;
    if (!options.scenario.empty()) {
      TRIMO_ASSIGN_OR_RETURN(const Scenario s, ReadScenario(options.scenario));
      params = s.params;
    }
    const ReferenceSession sessions[] = {
        {"static, thesis3", "static", 3},
        {"static, thesis4", "static", 4},
        {"arm_swing, thesis3", "arm_swing", 3},
        {"arm_swing, thesis4", "arm_swing", 4}};
    size_t done = 0;
    for (const ReferenceSession& r : sessions) {
      const std::string motion =
          options.motion.empty() ? r.motion : options.motion;
      TRIMO_ASSIGN_OR_RETURN(
          const auto streams,
          SimulateRealismSession(motion, r.sensors, 3.0, seconds, options.seed,
                                 params));
      const std::string source =
          options.motion.empty()
              ? r.name
              : fmt::format("{}, thesis{}", motion, r.sensors);
      for (size_t k = 0; k < streams.size(); ++k) {
        table.rows.push_back(RealismRow(source, std::to_string(k + 1),
                                        MeasureTrackerStream(streams[k])));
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
    for (const RealRange& r : kReal) row[r.key] = side == 0 ? r.low : r.high;
    row["inferred_share"] = side == 0 ? kRealInferredLow : kRealInferredHigh;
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
