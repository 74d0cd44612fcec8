#include "trimo/formats/export.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "trimo/protocol/convert.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using J = JointType;

class OutFile {
 public:
  explicit OutFile(const std::filesystem::path& path)
      : path_(path), tmp_(path.string() + ".tmp"), out_(tmp_) {}
  std::ofstream& stream() { return out_; }
  bool opened() const { return out_.is_open(); }
  Status Close() {
    out_.close();
    if (!out_) return UnavailableError("cannot write " + tmp_.string());
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec)
      return UnavailableError(fmt::format("cannot rename {} to {}: {}",
                                          tmp_.string(), path_.string(),
                                          ec.message()));
    return Status::Ok();
  }

 private:
  std::filesystem::path path_, tmp_;
  std::ofstream out_;
};

Status CannotOpen(const std::filesystem::path& path) {
  return UnavailableError(fmt::format("cannot write {}", path.string()));
}

}  // namespace

StatusOr<std::vector<ExportFrame>> FusedFramesOf(
    const RecordingContents& recording, const std::string& method) {
  std::vector<ExportFrame> out;
  for (const wire::RecordEntry& e : recording.entries) {
    if (!e.has_fused()) continue;
    const wire::FusedFrame& f = e.fused();
    if (!method.empty() && f.method() != method) continue;
    ExportFrame frame;
    frame.t_s = NanosToSeconds(f.t_server_ns());
    for (const wire::FusedPersonMsg& p : f.people()) {
      ExportPerson person;
      person.id = p.person_id();
      for (int j = 0; j < std::min(p.joints_size(), kJointCount); ++j) {
        const wire::FusedJointMsg& jm = p.joints(j);
        ExportJoint& ej = person.joints[j];
        ej.valid = jm.valid() && ToEigen(jm.position()).allFinite();
        ej.position = ToEigen(jm.position());
        ej.views = static_cast<int>(jm.views());
        ej.sigma_m = jm.sigma_m();
      }
      frame.people.push_back(person);
    }
    out.push_back(std::move(frame));
  }
  if (out.empty()) {
    return FailedPreconditionError(
        method.empty()
            ? "the recording has no fused frames: record with `trimo server "
              "--record` or fuse it first with `trimo fuse`"
            : fmt::format("the recording has no fused frames of method '{}'",
                          method));
  }
  std::stable_sort(
      out.begin(), out.end(),
      [](const ExportFrame& a, const ExportFrame& b) { return a.t_s < b.t_s; });
  return out;
}

// The longest session a uniform track is made for.
constexpr double kMaxTrackSpanS = 24 * 3600;

StatusOr<UniformTrack> ResampleTrack(const std::vector<ExportFrame>& frames,
                                     double rate_hz, uint64_t person_id) {
  if (!(rate_hz > 0 && rate_hz <= 1000))
    return InvalidArgumentError("rate must be in (0, 1000] Hz");
  // The person's frames; without an id, each frame's person with the
  // most valid joints (one subject whose id may change when tracking is
  // lost).
  std::vector<std::pair<double, const ExportPerson*>> mine;
  for (const ExportFrame& f : frames) {
    const ExportPerson* pick = nullptr;
    int pick_valid = -1;
    for (const ExportPerson& p : f.people) {
      if (person_id != 0 && p.id != person_id) continue;
      int valid = 0;
      for (const ExportJoint& j : p.joints) valid += j.valid ? 1 : 0;
      if (valid > pick_valid) {
        pick = &p;
        pick_valid = valid;
      }
    }
    if (pick) mine.emplace_back(f.t_s, pick);
  }
  if (mine.empty())
    return FailedPreconditionError(
        person_id ? fmt::format("no fused frames of person {}", person_id)
                  : std::string("no fused frames with a person in them"));
  // A uniform grid spans the first frame to the last: a time stamp far
  // from the others (a client's clock gone wrong) would make it huge. A
  // day at most, and the gap that made it longer named.
  const double span = mine.back().first - mine.front().first;
  if (span > kMaxTrackSpanS) {
    size_t widest = 1;
    for (size_t i = 1; i < mine.size(); ++i) {
      if (mine[i].first - mine[i - 1].first >
          mine[widest].first - mine[widest - 1].first)
        widest = i;
    }
    return InvalidArgumentError(fmt::format(
        "the fused frames span {:.0f} s, more than a uniform track of a "
        "day can hold: the widest gap is {:.1f} s, between frames at {:.3f} "
        "s and {:.3f} s (a time stamp far from the others?)",
        span, mine[widest].first - mine[widest - 1].first,
        mine[widest - 1].first, mine[widest].first));
  }
  UniformTrack track;
  track.rate_hz = rate_hz;
  track.person_id = person_id ? person_id : mine.front().second->id;
  track.t0_s = mine.front().first;
  const double period = 1.0 / rate_hz;
  size_t k = 0;
  for (double t = track.t0_s; t <= mine.back().first + 1e-9; t += period) {
    while (k + 1 < mine.size() &&
           std::abs(mine[k + 1].first - t) <= std::abs(mine[k].first - t))
      ++k;
    JointArray<std::optional<Eigen::Vector3d>> joints;
    JointArray<double> sigma{};
    JointArray<int> views{};
    if (std::abs(mine[k].first - t) <= 0.5 * period + 1e-9) {
      for (size_t j = 0; j < kJointCount; ++j) {
        const ExportJoint& ej = mine[k].second->joints[j];
        if (!ej.valid) continue;
        joints[j] = ej.position;
        sigma[j] = ej.sigma_m;
        views[j] = ej.views;
      }
    }
    track.frames.push_back(joints);
    track.sigma_m.push_back(sigma);
    track.views.push_back(views);
  }
  return track;
}

Status WriteTrc(const UniformTrack& track, const std::filesystem::path& path) {
  OutFile file(path);
  if (!file.opened()) return CannotOpen(path);
  std::ofstream& out = file.stream();
  const size_t n = track.frames.size();
  out << "PathFileType\t4\t(X/Y/Z)\t" << path.filename().string() << "\n";
  out << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
         "OrigDataStartFrame\tOrigNumFrames\n";
  out << fmt::format("{:g}\t{:g}\t{}\t{}\tmm\t{:g}\t1\t{}\n", track.rate_hz,
                     track.rate_hz, n, kJointCount, track.rate_hz, n);
  out << "Frame#\tTime";
  for (int j = 0; j < kJointCount; ++j)
    out << "\t" << JointName(JointAt(j)) << "\t\t";
  out << "\n\t";
  for (int j = 1; j <= kJointCount; ++j)
    out << fmt::format("\tX{}\tY{}\tZ{}", j, j, j);
  out << "\n\n";
  for (size_t i = 0; i < n; ++i) {
    out << fmt::format("{}\t{:.6f}", i + 1,
                       static_cast<double>(i) / track.rate_hz);
    for (const auto& joint : track.frames[i]) {
      if (joint) {
        out << fmt::format("\t{:.3f}\t{:.3f}\t{:.3f}", joint->x() * 1000,
                           joint->y() * 1000, joint->z() * 1000);
      } else {
        out << "\t\t\t";
      }
    }
    out << "\n";
  }
  return file.Close();
}

Status WriteCsv(const std::vector<ExportFrame>& frames,
                const std::filesystem::path& path) {
  OutFile file(path);
  if (!file.opened()) return CannotOpen(path);
  std::ofstream& out = file.stream();
  out << "t_s,person,joint,x_m,y_m,z_m,valid,views,sigma_m\n";
  for (const ExportFrame& f : frames) {
    for (const ExportPerson& p : f.people) {
      for (int j = 0; j < kJointCount; ++j) {
        const ExportJoint& ej = p.joints[j];
        if (ej.valid) {
          out << fmt::format("{:.6f},{},{},{:.5f},{:.5f},{:.5f},1,{},{:.5f}\n",
                             f.t_s, p.id, JointName(JointAt(j)),
                             ej.position.x(), ej.position.y(), ej.position.z(),
                             ej.views, ej.sigma_m);
        } else {
          out << fmt::format("{:.6f},{},{},,,,0,{},\n", f.t_s, p.id,
                             JointName(JointAt(j)), ej.views);
        }
      }
    }
  }
  return file.Close();
}

Status WriteJson(const std::vector<ExportFrame>& frames,
                 const std::filesystem::path& path) {
  OutFile file(path);
  if (!file.opened()) return CannotOpen(path);
  nlohmann::json j;
  j["joints"] = nlohmann::json::array();
  for (int k = 0; k < kJointCount; ++k)
    j["joints"].push_back(std::string(JointName(JointAt(k))));
  j["units"] = "m";
  j["frames"] = nlohmann::json::array();
  for (const ExportFrame& f : frames) {
    nlohmann::json jf = {{"t_s", f.t_s}, {"people", nlohmann::json::array()}};
    for (const ExportPerson& p : f.people) {
      nlohmann::json jp = {{"id", p.id}, {"joints", nlohmann::json::array()}};
      for (const ExportJoint& ej : p.joints) {
        if (!ej.valid) {
          jp["joints"].push_back(nullptr);
          continue;
        }
        jp["joints"].push_back(
            {{"position", {ej.position.x(), ej.position.y(), ej.position.z()}},
             {"views", ej.views},
             {"sigma_m", ej.sigma_m}});
      }
      jf["people"].push_back(std::move(jp));
    }
    j["frames"].push_back(std::move(jf));
  }
  file.stream() << j.dump() << "\n";
  return file.Close();
}

namespace {

// The BVH hierarchy: each joint's T-pose direction from its parent (person
// facing +z, y up, their left along +x) and the child whose bone sets its
// rotation.
struct BvhNode {
  J joint;
  Eigen::Vector3d rest_direction;  // from the parent joint
};

Eigen::Vector3d RestDirection(J j) {
  const auto side = [](J left, J joint) { return joint == left ? 1.0 : -1.0; };
  switch (j) {
    case J::kSpineMid:
    case J::kSpineShoulder:
    case J::kNeck:
    case J::kHead:
      return Eigen::Vector3d::UnitY();
    case J::kShoulderLeft:
    case J::kShoulderRight:
      return {side(J::kShoulderLeft, j), -0.2, 0};
    case J::kElbowLeft:
    case J::kElbowRight:
    case J::kWristLeft:
    case J::kWristRight:
    case J::kHandLeft:
    case J::kHandRight:
    case J::kHandTipLeft:
    case J::kHandTipRight: {
      const bool left = j == J::kElbowLeft || j == J::kWristLeft ||
                        j == J::kHandLeft || j == J::kHandTipLeft;
      return {left ? 1.0 : -1.0, 0, 0};
    }
    case J::kThumbLeft:
      return {1, 0, 0.6};
    case J::kThumbRight:
      return {-1, 0, 0.6};
    case J::kHipLeft:
      return {1, -0.4, 0};
    case J::kHipRight:
      return {-1, -0.4, 0};
    case J::kKneeLeft:
    case J::kKneeRight:
    case J::kAnkleLeft:
    case J::kAnkleRight:
      return -Eigen::Vector3d::UnitY();
    case J::kFootLeft:
    case J::kFootRight:
      return Eigen::Vector3d::UnitZ();
    default:
      return Eigen::Vector3d::UnitY();
  }
}

std::optional<J> PrimaryChild(J j) {
  switch (j) {
    case J::kSpineMid:
      return J::kSpineShoulder;
    case J::kNeck:
      return J::kHead;
    case J::kShoulderLeft:
      return J::kElbowLeft;
    case J::kShoulderRight:
      return J::kElbowRight;
    case J::kElbowLeft:
      return J::kWristLeft;
    case J::kElbowRight:
      return J::kWristRight;
    case J::kWristLeft:
      return J::kHandLeft;
    case J::kWristRight:
      return J::kHandRight;
    case J::kHandLeft:
      return J::kHandTipLeft;
    case J::kHandRight:
      return J::kHandTipRight;
    case J::kHipLeft:
      return J::kKneeLeft;
    case J::kHipRight:
      return J::kKneeRight;
    case J::kKneeLeft:
      return J::kAnkleLeft;
    case J::kKneeRight:
      return J::kAnkleRight;
    case J::kAnkleLeft:
      return J::kFootLeft;
    case J::kAnkleRight:
      return J::kFootRight;
    default:
      return std::nullopt;
  }
}

std::vector<J> ChildrenOf(J j) {
  std::vector<J> out;
  for (const Bone& b : Bones())
    if (b.parent == j) out.push_back(b.child);
  return out;
}

// A full orientation from a left-right axis and an up axis (rest: x left,
// y up, z forward).
std::optional<Eigen::Matrix3d> FrameFrom(const Eigen::Vector3d& left,
                                         const Eigen::Vector3d& up) {
  Eigen::Vector3d z = left.cross(up);
  if (z.norm() < 1e-6) return std::nullopt;
  z.normalize();
  const Eigen::Vector3d y = z.cross(left).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return m;
}

}  // namespace

Status WriteBvh(const UniformTrack& track, const std::filesystem::path& path) {
  if (track.frames.empty()) return InvalidArgumentError("no frames to write");
  auto at = [&](size_t f, J j) -> const std::optional<Eigen::Vector3d>& {
    return track.frames[f][j];
  };
  // Median bone lengths.
  JointArray<double> length{};
  for (const Bone& b : Bones()) {
    std::vector<double> l;
    for (size_t f = 0; f < track.frames.size(); ++f)
      if (at(f, b.parent) && at(f, b.child))
        l.push_back((*at(f, b.child) - *at(f, b.parent)).norm());
    double m = 0.05;
    if (!l.empty()) {
      std::nth_element(l.begin(), l.begin() + static_cast<long>(l.size() / 2),
                       l.end());
      m = l[l.size() / 2];
    }
    length[b.child] = m;
  }
  auto offset = [&](J j) {
    return Eigen::Vector3d(RestDirection(j).normalized() * length[j]);
  };
  // Depth-first order of the hierarchy, as written.
  std::vector<J> order;
  std::function<void(J)> visit = [&](J j) {
    order.push_back(j);
    for (J c : ChildrenOf(j)) visit(c);
  };
  visit(J::kSpineBase);

  OutFile file(path);
  if (!file.opened()) return CannotOpen(path);
  std::ofstream& out = file.stream();
  out << "HIERARCHY\n";
  std::function<void(J, int)> write = [&](J j, int depth) {
    const std::string pad(static_cast<size_t>(depth) * 2, ' ');
    if (j == J::kSpineBase) {
      out << "ROOT SpineBase\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition "
             "Yposition Zposition Zrotation Xrotation Yrotation\n";
    } else {
      const Eigen::Vector3d o = offset(j);
      out << pad << "JOINT " << JointName(j) << "\n"
          << pad << "{\n"
          << pad
          << fmt::format("  OFFSET {:.5f} {:.5f} {:.5f}\n", o.x(), o.y(), o.z())
          << pad << "  CHANNELS 3 Zrotation Xrotation Yrotation\n";
    }
    const std::vector<J> children = ChildrenOf(j);
    if (children.empty()) {
      const Eigen::Vector3d e = RestDirection(j).normalized() * 0.05;
      out << pad << "  End Site\n"
          << pad << "  {\n"
          << pad
          << fmt::format("    OFFSET {:.5f} {:.5f} {:.5f}\n", e.x(), e.y(),
                         e.z())
          << pad << "  }\n";
    }
    for (J c : children) write(c, depth + 1);
    out << pad << "}\n";
  };
  write(J::kSpineBase, 0);
  out << "MOTION\n";
  out << "Frames: " << track.frames.size() << "\n";
  out << fmt::format("Frame Time: {:.6f}\n", 1.0 / track.rate_hz);

  JointArray<Eigen::Matrix3d> local;
  for (auto& m : local) m.setIdentity();
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  for (size_t f = 0; f < track.frames.size(); ++f) {
    JointArray<Eigen::Matrix3d> world;
    for (J j : order) {
      const size_t ji = static_cast<size_t>(Index(j));
      const auto parent = ParentJoint(j);
      const Eigen::Matrix3d parent_world =
          parent ? world[static_cast<size_t>(Index(*parent))]
                 : Eigen::Matrix3d::Identity();
      std::optional<Eigen::Matrix3d> target;
      if (j == J::kSpineBase) {
        if (at(f, J::kSpineBase)) root_position = *at(f, J::kSpineBase);
        if (at(f, J::kHipLeft) && at(f, J::kHipRight) && at(f, J::kSpineMid) &&
            at(f, J::kSpineBase))
          target = FrameFrom(*at(f, J::kHipLeft) - *at(f, J::kHipRight),
                             *at(f, J::kSpineMid) - *at(f, J::kSpineBase));
      } else if (j == J::kSpineShoulder) {
        if (at(f, J::kShoulderLeft) && at(f, J::kShoulderRight) &&
            at(f, J::kNeck) && at(f, J::kSpineShoulder))
          target =
              FrameFrom(*at(f, J::kShoulderLeft) - *at(f, J::kShoulderRight),
                        *at(f, J::kNeck) - *at(f, J::kSpineShoulder));
      } else if (auto child = PrimaryChild(j)) {
        if (at(f, j) && at(f, *child)) {
          const Eigen::Vector3d d = (*at(f, *child) - *at(f, j)).normalized();
          const Eigen::Vector3d rest = RestDirection(*child).normalized();
          // The swing that takes the rest bone onto d, in world terms,
          // expressed from the parent's frame.
          const Eigen::Vector3d d_in_parent = parent_world.transpose() * d;
          local[ji] = Eigen::Quaterniond::FromTwoVectors(rest, d_in_parent)
                          .toRotationMatrix();
        }
      }
      if (target) local[ji] = parent_world.transpose() * *target;
      world[ji] = parent_world * local[ji];
    }
    std::string row = fmt::format("{:.5f} {:.5f} {:.5f}", root_position.x(),
                                  root_position.y(), root_position.z());
    for (J j : order) {
      const Eigen::Vector3d zxy = local[j].eulerAngles(2, 0, 1) * 180 / M_PI;
      row += fmt::format(" {:.4f} {:.4f} {:.4f}", zxy[0], zxy[1], zxy[2]);
    }
    out << row << "\n";
  }
  return file.Close();
}

void SkeletonSamplesOf(const UniformTrack& track, std::vector<double>* t_s,
                       std::vector<SkeletonSample>* frames) {
  t_s->clear();
  frames->clear();
  for (size_t i = 0; i < track.frames.size(); ++i) {
    SkeletonSample s{};
    for (int j = 0; j < kJointCount; ++j) {
      if (!track.frames[i][j]) continue;
      s[j].valid = true;
      s[j].position = *track.frames[i][j];
      s[j].sigma_m = i < track.sigma_m.size() ? track.sigma_m[i][j] : 0;
    }
    t_s->push_back(static_cast<double>(i) / track.rate_hz);
    frames->push_back(s);
  }
}

namespace {

void WriteAngleRows(const CoordinateTrack& track, char separator,
                    std::ostream& out) {
  out << "time";
  for (int c = 0; c < kCoordinateCount; ++c)
    out << separator << CoordinateName(CoordinateAt(c));
  out << "\n";
  for (size_t i = 0; i < track.q.size(); ++i) {
    out << fmt::format("{:.6f}", track.t_s[i]);
    for (int c = 0; c < kCoordinateCount; ++c) {
      out << separator
          << fmt::format("{:.6f}",
                         DisplayValue(CoordinateAt(c), track.q[i][c]));
    }
    out << "\n";
  }
}

}  // namespace

Status WriteMot(const CoordinateTrack& track,
                const std::filesystem::path& path) {
  OutFile file(path);
  if (!file.opened()) return CannotOpen(path);
  std::ofstream& out = file.stream();
  out << "Coordinates\n";
  out << "version=1\n";
  out << "nRows=" << track.q.size() << "\n";
  out << "nColumns=" << kCoordinateCount + 1 << "\n";
  out << "inDegrees=yes\n\n";
  out << "Joint angles from trimo's inverse kinematics of fused Kinect v2 "
         "joints. Units are S.I. units (seconds, metres); angles in "
         "degrees.\n\n";
  out << "endheader\n";
  WriteAngleRows(track, '\t', out);
  return file.Close();
}

Status WriteAnglesCsv(const CoordinateTrack& track,
                      const std::filesystem::path& path) {
  OutFile file(path);
  if (!file.opened()) return CannotOpen(path);
  WriteAngleRows(track, ',', file.stream());
  return file.Close();
}

}  // namespace trimo
