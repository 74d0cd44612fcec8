// `trimo eval import`: sessions written out as the body trackers' own files,
// imported, calibrated from the people in them and fused, against the same
// sessions calibrated and fused as trimo's clients recorded them.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "trimo/calib/calibration.h"
#include "trimo/calib/world_frame_error.h"
#include "trimo/eval/evals.h"
#include "trimo/eval/parallel.h"
#include "trimo/eval/simulated_session.h"
#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/recording.h"
#include "trimo/formats/recording_clocks.h"
#include "trimo/formats/sensor_export.h"
#include "trimo/formats/session_import.h"
#include "trimo/protocol/convert.h"
#include "trimo/server/offline_calibration.h"
#include "trimo/server/offline_fusion.h"
#include "trimo/util/atomic_file.h"
#include "trimo/util/data_dir.h"

namespace trimo {
namespace {

constexpr double kDeg = M_PI / 180;

// A calibration put onto the truth by the rigid transform that best fits
// the sensors (a calibration from people has its own world frame), and
// its worst sensor against the truth.
struct AlignedPoses {
  std::map<uint32_t, Rigid3> poses;
  double worst_position_m = 0, worst_rotation_deg = 0;
};
AlignedPoses Align(const Calibration& c,
                   const std::map<uint32_t, Rigid3>& truth) {
  AlignedPoses out;
  const Rigid3 true_from_c = MeasureWorldFrame(c, truth).truth_from_calibrated;
  for (const auto& [id, t] : truth) {
    const SensorCalibration* s = c.Find(id);
    if (!s) continue;
    out.poses[id] = true_from_c * s->world_from_sensor;
    out.worst_position_m =
        std::max(out.worst_position_m,
                 (out.poses[id].translation - t.translation).norm());
    out.worst_rotation_deg = std::max(
        out.worst_rotation_deg, RotationAngleBetween(out.poses[id], t) / kDeg);
  }
  return out;
}

struct Variant {
  std::string format;  // "k4abt-json", "ntu", "csv"
  bool shared_clock = false;
};

struct Outcome {
  Status status = Status::Ok();
  double import_s = 0, chain_s = 0;
  double worst_offset_error_s = 0, worst_offset_uncertainty_s = 0;
  AlignedPoses calibration;
  double mae_m = 0;
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// Writes the session's per-sensor files, imports them, calibrates and
// fuses the import as `trimo import --calibrate --fuse` does (timed), and
// scores the imported frames, on the times the import gave them, with the
// import's calibration.
Outcome RunImport(const SimulatedSession& session, const Variant& v,
                  double seconds, const std::filesystem::path& dir) {
  Outcome out;
  std::filesystem::create_directories(dir);
  // Azure Kinect device time is never negative: every stamp moves up 10 s.
  const int64_t base_ns = SecondsToNanos(10);
  std::vector<std::filesystem::path> files;
  std::map<uint32_t, Rigid3> truth;
  for (size_t k = 0; k < session.rig.sensors.size(); ++k) {
    const VirtualSensor& sensor = session.rig.sensors[k];
    truth[sensor.id] = sensor.world_from_sensor;
    std::vector<BodyFrame> frames;
    for (const SimulatedBodyFrame& f : session.frames[k]) {
      frames.push_back(f.frame);
      frames.back().t_client_ns =
          base_ns + (v.shared_clock ? f.t_true_ns : f.frame.t_client_ns);
    }
    const auto [path, text] = FormatSensorStream(
        v.format == "k4abt-json" ? SensorStreamFormat::kK4abtJson
        : v.format == "ntu"      ? SensorStreamFormat::kNtuSkeleton
                                 : SensorStreamFormat::kCsv,
        sensor.id, frames, dir, sensor.camera);
    out.status = WriteFileAtomically(path, text);
    if (!out.status.ok()) return out;
    files.push_back(path);
  }
  const auto start = std::chrono::steady_clock::now();
  SessionImportOptions io;
  io.shared_clock = v.shared_clock;
  io.overwrite = true;
  const std::filesystem::path rec_path = dir / "imported.trec";
  auto imported = ImportSession(files, rec_path, io);
  out.import_s = SecondsSince(start);
  if (!imported.ok()) {
    out.status = imported.status();
    return out;
  }
  auto rec = ReadRecording(rec_path);
  if (!rec.ok()) {
    out.status = rec.status();
    return out;
  }
  auto calibration = CalibrateRecordingOffline(*rec, rec_path.string(),
                                               CalibrationMethod::kSkeleton);
  if (!calibration.ok()) {
    out.status = calibration.status();
    return out;
  }
  OfflineFusionOptions fo;
  fo.calibration = calibration->calibration;
  fo.overwrite = true;
  auto fused = FuseRecordingOffline(rec_path, dir / "fused.trec", fo);
  out.chain_s = SecondsSince(start);
  if (!fused.ok()) {
    out.status = fused.status();
    return out;
  }
  out.calibration = Align(calibration->calibration, truth);

  // The reference (sensor 1) file's time to true time, by its frames.
  const auto& ref = session.frames[0];
  // What the file's reader stamps a frame: an NTU file has no stamps, its
  // rows (one per sequence number) are 1/30 s apart from 0.
  auto file_time = [&](const SimulatedBodyFrame& f) -> int64_t {
    if (v.format == "ntu") {
      const uint64_t first =
          session.frames[static_cast<size_t>(f.frame.sensor_id.value - 1)]
              .front()
              .frame.sequence;
      return SecondsToNanos(static_cast<double>(f.frame.sequence - first) /
                            kNtuFrameRateHz);
    }
    return base_ns + (v.shared_clock ? f.t_true_ns : f.frame.t_client_ns);
  };
  const double ref_rate =
      static_cast<double>(ref.back().t_true_ns - ref.front().t_true_ns) /
      static_cast<double>(file_time(ref.back()) - file_time(ref.front()));
  auto true_of = [&](int64_t t_ref) {
    return ref.front().t_true_ns +
           static_cast<int64_t>(
               ref_rate * static_cast<double>(t_ref - file_time(ref.front())));
  };
  // Each sensor's import offset against its true one, at its first frame.
  for (size_t k = 1; k < session.frames.size(); ++k) {
    const ImportedSensor& s = imported->sensors[k];
    const SimulatedBodyFrame& f = session.frames[k].front();
    const int64_t error = true_of(file_time(f) + s.offset_ns) - f.t_true_ns;
    out.worst_offset_error_s =
        std::max(out.worst_offset_error_s, std::abs(NanosToSeconds(error)));
    out.worst_offset_uncertainty_s = std::max(out.worst_offset_uncertainty_s,
                                              NanosToSeconds(s.uncertainty_ns));
  }
  // The imported frames, read back, at the true time of the time the
  // import gave them.
  SimulatedSession as_imported;
  as_imported.rig = session.rig;
  as_imported.scene = session.scene;
  as_imported.frames.resize(session.frames.size());
  RecordingClocks clocks;
  for (const wire::RecordEntry& e : rec->entries) {
    clocks.Add(e);
    if (!e.has_message() || !e.message().has_body_frame()) continue;
    auto f = FromWire(e.message().body_frame());
    if (!f.ok()) continue;
    SimulatedBodyFrame sf;
    sf.t_true_ns =
        true_of(clocks.ToRecordingTime(f->sensor_id.value, f->t_client_ns));
    sf.frame = std::move(*f);
    as_imported.frames[sf.frame.sensor_id.value - 1].push_back(std::move(sf));
  }
  for (auto& list : as_imported.frames) {
    std::stable_sort(
        list.begin(), list.end(),
        [](const SimulatedBodyFrame& a, const SimulatedBodyFrame& b) {
          return a.t_true_ns < b.t_true_ns;
        });
  }
  out.mae_m = FusedMaeWithPoses(as_imported, out.calibration.poses, seconds);
  return out;
}

}  // namespace

StatusOr<EvalTable> EvalImport(const EvalOptions& options) {
  EvalTable table;
  table.name = "import";
  table.title =
      "Body trackers' files in (trimo import): a session written as Azure "
      "Kinect JSON, NTU RGB+D and body CSV files, imported (clocks from the "
      "motion, or shared), calibrated from the people in view and fused, "
      "against the same session as trimo's clients recorded it, calibrated "
      "and fused the same way";
  table.columns = {{"format", "format"},
                   {"clock", "clock"},
                   {"seed", "seed", 1, 0},
                   {"import_s", "import s", 1, 2},
                   {"chain_s", "import+cal+fuse s", 1, 1},
                   {"offset_error_s", "worst clock err ms", 1000, 1},
                   {"offset_uncertainty_s", "its +- ms", 1000, 1},
                   {"position_error_m", "worst pos mm", 1000, 1},
                   {"rotation_error_deg", "worst rot deg", 1, 2},
                   {"mae_m", "MAE cm", 100, 2},
                   {"direct_mae_m", "as recorded cm", 100, 2},
                   {"mae_ratio", "MAE ratio", 1, 3}};
  const double seconds = options.seconds > 0 ? options.seconds : 60;
  const int seeds = options.sets > 0 ? options.sets : 2;
  const std::vector<Variant> variants = {{"k4abt-json", false},
                                         {"k4abt-json", true},
                                         {"ntu", false},
                                         {"csv", false},
                                         {"csv", true}};
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() /
      fmt::format("trimo_eval_import_{}", ::getpid());
  struct Job {
    uint64_t seed;
    SimulatedSession session;
    double direct_mae_m = 0;
    AlignedPoses direct;
    Status status = Status::Ok();
  };
  std::vector<Job> jobs(static_cast<size_t>(seeds));
  for (size_t i = 0; i < jobs.size(); ++i) {
    Scenario sc;
    TRIMO_ASSIGN_OR_RETURN(sc, BaseScenario(options));
    sc.seed = options.seed + i;
    sc.seconds = seconds;
    if (options.rig.empty()) sc.rig = "thesis4";
    // Two people one after the other, the second a third of a lap behind:
    // a mocap clip loops, and only people coming and going tells one lap
    // from the next.
    PersonScenario a, b;
    a.motion = options.motion.empty()
                   ? (DataDir() / "mocap/cmu/131_01.bvh").string()
                   : options.motion;
    a.enter_s = 2;
    a.leave_s = seconds / 2 - 1;
    b.motion = a.motion;
    b.time_offset_s = 3.1;
    b.enter_s = seconds / 2 + 1;
    b.leave_s = seconds - 2;
    sc.people = {a, b};
    jobs[i].seed = sc.seed;
    TRIMO_ASSIGN_OR_RETURN(jobs[i].session, SimulateSession(sc));
  }
  // As recorded: the frames at their true capture times, calibrated from
  // the people the same way.
  ParallelFor(jobs.size(), [&](size_t i) {
    Job& job = jobs[i];
    auto c = CalibrateSessionFromPeople(job.session);
    if (!c.ok()) {
      job.status = c.status();
      return;
    }
    job.direct = Align(c->calibration, c->true_poses);
    job.direct_mae_m =
        FusedMaeWithPoses(job.session, job.direct.poses, seconds);
  });
  std::vector<Outcome> outcomes(jobs.size() * variants.size());
  // One at a time: the timings are of one job on an otherwise idle machine.
  for (size_t n = 0; n < outcomes.size(); ++n) {
    const Job& job = jobs[n / variants.size()];
    const Variant& v = variants[n % variants.size()];
    outcomes[n] =
        RunImport(job.session, v, seconds,
                  root / fmt::format("{}_{}_{}", job.seed, v.format,
                                     v.shared_clock ? "shared" : "motion"));
    if (options.progress)
      options.progress(static_cast<double>(n + 1) /
                       static_cast<double>(outcomes.size()));
  }
  std::error_code ec;
  std::filesystem::remove_all(root, ec);
  double worst_ratio = 0;
  int failed = 0;
  for (size_t n = 0; n < outcomes.size(); ++n) {
    const Job& job = jobs[n / variants.size()];
    const Variant& v = variants[n % variants.size()];
    const Outcome& o = outcomes[n];
    nlohmann::json row = {{"format", v.format},
                          {"clock", v.shared_clock ? "shared" : "motion"},
                          {"seed", job.seed}};
    if (!job.status.ok() || !o.status.ok()) {
      ++failed;
      table.notes.push_back(fmt::format(
          "{} {} seed {}: {}", v.format, v.shared_clock ? "shared" : "motion",
          job.seed,
          job.status.ok() ? o.status.message() : job.status.message()));
      table.rows.push_back(row);
      continue;
    }
    row["import_s"] = o.import_s;
    row["chain_s"] = o.chain_s;
    if (!v.shared_clock) {
      row["offset_error_s"] = o.worst_offset_error_s;
      row["offset_uncertainty_s"] = o.worst_offset_uncertainty_s;
    }
    row["position_error_m"] = o.calibration.worst_position_m;
    row["rotation_error_deg"] = o.calibration.worst_rotation_deg;
    row["mae_m"] = o.mae_m;
    row["direct_mae_m"] = job.direct_mae_m;
    row["mae_ratio"] = o.mae_m / job.direct_mae_m;
    worst_ratio = std::max(worst_ratio, o.mae_m / job.direct_mae_m);
    table.rows.push_back(row);
  }
  table.rows.push_back({{"format", "all"},
                        {"clock", fmt::format("{} failed", failed)},
                        {"mae_ratio", worst_ratio}});
  table.notes.push_back(fmt::format(
      "{} s sessions on {}, {} seeds: two people one after the other, "
      "walking (CMU 131_01); 'as recorded' is the same frames at "
      "their true capture times calibrated from people the same way; both "
      "calibrations are put onto the truth by their best rigid fit before "
      "scoring. Target: MAE ratio at most 1.05.",
      seconds, jobs.empty() ? "" : jobs[0].session.rig.name, seeds));
  return table;
}

}  // namespace trimo
