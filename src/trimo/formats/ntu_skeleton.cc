#include "trimo/formats/ntu_skeleton.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "trimo/util/time.h"

namespace trimo {
namespace {

// Walks the file line by line; every read says what it expected.
class LineCursor {
 public:
  explicit LineCursor(const TextFile& file) : file_(file) {}

  StatusOr<std::vector<std::string_view>> Fields(size_t count,
                                                 const std::string& what) {
    // Blank lines carry nothing in this format; skip them.
    while (at_ < file_.line_count() && Trim(file_.line(at_)).empty()) ++at_;
    if (at_ >= file_.line_count()) {
      return file_.ErrorAt(file_.line_count() ? file_.line_count() - 1 : 0,
                           "file ends where " + what + " was expected");
    }
    auto f = SplitWhitespace(file_.line(at_));
    if (f.size() != count) {
      return file_.ErrorAt(
          at_, fmt::format("expected {} ({} fields), found {} fields", what,
                           count, f.size()));
    }
    last_ = at_++;
    return f;
  }

  StatusOr<long long> Integer(const std::string& what, long long lo,
                              long long hi) {
    TRIMO_ASSIGN_OR_RETURN(auto f, Fields(1, what));
    long long v = 0;
    if (!ParseInt(f[0], &v) || v < lo || v > hi) {
      return file_.ErrorAt(
          last_, fmt::format("expected {} (an integer {} to {}), found '{}'",
                             what, lo, hi, f[0]));
    }
    return v;
  }

  Status ErrorHere(const std::string& m) const {
    return file_.ErrorAt(last_, m);
  }
  bool AtEnd() {
    while (at_ < file_.line_count() && Trim(file_.line(at_)).empty()) ++at_;
    return at_ >= file_.line_count();
  }
  size_t line() const { return at_; }

 private:
  const TextFile& file_;
  size_t at_ = 0;
  size_t last_ = 0;
};

}  // namespace

bool ParseNtuFileName(const std::string& file_name, NtuFileName* out) {
  char tail[64] = {};
  // %n is not counted; check the suffix by hand.
  if (std::sscanf(file_name.c_str(), "S%3dC%3dP%3dR%3dA%3d%63s", &out->setup,
                  &out->camera, &out->performer, &out->replication,
                  &out->action, tail) != 6) {
    return false;
  }
  return std::string(tail) == ".skeleton";
}

StatusOr<NtuRecording> ParseNtuSkeleton(const TextFile& file,
                                        SensorId sensor_id) {
  LineCursor cursor(file);
  NtuRecording rec;
  TRIMO_ASSIGN_OR_RETURN(const long long frame_count,
                         cursor.Integer("the frame count", 0, 10'000'000));
  rec.frames.reserve(
      static_cast<size_t>(std::min<long long>(frame_count, 100'000)));
  for (long long f = 0; f < frame_count; ++f) {
    BodyFrame frame;
    frame.sensor_id = sensor_id;
    frame.sequence = static_cast<uint64_t>(f);
    frame.t_client_ns =
        SecondsToNanos(static_cast<double>(f) / kNtuFrameRateHz);
    TRIMO_ASSIGN_OR_RETURN(
        const long long body_count,
        cursor.Integer(fmt::format("the body count of frame {}", f), 0,
                       kMaxBodies));
    for (long long b = 0; b < body_count; ++b) {
      TRIMO_ASSIGN_OR_RETURN(
          auto info,
          cursor.Fields(10, fmt::format("body {} of frame {}: trackingID "
                                        "and 9 body fields",
                                        b, f)));
      Body body;
      // Tracking ids are 64-bit unsigned; parse as such.
      const std::string id(info[0]);
      char* end = nullptr;
      body.tracking_id = std::strtoull(id.c_str(), &end, 10);
      if (end == id.c_str() || *end != '\0') {
        return cursor.ErrorHere(
            fmt::format("trackingID '{}' is not an unsigned integer", id));
      }
      TRIMO_ASSIGN_OR_RETURN(
          const long long joint_count,
          cursor.Integer(
              fmt::format("the joint count of body {} in frame {}", b, f), 0,
              1000));
      if (joint_count != kJointCount) {
        return cursor.ErrorHere(
            fmt::format("body {} of frame {} has {} joints, expected {}", b, f,
                        joint_count, kJointCount));
      }
      for (int j = 0; j < kJointCount; ++j) {
        TRIMO_ASSIGN_OR_RETURN(
            auto v, cursor.Fields(
                        12, fmt::format("joint {} ({}) of body {} in frame {}",
                                        j, JointName(JointAt(j)), b, f)));
        double xyz[3];
        for (int k = 0; k < 3; ++k) {
          if (!ParseDouble(v[static_cast<size_t>(k)], &xyz[k]) ||
              !std::isfinite(xyz[k])) {
            return cursor.ErrorHere(fmt::format(
                "joint {} ({}) coordinate {} is '{}', expected a finite number",
                j, JointName(JointAt(j)), "xyz"[k], v[static_cast<size_t>(k)]));
          }
        }
        for (size_t k = 3; k < 11; ++k) {
          double unused = 0;
          if (!ParseDouble(v[k], &unused)) {
            return cursor.ErrorHere(
                fmt::format("joint {} ({}) field {} is '{}', expected a number",
                            j, JointName(JointAt(j)), k + 1, v[k]));
          }
        }
        long long state = 0;
        if (!ParseInt(v[11], &state) ||
            !TrackingStateFromInt(static_cast<int>(state))) {
          return cursor.ErrorHere(fmt::format(
              "joint {} ({}) tracking state is '{}', expected 0, 1 or 2", j,
              JointName(JointAt(j)), v[11]));
        }
        body.joints[j] = {Eigen::Vector3d(xyz[0], xyz[1], xyz[2]),
                          *TrackingStateFromInt(static_cast<int>(state))};
      }
      frame.bodies.push_back(body);
    }
    rec.max_bodies =
        std::max(rec.max_bodies, static_cast<uint32_t>(frame.bodies.size()));
    rec.frames.push_back(std::move(frame));
  }
  if (!cursor.AtEnd()) {
    return file.ErrorAt(cursor.line(),
                        fmt::format("unexpected content after the {} frames "
                                    "the file declares",
                                    frame_count));
  }
  return rec;
}

StatusOr<NtuRecording> ReadNtuSkeleton(const std::filesystem::path& path,
                                       SensorId fallback_sensor_id) {
  TRIMO_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(path));
  NtuFileName name;
  const SensorId id = ParseNtuFileName(path.filename().string(), &name)
                          ? SensorId{static_cast<uint32_t>(name.camera)}
                          : fallback_sensor_id;
  return ParseNtuSkeleton(file, id);
}

std::string FormatNtuSkeleton(const std::vector<BodyFrame>& frames,
                              const PinholeCamera& depth_camera) {
  std::vector<const BodyFrame*> rows;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0 && frames[i].sequence > frames[i - 1].sequence + 1) {
      const uint64_t missing = frames[i].sequence - frames[i - 1].sequence - 1;
      for (uint64_t k = 0; k < missing; ++k) rows.push_back(nullptr);
    }
    rows.push_back(&frames[i]);
  }
  std::string out = fmt::format("{}\n", rows.size());
  for (const BodyFrame* f : rows) {
    if (f == nullptr) {
      out += "0\n";
      continue;
    }
    out += fmt::format("{}\n", f->bodies.size());
    for (const Body& body : f->bodies) {
      out += fmt::format("{} 0 0 0 0 0 0 0 0 2\n{}\n", body.tracking_id,
                         kJointCount);
      for (const JointObservation& j : body.joints) {
        const Eigen::Vector3d& p = j.position_in_sensor;
        Eigen::Vector2d px = Eigen::Vector2d::Zero();
        if (j.state != TrackingState::kNotTracked) {
          if (auto projected = depth_camera.Project(p)) px = *projected;
        }
        out += fmt::format("{} {} {} {} {} 0 0 0 0 0 0 {}\n", p.x(), p.y(),
                           p.z(), px.x(), px.y(), static_cast<int>(j.state));
      }
    }
  }
  return out;
}

Status WriteNtuSkeleton(const std::filesystem::path& path,
                        const std::vector<BodyFrame>& frames,
                        const PinholeCamera& depth_camera) {
  std::ofstream file(path, std::ios::binary);
  if (!file) {
    return InvalidArgumentError(
        fmt::format("{}: cannot open for writing", path.string()));
  }
  file << FormatNtuSkeleton(frames, depth_camera);
  file.close();
  if (!file) {
    return InternalError(fmt::format("{}: write failed", path.string()));
  }
  return Status::Ok();
}

}  // namespace trimo
