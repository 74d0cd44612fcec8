#include "trimo/formats/asf_amc.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <map>
#include <queue>
#include <vector>

#include "trimo/formats/kinect_mapping.h"

namespace trimo {
namespace {

Eigen::Matrix3d AxisAngle(int axis, double radians) {
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::Unit(axis))
      .toRotationMatrix();
}

// ASF rotation orders name the axis applied first first: "XYZ" is
// Rz * Ry * Rx acting on column vectors.
StatusOr<Eigen::Matrix3d> OrderedRotation(std::string_view order,
                                          const Eigen::Vector3d& radians) {
  if (order.size() != 3) return InvalidArgumentError("bad rotation order");
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (char c : order) {
    const int axis = c == 'X' ? 0 : c == 'Y' ? 1 : c == 'Z' ? 2 : -1;
    if (axis < 0) {
      return InvalidArgumentError(
          fmt::format("bad rotation order '{}'", order));
    }
    r = AxisAngle(axis, radians[axis]) * r;
  }
  return r;
}

int DofIndex(std::string_view t) {
  static const std::map<std::string_view, int> kDofs = {
      {"rx", 0}, {"ry", 1}, {"rz", 2}, {"tx", 3}, {"ty", 4}, {"tz", 5},
      {"RX", 0}, {"RY", 1}, {"RZ", 2}, {"TX", 3}, {"TY", 4}, {"TZ", 5}};
  auto it = kDofs.find(t);
  return it == kDofs.end() ? -1 : it->second;
}

bool ParseVector(const std::vector<std::string_view>& f, size_t first,
                 Eigen::Vector3d* out) {
  if (f.size() < first + 3) return false;
  for (int k = 0; k < 3; ++k) {
    if (!ParseDouble(f[first + static_cast<size_t>(k)], &(*out)[k]) ||
        !std::isfinite((*out)[k])) {
      return false;
    }
  }
  return true;
}

Eigen::Matrix3d MotionRotation(const std::vector<int>& dof,
                               const std::vector<double>& values,
                               double angle_scale) {
  // AMC values are applied x, then y, then z, whatever order the dof line
  // lists them in (the CMU viewer's convention).
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < dof.size() && i < values.size(); ++i) {
    if (dof[i] < 3) r[dof[i]] = values[i] * angle_scale;
  }
  return AxisAngle(2, r.z()) * AxisAngle(1, r.y()) * AxisAngle(0, r.x());
}

}  // namespace

std::vector<std::string> AsfSkeleton::PointNames() const {
  std::vector<std::string> names{"root"};
  for (const auto& b : bones) names.push_back(b.name);
  return names;
}

StatusOr<AsfSkeleton> ParseAsf(const TextFile& file) {
  AsfSkeleton asf;
  std::string section;
  std::map<std::string, int> index_of;
  AsfBone bone;
  bool in_bone = false;
  bool saw_bonedata = false, saw_hierarchy = false;
  std::string axis_order_root = "XYZ";
  Eigen::Vector3d root_orientation = Eigen::Vector3d::Zero();
  std::vector<std::pair<std::string, std::vector<std::string>>> hierarchy;
  std::vector<std::pair<std::string, Eigen::Vector3d>> bone_axis_angles;
  std::vector<std::string> bone_axis_orders;

  for (size_t i = 0; i < file.line_count(); ++i) {
    std::string_view line = Trim(file.line(i));
    if (line.empty() || line[0] == '#') continue;
    const auto f = SplitWhitespace(line);
    if (line[0] == ':') {
      section = std::string(f[0]);
      if (section == ":bonedata") saw_bonedata = true;
      if (section == ":hierarchy") saw_hierarchy = true;
      continue;
    }
    if (section == ":units") {
      if (f.size() >= 2 && f[0] == "length") {
        if (!ParseDouble(f[1], &asf.length_unit) || !(asf.length_unit > 0)) {
          return file.ErrorAt(i, "expected 'length <positive number>'");
        }
      } else if (f.size() >= 2 && f[0] == "angle") {
        if (f[1] == "deg") {
          asf.degrees = true;
        } else if (f[1] == "rad") {
          asf.degrees = false;
        } else {
          return file.ErrorAt(
              i, fmt::format("angle unit '{}', expected deg or rad", f[1]));
        }
      }
    } else if (section == ":root") {
      if (f[0] == "order") {
        for (size_t k = 1; k < f.size(); ++k) {
          const int d = DofIndex(f[k]);
          if (d < 0)
            return file.ErrorAt(i,
                                fmt::format("unknown root channel '{}'", f[k]));
          asf.root_order.push_back(d);
        }
      } else if (f[0] == "axis" && f.size() == 2) {
        axis_order_root = std::string(f[1]);
      } else if (f[0] == "position") {
        if (!ParseVector(f, 1, &asf.root_position)) {
          return file.ErrorAt(i, "expected 'position x y z'");
        }
      } else if (f[0] == "orientation") {
        if (!ParseVector(f, 1, &root_orientation)) {
          return file.ErrorAt(i, "expected 'orientation rx ry rz'");
        }
      }
    } else if (section == ":bonedata") {
      if (f[0] == "begin") {
        if (asf.bones.size() >= kMaxSkeletonJoints)
          return file.ErrorAt(
              i,
              fmt::format(
                  "more than {} bones: no skeleton trimo reads is this large",
                  kMaxSkeletonJoints));
        bone = AsfBone();
        in_bone = true;
        bone_axis_angles.push_back({"", Eigen::Vector3d::Zero()});
        bone_axis_orders.push_back("XYZ");
      } else if (!in_bone) {
        return file.ErrorAt(i,
                            fmt::format("expected 'begin', found '{}'", f[0]));
      } else if (f[0] == "end") {
        if (bone.name.empty()) return file.ErrorAt(i, "bone without a name");
        if (index_of.count(bone.name)) {
          return file.ErrorAt(
              i, fmt::format("bone '{}' defined twice", bone.name));
        }
        index_of[bone.name] = static_cast<int>(asf.bones.size());
        bone_axis_angles.back().first = bone.name;
        asf.bones.push_back(bone);
        in_bone = false;
      } else if (f[0] == "name" && f.size() == 2) {
        bone.name = std::string(f[1]);
      } else if (f[0] == "direction") {
        if (!ParseVector(f, 1, &bone.direction) ||
            bone.direction.norm() < 1e-9) {
          return file.ErrorAt(i, "expected 'direction x y z' (non-zero)");
        }
        bone.direction.normalize();
      } else if (f[0] == "length") {
        if (f.size() != 2 || !ParseDouble(f[1], &bone.length) ||
            bone.length < 0) {
          return file.ErrorAt(i, "expected 'length <non-negative number>'");
        }
      } else if (f[0] == "axis") {
        Eigen::Vector3d a;
        if (!ParseVector(f, 1, &a) || f.size() != 5) {
          return file.ErrorAt(i, "expected 'axis ax ay az ORDER'");
        }
        bone_axis_angles.back().second = a;
        bone_axis_orders.back() = std::string(f[4]);
      } else if (f[0] == "dof") {
        for (size_t k = 1; k < f.size(); ++k) {
          const int d = DofIndex(f[k]);
          if (d < 0 || d > 2) {
            if (f[k] == "l") continue;  // bone stretch: no effect on pose
            return file.ErrorAt(i, fmt::format("unsupported dof '{}'", f[k]));
          }
          bone.dof.push_back(d);
        }
      }
      // "id", "limits" and their continuation lines carry nothing we use.
    } else if (section == ":hierarchy") {
      if (f[0] == "begin" || f[0] == "end") continue;
      std::vector<std::string> children;
      for (size_t k = 1; k < f.size(); ++k) children.emplace_back(f[k]);
      hierarchy.push_back({std::string(f[0]), children});
    }
  }
  if (!saw_bonedata)
    return file.ErrorAt(file.line_count() ? file.line_count() - 1 : 0,
                        "no :bonedata section");
  if (!saw_hierarchy)
    return file.ErrorAt(file.line_count() ? file.line_count() - 1 : 0,
                        "no :hierarchy section");
  if (in_bone)
    return file.ErrorAt(file.line_count() - 1,
                        "file ends inside a bone (no 'end')");
  const double angle_scale = asf.degrees ? M_PI / 180.0 : 1.0;
  for (size_t b = 0; b < asf.bones.size(); ++b) {
    auto r = OrderedRotation(bone_axis_orders[b],
                             bone_axis_angles[b].second * angle_scale);
    if (!r.ok())
      return r.status().WithContext(file.name() + ": bone " +
                                    asf.bones[b].name);
    asf.bones[b].axis = *r;
  }
  {
    auto r = OrderedRotation(axis_order_root, root_orientation * angle_scale);
    if (!r.ok()) return r.status().WithContext(file.name() + ": root");
    asf.root_axis = *r;
  }
  // Parents from the hierarchy, then order bones so parents come first.
  std::vector<int> parent(asf.bones.size(), -2);
  for (const auto& [p, children] : hierarchy) {
    int pi = -1;
    if (p != "root") {
      auto it = index_of.find(p);
      if (it == index_of.end())
        return InvalidArgumentError(
            file.name() + ": hierarchy names unknown bone '" + p + "'");
      pi = it->second;
    }
    for (const auto& c : children) {
      auto it = index_of.find(c);
      if (it == index_of.end())
        return InvalidArgumentError(
            file.name() + ": hierarchy names unknown bone '" + c + "'");
      parent[static_cast<size_t>(it->second)] = pi;
    }
  }
  // Parents before children, otherwise in the file's order: a bone is
  // taken once its parent is, the lowest index first (Kahn's algorithm
  // with a heap: n log n, where taking passes over the bones until none
  // moves was quadratic on a long chain listed backwards).
  std::vector<std::vector<size_t>> children_of(asf.bones.size());
  std::priority_queue<size_t, std::vector<size_t>, std::greater<>> ready;
  for (size_t b = 0; b < asf.bones.size(); ++b) {
    if (parent[b] == -2) {
      return InvalidArgumentError(file.name() + ": bone '" +
                                  PrintableText(asf.bones[b].name) +
                                  "' is not in the hierarchy");
    }
    if (parent[b] == -1)
      ready.push(b);
    else
      children_of[static_cast<size_t>(parent[b])].push_back(b);
  }
  std::vector<AsfBone> ordered;
  ordered.reserve(asf.bones.size());
  std::vector<int> new_index(asf.bones.size(), -1);
  while (!ready.empty()) {
    const size_t b = ready.top();
    ready.pop();
    AsfBone copy = std::move(asf.bones[b]);
    copy.parent =
        parent[b] < 0 ? -1 : new_index[static_cast<size_t>(parent[b])];
    new_index[b] = static_cast<int>(ordered.size());
    ordered.push_back(std::move(copy));
    for (size_t c : children_of[b]) ready.push(c);
  }
  if (ordered.size() < asf.bones.size()) {
    return InvalidArgumentError(file.name() + ": the hierarchy has a cycle");
  }
  asf.bones = std::move(ordered);
  if (asf.root_order.empty()) asf.root_order = {3, 4, 5, 0, 1, 2};
  return asf;
}

StatusOr<AsfSkeleton> ReadAsf(const std::filesystem::path& path) {
  TRIMO_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(path));
  return ParseAsf(file);
}

StatusOr<AmcMotion> ParseAmc(const TextFile& file, const AsfSkeleton& asf) {
  std::map<std::string, int> index_of;
  for (size_t b = 0; b < asf.bones.size(); ++b)
    index_of[asf.bones[b].name] = static_cast<int>(b);
  AmcMotion motion;
  AmcFrame* frame = nullptr;
  std::vector<bool> seen;
  long long expected_number = 0;
  auto finish_frame = [&](size_t line) -> Status {
    if (frame == nullptr) return Status::Ok();
    if (frame->root.empty()) {
      return file.ErrorAt(
          line, fmt::format("frame {} has no root line", motion.frames.size()));
    }
    for (size_t b = 0; b < asf.bones.size(); ++b) {
      if (!seen[b] && !asf.bones[b].dof.empty()) {
        return file.ErrorAt(
            line, fmt::format("frame {} lacks bone '{}'", motion.frames.size(),
                              asf.bones[b].name));
      }
    }
    return Status::Ok();
  };
  for (size_t i = 0; i < file.line_count(); ++i) {
    std::string_view line = Trim(file.line(i));
    if (line.empty() || line[0] == '#' || line[0] == ':') continue;
    const auto f = SplitWhitespace(line);
    long long number = 0;
    if (f.size() == 1 && ParseInt(f[0], &number)) {
      TRIMO_RETURN_IF_ERROR(finish_frame(i));
      if (!motion.frames.empty() && number != expected_number) {
        return file.ErrorAt(i, fmt::format("frame number {}, expected {}",
                                           number, expected_number));
      }
      expected_number = number + 1;
      if (motion.frames.size() >= kMaxMotionFrames)
        return file.ErrorAt(i, fmt::format("more than {} frames (an hour at "
                                           "120 Hz): more than trimo reads",
                                           kMaxMotionFrames));
      motion.frames.emplace_back();
      frame = &motion.frames.back();
      frame->bones.assign(asf.bones.size(), {});
      seen.assign(asf.bones.size(), false);
      continue;
    }
    if (frame == nullptr) {
      return file.ErrorAt(
          i, fmt::format("expected a frame number, found '{}'", f[0]));
    }
    std::vector<double> values;
    for (size_t k = 1; k < f.size(); ++k) {
      double v = 0;
      if (!ParseDouble(f[k], &v) || !std::isfinite(v)) {
        return file.ErrorAt(
            i, fmt::format("value '{}' of '{}' is not a finite number", f[k],
                           f[0]));
      }
      values.push_back(v);
    }
    if (f[0] == "root") {
      if (values.size() != asf.root_order.size()) {
        return file.ErrorAt(
            i, fmt::format("root has {} values, expected {}", values.size(),
                           asf.root_order.size()));
      }
      frame->root = std::move(values);
      continue;
    }
    auto it = index_of.find(std::string(f[0]));
    if (it == index_of.end()) {
      return file.ErrorAt(
          i, fmt::format("unknown bone '{}' (not in the ASF)", f[0]));
    }
    const auto b = static_cast<size_t>(it->second);
    if (values.size() != asf.bones[b].dof.size()) {
      return file.ErrorAt(
          i, fmt::format("bone '{}' has {} values, expected {}", f[0],
                         values.size(), asf.bones[b].dof.size()));
    }
    frame->bones[b] = std::move(values);
    seen[b] = true;
  }
  TRIMO_RETURN_IF_ERROR(
      finish_frame(file.line_count() ? file.line_count() - 1 : 0));
  if (motion.frames.empty()) return file.ErrorAt(0, "no frames");
  return motion;
}

std::vector<Eigen::Vector3d> AsfPointPositions(const AsfSkeleton& asf,
                                               const AmcFrame& frame) {
  const double angle_scale = asf.degrees ? M_PI / 180.0 : 1.0;
  Eigen::Vector3d root_t = asf.root_position;
  Eigen::Vector3d root_r = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < asf.root_order.size() && k < frame.root.size(); ++k) {
    const int d = asf.root_order[k];
    if (d >= 3) {
      root_t[d - 3] = frame.root[k];
    } else {
      root_r[d] = frame.root[k] * angle_scale;
    }
  }
  const Eigen::Matrix3d root_m = AxisAngle(2, root_r.z()) *
                                 AxisAngle(1, root_r.y()) *
                                 AxisAngle(0, root_r.x());
  const Eigen::Matrix3d root_rotation =
      asf.root_axis * root_m * asf.root_axis.transpose();

  std::vector<Eigen::Vector3d> points(asf.bones.size() + 1);
  std::vector<Eigen::Matrix3d> rotation(asf.bones.size());
  points[0] = root_t;
  for (size_t b = 0; b < asf.bones.size(); ++b) {
    const AsfBone& bone = asf.bones[b];
    const Eigen::Matrix3d& parent_rotation =
        bone.parent < 0 ? root_rotation
                        : rotation[static_cast<size_t>(bone.parent)];
    const Eigen::Vector3d& parent_end =
        bone.parent < 0 ? points[0]
                        : points[static_cast<size_t>(bone.parent) + 1];
    const Eigen::Matrix3d m =
        MotionRotation(bone.dof, frame.bones[b], angle_scale);
    rotation[b] = parent_rotation * bone.axis * m * bone.axis.transpose();
    points[b + 1] = parent_end + bone.length * (rotation[b] * bone.direction);
  }
  return points;
}

StatusOr<std::filesystem::path> FindAsfFor(const std::filesystem::path& amc) {
  const std::string stem = amc.stem().string();
  std::vector<std::filesystem::path> tried;
  tried.push_back(amc.parent_path() / (stem + ".asf"));
  if (auto u = stem.find('_'); u != std::string::npos) {
    tried.push_back(amc.parent_path() / (stem.substr(0, u) + ".asf"));
  }
  for (const auto& p : tried) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p;
  }
  std::string names;
  for (const auto& p : tried)
    names += (names.empty() ? "" : " or ") + p.string();
  return NotFoundError(
      fmt::format("{}: no skeleton file found (looked for {}); "
                  "give the .asf explicitly",
                  amc.string(), names));
}

StatusOr<MotionClip> ReadAsfAmcMotion(const std::filesystem::path& amc_path,
                                      std::filesystem::path asf_path,
                                      double frame_rate_hz) {
  if (asf_path.empty()) {
    TRIMO_ASSIGN_OR_RETURN(asf_path, FindAsfFor(amc_path));
  }
  TRIMO_ASSIGN_OR_RETURN(AsfSkeleton asf, ReadAsf(asf_path));
  TRIMO_ASSIGN_OR_RETURN(TextFile amc_file, TextFile::Read(amc_path));
  TRIMO_ASSIGN_OR_RETURN(AmcMotion motion, ParseAmc(amc_file, asf));
  auto mapper = KinectMapper::ForSkeleton(asf.PointNames());
  if (!mapper.ok()) return mapper.status().WithContext(asf_path.string());
  MotionClip clip;
  clip.name = amc_path.filename().string();
  clip.frame_rate_hz = frame_rate_hz;
  const double scale = asf.MetresPerUnit();
  for (const AmcFrame& frame : motion.frames) {
    std::vector<Eigen::Vector3d> points = AsfPointPositions(asf, frame);
    for (auto& p : points) p *= scale;
    clip.frames.push_back(mapper->Map(points));
  }
  return clip;
}

}  // namespace trimo
