#include "trimo/fusion/people_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>

#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/test_scenes.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

// One person walking the circle (walk_arm_swing).
Scene OneWalker() {
  Scene scene;
  PersonSpec walker;
  walker.motion = MakeParametricMotion("walk_arm_swing");
  scene.AddPerson(walker);
  return scene;
}

// A simulated sensor for each of the rig's.
std::vector<SensorSimulator> SimulatorsOf(const Rig& rig, uint64_t seed) {
  std::vector<SensorSimulator> sims;
  for (const VirtualSensor& s : rig.sensors)
    sims.emplace_back(s, SimulationParams(), seed);
  return sims;
}

// Every sensor of `rig` measures the scene at t.
std::vector<BodyFrame> MeasureAll(std::vector<SensorSimulator>* sims,
                                  const Scene& scene, double t) {
  std::vector<BodyFrame> frames;
  frames.reserve(sims->size());
  for (auto& sim : *sims) frames.push_back(sim.Measure(scene, t));
  return frames;
}

// One view per body of every frame (frames[k] from rig.sensors[k]).
std::vector<BodyView> ViewsOf(const Rig& rig,
                              const std::vector<BodyFrame>& frames, double t) {
  std::vector<BodyView> views;
  for (size_t k = 0; k < frames.size(); ++k) {
    for (const Body& b : frames[k].bodies) {
      views.push_back({rig.sensors[k].id, rig.sensors[k].world_from_sensor,
                       rig.sensors[k].camera, &b, t});
    }
  }
  return views;
}

TEST(SolveAssignment, FindsTheMinimumCostMatching) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3, 2, 0, 5, 3, 2, 2;
  // Brute force over all 6 permutations for the expected optimum.
  std::vector<int> perm = {0, 1, 2}, best;
  double best_cost = 1e9;
  do {
    const double cost = c(0, perm[0]) + c(1, perm[1]) + c(2, perm[2]);
    if (cost < best_cost) {
      best_cost = cost;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  EXPECT_EQ(SolveAssignment(c, 100), best);
}

TEST(SolveAssignment, RandomRectangularMatchesBruteForce) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 100; ++trial) {
    const int rows = 1 + trial % 4, cols = 1 + (trial / 4) % 5;
    Eigen::MatrixXd c(rows, cols);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) c(i, j) = u(rng);
    }
    const std::vector<int> m = SolveAssignment(c, 10);
    double got = 0;
    int assigned = 0;
    for (int i = 0; i < rows; ++i) {
      if (m[static_cast<size_t>(i)] >= 0) {
        got += c(i, m[static_cast<size_t>(i)]);
        ++assigned;
      }
    }
    EXPECT_EQ(assigned, std::min(rows, cols));
    // Brute force: columns permuted, the first `rows` taken.
    std::vector<int> cols_perm(static_cast<size_t>(std::max(rows, cols)));
    std::iota(cols_perm.begin(), cols_perm.end(), 0);
    double best = 1e9;
    do {
      double cost = 0;
      for (int i = 0; i < rows; ++i) {
        if (cols_perm[static_cast<size_t>(i)] < cols)
          cost += c(i, cols_perm[static_cast<size_t>(i)]);
      }
      best = std::min(best, cost);
    } while (std::next_permutation(cols_perm.begin(), cols_perm.end()));
    EXPECT_NEAR(got, best, 1e-12) << trial;
  }
  // Gated pairs stay unassigned.
  Eigen::MatrixXd far(1, 1);
  far << 5;
  EXPECT_EQ(SolveAssignment(far, 1.0), std::vector<int>{-1});
}

TEST(PeopleTracker, KeepsTwoPeopleApartWithStableIdsAndAddsANewcomer) {
  Scene scene;
  for (double x : {-0.8, 0.8}) {
    PersonSpec p;
    p.motion = MakeParametricMotion("arm_swing");
    p.position_xz = {x, 0.0};
    scene.AddPerson(p);
  }
  PersonSpec late;
  late.motion = MakeParametricMotion("static");
  late.position_xz = {0.0, -1.0};
  late.enter_s = 2.0;
  scene.AddPerson(late);
  const Rig rig = *MakeRigPreset("ring8");
  std::vector<SensorSimulator> sims;
  for (const VirtualSensor& s : rig.sensors)
    sims.emplace_back(s, SimulationParams(), 9);
  PeopleTracker tracker;
  std::map<uint64_t, size_t> id_to_person;
  double worst = 0;
  for (int tick = 0; tick < 120; ++tick) {
    const double t = tick / 30.0;
    std::vector<BodyFrame> frames = MeasureAll(&sims, scene, t);
    const std::vector<BodyView> views = ViewsOf(rig, frames, t);
    const auto people = tracker.Update(t, views);
    EXPECT_EQ(people.size(), t < 2.0 ? 2u : 3u) << t;
    for (const FusedPerson& p : people) {
      // The nearest true person.
      size_t nearest = 0;
      double best = 1e9;
      for (size_t q = 0; q < scene.person_count(); ++q) {
        if (!scene.Present(q, t)) continue;
        const double d =
            (p.body.joints[0].position - scene.PoseInWorld(q, t)[0]).norm();
        if (d < best) {
          best = d;
          nearest = q;
        }
      }
      worst = std::max(worst, best);
      auto [it, inserted] = id_to_person.emplace(p.id, nearest);
      EXPECT_EQ(it->second, nearest)
          << "id " << p.id << " switched people at " << t;
    }
  }
  EXPECT_EQ(id_to_person.size(), 3u);
  EXPECT_LT(worst, 0.15);
}

}  // namespace
}  // namespace trimo

namespace trimo {
namespace {

TEST(PeopleTracker, ABodyWithItsPelvisNotTrackedKeepsItsId) {
  Scene scene = testing::OnePersonScene(StandingPose());
  const Rig rig = *MakeRigPreset("thesis4");
  std::vector<SensorSimulator> sims;
  for (const VirtualSensor& s : rig.sensors)
    sims.emplace_back(s, SimulationParams(), 2);
  PeopleTracker tracker;
  std::set<uint64_t> ids;
  for (int tick = 0; tick < 10; ++tick) {
    std::vector<BodyFrame> frames = MeasureAll(&sims, scene, tick / 30.0);
    // One sensor loses the pelvis (reported at its origin, as NotTracked
    // joints are).
    frames[0].bodies.at(0).joints[Index(JointType::kSpineBase)] = {
        Eigen::Vector3d::Zero(), TrackingState::kNotTracked};
    const std::vector<BodyView> views = ViewsOf(rig, frames, tick / 30.0);
    for (const FusedPerson& p : tracker.Update(tick / 30.0, views))
      ids.insert(p.id);
  }
  EXPECT_EQ(ids.size(), 1u);
}

}  // namespace
}  // namespace trimo

namespace trimo {
namespace {

// The mean distance of the fused sided joints from the true ones as
// labelled, and from the true ones mirrored.
std::pair<double, double> SidedErrors(const FusedBody& body,
                                      const JointPositions& truth) {
  double as_is = 0, mirrored = 0;
  int n = 0;
  for (int j = 0; j < kJointCount; ++j) {
    const JointType m = MirrorJoint(JointAt(j));
    if (m == JointAt(j) || !body.joints[j].valid) continue;
    const Eigen::Vector3d& p = body.joints[j].position;
    as_is += (p - truth[j]).norm();
    mirrored += (p - truth[m]).norm();
    ++n;
  }
  return {as_is / n, mirrored / n};
}

// Walks one person past four sensors for `seconds`; on the first frame
// every view's left and right are exchanged and its feet turned back
// (when `start_mirrored`), so the labelling starts as the mirror.
struct SideRun {
  int mirrored_frames_after_1s = 0;
  int frames_after_1s = 0;
  int switches = 0;
  double last_confidence = 0;
};
SideRun WalkPastFourSensors(bool start_mirrored, double seconds) {
  const Scene scene = OneWalker();
  const Rig rig = *MakeRigPreset("thesis4");
  std::vector<SensorSimulator> sims = SimulatorsOf(rig, 3);
  PeopleTracker tracker;
  SideRun run;
  for (int tick = 0; tick < static_cast<int>(seconds * 30); ++tick) {
    const double t = tick / 30.0;
    std::vector<BodyFrame> frames = MeasureAll(&sims, scene, t);
    if (tick == 0 && start_mirrored) {
      for (BodyFrame& f : frames) {
        for (Body& b : f.bodies) {
          const Body original = b;
          for (int j = 0; j < kJointCount; ++j) {
            b.joints[j] = original.joints[static_cast<size_t>(
                Index(MirrorJoint(JointAt(j))))];
          }
          for (auto [foot, ankle] :
               {std::pair{JointType::kFootLeft, JointType::kAnkleLeft},
                {JointType::kFootRight, JointType::kAnkleRight}}) {
            auto& fp = b.joints[foot];
            const auto& ap = b.joints[ankle];
            fp.position_in_sensor =
                2 * ap.position_in_sensor - fp.position_in_sensor;
          }
        }
      }
    }
    const std::vector<BodyView> views = ViewsOf(rig, frames, t);
    const auto people = tracker.Update(t, views);
    if (people.size() != 1) continue;
    const auto [as_is, mirrored] =
        SidedErrors(people[0].body, scene.PoseInWorld(0, t));
    if (t >= 1.0) {
      ++run.frames_after_1s;
      run.mirrored_frames_after_1s += mirrored < as_is ? 1 : 0;
    }
    run.switches = people[0].side_switches;
    run.last_confidence = people[0].side_confidence;
  }
  return run;
}

TEST(PeopleTracker, TurnsALeftRightLabellingThatStartedMirrored) {
  const SideRun run = WalkPastFourSensors(true, 8);
  ASSERT_GT(run.frames_after_1s, 150);
  // Turned within the first second, once, and right from then on.
  EXPECT_EQ(run.mirrored_frames_after_1s, 0);
  EXPECT_EQ(run.switches, 1);
  EXPECT_GT(run.last_confidence, 0.9);
}

TEST(PeopleTracker, KeepsARightLabellingWithoutSwitching) {
  const SideRun run = WalkPastFourSensors(false, 8);
  EXPECT_EQ(run.mirrored_frames_after_1s, 0);
  EXPECT_EQ(run.switches, 0);
  EXPECT_GT(run.last_confidence, 0.9);
}

}  // namespace
}  // namespace trimo

namespace trimo {
namespace {

// A walker seen by thesis4, out of every view from 2 s for `gap_s`; the
// ids the tracker gave them.
std::set<uint64_t> IdsAcrossAGap(double gap_s) {
  const Scene scene = OneWalker();
  const Rig rig = *MakeRigPreset("thesis4");
  std::vector<SensorSimulator> sims = SimulatorsOf(rig, 5);
  PeopleTracker tracker;
  std::set<uint64_t> ids;
  for (int tick = 0; tick < 30 * (4 + static_cast<int>(gap_s)); ++tick) {
    const double t = tick / 30.0;
    std::vector<BodyFrame> frames = MeasureAll(&sims, scene, t);
    const bool hidden = t >= 2.0 && t < 2.0 + gap_s;
    const std::vector<BodyView> views =
        hidden ? std::vector<BodyView>{} : ViewsOf(rig, frames, t);
    for (const FusedPerson& person : tracker.Update(t, views))
      ids.insert(person.id);
  }
  return ids;
}

TEST(PeopleTracker, AWalkerOutOfEveryViewForTwoSecondsKeepsTheirId) {
  // The circle walk turns about 1.1 m away from the straight line in 2 s:
  // the gap's wider gate still finds them.
  EXPECT_EQ(IdsAcrossAGap(2.0).size(), 1u);
  // Beyond forget_after_s (2.5 s) they are someone new.
  EXPECT_EQ(IdsAcrossAGap(3.0).size(), 2u);
}

}  // namespace
// Three sensors at one distance from a still person, each seeing the whole
// skeleton shifted its own way. With all three, any fusion gives the truth
// plus their mean shift; a joint one of them does not report comes out
// nearer the other two, unless each view's shift against the others has
// been learned and taken off.
TEST(PeopleTracker, ALearnedViewShiftPutsAJointSomeViewsMissWhereAllWould) {
  const JointPositions truth = StandingPose();
  const std::array<Eigen::Vector3d, 3> shifts = {
      Eigen::Vector3d(0.09, 0, 0), Eigen::Vector3d(0, 0, 0.03),
      Eigen::Vector3d(-0.02, 0.02, 0)};
  const Eigen::Vector3d mean_shift = (shifts[0] + shifts[1] + shifts[2]) / 3;
  std::vector<VirtualSensor> sensors;
  std::array<Body, 3> bodies;
  for (int k = 0; k < 3; ++k) {
    const double azimuth = (k - 1) * M_PI / 3;
    sensors.push_back(testing::SensorAt(
        {2.5 * std::sin(azimuth), 1.1, 2.5 * std::cos(azimuth)},
        static_cast<uint32_t>(k + 1)));
    bodies[k].tracking_id = 7;
    for (int j = 0; j < kJointCount; ++j) {
      bodies[k].joints[j] = {
          sensors[k].world_from_sensor.Inverse() * (truth[j] + shifts[k]),
          TrackingState::kTracked};
    }
  }
  // The first view, the one shifted most, does not see the left hand.
  bodies[0].joints[JointType::kHandLeft].state = TrackingState::kNotTracked;
  const auto fused_hand_after = [&](double time_constant_s) {
    PeopleTracker::Options options;
    options.fusion.facing_turn_shoulders_deg = 0;
    options.fusion.depth_bias_m = {0, 0, 0};
    options.view_shift_time_constant_s = time_constant_s;
    PeopleTracker tracker(options);
    Eigen::Vector3d hand = Eigen::Vector3d::Zero();
    for (int frame = 0; frame < 90; ++frame) {
      const double t = frame / 30.0;
      std::vector<BodyView> views;
      views.reserve(3);
      for (int k = 0; k < 3; ++k) {
        views.push_back({sensors[k].id, sensors[k].world_from_sensor,
                         sensors[k].camera, &bodies[k], t});
      }
      const auto people = tracker.Update(t, views);
      EXPECT_EQ(people.size(), 1u);
      if (people.empty()) continue;
      hand = people[0].body.joints[JointType::kHandLeft].position;
      // The joints every view sees stay at the truth plus the mean shift.
      EXPECT_NEAR((people[0].body.joints[JointType::kHead].position -
                   truth[JointType::kHead] - mean_shift)
                      .norm(),
                  0, 0.003);
    }
    return hand;
  };
  const Eigen::Vector3d all_views = truth[JointType::kHandLeft] + mean_shift;
  // As reported: the mean of the other two views' shifts.
  const Eigen::Vector3d two_views =
      truth[JointType::kHandLeft] + (shifts[1] + shifts[2]) / 2;
  // (Within 5 mm: the views' weights differ a little with their distance
  // to the hand.)
  EXPECT_LT((fused_hand_after(0) - two_views).norm(), 0.005);
  EXPECT_GT((fused_hand_after(0) - all_views).norm(), 0.03);
  EXPECT_LT((fused_hand_after(1.0) - all_views).norm(), 0.005);
}

}  // namespace trimo
