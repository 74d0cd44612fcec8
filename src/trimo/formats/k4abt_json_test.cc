#include "trimo/formats/k4abt_json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "trimo/skeleton/k4abt_joints.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

// The offline processor's layout, written here by hand: the joint names in
// the SDK's order with its samples' spelling SPINE_NAVAL, no confidence
// levels. Joint k of body b at frame f sits at (10 k, -100 b - 5 k, 2000 +
// f) mm.
nlohmann::json OfflineProcessorJson(int frames, int bodies) {
  static const char* kNames[32] = {
      "PELVIS",         "SPINE_NAVAL",   "SPINE_CHEST", "NECK",
      "CLAVICLE_LEFT",  "SHOULDER_LEFT", "ELBOW_LEFT",  "WRIST_LEFT",
      "HAND_LEFT",      "HANDTIP_LEFT",  "THUMB_LEFT",  "CLAVICLE_RIGHT",
      "SHOULDER_RIGHT", "ELBOW_RIGHT",   "WRIST_RIGHT", "HAND_RIGHT",
      "HANDTIP_RIGHT",  "THUMB_RIGHT",   "HIP_LEFT",    "KNEE_LEFT",
      "ANKLE_LEFT",     "FOOT_LEFT",     "HIP_RIGHT",   "KNEE_RIGHT",
      "ANKLE_RIGHT",    "FOOT_RIGHT",    "HEAD",        "NOSE",
      "EYE_LEFT",       "EAR_LEFT",      "EYE_RIGHT",   "EAR_RIGHT"};
  nlohmann::json root;
  root["k4abt_sdk_version"] = "1.1.2";
  root["source_file"] = "master.mkv";
  root["joint_names"] = kNames;
  root["bone_list"] = nlohmann::json::array({{"SPINE_CHEST", "SPINE_NAVAL"}});
  root["frames"] = nlohmann::json::array();
  for (int f = 0; f < frames; ++f) {
    nlohmann::json frame = {{"frame_id", f},
                            {"timestamp_usec", 233367 + 33333 * f},
                            {"num_bodies", bodies},
                            {"bodies", nlohmann::json::array()}};
    for (int b = 0; b < bodies; ++b) {
      nlohmann::json body = {{"body_id", b + 1}};
      for (int k = 0; k < 32; ++k) {
        body["joint_positions"].push_back(
            {10.0 * k, -100.0 * b - 5.0 * k, 2000.0 + f});
        body["joint_orientations"].push_back({1.0, 0.0, 0.0, 0.0});
      }
      frame["bodies"].push_back(body);
    }
    root["frames"].push_back(frame);
  }
  return root;
}

TEST(K4abtJsonTest, ReadsTheOfflineProcessorsLayout) {
  auto t =
      ParseK4abtJson(OfflineProcessorJson(3, 2).dump(4), "a.json", SensorId{4});
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->format, "k4abt_json");
  EXPECT_EQ(t->model, "azure_kinect");
  EXPECT_EQ(t->device, "master.mkv");
  ASSERT_EQ(t->frames.size(), 3u);
  EXPECT_EQ(t->frames[2].t_client_ns, (233367 + 2 * 33333) * 1000LL);
  EXPECT_EQ(t->frames[1].sensor_id.value, 4u);
  ASSERT_EQ(t->frames[1].bodies.size(), 2u);
  const Body& b = t->frames[1].bodies[1];
  EXPECT_EQ(b.tracking_id, 2u);
  // docs/bridges.md's table and axes: Kinect (x, y, z) = (-x, -y, z) / 1000.
  auto expect = [&](JointType j, int k4abt_index) {
    const Eigen::Vector3d want(-10.0 * k4abt_index / 1000,
                               (100.0 + 5.0 * k4abt_index) / 1000, 2.001);
    EXPECT_LT((b.joints[j].position_in_sensor - want).norm(), 1e-12)
        << JointName(j);
    EXPECT_EQ(b.joints[j].state, TrackingState::kTracked) << JointName(j);
  };
  expect(JointType::kSpineBase, 0);
  expect(JointType::kSpineMid, 1);
  expect(JointType::kSpineShoulder, 2);
  expect(JointType::kNeck, 3);
  expect(JointType::kHead, 26);
  expect(JointType::kShoulderRight, 12);
  expect(JointType::kThumbRight, 17);
  expect(JointType::kFootRight, 25);
}

TEST(K4abtJsonTest, MapsJointsByTheFilesNamesAndConfidenceToStates) {
  nlohmann::json j = OfflineProcessorJson(1, 1);
  // Names in another order: HEAD and PELVIS swapped, positions with them.
  std::swap(j["joint_names"][0], j["joint_names"][26]);
  auto& positions = j["frames"][0]["bodies"][0]["joint_positions"];
  std::swap(positions[0], positions[26]);
  std::vector<int> levels(32, 3);
  levels[26] = 1;  // the file's entry 26 is PELVIS now: LOW
  levels[7] = 0;   // WRIST_LEFT: NONE
  levels[6] = 2;   // ELBOW_LEFT: MEDIUM
  j["frames"][0]["bodies"][0]["joint_confidence_levels"] = levels;
  auto t = ParseK4abtJson(j.dump(), "b.json", SensorId{1});
  ASSERT_TRUE(t.ok()) << t.status().message();
  const Body& b = t->frames[0].bodies[0];
  EXPECT_NEAR(b.joints[JointType::kSpineBase].position_in_sensor.z(), 2.0,
              1e-12);
  EXPECT_NEAR(b.joints[JointType::kSpineBase].position_in_sensor.x(), 0, 1e-12);
  EXPECT_NEAR(b.joints[JointType::kHead].position_in_sensor.x(), -0.26, 1e-12);
  EXPECT_EQ(b.joints[JointType::kSpineBase].state, TrackingState::kInferred);
  EXPECT_EQ(b.joints[JointType::kWristLeft].state, TrackingState::kNotTracked);
  EXPECT_EQ(b.joints[JointType::kElbowLeft].state, TrackingState::kTracked);
  EXPECT_EQ(b.joints[JointType::kHead].state, TrackingState::kTracked);
}

TEST(K4abtJsonTest, KeepsFramesWithNoBody) {
  nlohmann::json j = OfflineProcessorJson(2, 1);
  j["frames"][1]["bodies"] = nlohmann::json::array();
  j["frames"][1]["num_bodies"] = 0;
  auto t = ParseK4abtJson(j.dump(), "c.json", SensorId{1});
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->frames.size(), 2u);
  EXPECT_TRUE(t->frames[1].bodies.empty());
}

TEST(K4abtJsonTest, BadFilesAreRefusedNamingTheFileAndFrame) {
  const std::string good = OfflineProcessorJson(3, 1).dump();
  struct Case {
    std::string text, want;
  };
  std::vector<Case> cases;
  cases.push_back({good.substr(0, good.size() / 2), "not valid JSON"});
  cases.push_back({R"({"version": 2, "bodies": []})", "no `frames` array"});
  cases.push_back({"[1, 2, 3]", "no `frames` array"});
  cases.push_back({R"({"frames": [{"timestamp_usec": 9e888}]})",
                   "not valid JSON (" /* a number past a double */});
  {
    nlohmann::json j = OfflineProcessorJson(3, 1);
    j["frames"][1]["bodies"][0]["joint_positions"].erase(31);
    cases.push_back({j.dump(), "frame 1 (frame_id 1), body 1: 31 joint"});
  }
  {
    nlohmann::json j = OfflineProcessorJson(3, 1);
    j["frames"][2]["timestamp_usec"] = 10;
    cases.push_back(
        {j.dump(), "frame 2 (frame_id 2): the clock does not rise"});
  }
  {
    nlohmann::json j = OfflineProcessorJson(3, 1);
    for (auto& p : j["frames"][0]["bodies"][0]["joint_positions"])
      for (auto& x : p) x = x.get<double>() / 1000;
    cases.push_back({j.dump(), "is the file in metres?"});
  }
  {
    nlohmann::json j = OfflineProcessorJson(3, 1);
    j["frames"][1]["bodies"][0]["joint_positions"][5][1] = nullptr;
    cases.push_back({j.dump(), "SHOULDER_LEFT: the position"});
  }
  {
    nlohmann::json j = OfflineProcessorJson(3, 1);
    j["frames"][0]["num_bodies"] = 2;
    cases.push_back({j.dump(), "num_bodies 2 but 1 bodies"});
  }
  {
    nlohmann::json j = OfflineProcessorJson(3, 1);
    j["joint_names"][3] = "CHIN";
    cases.push_back({j.dump(), "joint_names[3] is \"CHIN\""});
  }
  {
    nlohmann::json j = OfflineProcessorJson(1, 1);
    j["frames"][0]["bodies"][0]["joint_confidence_levels"] =
        std::vector<int>(32, 7);
    cases.push_back({j.dump(), "is not 0, 1, 2 or 3"});
  }
  for (const Case& c : cases) {
    auto t = ParseK4abtJson(c.text, "bad.json", SensorId{1});
    ASSERT_FALSE(t.ok()) << c.want;
    EXPECT_THAT(t.status().message(), HasSubstr("bad.json"));
    EXPECT_THAT(t.status().message(), HasSubstr(c.want));
  }
}

TEST(K4abtJsonTest, WhatItWritesReadsBack) {
  BodyFrame f;
  f.sensor_id = SensorId{2};
  f.t_client_ns = 5'000'123'000;
  Body b;
  b.tracking_id = 7;
  for (JointType j : AllJoints()) {
    b.joints[j].position_in_sensor =
        Eigen::Vector3d(0.1 * Index(j) - 1, 0.05 * Index(j), 2.5);
    b.joints[j].state =
        Index(j) % 3 == 0 ? TrackingState::kInferred : TrackingState::kTracked;
  }
  b.joints[JointType::kHandTipLeft].state = TrackingState::kNotTracked;
  f.bodies = {b};
  BodyFrame empty = f;
  empty.t_client_ns += 33'333'000;
  empty.bodies.clear();
  const std::string text = FormatK4abtJson({f, empty}, "dev.mkv");
  auto t = ParseK4abtJson(text, "rt.json", SensorId{2});
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->frames.size(), 2u);
  EXPECT_EQ(t->frames[0].t_client_ns, f.t_client_ns);
  EXPECT_EQ(t->device, "dev.mkv");
  ASSERT_EQ(t->frames[0].bodies.size(), 1u);
  for (JointType j : AllJoints()) {
    EXPECT_LT((t->frames[0].bodies[0].joints[j].position_in_sensor -
               b.joints[j].position_in_sensor)
                  .norm(),
              1e-12);
    EXPECT_EQ(t->frames[0].bodies[0].joints[j].state, b.joints[j].state);
  }
  // The 32 joints the SDK has, its names in its order.
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["joint_names"].size(), 32u);
  EXPECT_EQ(j["joint_names"][1], "SPINE_NAVEL");
  EXPECT_EQ(j["frames"][0]["bodies"][0]["joint_positions"].size(), 32u);
}

}  // namespace
}  // namespace trimo
