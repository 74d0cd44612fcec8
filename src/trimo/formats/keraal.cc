#include "trimo/formats/keraal.h"

#include <fmt/format.h>

#include <cmath>
#include <string>

namespace trimo {
namespace {

// Line `index`'s numbers, `expected` of them, each finite.
Status ParseNumbers(const TextFile& file, size_t index, int expected,
                    const char* layout, std::vector<double>* out) {
  const std::vector<std::string_view> fields =
      SplitWhitespace(file.line(index));
  if (static_cast<int>(fields.size()) != expected) {
    return file.ErrorAt(index,
                        fmt::format("{} numbers where a KERAAL {} frame has {}",
                                    fields.size(), layout, expected));
  }
  out->resize(fields.size());
  for (size_t i = 0; i < fields.size(); ++i) {
    if (!ParseDouble(fields[i], &(*out)[i]) || !std::isfinite((*out)[i])) {
      return file.ErrorAt(
          index, fmt::format("number {}, '{}', is not a finite number", i + 1,
                             std::string(fields[i])));
    }
  }
  return Status::Ok();
}

bool Blank(std::string_view line) { return Trim(line).empty(); }

}  // namespace

StatusOr<KeraalLayout> KeraalLayoutOf(const TextFile& file) {
  for (size_t i = 0; i < file.line_count(); ++i) {
    if (Blank(file.line(i))) continue;
    const size_t n = SplitWhitespace(file.line(i)).size();
    if (n == kKeraalKinectNumbers) return KeraalLayout::kKinect;
    if (n == kKeraalMarkerNumbers) return KeraalLayout::kMarkers;
    return file.ErrorAt(
        i, fmt::format("{} numbers: not a KERAAL file (a Kinect frame has {}, "
                       "a marker frame {})",
                       n, kKeraalKinectNumbers, kKeraalMarkerNumbers));
  }
  return InvalidArgumentError(file.name() + ": no frames");
}

StatusOr<std::vector<JointArray<std::optional<Eigen::Vector3d>>>>
ParseKeraalKinect(const TextFile& file) {
  std::vector<JointArray<std::optional<Eigen::Vector3d>>> frames;
  std::vector<double> v;
  for (size_t i = 0; i < file.line_count(); ++i) {
    if (Blank(file.line(i))) continue;
    TRIMO_RETURN_IF_ERROR(
        ParseNumbers(file, i, kKeraalKinectNumbers, "Kinect", &v));
    JointArray<std::optional<Eigen::Vector3d>> frame;
    for (int j = 0; j < kJointCount; ++j) {
      const double* x = &v[7 * static_cast<size_t>(j)];
      const Eigen::Vector3d p(x[0], x[1], x[2]);
      if (!p.isZero(0)) frame[j] = p;
    }
    frames.push_back(frame);
  }
  if (frames.empty()) return InvalidArgumentError(file.name() + ": no frames");
  return frames;
}

StatusOr<std::vector<KeraalMarkerFrame>> ParseKeraalMarkers(
    const TextFile& file) {
  std::vector<KeraalMarkerFrame> frames;
  std::vector<double> v;
  for (size_t i = 0; i < file.line_count(); ++i) {
    if (Blank(file.line(i))) continue;
    TRIMO_RETURN_IF_ERROR(
        ParseNumbers(file, i, kKeraalMarkerNumbers, "marker", &v));
    KeraalMarkerFrame frame;
    for (int c = 0; c < kKeraalClusters; ++c) {
      const double* x = &v[7 * static_cast<size_t>(c)];
      // x y z w in the file; Eigen's constructor takes w first.
      const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
      KeraalClusterPose& pose = frame[static_cast<size_t>(c)];
      if (q.norm() < 0.5) continue;  // not seen
      if (std::abs(q.norm() - 1) > 0.01) {
        return file.ErrorAt(
            i, fmt::format("cluster {}'s quaternion has norm {:.4f}, not 1", c,
                           q.norm()));
      }
      pose.valid = true;
      pose.position_m = Eigen::Vector3d(x[0], x[1], x[2]) / 1000;
      pose.rotation = q.normalized();
    }
    frames.push_back(frame);
  }
  if (frames.empty()) return InvalidArgumentError(file.name() + ": no frames");
  return frames;
}

KeraalCluster KeraalClusterOf(JointType joint) {
  using J = JointType;
  using C = KeraalCluster;
  switch (joint) {
    case J::kSpineBase:
    case J::kHipLeft:
    case J::kHipRight:
      return C::kHips;
    case J::kSpineMid:
    case J::kSpineShoulder:
      return C::kChest;
    case J::kNeck:
    case J::kHead:
      return C::kHead;
    case J::kShoulderLeft:
      return C::kLeftShoulder;
    case J::kShoulderRight:
      return C::kRightShoulder;
    case J::kElbowLeft:
      return C::kLeftArm;
    case J::kElbowRight:
      return C::kRightArm;
    case J::kWristLeft:
      return C::kLeftForearm;
    case J::kWristRight:
      return C::kRightForearm;
    case J::kHandLeft:
    case J::kHandTipLeft:
    case J::kThumbLeft:
      return C::kLeftHand;
    case J::kHandRight:
    case J::kHandTipRight:
    case J::kThumbRight:
      return C::kRightHand;
    case J::kKneeLeft:
      return C::kLeftThigh;
    case J::kKneeRight:
      return C::kRightThigh;
    case J::kAnkleLeft:
      return C::kLeftTibia;
    case J::kAnkleRight:
      return C::kRightTibia;
    case J::kFootLeft:
      return C::kLeftFoot;
    case J::kFootRight:
      return C::kRightFoot;
  }
  return C::kHips;
}

}  // namespace trimo
