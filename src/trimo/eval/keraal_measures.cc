#include "trimo/eval/keraal_measures.h"

#include <algorithm>
#include <cmath>

#include "trimo/util/quantile.h"

namespace trimo {
namespace {

using C = KeraalCluster;
using J = JointType;

const KeraalClusterPose& Cluster(const KeraalMarkerFrame& f, C c) {
  return f[static_cast<size_t>(c)];
}

// The two marker frames around fractional frame `at` and the weight of
// the second; none outside the file's span.
struct Bracket {
  size_t first = 0, second = 0;
  double weight = 0;
};
std::optional<Bracket> BracketOf(size_t frames, double at) {
  if (frames == 0 || at < 0 || at > static_cast<double>(frames - 1))
    return std::nullopt;
  Bracket b;
  b.first = std::min(static_cast<size_t>(at), frames - 1);
  b.second = std::min(b.first + 1, frames - 1);
  b.weight = at - static_cast<double>(b.first);
  return b;
}

// Marker frame `at` (fractional): positions interpolated, rotations
// slerped, a cluster valid where both neighbours are.
std::optional<KeraalMarkerFrame> MarkersAt(
    const std::vector<KeraalMarkerFrame>& markers, double at) {
  const std::optional<Bracket> br = BracketOf(markers.size(), at);
  if (!br) return std::nullopt;
  const double w = br->weight;
  KeraalMarkerFrame out;
  for (size_t c = 0; c < out.size(); ++c) {
    const KeraalClusterPose& a = markers[br->first][c];
    const KeraalClusterPose& b = markers[br->second][c];
    if (!a.valid || !b.valid) continue;
    out[c].valid = true;
    out[c].position_m = (1 - w) * a.position_m + w * b.position_m;
    out[c].rotation = a.rotation.slerp(w, b.rotation);
  }
  return out;
}

// The Kinect's hands' distance apart, frame by frame (none where a hand
// is not given).
std::vector<std::optional<double>> KinectHandsApart(
    const std::vector<OptionalJoints>& kinect) {
  std::vector<std::optional<double>> apart(kinect.size());
  for (size_t k = 0; k < kinect.size(); ++k) {
    const auto& l = kinect[k][Index(J::kHandLeft)];
    const auto& r = kinect[k][Index(J::kHandRight)];
    if (l && r) apart[k] = (*l - *r).norm();
  }
  return apart;
}

// The hand clusters' distance at fractional marker frame `at`.
std::optional<double> MarkerHandsApart(
    const std::vector<KeraalMarkerFrame>& markers, double at) {
  const std::optional<Bracket> br = BracketOf(markers.size(), at);
  if (!br) return std::nullopt;
  const double w = br->weight;
  double d[2];
  for (int n = 0; n < 2; ++n) {
    const KeraalMarkerFrame& f = markers[n == 0 ? br->first : br->second];
    const KeraalClusterPose& l = Cluster(f, C::kLeftHand);
    const KeraalClusterPose& r = Cluster(f, C::kRightHand);
    if (!l.valid || !r.valid) return std::nullopt;
    d[n] = (l.position_m - r.position_m).norm();
  }
  return (1 - w) * d[0] + w * d[1];
}

struct Correlation {
  double r = -2;
  int64_t n = 0;
};

Correlation Correlate(const std::vector<std::optional<double>>& kinect,
                      const std::vector<KeraalMarkerFrame>& markers,
                      double ratio, double offset) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  int64_t n = 0;
  for (size_t k = 0; k < kinect.size(); ++k) {
    if (!kinect[k]) continue;
    const auto m =
        MarkerHandsApart(markers, ratio * static_cast<double>(k) + offset);
    if (!m) continue;
    const double x = *kinect[k], y = *m;
    sx += x;
    sy += y;
    sxx += x * x;
    syy += y * y;
    sxy += x * y;
    ++n;
  }
  Correlation c;
  c.n = n;
  if (n < 3) return c;
  const double dn = static_cast<double>(n);
  const double vx = sxx - sx * sx / dn, vy = syy - sy * sy / dn;
  if (vx <= 0 || vy <= 0) return c;
  c.r = (sxy - sx * sy / dn) / std::sqrt(vx * vy);
  return c;
}

// The median distance from `cluster` to `hand` over the frames that see
// both.
double MedianDistance(const std::vector<KeraalMarkerFrame>& markers, C cluster,
                      C hand) {
  std::vector<double> d;
  for (const KeraalMarkerFrame& f : markers) {
    const KeraalClusterPose& a = Cluster(f, cluster);
    const KeraalClusterPose& b = Cluster(f, hand);
    if (a.valid && b.valid) d.push_back((a.position_m - b.position_m).norm());
  }
  return d.empty() ? 0 : Median(std::move(d));
}

// Swaps the forearm and upper-arm clusters where the forearm's is the
// farther from the hand.
bool UnswapArm(std::vector<KeraalMarkerFrame>* markers, C forearm, C arm,
               C hand) {
  if (MedianDistance(*markers, forearm, hand) <=
      MedianDistance(*markers, arm, hand))
    return false;
  for (KeraalMarkerFrame& f : *markers)
    std::swap(f[static_cast<size_t>(forearm)], f[static_cast<size_t>(arm)]);
  return true;
}

// The lab's horizontal angle of a direction (z up).
double Heading(const Eigen::Vector3d& v) { return std::atan2(v.y(), v.x()); }

// The cluster's local axis (x, y or z) that lies most horizontal in the
// lab on average: its heading turns as the segment does.
int MostHorizontalAxis(const std::vector<KeraalMarkerFrame>& markers, C c) {
  double tilt[3] = {0, 0, 0};
  for (const KeraalMarkerFrame& f : markers) {
    const KeraalClusterPose& p = Cluster(f, c);
    if (!p.valid) continue;
    for (int a = 0; a < 3; ++a)
      tilt[a] += std::abs((p.rotation * Eigen::Vector3d::Unit(a)).z());
  }
  return static_cast<int>(std::min_element(tilt, tilt + 3) - tilt);
}

// A right-handed frame with x along `along` and y toward `toward` (its
// part across x). Where the two come within about 17 degrees of parallel
// (a straight limb) `fallback` is mixed in, more the straighter, so that
// the frame stays defined and turns smoothly; every direction is the
// body's own, so the frame turns with the body.
Eigen::Quaterniond FrameOf(const Eigen::Vector3d& along,
                           const Eigen::Vector3d& toward,
                           const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d x = along.normalized();
  const Eigen::Vector3d t = toward.normalized();
  const double w = std::max(0.0, 1 - x.cross(t).norm() / 0.3);
  Eigen::Vector3d z = x.cross(t + w * fallback.normalized());
  if (z.norm() < 1e-9) z = x.unitOrthogonal();
  z.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return Eigen::Quaterniond(r);
}

}  // namespace

JointRotations KeraalSegmentFrames(const JointPositions& pose) {
  auto at = [&](J j) -> const Eigen::Vector3d& { return pose[Index(j)]; };
  const Eigen::Vector3d across = at(J::kShoulderLeft) - at(J::kShoulderRight);
  const Eigen::Vector3d up = at(J::kHead) - at(J::kSpineBase);
  std::array<Eigen::Quaterniond, kKeraalClusters> frame;
  auto set = [&](C c, const Eigen::Quaterniond& q) {
    frame[static_cast<size_t>(c)] = q;
  };
  set(C::kHips, FrameOf(at(J::kHipLeft) - at(J::kHipRight),
                        at(J::kSpineMid) - at(J::kSpineBase), up));
  const Eigen::Quaterniond chest =
      FrameOf(across, at(J::kSpineShoulder) - at(J::kSpineMid), up);
  set(C::kChest, chest);
  set(C::kLeftShoulder, chest);
  set(C::kRightShoulder, chest);
  set(C::kHead, FrameOf(at(J::kHead) - at(J::kNeck), across, up));
  struct Side {
    J shoulder, elbow, wrist, hand, thumb, hip, knee, ankle, foot;
    C arm, forearm, hand_cluster, thigh, tibia, foot_cluster;
  };
  const Side sides[] = {
      {J::kShoulderLeft, J::kElbowLeft, J::kWristLeft, J::kHandLeft,
       J::kThumbLeft, J::kHipLeft, J::kKneeLeft, J::kAnkleLeft, J::kFootLeft,
       C::kLeftArm, C::kLeftForearm, C::kLeftHand, C::kLeftThigh, C::kLeftTibia,
       C::kLeftFoot},
      {J::kShoulderRight, J::kElbowRight, J::kWristRight, J::kHandRight,
       J::kThumbRight, J::kHipRight, J::kKneeRight, J::kAnkleRight,
       J::kFootRight, C::kRightArm, C::kRightForearm, C::kRightHand,
       C::kRightThigh, C::kRightTibia, C::kRightFoot}};
  for (const Side& s : sides) {
    set(s.arm, FrameOf(at(s.elbow) - at(s.shoulder), at(s.wrist) - at(s.elbow),
                       across));
    set(s.forearm, FrameOf(at(s.wrist) - at(s.elbow),
                           at(s.shoulder) - at(s.elbow), across));
    set(s.hand_cluster,
        FrameOf(at(s.hand) - at(s.wrist), at(s.thumb) - at(s.hand), across));
    set(s.thigh,
        FrameOf(at(s.knee) - at(s.hip), at(s.ankle) - at(s.knee), across));
    set(s.tibia,
        FrameOf(at(s.ankle) - at(s.knee), at(s.hip) - at(s.knee), across));
    set(s.foot_cluster,
        FrameOf(at(s.foot) - at(s.ankle), at(s.knee) - at(s.ankle), across));
  }
  JointRotations out;
  for (int j = 0; j < kJointCount; ++j)
    out[j] = frame[static_cast<size_t>(KeraalClusterOf(JointAt(j)))];
  return out;
}

StatusOr<KeraalAlignment> AlignKeraal(
    const std::vector<OptionalJoints>& kinect,
    const std::vector<KeraalMarkerFrame>& markers) {
  const std::vector<std::optional<double>> hands = KinectHandsApart(kinect);
  const int64_t given = std::count_if(
      hands.begin(), hands.end(), [](const auto& h) { return h.has_value(); });
  if (given < 30 || markers.size() < 60) {
    return FailedPreconditionError(
        "too short to pair the Kinect's frames with the markers' (at least "
        "1 s of both hands in each)");
  }
  // Nine in ten of the Kinect's frames paired: the files start together,
  // and a repeated exercise's hand motion correlates with itself a
  // repetition away, which a shorter overlap would let in.
  const int64_t min_pairs = given * 9 / 10;
  KeraalAlignment best;
  best.correlation = -2;
  auto consider = [&](double ratio, double offset) {
    const Correlation c = Correlate(hands, markers, ratio, offset);
    if (c.n >= min_pairs && c.r > best.correlation) {
      best.correlation = c.r;
      best.frames = c.n;
      best.marker_frames_per_kinect_frame = ratio;
      best.offset_marker_frames = offset;
    }
  };
  // The offset within a second of the marker system's frames.
  const double max_offset =
      std::round(static_cast<double>(markers.size()) /
                 static_cast<double>(kinect.size()) * kKeraalKinectRateHz);
  for (double ratio = 1.9; ratio <= 2.1; ratio += 0.001)
    for (double offset = -max_offset; offset <= max_offset; offset += 1)
      consider(ratio, offset);
  if (best.correlation < -1) {
    return FailedPreconditionError(
        "the Kinect's frames and the markers' do not overlap for nine in ten "
        "of the Kinect's frames at any rate between 1.9 and 2.1 marker "
        "frames per Kinect frame (the marker file must cover the Kinect "
        "file's span at about 60 Hz)");
  }
  const double r0 = best.marker_frames_per_kinect_frame;
  const double o0 = best.offset_marker_frames;
  for (double ratio = r0 - 0.001; ratio <= r0 + 0.001; ratio += 0.0001)
    for (double offset = o0 - 1; offset <= o0 + 1; offset += 0.05)
      consider(ratio, offset);
  return best;
}

StatusOr<KeraalMeasures> MeasureKeraalPair(
    const std::vector<OptionalJoints>& kinect,
    std::vector<KeraalMarkerFrame> markers) {
  KeraalMeasures out;
  out.left_arm_clusters_swapped =
      UnswapArm(&markers, C::kLeftForearm, C::kLeftArm, C::kLeftHand);
  out.right_arm_clusters_swapped =
      UnswapArm(&markers, C::kRightForearm, C::kRightArm, C::kRightHand);
  TRIMO_ASSIGN_OR_RETURN(out.alignment, AlignKeraal(kinect, markers));

  // (c): each given joint against its cluster at the paired instant.
  struct Paired {
    std::vector<OptionalJoints> tracker;
    std::vector<JointPositions> reference;
    std::vector<JointRotations> rotation;
    std::vector<KeraalMarkerFrame> markers;
  };
  auto pair = [&](double ratio, double offset) {
    Paired p;
    for (size_t k = 0; k < kinect.size(); ++k) {
      const auto m =
          MarkersAt(markers, ratio * static_cast<double>(k) + offset);
      if (!m) continue;
      OptionalJoints t;
      JointPositions x;
      JointRotations q;
      for (int j = 0; j < kJointCount; ++j) {
        const KeraalClusterPose& c = Cluster(*m, KeraalClusterOf(JointAt(j)));
        x[j] = c.position_m;
        q[j] = c.rotation;
        if (c.valid) t[j] = kinect[k][j];
      }
      p.tracker.push_back(t);
      p.reference.push_back(x);
      p.rotation.push_back(q);
      p.markers.push_back(*m);
    }
    return p;
  };
  // The fit's truncated loss: each sample's squared residual, at most
  // 100 mm's, over all samples; and a timing that pairs fewer frames is
  // charged the full loss for each frame it leaves out.
  auto loss = [&](const Paired& p, const FitResidual& r) {
    double sum = 0;
    int64_t n = 0;
    for (const ResidualClass& c : r.classes) {
      const double over = c.over_100mm_share * static_cast<double>(c.samples);
      sum += c.rms_m * c.rms_m * (static_cast<double>(c.samples) - over) +
             kFitOutlierM * kFitOutlierM * over;
      n += c.samples;
    }
    const double missing = static_cast<double>(kinect.size()) -
                           static_cast<double>(p.tracker.size());
    return n ? sum / static_cast<double>(n) +
                   kFitOutlierM * kFitOutlierM * missing /
                       static_cast<double>(kinect.size())
             : kFitOutlierM * kFitOutlierM;
  };
  // The hands' timing refined by the whole body's: the hands alone are
  // pulled by a hand the tracker lost (the flank stretch's arm overhead).
  double best_loss = 0;
  Paired best_pair;
  auto consider = [&](double ratio, double offset) {
    Paired p = pair(ratio, offset);
    if (p.tracker.size() < 3) return;
    FitResidual r = MeasureFitResidual(p.tracker, p.reference, p.rotation,
                                       kKeraalKinectRateHz);
    const double l = loss(p, r);
    if (!best_pair.tracker.empty() && l >= best_loss) return;
    best_loss = l;
    best_pair = std::move(p);
    out.residual = std::move(r);
    out.alignment.marker_frames_per_kinect_frame = ratio;
    out.alignment.offset_marker_frames = offset;
  };
  const double r0 = out.alignment.marker_frames_per_kinect_frame;
  const double o0 = out.alignment.offset_marker_frames;
  consider(r0, o0);
  for (double ratio = r0 - 0.03; ratio <= r0 + 0.0301; ratio += 0.005)
    for (double offset = o0 - 4; offset <= o0 + 4.01; offset += 1)
      consider(ratio, offset);
  const double r1 = out.alignment.marker_frames_per_kinect_frame;
  const double o1 = out.alignment.offset_marker_frames;
  for (double ratio = r1 - 0.005; ratio <= r1 + 0.00501; ratio += 0.001)
    for (double offset = o1 - 1; offset <= o1 + 1.01; offset += 0.25)
      consider(ratio, offset);
  out.alignment.frames = static_cast<int64_t>(best_pair.tracker.size());
  out.alignment.correlation =
      Correlate(KinectHandsApart(kinect), markers,
                out.alignment.marker_frames_per_kinect_frame,
                out.alignment.offset_marker_frames)
          .r;
  const std::vector<OptionalJoints>& tracker = best_pair.tracker;
  const std::vector<KeraalMarkerFrame>& paired = best_pair.markers;

  // (b), in the lab.
  const Rigid3 lab_from_kinect = out.residual.tracker_from_reference.Inverse();
  const int chest_axis = MostHorizontalAxis(paired, C::kChest);
  const int hips_axis = MostHorizontalAxis(paired, C::kHips);
  std::vector<double> k_sh, m_sh, k_sh2, m_chest, k_hip, m_hips;
  for (size_t k = 0; k < tracker.size(); ++k) {
    const OptionalJoints& t = tracker[k];
    const KeraalMarkerFrame& m = paired[k];
    auto line = [&](J left, J right) -> std::optional<double> {
      if (!t[Index(left)] || !t[Index(right)]) return std::nullopt;
      return Heading(lab_from_kinect * *t[Index(left)] -
                     lab_from_kinect * *t[Index(right)]);
    };
    const auto shoulders = line(J::kShoulderLeft, J::kShoulderRight);
    const auto hips = line(J::kHipLeft, J::kHipRight);
    const KeraalClusterPose& ls = Cluster(m, C::kLeftShoulder);
    const KeraalClusterPose& rs = Cluster(m, C::kRightShoulder);
    const KeraalClusterPose& chest = Cluster(m, C::kChest);
    const KeraalClusterPose& hip = Cluster(m, C::kHips);
    if (shoulders && ls.valid && rs.valid) {
      k_sh.push_back(*shoulders);
      m_sh.push_back(Heading(ls.position_m - rs.position_m));
    }
    if (shoulders && chest.valid) {
      k_sh2.push_back(*shoulders);
      m_chest.push_back(
          Heading(chest.rotation * Eigen::Vector3d::Unit(chest_axis)));
    }
    if (hips && hip.valid) {
      k_hip.push_back(*hips);
      m_hips.push_back(
          Heading(hip.rotation * Eigen::Vector3d::Unit(hips_axis)));
    }
  }
  out.shoulders_on_shoulder_clusters = MeasureTurnGain(k_sh, m_sh);
  out.shoulders_on_chest = MeasureTurnGain(k_sh2, m_chest);
  out.hips_on_hips_cluster = MeasureTurnGain(k_hip, m_hips);
  return out;
}

}  // namespace trimo
