#include "trimo/server/depth_wand_finder.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "trimo/protocol/convert.h"
#include "trimo/sim/depth_render.h"
#include "trimo/sim/test_scenes.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

// Collects the finder's results (they come on its thread).
class Results {
 public:
  void Add(const DepthWandResult& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    results_.push_back(r);
    changed_.notify_all();
  }
  // Waits until `n` have come (or 60 s, for a loaded sanitizer run).
  std::vector<DepthWandResult> WaitFor(size_t n) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, std::chrono::seconds(60),
                      [&]() { return results_.size() >= n; });
    return results_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<DepthWandResult> results_;
};

DepthWandJob JobOf(const VirtualSensor& sensor, const DepthImage& img,
                   double t_s) {
  DepthWandJob job;
  job.sensor_id = sensor.id;
  job.camera = sensor.camera;
  job.t_server_ns = SecondsToNanos(t_s);
  job.t_client_ns = SecondsToNanos(t_s) + 12345;
  job.width = img.width;
  job.height = img.height;
  job.depth_mm = DepthToWireBytes(img.depth_mm);
  return job;
}

// A wand held out of view for the first second, then still at a point
// beside the sensor's line of sight.
Scene WandScene() {
  Scene scene;
  WandSpec wand;
  wand.tip_centre = {0.4, 1.2, 0.3};
  wand.enter_s = 1.0;
  scene.SetWand(wand);
  return scene;
}

TEST(DepthWandFinderTest, FindsTheWandAfterTheBackgroundSecond) {
  const VirtualSensor sensor = testing::SensorAt({0, 1.0, 2.5}, 3);
  const Scene scene = WandScene();
  DepthRenderer renderer(sensor, RoomSpec::WithClutter(), DepthNoiseParams());
  std::mt19937_64 rng(5);
  Results results;
  DepthWandFinder finder({}, [&](const DepthWandResult& r) { results.Add(r); });
  const uint64_t calibration = finder.Begin(SecondsToNanos(1.0));
  // Frames at 5 Hz from 0 to 3 s: five of the empty room, then the wand.
  // Submitted one at a time, so that none is dropped.
  const int frames = 15;
  for (int i = 0; i < frames; ++i) {
    const double t = 0.2 * i;
    ASSERT_TRUE(
        finder.Submit(JobOf(sensor, renderer.Render(scene, t, rng), t)));
    results.WaitFor(static_cast<size_t>(i) + 1);
  }
  const std::vector<DepthWandResult> got =
      results.WaitFor(static_cast<size_t>(frames));
  ASSERT_EQ(got.size(), static_cast<size_t>(frames));
  const Eigen::Vector3d truth =
      sensor.world_from_sensor.Inverse() * scene.wand()->TipAt(2.0);
  int found = 0;
  for (const DepthWandResult& r : got) {
    EXPECT_EQ(r.calibration, calibration);
    EXPECT_EQ(r.t_client_ns, r.t_server_ns + 12345);
    const double t = NanosToSeconds(r.t_server_ns);
    EXPECT_EQ(r.background, t < 1.0) << t;
    if (r.background) continue;
    ASSERT_TRUE(r.detection.found) << t << ": " << r.detection.why_not;
    ++found;
    // The detector's own test bounds its mean error by 5 mm; one frame,
    // by twice that.
    EXPECT_LT((r.detection.tip_in_sensor - truth).norm(), 0.01) << t;
  }
  EXPECT_EQ(found, 10);
  const DepthWandFinder::Stats stats = finder.stats();
  EXPECT_EQ(stats.background, 5u);
  EXPECT_EQ(stats.searched, 10u);
  EXPECT_EQ(stats.found, 10u);
  EXPECT_EQ(stats.dropped, 0u);
  EXPECT_GT(stats.cpu_s, 0);
}

TEST(DepthWandFinderTest, KeepsOnlyTheNewestFramesOfASensorThatFloods) {
  const VirtualSensor sensor = testing::SensorAt({0, 1.0, 2.5}, 1);
  DepthRenderer renderer(sensor, RoomSpec::WithClutter(), DepthNoiseParams());
  std::mt19937_64 rng(2);
  const DepthImage img = renderer.Render(WandScene(), 2.0, rng);
  Results results;
  DepthWandFinder::Options options;
  options.max_queued_per_sensor = 2;
  DepthWandFinder finder(options,
                         [&](const DepthWandResult& r) { results.Add(r); });
  finder.Begin(0);
  // 40 frames at once: the thread takes one while the rest queue, two at
  // most; every other one is dropped.
  const int frames = 40;
  for (int i = 0; i < frames; ++i) {
    DepthWandJob job = JobOf(sensor, img, 2.0 + 0.01 * i);
    job.sequence = static_cast<uint64_t>(i);
    finder.Submit(std::move(job));
  }
  // Every frame is searched or dropped (60 s at most, for a loaded
  // sanitizer run); the newest is never the one dropped.
  for (int wait = 0; wait < 600; ++wait) {
    const DepthWandFinder::Stats s = finder.stats();
    if (s.searched + s.dropped == static_cast<uint64_t>(frames)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const DepthWandFinder::Stats stats = finder.stats();
  EXPECT_EQ(stats.searched + stats.dropped, static_cast<uint64_t>(frames));
  // At most the one in hand and two queued were searched before the rest
  // came; a fast machine may have searched a few more meanwhile.
  EXPECT_GT(stats.dropped, static_cast<uint64_t>(frames / 2));
  const std::vector<DepthWandResult> got = results.WaitFor(stats.searched);
  ASSERT_EQ(got.size(), stats.searched);
  EXPECT_EQ(got.back().sequence, static_cast<uint64_t>(frames - 1));
}

TEST(DepthWandFinderTest, SaysWhyAFrameOfTheWrongSizeCannotBeUsed) {
  const VirtualSensor sensor = testing::SensorAt({0, 1.0, 2.5}, 4);
  Results results;
  DepthWandFinder finder({}, [&](const DepthWandResult& r) { results.Add(r); });
  finder.Begin(0);
  DepthWandJob job;
  job.sensor_id = 4;
  job.camera = sensor.camera;  // 512 x 424
  job.width = 320;
  job.height = 240;
  job.depth_mm = std::string(size_t{320} * 240 * 2, '\0');
  ASSERT_TRUE(finder.Submit(std::move(job)));
  const std::vector<DepthWandResult> got = results.WaitFor(1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NE(got[0].unusable.find("320 x 240"), std::string::npos)
      << got[0].unusable;
  EXPECT_NE(got[0].unusable.find("512 x 424"), std::string::npos);
  EXPECT_EQ(finder.stats().mismatched, 1u);
}

TEST(DepthWandFinderTest, TakesNoFramesOutsideACalibration) {
  const VirtualSensor sensor = testing::SensorAt({0, 1.0, 2.5}, 1);
  DepthWandFinder finder({}, [](const DepthWandResult&) {});
  DepthWandJob job;
  job.sensor_id = 1;
  job.camera = sensor.camera;
  EXPECT_FALSE(finder.Submit(job));  // none begun
  finder.Begin(0);
  finder.End();
  EXPECT_FALSE(finder.Submit(job));
}

}  // namespace
}  // namespace trimo
