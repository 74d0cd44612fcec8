#include "trimo/formats/file_info.h"

#include <fmt/format.h>

#include <algorithm>

#include "trimo/formats/asf_amc.h"
#include "trimo/formats/bvh.h"
#include "trimo/formats/c3d.h"
#include "trimo/formats/kinect_mapping.h"
#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/recording.h"
#include "trimo/formats/trc.h"
#include "trimo/util/file_check.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

std::string Extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return e;
}

FileInfo::Sensor SensorEntry(uint32_t id, uint64_t frames,
                             uint64_t depth_frames) {
  FileInfo::Sensor s;
  s.id = id;
  s.frames = frames;
  s.depth_frames = depth_frames;
  return s;
}

StatusOr<FileInfo> DescribeRecording(const std::filesystem::path& path) {
  TRIMO_ASSIGN_OR_RETURN(RecordingContents contents, ReadRecording(path));
  const RecordingSummary s = Summarize(contents);
  FileInfo info;
  info.kind = "recording";
  for (const auto& [id, n] : s.body_frames_by_sensor) {
    info.sensors.push_back(SensorEntry(id, n, 0));
    info.frames += n;
  }
  for (const auto& [sensor_id, n] : s.depth_frames_by_sensor) {
    // (A copy: a lambda cannot capture a structured binding in C++20.)
    const auto id = sensor_id;
    auto it =
        std::find_if(info.sensors.begin(), info.sensors.end(),
                     [&](const FileInfo::Sensor& x) { return x.id == id; });
    if (it == info.sensors.end()) {
      info.sensors.push_back(SensorEntry(id, 0, n));
    } else {
      it->depth_frames = n;
    }
  }
  auto sensor = [&](uint32_t id) -> FileInfo::Sensor& {
    for (FileInfo::Sensor& x : info.sensors)
      if (x.id == id) return x;
    info.sensors.push_back(SensorEntry(id, 0, 0));
    return info.sensors.back();
  };
  for (const wire::RecordEntry& e : contents.entries) {
    if (e.has_message() && e.message().has_handshake()) {
      const wire::Handshake& h = e.message().handshake();
      sensor(h.sensor_id()).model = h.sensor().model();
    } else if (e.has_sensor_truth()) {
      FileInfo::Sensor& x = sensor(e.sensor_truth().sensor_id());
      x.clock = "simulated";
      x.clock_offset_s = NanosToSeconds(e.sensor_truth().clock_offset_ns());
    } else if (e.has_sensor_clock()) {
      const wire::SensorClock& c = e.sensor_clock();
      FileInfo::Sensor& x = sensor(c.sensor_id());
      x.clock = c.method();
      x.clock_offset_s = NanosToSeconds(c.offset_ns());
      x.clock_uncertainty_s = NanosToSeconds(c.uncertainty_ns());
      x.source_file = c.source_file();
      x.source_format = c.source_format();
    }
  }
  std::sort(info.sensors.begin(), info.sensors.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  info.duration_s = s.duration_s;
  info.rate_hz = s.body_frame_rate_hz;
  info.bodies = s.max_bodies_in_frame;
  info.joints = kJointCount;
  info.messages = s.messages_by_kind;
  info.tail_problem = contents.tail_problem;
  info.world_frame = s.world_frame;
  info.world_frame_description = s.world_frame_description;
  info.has_ground_truth = s.ground_truth_frames > 0 || s.sensor_truths > 0 ||
                          s.body_frames_with_truth > 0;
  info.ground_truth_frames = s.ground_truth_frames;
  info.body_frames_with_truth = s.body_frames_with_truth;
  return info;
}

void FillMotion(const MotionClip& clip, FileInfo* info) {
  info->frames = clip.frames.size();
  info->rate_hz = clip.frame_rate_hz;
  info->duration_s = clip.DurationSeconds();
  info->bodies = 1;
  info->height_m = clip.frames.empty() ? 0 : HeadToFootHeight(clip.frames[0]);
}

}  // namespace

StatusOr<FileInfo> DescribeFile(const std::filesystem::path& path) {
  TRIMO_RETURN_IF_ERROR(CheckRegularFile(path));
  StatusOr<FileInfo> result = InternalError("unreachable");
  const std::string ext = Extension(path);
  if (LooksLikeRecording(path)) {
    result = DescribeRecording(path);
  } else if (ext == ".trec") {
    return InvalidArgumentError(
        path.string() + " is not a trimo recording (no TRIMOREC magic)");
  } else if (ext == ".bvh") {
    TRIMO_ASSIGN_OR_RETURN(BvhFile bvh, ReadBvh(path));
    TRIMO_ASSIGN_OR_RETURN(MotionClip clip,
                           BvhToMotion(bvh, path.filename().string()));
    FileInfo info;
    info.kind = "bvh";
    FillMotion(clip, &info);
    info.joints = static_cast<uint32_t>(
        std::count_if(bvh.joints.begin(), bvh.joints.end(),
                      [](const BvhJoint& j) { return !j.end_site; }));
    auto mapper = KinectMapper::ForSkeleton(bvh.PointNames());
    info.mapping = mapper.ok() ? mapper->profile_name() : "";
    const double scale = GuessMetresPerUnit(bvh.RestHeight());
    info.units =
        fmt::format("{:.5g} m per unit (guessed from the rest height)", scale);
    result = info;
  } else if (ext == ".amc" || ext == ".asf") {
    const std::filesystem::path& amc = path;
    std::filesystem::path asf;
    if (ext == ".asf") {
      // The ASF alone has no motion: describe the skeleton.
      TRIMO_ASSIGN_OR_RETURN(AsfSkeleton skeleton, ReadAsf(path));
      FileInfo info;
      info.kind = "asf";
      info.joints = static_cast<uint32_t>(skeleton.bones.size());
      info.units = fmt::format("{:.5g} m per unit", skeleton.MetresPerUnit());
      auto mapper = KinectMapper::ForSkeleton(skeleton.PointNames());
      info.mapping = mapper.ok() ? mapper->profile_name() : "";
      result = info;
    } else {
      TRIMO_ASSIGN_OR_RETURN(asf, FindAsfFor(amc));
      TRIMO_ASSIGN_OR_RETURN(AsfSkeleton skeleton, ReadAsf(asf));
      TRIMO_ASSIGN_OR_RETURN(MotionClip clip, ReadAsfAmcMotion(amc, asf));
      FileInfo info;
      info.kind = "asf_amc";
      FillMotion(clip, &info);
      info.joints = static_cast<uint32_t>(skeleton.bones.size());
      info.units = fmt::format("{:.5g} m per unit", skeleton.MetresPerUnit());
      info.mapping = "cmu-asf";
      result = info;
    }
  } else if (ext == ".skeleton") {
    TRIMO_ASSIGN_OR_RETURN(NtuRecording rec, ReadNtuSkeleton(path));
    FileInfo info;
    info.kind = "ntu_skeleton";
    info.frames = rec.frames.size();
    info.rate_hz = kNtuFrameRateHz;
    info.duration_s =
        rec.frames.empty()
            ? 0
            : static_cast<double>(rec.frames.size() - 1) / kNtuFrameRateHz;
    info.bodies = rec.max_bodies;
    info.joints = kJointCount;
    info.sensors.push_back(
        SensorEntry(rec.frames.empty() ? 1 : rec.frames[0].sensor_id.value,
                    rec.frames.size(), 0));
    result = info;
  } else if (ext == ".trc") {
    TRIMO_ASSIGN_OR_RETURN(TrcData trc, ReadTrc(path));
    FileInfo info;
    info.kind = "trc";
    info.frames = trc.frame_count();
    info.rate_hz = trc.data_rate_hz;
    info.duration_s =
        trc.frame_count() ? trc.times_s.back() - trc.times_s.front() : 0;
    info.markers = static_cast<uint32_t>(trc.markers.size());
    info.bodies = 1;
    info.units = trc.units;
    result = info;
  } else if (ext == ".c3d" || LooksLikeC3d(path)) {
    TRIMO_ASSIGN_OR_RETURN(const C3dPoints c3d, ReadC3d(path));
    FileInfo info;
    info.kind = "c3d";
    info.frames = c3d.frames.size();
    info.rate_hz = c3d.rate_hz;
    info.duration_s =
        c3d.frames.empty()
            ? 0
            : static_cast<double>(c3d.frames.size() - 1) / c3d.rate_hz;
    info.markers = static_cast<uint32_t>(c3d.labels.size());
    info.bodies = 1;
    info.units = c3d.units;
    result = info;
  } else {
    return InvalidArgumentError(fmt::format(
        "{}: unknown file kind '{}' (trimo reads recordings, .bvh, .asf/.amc, "
        ".skeleton, .trc and .c3d)",
        path.string(), ext));
  }
  if (result.ok()) result->path = path.string();
  return result;
}

}  // namespace trimo
