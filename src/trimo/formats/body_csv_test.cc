#include "trimo/formats/body_csv.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace trimo {
namespace {

using ::testing::HasSubstr;

StatusOr<SensorTrack> Parse(const std::string& text,
                            const BodyCsvLayout& layout = {}) {
  return ParseBodyCsv(TextFile::FromString("t.csv", text), layout, SensorId{3});
}

TEST(BodyCsvTest, ReadsKinectNamesInMetresWithStates) {
  // Columns in their own order, a column trimo does not use, two bodies in
  // one frame, an empty frame, a joint with empty cells.
  const std::string text =
      "frame,time_ms,body,SpineBase_x,SpineBase_y,SpineBase_z,"
      "SpineBase_state,Head_z,Head_x,Head_y\n"
      "0,1000.5,7,0.1,-0.2,2.5,1,2.4,0.1,0.5\n"
      "0,1000.5,9,-0.5,0.0,3.0,2,,,\n"
      "1,1033.8,,,,,,,,\n"
      "2,1067.2,7,0.11,-0.2,2.5,2,2.4,0.11,0.5\n";
  auto t = Parse(text);
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->format, "csv");
  EXPECT_EQ(t->model, "kinect_v2");
  ASSERT_EQ(t->frames.size(), 3u);
  EXPECT_EQ(t->frames[0].t_client_ns, 1'000'500'000);
  EXPECT_EQ(t->frames[0].sensor_id.value, 3u);
  ASSERT_EQ(t->frames[0].bodies.size(), 2u);
  EXPECT_TRUE(t->frames[1].bodies.empty());
  const Body& b = t->frames[0].bodies[0];
  EXPECT_EQ(b.tracking_id, 7u);
  EXPECT_EQ(b.joints[JointType::kSpineBase].position_in_sensor,
            Eigen::Vector3d(0.1, -0.2, 2.5));
  EXPECT_EQ(b.joints[JointType::kSpineBase].state, TrackingState::kInferred);
  EXPECT_EQ(b.joints[JointType::kHead].position_in_sensor,
            Eigen::Vector3d(0.1, 0.5, 2.4));
  EXPECT_EQ(b.joints[JointType::kHead].state, TrackingState::kTracked);
  EXPECT_EQ(b.joints[JointType::kKneeLeft].state, TrackingState::kNotTracked);
  EXPECT_EQ(t->frames[0].bodies[1].joints[JointType::kHead].state,
            TrackingState::kNotTracked);
}

TEST(BodyCsvTest, ReadsAzureNamesInMillimetresAndTheirAxes) {
  const std::string text =
      "timestamp_usec,body_id,PELVIS_x,PELVIS_y,PELVIS_z,PELVIS_confidence,"
      "CLAVICLE_LEFT_x,CLAVICLE_LEFT_y,CLAVICLE_LEFT_z,"
      "SPINE_CHEST_x,SPINE_CHEST_y,SPINE_CHEST_z\n"
      "500000,1,100,-200,2000,1,0,0,0,50,-600,2010\n";
  auto t = Parse(text);
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->model, "azure_kinect");
  EXPECT_EQ(t->frames[0].t_client_ns, 500'000'000);
  const Body& b = t->frames[0].bodies[0];
  // K4A axes (+x right, +y down) in mm to Kinect v2's in metres.
  EXPECT_LT((b.joints[JointType::kSpineBase].position_in_sensor -
             Eigen::Vector3d(-0.1, 0.2, 2.0))
                .norm(),
            1e-12);
  EXPECT_EQ(b.joints[JointType::kSpineBase].state, TrackingState::kInferred);
  EXPECT_LT((b.joints[JointType::kSpineShoulder].position_in_sensor -
             Eigen::Vector3d(-0.05, 0.6, 2.01))
                .norm(),
            1e-12);
  // Flags override the defaults the names give.
  BodyCsvLayout layout;
  ASSERT_TRUE(ParseBodyCsvLayoutOption("axes", "kinect", &layout).ok());
  ASSERT_TRUE(ParseBodyCsvLayoutOption("time-unit", "ns", &layout).ok());
  auto u = Parse(text, layout);
  ASSERT_TRUE(u.ok()) << u.status().message();
  EXPECT_EQ(u->frames[0].t_client_ns, 500'000);
  EXPECT_LT(
      (u->frames[0].bodies[0].joints[JointType::kSpineBase].position_in_sensor -
       Eigen::Vector3d(0.1, -0.2, 2.0))
          .norm(),
      1e-12);
}

TEST(BodyCsvTest, BadFilesAndOptionsAreRefusedNamingTheLine) {
  const std::string head = "time,body,SpineBase_x,SpineBase_y,SpineBase_z\n";
  struct Case {
    std::string text, want;
  };
  const std::vector<Case> cases = {
      {"", "no header row"},
      {"body,SpineBase_x,SpineBase_y,SpineBase_z\n1,0,0,2\n",
       "t.csv:1: no time column"},
      {"time,body\n0,1\n", "no joint columns"},
      {"time,SpineBase_x,SpineBase_y\n0,1,2\n", "SpineBase has 2 of its"},
      {"time,SpineBase_x,SpineBase_y,SpineBase_z,SPINE_NAVEL_x,SPINE_NAVEL_y,"
       "SPINE_NAVEL_z\n",
       "both as Kinect v2 does and as the Azure Kinect does"},
      {head + "1,0,0,0,2\n0.5,0,0,0,2\n", "t.csv:3: the clock runs backwards"},
      {head + "0,0,0,0\n", "t.csv:2: 4 fields; the header has 5"},
      {head + "0,0,0,x,2\n", "t.csv:2: a coordinate 'x' (column 4)"},
      {head + "0,0,0,0,inf\n", "not a finite number"},
      {head + "0,0,0,0,2000\n", "2000 m from the sensor"},
      {head + "0,-3,0,0,2\n", "body id '-3'"},
      {head + "0,1,0,,2\n", "SpineBase has 2 of its 3 coordinates"},
      {"time,body,SpineBase_x,SpineBase_y,SpineBase_z,SpineBase_state\n"
       "0,1,0,0,2,3\n",
       "SpineBase's state 3 is not 0, 1 or 2"},
  };
  for (const Case& c : cases) {
    auto t = Parse(c.text);
    ASSERT_FALSE(t.ok()) << c.want;
    EXPECT_THAT(t.status().message(), HasSubstr("t.csv"));
    EXPECT_THAT(t.status().message(), HasSubstr(c.want));
  }
  BodyCsvLayout layout;
  const Status bad = ParseBodyCsvLayoutOption("units", "cm", &layout);
  EXPECT_THAT(bad.message(), HasSubstr("--csv-units cm: expected m or mm"));
}

TEST(BodyCsvTest, WhatItWritesReadsBack) {
  std::vector<BodyFrame> frames(3);
  for (int i = 0; i < 3; ++i) {
    frames[i].sensor_id = SensorId{3};
    frames[i].t_client_ns = -1'500'000'001 + 33'333'333LL * i;
  }
  for (int i : {0, 2}) {
    for (uint64_t id : {11u, 12u}) {
      Body b;
      b.tracking_id = id;
      for (JointType j : AllJoints()) {
        b.joints[j].position_in_sensor = Eigen::Vector3d(
            0.1 / 3 * Index(j), -0.7 + id * 0.01, 2.0 + 1e-7 * i);
        b.joints[j].state = static_cast<TrackingState>(Index(j) % 3);
      }
      frames[i].bodies.push_back(b);
    }
  }
  auto t = Parse(FormatBodyCsv(frames));
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->frames.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(t->frames[i].t_client_ns, frames[i].t_client_ns);
    ASSERT_EQ(t->frames[i].bodies.size(), frames[i].bodies.size());
    for (size_t k = 0; k < frames[i].bodies.size(); ++k) {
      const Body& want = frames[i].bodies[k];
      const Body& got = t->frames[i].bodies[k];
      EXPECT_EQ(got.tracking_id, want.tracking_id);
      for (JointType j : AllJoints()) {
        EXPECT_EQ(got.joints[j].state, want.joints[j].state);
        if (want.joints[j].state != TrackingState::kNotTracked) {
          EXPECT_EQ(got.joints[j].position_in_sensor,
                    want.joints[j].position_in_sensor);
        }
      }
    }
  }
}

}  // namespace
}  // namespace trimo
