#include "trimo/server/server_report.h"

#include <gtest/gtest.h>

namespace trimo {
namespace {

TEST(ServerReport, ClientReportHasItsCountsClockAndWhyItClosed) {
  ClientReport r;
  r.peer = "127.0.0.1:40000";
  r.name = "kinect-2";
  r.sensor_id = 2;
  r.body_frames = 900;
  r.depth_frames = 30;
  r.wand_observations = 250;
  r.wand_found = 240;
  r.wand_input = "server";
  r.dropped_frames = 3;
  r.untimely_frames = 4;
  r.backwards_frames = 5;
  r.rate_limited_frames = 6;
  r.clock_offset_s = -1.5;
  r.clock_drift = 2e-5;
  r.sync_bound_s = 0.0007;
  r.pose_source = "calibration";
  r.closed_because = "the client closed the connection";
  r.sync_errors_s = {0.001, 0.002};
  const nlohmann::json j = ClientReportJson(r);
  EXPECT_EQ(j.at("peer"), "127.0.0.1:40000");
  EXPECT_EQ(j.at("name"), "kinect-2");
  EXPECT_EQ(j.at("sensor_id"), 2);
  EXPECT_EQ(j.at("body_frames"), 900);
  EXPECT_EQ(j.at("depth_frames"), 30);
  EXPECT_EQ(j.at("wand_observations"), 250);
  EXPECT_EQ(j.at("wand_found"), 240);
  EXPECT_EQ(j.at("wand_input"), "server");
  EXPECT_EQ(j.at("dropped_frames"), 3);
  EXPECT_EQ(j.at("untimely_frames"), 4);
  EXPECT_EQ(j.at("backwards_frames"), 5);
  EXPECT_EQ(j.at("rate_limited_frames"), 6);
  EXPECT_EQ(j.at("clock_offset_s"), -1.5);
  EXPECT_EQ(j.at("clock_drift"), 2e-5);
  EXPECT_EQ(j.at("sync_bound_s"), 0.0007);
  EXPECT_EQ(j.at("pose_source"), "calibration");
  EXPECT_EQ(j.at("closed_because"), "the client closed the connection");
  // The 17 fields above and nothing else: the per-frame clock errors stay
  // out of the report.
  EXPECT_EQ(j.size(), 17u);
  EXPECT_FALSE(j.contains("sync_errors_s"));
}

}  // namespace
}  // namespace trimo
