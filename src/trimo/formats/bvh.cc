#include "trimo/formats/bvh.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "trimo/formats/kinect_mapping.h"
#include "trimo/util/option_check.h"

namespace trimo {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Walks the tokens of the HIERARCHY block, a line at a time (holding one
// line's tokens, not the whole block's: a hierarchy of 50 MB took 24 bytes
// a token at once).
class TokenStream {
 public:
  TokenStream(const TextFile& file, size_t end_line)
      : file_(file), end_line_(end_line) {
    Fill();
  }
  bool done() const { return at_ >= tokens_.size(); }
  size_t line() const { return done() ? last_line_ : line_; }
  Status Error(const std::string& what) const {
    return file_.ErrorAt(line(), what);
  }
  // An error about the token just taken.
  Status ErrorAtLast(const std::string& what) const {
    return file_.ErrorAt(last_line_, what);
  }
  StatusOr<std::string_view> Next(const char* expected) {
    if (done())
      return Error(fmt::format("file ends where {} was expected", expected));
    last_line_ = line_;
    const std::string_view t = tokens_[at_++];
    previous_ = {t, last_line_};
    if (done()) Fill();
    return t;
  }
  // Gives the token just taken back (once).
  void Unget() {
    if (at_ > 0 && line_ == previous_.second) {
      --at_;
    } else {
      tokens_.insert(tokens_.begin() + static_cast<std::ptrdiff_t>(at_),
                     previous_.first);
      line_ = previous_.second;
    }
  }
  Status Expect(std::string_view word) {
    TRIMO_ASSIGN_OR_RETURN(std::string_view t, Next(std::string(word).c_str()));
    if (t != word) {
      Unget();
      return Error(fmt::format("expected '{}', found '{}'", word, t));
    }
    return Status::Ok();
  }
  StatusOr<double> Number(const char* what) {
    TRIMO_ASSIGN_OR_RETURN(std::string_view t, Next(what));
    double v = 0;
    if (!ParseDouble(t, &v) || !std::isfinite(v)) {
      Unget();
      return Error(fmt::format("expected {} (a number), found '{}'", what, t));
    }
    return v;
  }

 private:
  // The next line with tokens, if any.
  void Fill() {
    tokens_.clear();
    at_ = 0;
    while (tokens_.empty() && next_line_ < end_line_) {
      line_ = next_line_++;
      tokens_ = SplitWhitespace(file_.line(line_));
    }
  }

  const TextFile& file_;
  size_t end_line_;
  size_t next_line_ = 0;
  size_t line_ = 0;       // of tokens_
  size_t last_line_ = 0;  // of the token taken last
  std::vector<std::string_view> tokens_;
  size_t at_ = 0;
  std::pair<std::string_view, size_t> previous_;
};

StatusOr<BvhChannel> ParseChannel(std::string_view t) {
  if (t == "Xposition") return BvhChannel::kXposition;
  if (t == "Yposition") return BvhChannel::kYposition;
  if (t == "Zposition") return BvhChannel::kZposition;
  if (t == "Xrotation") return BvhChannel::kXrotation;
  if (t == "Yrotation") return BvhChannel::kYrotation;
  if (t == "Zrotation") return BvhChannel::kZrotation;
  return InvalidArgumentError(fmt::format(
      "unknown channel '{}' (expected X/Y/Z position or rotation)", t));
}

Status ParseJoint(TokenStream& ts, int parent, bool end_site, std::string name,
                  BvhFile* bvh, int depth) {
  if (depth > 256) return ts.Error("hierarchy nested deeper than 256 joints");
  if (bvh->joints.size() >= kMaxSkeletonJoints)
    return ts.Error(fmt::format(
        "more than {} joints: no skeleton trimo reads is this large",
        kMaxSkeletonJoints));
  const int index = static_cast<int>(bvh->joints.size());
  bvh->joints.push_back({});
  bvh->joints.back().name = std::move(name);
  bvh->joints.back().parent = parent;
  bvh->joints.back().end_site = end_site;
  TRIMO_RETURN_IF_ERROR(ts.Expect("{"));
  TRIMO_RETURN_IF_ERROR(ts.Expect("OFFSET"));
  Eigen::Vector3d offset;
  for (int k = 0; k < 3; ++k) {
    TRIMO_ASSIGN_OR_RETURN(offset[k], ts.Number("an OFFSET coordinate"));
  }
  bvh->joints[static_cast<size_t>(index)].offset = offset;
  if (!end_site) {
    TRIMO_RETURN_IF_ERROR(ts.Expect("CHANNELS"));
    TRIMO_ASSIGN_OR_RETURN(const double count, ts.Number("the channel count"));
    if (count < 0 || count > 6 || count != std::floor(count)) {
      return ts.Error(fmt::format("channel count {} is not 0 to 6", count));
    }
    auto& joint = bvh->joints[static_cast<size_t>(index)];
    joint.first_channel = bvh->channel_count;
    for (int c = 0; c < static_cast<int>(count); ++c) {
      TRIMO_ASSIGN_OR_RETURN(std::string_view t, ts.Next("a channel name"));
      auto channel = ParseChannel(t);
      if (!channel.ok()) return ts.ErrorAtLast(channel.status().message());
      bvh->joints[static_cast<size_t>(index)].channels.push_back(*channel);
    }
    bvh->channel_count += static_cast<int>(count);
  }
  while (true) {
    TRIMO_ASSIGN_OR_RETURN(std::string_view t,
                           ts.Next("'}', JOINT or End Site"));
    if (t == "}") return Status::Ok();
    if (end_site)
      return ts.Error(
          fmt::format("expected '}}' closing End Site, found '{}'", t));
    if (t == "JOINT") {
      TRIMO_ASSIGN_OR_RETURN(std::string_view child, ts.Next("a joint name"));
      TRIMO_RETURN_IF_ERROR(
          ParseJoint(ts, index, false, std::string(child), bvh, depth + 1));
    } else if (t == "End") {
      TRIMO_RETURN_IF_ERROR(ts.Expect("Site"));
      TRIMO_RETURN_IF_ERROR(
          ParseJoint(ts, index, true,
                     bvh->joints[static_cast<size_t>(index)].name + "_end", bvh,
                     depth + 1));
    } else {
      return ts.Error(
          fmt::format("expected '}}', JOINT or End Site, found '{}'", t));
    }
  }
}

Eigen::Matrix3d AxisRotation(BvhChannel c, double degrees) {
  const double a = degrees * kDegToRad;
  switch (c) {
    case BvhChannel::kXrotation:
      return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
    case BvhChannel::kYrotation:
      return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
    case BvhChannel::kZrotation:
      return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    default:
      return Eigen::Matrix3d::Identity();
  }
}

}  // namespace

std::vector<std::string> BvhFile::PointNames() const {
  std::vector<std::string> names;
  names.reserve(joints.size());
  for (const auto& j : joints) names.push_back(j.name);
  return names;
}

std::vector<Eigen::Vector3d> BvhFile::PointPositions(size_t frame) const {
  std::vector<Eigen::Matrix3d> rotation(joints.size());
  std::vector<Eigen::Vector3d> position(joints.size());
  const double* row =
      frame < frame_count()
          ? values.data() + frame * static_cast<size_t>(channel_count)
          : nullptr;
  for (size_t i = 0; i < joints.size(); ++i) {
    const BvhJoint& j = joints[i];
    Eigen::Vector3d local_t = j.offset;
    Eigen::Matrix3d local_r = Eigen::Matrix3d::Identity();
    for (size_t c = 0; c < j.channels.size() && row; ++c) {
      const double v = row[static_cast<size_t>(j.first_channel) + c];
      switch (j.channels[c]) {
        case BvhChannel::kXposition:
          local_t.x() += v;
          break;
        case BvhChannel::kYposition:
          local_t.y() += v;
          break;
        case BvhChannel::kZposition:
          local_t.z() += v;
          break;
        default:
          local_r = local_r * AxisRotation(j.channels[c], v);
      }
    }
    if (j.parent < 0) {
      position[i] = local_t;
      rotation[i] = local_r;
    } else {
      const auto p = static_cast<size_t>(j.parent);
      position[i] = position[p] + rotation[p] * local_t;
      rotation[i] = rotation[p] * local_r;
    }
  }
  return position;
}

double BvhFile::RestHeight() const {
  std::vector<Eigen::Vector3d> rest(joints.size());
  double lo = 0, hi = 0;
  for (size_t i = 0; i < joints.size(); ++i) {
    rest[i] = joints[i].offset;
    if (joints[i].parent >= 0)
      rest[i] += rest[static_cast<size_t>(joints[i].parent)];
    lo = std::min(lo, rest[i].y());
    hi = std::max(hi, rest[i].y());
  }
  return hi - lo;
}

StatusOr<BvhFile> ParseBvh(const TextFile& file) {
  size_t motion_line = file.line_count();
  for (size_t i = 0; i < file.line_count(); ++i) {
    if (Trim(file.line(i)) == "MOTION") {
      motion_line = i;
      break;
    }
  }
  if (motion_line == file.line_count()) {
    return file.ErrorAt(file.line_count() == 0 ? 0 : file.line_count() - 1,
                        "no MOTION block");
  }
  BvhFile bvh;
  TokenStream ts(file, motion_line);
  TRIMO_RETURN_IF_ERROR(ts.Expect("HIERARCHY"));
  while (!ts.done()) {
    TRIMO_RETURN_IF_ERROR(ts.Expect("ROOT"));
    TRIMO_ASSIGN_OR_RETURN(std::string_view name, ts.Next("the root's name"));
    TRIMO_RETURN_IF_ERROR(
        ParseJoint(ts, -1, false, std::string(name), &bvh, 0));
  }
  if (bvh.joints.empty()) return file.ErrorAt(0, "the hierarchy has no joints");

  // MOTION: "Frames: N", "Frame Time: dt", then N rows of channel values.
  size_t at = motion_line + 1;
  auto next_content_line = [&]() {
    while (at < file.line_count() && Trim(file.line(at)).empty()) ++at;
  };
  next_content_line();
  long long frame_count = 0;
  const size_t frames_line = at;
  {
    if (at >= file.line_count())
      return file.ErrorAt(motion_line, "MOTION has no 'Frames:' line");
    const auto f = SplitWhitespace(file.line(at));
    if (f.size() != 2 || f[0] != "Frames:" || !ParseInt(f[1], &frame_count) ||
        frame_count < 0) {
      return file.ErrorAt(at, "expected 'Frames: <count>'");
    }
    ++at;
  }
  next_content_line();
  {
    if (at >= file.line_count())
      return file.ErrorAt(at - 1, "MOTION has no 'Frame Time:' line");
    const auto f = SplitWhitespace(file.line(at));
    if (f.size() != 3 || f[0] != "Frame" || f[1] != "Time:" ||
        !ParseDouble(f[2], &bvh.frame_time_s) || !(bvh.frame_time_s > 0) ||
        !std::isfinite(bvh.frame_time_s)) {
      return file.ErrorAt(
          at, "expected 'Frame Time: <seconds>' with a positive time");
    }
    ++at;
  }
  if (frame_count > static_cast<long long>(kMaxMotionFrames)) {
    return file.ErrorAt(
        frames_line,
        fmt::format("{} frames: more than trimo reads ({}, an hour "
                    "at 120 Hz)",
                    frame_count, kMaxMotionFrames));
  }
  // Reserved only as far as the file's own lines can hold frames.
  bvh.values.reserve(
      static_cast<size_t>(std::min<long long>(
          frame_count, static_cast<long long>(file.line_count() - at))) *
      static_cast<size_t>(bvh.channel_count));
  for (long long f = 0; f < frame_count; ++f) {
    next_content_line();
    if (at >= file.line_count()) {
      return file.ErrorAt(
          file.line_count() - 1,
          fmt::format("file ends after {} of {} frames", f, frame_count));
    }
    const auto fields = SplitWhitespace(file.line(at));
    if (fields.size() != static_cast<size_t>(bvh.channel_count)) {
      return file.ErrorAt(at, fmt::format("frame {} has {} values, expected {} "
                                          "(one per channel)",
                                          f, fields.size(), bvh.channel_count));
    }
    for (size_t c = 0; c < fields.size(); ++c) {
      double v = 0;
      if (!ParseDouble(fields[c], &v) || !std::isfinite(v)) {
        return file.ErrorAt(at,
                            fmt::format("frame {} value {} is '{}', expected "
                                        "a finite number",
                                        f, c + 1, fields[c]));
      }
      bvh.values.push_back(v);
    }
    ++at;
  }
  return bvh;
}

StatusOr<BvhFile> ReadBvh(const std::filesystem::path& path) {
  TRIMO_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(path));
  return ParseBvh(file);
}

double GuessMetresPerUnit(double rest_height) {
  const double candidates[] = {1.0, 0.0254 / 0.45, 0.0254, 0.01, 0.001};
  for (double scale : candidates) {
    const double h = rest_height * scale;
    if (h >= 1.0 && h <= 2.3) return scale;
  }
  return 0;
}

Status MotionReadOptions::Check() const {
  return CheckOption("metres_per_unit", metres_per_unit,
                     OptionRange::Within(0, 1000));
}

StatusOr<MotionClip> BvhToMotion(const BvhFile& bvh, std::string name,
                                 const MotionReadOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  double scale = options.metres_per_unit;
  if (scale <= 0) {
    scale = GuessMetresPerUnit(bvh.RestHeight());
    if (scale == 0) {
      return InvalidArgumentError(fmt::format(
          "{}: cannot tell the units of a skeleton {} units tall; give "
          "metres per unit explicitly",
          name, bvh.RestHeight()));
    }
  }
  auto mapper = KinectMapper::ForSkeleton(bvh.PointNames());
  if (!mapper.ok()) return mapper.status().WithContext(name);
  MotionClip clip;
  clip.name = std::move(name);
  clip.frame_rate_hz = 1.0 / bvh.frame_time_s;
  clip.frames.reserve(bvh.frame_count());
  for (size_t f = 0; f < bvh.frame_count(); ++f) {
    std::vector<Eigen::Vector3d> points = bvh.PointPositions(f);
    for (auto& p : points) p *= scale;
    clip.frames.push_back(mapper->Map(points));
  }
  return clip;
}

StatusOr<MotionClip> ReadBvhMotion(const std::filesystem::path& path,
                                   const MotionReadOptions& options) {
  TRIMO_ASSIGN_OR_RETURN(BvhFile bvh, ReadBvh(path));
  return BvhToMotion(bvh, path.filename().string(), options);
}

}  // namespace trimo
