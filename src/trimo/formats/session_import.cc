#include "trimo/formats/session_import.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <numeric>
#include <system_error>

#include "trimo/formats/k4abt_json.h"
#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/recording.h"
#include "trimo/geometry/depth_sensors.h"
#include "trimo/protocol/convert.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

// What a sensor of each model is, for the recording's handshakes: its
// depth camera's pinhole model, range and frame rate.
wire::SensorDescription DescriptionOf(const SensorTrack& track) {
  const DepthSensorSpec spec = track.model == "azure_kinect"
                                   ? AzureKinectDepthSpec()
                                   : KinectV2DepthSpec();
  wire::SensorDescription d;
  d.set_model(track.model);
  d.set_serial(track.device);
  ToWire(spec.camera, d.mutable_depth_intrinsics());
  d.set_depth_width(static_cast<uint32_t>(spec.camera.width));
  d.set_depth_height(static_cast<uint32_t>(spec.camera.height));
  d.set_min_range_m(spec.min_range_m);
  d.set_max_range_m(spec.max_range_m);
  d.set_frame_rate_hz(30);
  return d;
}

// Two files of one device hold the same bodies at the same instants: the
// first 60 frames with bodies compared (frames without any, the same in
// every file of an empty room, say nothing).
bool SameFrames(const SensorTrack& a, const SensorTrack& b) {
  auto with_bodies = [](const SensorTrack& t) {
    std::vector<const BodyFrame*> out;
    for (const BodyFrame& f : t.frames) {
      if (f.bodies.empty()) continue;
      out.push_back(&f);
      if (out.size() == 60) break;
    }
    return out;
  };
  const auto fa = with_bodies(a), fb = with_bodies(b);
  if (fa.size() != fb.size() || fa.size() < 10) return false;
  for (size_t i = 0; i < fa.size(); ++i) {
    if (fa[i]->t_client_ns != fb[i]->t_client_ns ||
        fa[i]->bodies.size() != fb[i]->bodies.size())
      return false;
    for (size_t k = 0; k < fa[i]->bodies.size(); ++k)
      for (JointType j : AllJoints())
        if (fa[i]->bodies[k].joints[j].position_in_sensor !=
            fb[i]->bodies[k].joints[j].position_in_sensor)
          return false;
  }
  return true;
}

double SpanS(const SensorTrack& t) {
  return NanosToSeconds(t.frames.back().t_client_ns -
                        t.frames.front().t_client_ns);
}

}  // namespace

StatusOr<SensorTrack> ReadSensorTrack(const std::filesystem::path& path,
                                      const BodyCsvLayout& csv_layout,
                                      SensorId sensor_id) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot open " + path.string());
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  in.close();
  if (head.rfind(kRecordingMagic, 0) == 0) {
    return InvalidArgumentError(
        path.string() +
        " is a trimo recording already: calibrate, fuse or report it as it "
        "is");
  }
  // A JSON object: the body tracker's JSON (its reader says if not).
  if (const size_t start = head.find_first_not_of(" \t\r\n");
      start != std::string::npos && head[start] == '{')
    return ReadK4abtJson(path, sensor_id);
  const std::string first_line = head.substr(0, head.find('\n'));
  if (LooksLikeBodyCsv(first_line))
    return ReadBodyCsv(path, csv_layout, sensor_id);
  long long frame_count = 0;
  if (ParseInt(Trim(first_line), &frame_count) && frame_count >= 0) {
    TRIMO_ASSIGN_OR_RETURN(NtuRecording ntu, ReadNtuSkeleton(path, sensor_id));
    SensorTrack track;
    track.format = "ntu_skeleton";
    track.model = "kinect_v2";
    track.frames = std::move(ntu.frames);
    for (BodyFrame& f : track.frames) f.sensor_id = sensor_id;
    return track;
  }
  return InvalidArgumentError(
      path.string() +
      ": not a format trimo imports (an Azure Kinect or Orbbec body-tracking "
      "JSON, an NTU RGB+D .skeleton, or a body CSV with a header row naming "
      "time and JOINT_x columns: docs/formats.md)");
}

StatusOr<SessionImportSummary> ImportSession(
    const std::vector<std::filesystem::path>& files,
    const std::filesystem::path& out, const SessionImportOptions& options) {
  if (files.empty()) return InvalidArgumentError("no files to import");
  for (const auto& [id, offset] : options.given_offsets_ns) {
    if (id < 2 || id > files.size()) {
      return InvalidArgumentError(fmt::format(
          "an offset for sensor {}: the sensors to give one for are 2 to {} "
          "(sensor 1's clock is the recording's)",
          id, files.size()));
    }
  }
  TRIMO_RETURN_IF_ERROR(options.motion.Check());
  std::error_code ec;
  if (!options.overwrite && std::filesystem::exists(out, ec)) {
    return AlreadyExistsError(out.string() +
                              " exists (give --overwrite to replace it)");
  }
  auto say = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };
  std::vector<SensorTrack> tracks;
  SessionImportSummary summary;
  for (size_t i = 0; i < files.size(); ++i) {
    const SensorId id{static_cast<uint32_t>(i + 1)};
    TRIMO_ASSIGN_OR_RETURN(SensorTrack t,
                           ReadSensorTrack(files[i], options.csv_layout, id));
    ImportedSensor s;
    s.sensor_id = id.value;
    s.file = files[i].string();
    s.format = t.format;
    s.model = t.model;
    s.frames = t.frames.size();
    for (const BodyFrame& f : t.frames) {
      s.frames_with_bodies += !f.bodies.empty();
      s.max_bodies =
          std::max(s.max_bodies, static_cast<uint32_t>(f.bodies.size()));
    }
    if (s.frames_with_bodies == 0)
      return InvalidArgumentError(s.file + ": no frame has a body in it");
    s.duration_s = SpanS(t);
    say(
        fmt::format("read {}: {} ({}), {} frames over {:.1f} s, {} with "
                    "bodies",
                    s.file, t.format, t.model, s.frames, s.duration_s,
                    s.frames_with_bodies));
    tracks.push_back(std::move(t));
    summary.sensors.push_back(std::move(s));
  }
  for (size_t a = 0; a < tracks.size(); ++a) {
    for (size_t b = a + 1; b < tracks.size(); ++b) {
      if ((!tracks[a].device.empty() && tracks[a].device == tracks[b].device) ||
          SameFrames(tracks[a], tracks[b])) {
        return InvalidArgumentError(fmt::format(
            "{} and {} are of one device ({}): import one file per sensor",
            summary.sensors[a].file, summary.sensors[b].file,
            tracks[a].device.empty() ? "the same frames"
                                     : "both from " + tracks[a].device));
      }
    }
  }
  // Every file onto the first's clock.
  const MotionSignal reference = MotionSignalOf(tracks[0].frames);
  summary.sensors[0].clock = "reference";
  for (size_t i = 1; i < tracks.size(); ++i) {
    ImportedSensor& s = summary.sensors[i];
    if (auto given = options.given_offsets_ns.find(s.sensor_id);
        given != options.given_offsets_ns.end()) {
      s.clock = "given";
      s.offset_ns = given->second;
      continue;
    }
    if (options.shared_clock) {
      s.clock = "shared";
      continue;
    }
    auto offset = EstimateMotionOffset(
        reference, MotionSignalOf(tracks[i].frames), options.motion);
    if (!offset.ok()) {
      return Status(
          offset.status().code(),
          fmt::format("the clock offset of {} to {}: {}", s.file,
                      summary.sensors[0].file, offset.status().message()));
    }
    s.clock = "motion";
    s.offset_ns = offset->offset_ns;
    s.uncertainty_ns = offset->uncertainty_ns;
    s.correlation = offset->correlation;
    say(
        fmt::format("clock of {}: {:+.4f} s +- {:.1f} ms to {} (motion "
                    "correlation {:.2f})",
                    s.file, NanosToSeconds(s.offset_ns),
                    NanosToSeconds(s.uncertainty_ns) * 1000,
                    summary.sensors[0].file, s.correlation));
  }
  // The time every sensor is seen in, in the reference's time.
  int64_t start = INT64_MIN, end = INT64_MAX;
  for (size_t i = 0; i < tracks.size(); ++i) {
    start = std::max(start, tracks[i].frames.front().t_client_ns +
                                summary.sensors[i].offset_ns);
    end = std::min(end, tracks[i].frames.back().t_client_ns +
                            summary.sensors[i].offset_ns);
  }
  summary.overlap_s = end > start ? NanosToSeconds(end - start) : 0;
  if (summary.overlap_s < 1.0) {
    return InvalidArgumentError(fmt::format(
        "the files do not overlap in time{} ({:.1f} s when all of them "
        "are seen): are they of one session?",
        options.shared_clock ? " on their shared clock" : "",
        summary.overlap_s));
  }

  const std::filesystem::path part = out.string() + ".part";
  std::filesystem::remove(part, ec);
  Status written = [&]() -> Status {
    TRIMO_ASSIGN_OR_RETURN(
        auto writer,
        RecordingWriter::Create(
            part,
            fmt::format("imported from {} files by trimo import", files.size()),
            /*overwrite=*/true, /*created_unix_ns=*/0));
    for (size_t i = 0; i < tracks.size(); ++i) {
      const ImportedSensor& s = summary.sensors[i];
      wire::Envelope hello;
      wire::Handshake* h = hello.mutable_handshake();
      h->set_sensor_id(s.sensor_id);
      h->set_client_name(std::filesystem::path(s.file).filename().string());
      *h->mutable_sensor() = DescriptionOf(tracks[i]);
      TRIMO_RETURN_IF_ERROR(writer->Append(0, s.sensor_id, hello));
      wire::RecordEntry clock;
      clock.set_sensor_id(s.sensor_id);
      wire::SensorClock* c = clock.mutable_sensor_clock();
      c->set_sensor_id(s.sensor_id);
      c->set_offset_ns(s.offset_ns);
      c->set_uncertainty_ns(s.uncertainty_ns);
      c->set_method(s.clock);
      c->set_source_file(s.file);
      c->set_source_format(s.format);
      TRIMO_RETURN_IF_ERROR(writer->AppendEntry(clock));
    }
    // Frames in reference time, the sensors interleaved as they would
    // have arrived.
    std::vector<size_t> next(tracks.size(), 0);
    for (;;) {
      size_t pick = tracks.size();
      int64_t pick_t = INT64_MAX;
      for (size_t i = 0; i < tracks.size(); ++i) {
        if (next[i] >= tracks[i].frames.size()) continue;
        const int64_t t = tracks[i].frames[next[i]].t_client_ns +
                          summary.sensors[i].offset_ns;
        if (t < pick_t) {
          pick_t = t;
          pick = i;
        }
      }
      if (pick == tracks.size()) break;
      const BodyFrame& f = tracks[pick].frames[next[pick]++];
      wire::Envelope m;
      ToWire(f, m.mutable_body_frame());
      TRIMO_RETURN_IF_ERROR(writer->Append(pick_t, f.sensor_id.value, m));
    }
    summary.records = writer->records_written();
    return writer->Close();
  }();
  if (!written.ok()) {
    std::filesystem::remove(part, ec);
    return written;
  }
  std::filesystem::rename(part, out, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(part, ec);
    return UnavailableError("cannot rename " + part.string() + " to " +
                            out.string() + ": " + why);
  }
  return summary;
}

}  // namespace trimo
