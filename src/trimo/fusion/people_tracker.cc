#include "trimo/fusion/people_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "trimo/util/option_check.h"

namespace trimo {

Status PeopleTracker::Options::Check() const {
  TRIMO_RETURN_IF_ERROR(fusion.Check());
  TRIMO_RETURN_IF_ERROR(CheckOption("gate_m", gate_m, OptionRange::Positive()));
  TRIMO_RETURN_IF_ERROR(CheckOption("forget_after_s", forget_after_s,
                                    OptionRange::NotNegative()));
  TRIMO_RETURN_IF_ERROR(
      CheckOption("gap_gate_mps", gap_gate_mps, OptionRange::NotNegative()));
  TRIMO_RETURN_IF_ERROR(
      CheckOption("merge_m", merge_m, OptionRange::Within(0, gate_m)));
  TRIMO_RETURN_IF_ERROR(CheckOption("same_id_bonus_m", same_id_bonus_m,
                                    OptionRange::NotNegative()));
  TRIMO_RETURN_IF_ERROR(CheckOption(
      "side_time_constant_s", side_time_constant_s, OptionRange::Positive()));
  TRIMO_RETURN_IF_ERROR(CheckOption(
      "side_switch_evidence", side_switch_evidence, OptionRange::Positive()));
  return CheckOption("view_shift_time_constant_s", view_shift_time_constant_s,
                     OptionRange::NotNegative());
}

std::vector<int> SolveAssignment(const Eigen::MatrixXd& cost, double max_cost) {
  const int rows = static_cast<int>(cost.rows()),
            cols = static_cast<int>(cost.cols());
  std::vector<int> result(static_cast<size_t>(rows), -1);
  if (rows == 0 || cols == 0) return result;
  // Square it up; gated pairs cost a large constant so they are chosen
  // only when nothing else is possible, then dropped.
  const int n = std::max(rows, cols);
  const double big = 1e6 + 10 * std::max(1.0, cost.cwiseAbs().maxCoeff());
  Eigen::MatrixXd c = Eigen::MatrixXd::Constant(n, n, big);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j)
      c(i, j) = cost(i, j) <= max_cost ? cost(i, j) : big;
  }
  // Potentials u, v and the matching p (column -> row), 1-based with a
  // sentinel column 0 (the classic e-maxx formulation).
  std::vector<double> u(static_cast<size_t>(n + 1)),
      v(static_cast<size_t>(n + 1));
  std::vector<int> p(static_cast<size_t>(n + 1)),
      way(static_cast<size_t>(n + 1));
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<size_t>(n + 1),
                             std::numeric_limits<double>::infinity());
    std::vector<bool> used(static_cast<size_t>(n + 1), false);
    do {
      used[static_cast<size_t>(j0)] = true;
      const int i0 = p[static_cast<size_t>(j0)];
      double delta = std::numeric_limits<double>::infinity();
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = c(i0 - 1, j - 1) - u[static_cast<size_t>(i0)] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[static_cast<size_t>(p[j])] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<size_t>(j0)];
      p[static_cast<size_t>(j0)] = p[static_cast<size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= n; ++j) {
    const int i = p[j] - 1;
    if (i < rows && j - 1 < cols && cost(i, j - 1) <= max_cost)
      result[static_cast<size_t>(i)] = j - 1;
  }
  return result;
}

namespace {

// Where a body is, for association: the mean of its reported trunk joints
// (a NotTracked joint's position means nothing), else of any it reported.
Eigen::Vector3d Pelvis(const BodyView& b) {
  static constexpr JointType kTrunk[] = {
      JointType::kSpineBase, JointType::kSpineMid, JointType::kSpineShoulder,
      JointType::kHipLeft, JointType::kHipRight};
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (JointType j : kTrunk) {
    const JointObservation& o = b.body->joints[j];
    if (o.state == TrackingState::kNotTracked) continue;
    sum += o.position_in_sensor;
    ++n;
  }
  if (n == 0) {
    for (const JointObservation& o : b.body->joints) {
      if (o.state == TrackingState::kNotTracked) continue;
      sum += o.position_in_sensor;
      ++n;
    }
  }
  return b.world_from_sensor *
         (n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero());
}

// Whether a body reports any of its trunk: one that does not (a hand or
// a foot at the edge of the view) may join a person but not start one.
bool HasTrunk(const BodyView& b) {
  for (JointType j :
       {JointType::kSpineBase, JointType::kSpineMid, JointType::kSpineShoulder,
        JointType::kHipLeft, JointType::kHipRight}) {
    if (b.body->joints[j].state != TrackingState::kNotTracked) return true;
  }
  return false;
}

// The same point of a fused or predicted pose.
Eigen::Vector3d Pelvis(const JointPositions& p) {
  return (p[Index(JointType::kSpineBase)] + p[Index(JointType::kSpineMid)] +
          p[Index(JointType::kSpineShoulder)] + p[Index(JointType::kHipLeft)] +
          p[Index(JointType::kHipRight)]) /
         5.0;
}

}  // namespace

void PeopleTracker::ApplyViewShifts(const Track& track,
                                    std::span<BodyView> views) const {
  if (options_.view_shift_time_constant_s <= 0 || views.size() < 2) return;
  // Only the differences are taken off: the mean over the views fused now
  // stays where the views put it. A view not learned yet is taken as it is.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const BodyView& v : views) {
    auto it = track.view_shifts.find(v.sensor_id);
    if (it != track.view_shifts.end()) mean += it->second.shift;
  }
  mean /= static_cast<double>(views.size());
  for (BodyView& v : views) {
    auto it = track.view_shifts.find(v.sensor_id);
    v.world_shift = it != track.view_shifts.end()
                        ? Eigen::Vector3d(mean - it->second.shift)
                        : Eigen::Vector3d::Zero();
  }
}

void PeopleTracker::LearnViewShifts(std::span<const BodyView> views,
                                    const FusedBody& body, double dt_s,
                                    Track* track) const {
  if (options_.view_shift_time_constant_s <= 0 || views.size() < 2) return;
  // A joint further than this from the fused one is a failure of the view
  // (or of the others), not its shift.
  constexpr double kFarM = 0.15;
  const double forget =
      1 - std::exp(-std::max(0.0, dt_s) / options_.view_shift_time_constant_s);
  const size_t n = std::min<size_t>(views.size(), kMaxViews);
  for (size_t i = 0; i < n; ++i) {
    const BodyView& v = views[i];
    const JointPositions seen =
        ViewJointsAsFused(v, body.swapped[i], body.turns[i]);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (JointType j : {JointType::kSpineBase, JointType::kSpineMid,
                        JointType::kSpineShoulder, JointType::kHipLeft,
                        JointType::kHipRight}) {
      const JointType source = body.swapped[i] ? MirrorJoint(j) : j;
      if (v.body->joints[source].state != TrackingState::kTracked ||
          !body.joints[j].valid)
        continue;
      // The view as reported against the fused body: its shift less the
      // views' mean shift, which the fused body carries.
      const Eigen::Vector3d r = seen[j] - body.joints[j].position;
      if (r.norm() > kFarM) continue;
      sum += r;
      ++count;
    }
    if (count == 0) continue;
    Track::ViewShift& s = track->view_shifts[v.sensor_id];
    ++s.frames;
    // A plain mean until the running one's window is full.
    const double gain = std::max(forget, 1.0 / s.frames);
    s.shift += gain * (sum / count - s.shift);
  }
}

std::vector<FusedPerson> PeopleTracker::Update(
    double t_s, std::span<const BodyView> bodies) {
  // Which track each body joins (-1: none yet).
  std::vector<int> owner(bodies.size(), -1);
  std::map<uint32_t, std::vector<size_t>> by_sensor;
  for (size_t b = 0; b < bodies.size(); ++b)
    by_sensor[bodies[b].sensor_id].push_back(b);
  for (const auto& [sensor, list] : by_sensor) {
    Eigen::MatrixXd cost(static_cast<Eigen::Index>(list.size()),
                         static_cast<Eigen::Index>(tracks_.size()));
    for (size_t r = 0; r < list.size(); ++r) {
      const BodyView& b = bodies[list[r]];
      for (size_t k = 0; k < tracks_.size(); ++k) {
        // Over a gap, where the person was heading, and a wider gate.
        const double gap = std::max(0.0, t_s - tracks_[k].last_seen_s);
        const double ahead = gap > 0.1 ? gap : 0.0;
        double d = (Pelvis(b) -
                    (Pelvis(tracks_[k].pose) + ahead * tracks_[k].velocity))
                       .norm();
        d = std::max(0.0, d - options_.gap_gate_mps * ahead);
        auto it = tracks_[k].tracking_ids.find(sensor);
        if (it != tracks_[k].tracking_ids.end() &&
            it->second == b.body->tracking_id) {
          d = std::max(0.0, d - options_.same_id_bonus_m);
        }
        cost(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = d;
      }
    }
    const std::vector<int> match = SolveAssignment(cost, options_.gate_m);
    for (size_t r = 0; r < list.size(); ++r) owner[list[r]] = match[r];
  }
  // Bodies no track claimed: group them across sensors (one body per
  // sensor, near each other) into new people.
  for (size_t b = 0; b < bodies.size(); ++b) {
    if (owner[b] >= 0 || !HasTrunk(bodies[b])) continue;
    Track t;
    t.id = next_id_++;
    t.last_seen_s = t_s;
    for (auto& p : t.pose) p = Pelvis(bodies[b]);
    tracks_.push_back(t);
    const int k = static_cast<int>(tracks_.size() - 1);
    owner[b] = k;
    std::map<uint32_t, bool> taken{{bodies[b].sensor_id, true}};
    for (size_t c = b + 1; c < bodies.size(); ++c) {
      if (owner[c] >= 0 || taken.count(bodies[c].sensor_id)) continue;
      if ((Pelvis(bodies[c]) - Pelvis(bodies[b])).norm() <= options_.gate_m) {
        owner[c] = k;
        taken[bodies[c].sensor_id] = true;
      }
    }
  }
  std::vector<FusedPerson> out;
  for (size_t k = 0; k < tracks_.size(); ++k) {
    std::vector<BodyView> views;
    FusedPerson person;
    for (size_t b = 0; b < bodies.size(); ++b) {
      if (owner[b] != static_cast<int>(k)) continue;
      views.push_back(bodies[b]);
      person.views.push_back(b);
    }
    if (views.empty()) continue;
    Track& track = tracks_[k];
    // New, or back after a gap: the last pose is no reference for the
    // labelling nor for the velocity.
    const bool fresh =
        (track.last_seen_s == t_s && track.tracking_ids.empty()) ||
        t_s - track.last_seen_s > 0.5;
    person.id = track.id;
    person.sensors = static_cast<int>(views.size());
    ApplyViewShifts(track, views);
    person.body =
        FuseBody(views, options_.fusion, fresh ? nullptr : &track.pose);
    const Eigen::Vector3d pelvis_before = Pelvis(track.pose);
    const double dt = t_s - track.last_seen_s;
    LearnViewShifts(views, person.body, dt, &track);
    // The left/right hypothesis and its evidence.
    const double decay =
        dt > 0 ? std::exp(-dt / options_.side_time_constant_s) : 1.0;
    track.side_evidence =
        decay * track.side_evidence +
        SideEvidence(views, person.body,
                     fresh ? Eigen::Vector3d::Zero() : track.velocity);
    if (track.side_evidence < -options_.side_switch_evidence) {
      MirrorLabels(&person.body);
      track.side_evidence = -track.side_evidence;
      ++track.side_switches;
    }
    person.side_confidence = 1.0 / (1.0 + std::exp(-track.side_evidence / 5.0));
    person.side_switches = track.side_switches;
    for (int j = 0; j < kJointCount; ++j) {
      if (person.body.joints[j].valid) {
        track.pose[j] = person.body.joints[j].position;
      }
    }
    if (!fresh && dt > 1e-3 && dt < 0.5) {
      const Eigen::Vector3d v = (Pelvis(track.pose) - pelvis_before) / dt;
      track.velocity += 0.2 * (v - track.velocity);
    }
    track.last_seen_s = t_s;
    track.tracking_ids.clear();
    for (const BodyView& v : views)
      track.tracking_ids[v.sensor_id] = v.body->tracking_id;
    out.push_back(std::move(person));
  }
  // A track seen now on top of an older one seen now is that one.
  std::set<uint64_t> merged;
  for (size_t a = 0; a < tracks_.size(); ++a) {
    for (size_t b = a + 1; b < tracks_.size(); ++b) {
      const Track& older =
          tracks_[a].id < tracks_[b].id ? tracks_[a] : tracks_[b];
      const Track& newer =
          tracks_[a].id < tracks_[b].id ? tracks_[b] : tracks_[a];
      if (older.last_seen_s == t_s && newer.last_seen_s == t_s &&
          !merged.count(older.id) &&
          (Pelvis(older.pose) - Pelvis(newer.pose)).norm() < options_.merge_m)
        merged.insert(newer.id);
    }
  }
  std::erase_if(out, [&](const FusedPerson& p) { return merged.count(p.id); });
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) {
                                 return merged.count(t.id) ||
                                        t_s - t.last_seen_s >
                                            options_.forget_after_s;
                               }),
                tracks_.end());
  std::sort(
      out.begin(), out.end(),
      [](const FusedPerson& a, const FusedPerson& b) { return a.id < b.id; });
  return out;
}

}  // namespace trimo
