#include "trimo/sim/simulated_wand.h"

#include <gtest/gtest.h>

#include "trimo/sim/scenario.h"

namespace trimo {
namespace {

// The sweep's wand session (trimo eval sweep): floor marks, then 14 s of
// waving, with a person swinging their arms 1 m along -x, at the edge of
// the waving. Sensors 3 and 7 of ring8 see that person from the side,
// where the tracker turns their arms toward itself by up to 24 degrees
// (10-25 cm at the hands, beyond the detector's 20 cm person margin).
struct SideViewCount {
  int found = 0;
  int at_tip = 0;
};

SideViewCount CountSideViews(const SimulationParams& tracker) {
  Scenario scenario;
  scenario.rig = "ring8";
  scenario.people = {PersonScenario{"arm_swing"}};
  scenario.people[0].position_xz = {-1.0, 0.0};
  auto rig = LoadRig(scenario.rig);
  auto scene = BuildScene(scenario);
  EXPECT_TRUE(rig.ok() && scene.ok());
  if (!rig.ok() || !scene.ok()) return {};
  WandSpec wand;
  wand.waved = true;
  wand.tip_centre = {0, 1.1, 0};
  wand.enter_s = 1.0;
  wand.AddFloorMarks(1.5);
  wand.leave_s = 1.5 + 3 * 1.5 + 14;
  scene->SetWand(wand);
  SideViewCount count;
  for (const VirtualSensor& s : rig->sensors) {
    if (s.id != 3 && s.id != 7) continue;
    for (const TimedWandDetection& d : SimulateWandDetections(
             *scene, s, RoomSpec::WithClutter(), DepthNoiseParams(),
             WandGeometry(), 0, wand.leave_s, 15, 1, false, tracker)) {
      if (!d.detection.found) continue;
      ++count.found;
      const Eigen::Vector3d tip =
          s.world_from_sensor * d.detection.tip_in_sensor;
      // The detector's error at these 2-4 m is under 12 mm
      // (docs/accuracy.md): 3 cm is the tip, anything else a hand.
      count.at_tip += (tip - scene->wand()->TipAt(d.t_true_s)).norm() < 0.03;
    }
  }
  return count;
}

TEST(SimulatedWandTest, SideViewsDoNotTakeTheTurnedArmsHandsForTheTip) {
  // With the arms masked where the tracker reports them, 25 % and 67 % of
  // these two sensors' detections were the tip; a tracker without the
  // facing bias gives 93-97 %.
  const SideViewCount biased = CountSideViews(SimulationParams());
  ASSERT_GT(biased.found, 200);
  EXPECT_GT(biased.at_tip, 0.8 * biased.found)
      << biased.at_tip << " of " << biased.found << " at the tip";
}

}  // namespace
}  // namespace trimo
