#include "trimo/sync/motion_offset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "trimo/formats/test_data.h"
#include "trimo/sim/test_scenes.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

struct SimulatedPair {
  std::vector<BodyFrame> a, b;
  // The true offset: a's clock = b's clock + offset.
  double true_offset_s = 0;
};

// Two sensors of `rig` (ids `ia`, `ib`) watching one person do `motion`
// for `seconds`, with their simulated clocks.
SimulatedPair Simulate(const std::string& motion, const std::string& rig,
                       uint32_t ia, uint32_t ib, double seconds, uint64_t seed,
                       bool comes_and_goes = true) {
  Scenario sc;
  sc.seconds = seconds;
  sc.seed = seed;
  sc.rig = rig;
  sc.people[0].motion = motion;
  // Comes and goes: a mocap clip loops, and only this tells its laps apart.
  if (comes_and_goes) {
    sc.people[0].enter_s = 2;
    sc.people[0].leave_s = seconds - 5;
  }
  auto sim = testing::SimulateSensors(sc, {ia, ib});
  EXPECT_TRUE(sim.ok()) << sim.status().message();
  SimulatedPair pair;
  for (auto& f : sim->frames[ia]) pair.a.push_back(std::move(f.frame));
  for (auto& f : sim->frames[ib]) pair.b.push_back(std::move(f.frame));
  // t_a = oa + t, t_b = ob + t (drift aside): t_a = t_b + (oa - ob).
  pair.true_offset_s =
      NanosToSeconds(sim->clocks[ia].offset_ns - sim->clocks[ib].offset_ns);
  return pair;
}

// The offset within 10 ms, a third of a frame: what the pipeline's
// alignment needs; and the reported uncertainty covers the error.
TEST(MotionOffsetTest, FindsTheOffsetOfTwoViewsOfRealMotion) {
  const std::string walk = testing::DataPath("mocap/cmu/131_01.bvh").string();
  int found = 0;
  for (auto [rig, ia, ib] :
       {std::tuple{"thesis4", 1u, 2u}, std::tuple{"ring8", 1u, 3u},
        std::tuple{"ring8", 2u, 5u}}) {
    for (uint64_t seed : {7u, 8u}) {
      const SimulatedPair p = Simulate(walk, rig, ia, ib, 30, seed);
      auto got = EstimateMotionOffset(MotionSignalOf(p.a), MotionSignalOf(p.b),
                                      MotionOffsetOptions{});
      ASSERT_TRUE(got.ok()) << rig << " " << ia << "-" << ib << " seed " << seed
                            << ": " << got.status().message();
      const double error_s = NanosToSeconds(got->offset_ns) - p.true_offset_s;
      EXPECT_LT(std::abs(error_s), 0.010) << rig << " seed " << seed;
      EXPECT_LT(std::abs(error_s),
                4 * NanosToSeconds(got->uncertainty_ns) + 0.002)
          << rig << " seed " << seed;
      EXPECT_GT(got->overlap_s, 10);
      ++found;
    }
  }
  EXPECT_EQ(found, 6);
}

// A parametric walk repeats every stride and never leaves: any whole
// number of strides fits, and the estimate says so instead of picking one.
TEST(MotionOffsetTest, RefusesMotionThatRepeats) {
  const SimulatedPair p = Simulate("walk_arm_swing", "thesis4", 1, 2, 30, 7,
                                   /*comes_and_goes=*/false);
  auto got = EstimateMotionOffset(MotionSignalOf(p.a), MotionSignalOf(p.b),
                                  MotionOffsetOptions{});
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("repeats"), std::string::npos)
      << got.status().message();
}

TEST(MotionOffsetTest, RefusesAStillPerson) {
  const SimulatedPair p =
      Simulate("static", "thesis4", 1, 2, 20, 7, /*comes_and_goes=*/false);
  auto got = EstimateMotionOffset(MotionSignalOf(p.a), MotionSignalOf(p.b),
                                  MotionOffsetOptions{});
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("too little motion"), std::string::npos)
      << got.status().message();
}

// Files of two sessions an hour apart cannot overlap within a minute.
TEST(MotionOffsetTest, RefusesFilesThatCannotOverlap) {
  SimulatedPair p = Simulate(testing::DataPath("mocap/cmu/131_01.bvh").string(),
                             "thesis4", 1, 2, 30, 7);
  for (BodyFrame& f : p.b) f.t_client_ns += SecondsToNanos(3600);
  auto got = EstimateMotionOffset(MotionSignalOf(p.a), MotionSignalOf(p.b),
                                  MotionOffsetOptions{});
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("cannot overlap"), std::string::npos)
      << got.status().message();
}

}  // namespace
}  // namespace trimo
