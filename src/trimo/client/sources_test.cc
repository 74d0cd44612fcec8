#include "trimo/client/sources.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "trimo/protocol/framing.h"
#include "trimo/sim/simulation_writer.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

std::string TwentyFiveJoints(int state) {
  // Appended piece by piece: GCC 12 at -O3 warns falsely (-Wrestrict) on
  // a chain of std::string temporaries joined with +.
  std::string s;
  for (int k = 0; k < kJointCount; ++k) {
    if (k > 0) s.append(",");
    s.append("[0.1, ");
    s.append(std::to_string(0.05 * k));
    s.append(", 2.0, ");
    s.append(std::to_string(state));
    s.append("]");
  }
  return s;
}

TEST(StdinSourceTest, ParsesAFrameAndNamesWhatIsWrong) {
  auto f = StdinSource::ParseLine(
      R"({"t_s": 1.5, "bodies": [{"tracking_id": 7, "joints": [)" +
          TwentyFiveJoints(2) + "]}]}",
      3);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->sensor_id.value, 3u);
  EXPECT_EQ(f->t_client_ns, 1'500'000'000);
  ASSERT_EQ(f->bodies.size(), 1u);
  EXPECT_EQ(f->bodies[0].tracking_id, 7u);
  EXPECT_DOUBLE_EQ(f->bodies[0].joints[2].position_in_sensor.y(), 0.1);
  EXPECT_EQ(f->bodies[0].joints[24].state, TrackingState::kTracked);

  auto bad_json = StdinSource::ParseLine("{not json", 1);
  ASSERT_FALSE(bad_json.ok());
  EXPECT_NE(bad_json.status().message().find("not JSON"), std::string::npos);
  auto few =
      StdinSource::ParseLine(R"({"bodies": [{"joints": [[0,0,1,2]]}]})", 1);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.status().message().find("1 joints, not 25"), std::string::npos);
  auto state = StdinSource::ParseLine(
      R"({"bodies": [{"joints": [)" + TwentyFiveJoints(5) + "]}]}", 1);
  ASSERT_FALSE(state.ok());
  EXPECT_NE(state.status().message().find("SpineBase"), std::string::npos)
      << state.status().message();
  auto nan = StdinSource::ParseLine(
      R"({"bodies": [{"joints": [[NaN, 0, 1, 2]]}]})", 1);
  EXPECT_FALSE(nan.ok());
}

TEST(FileSourceTest, ReplaysOneSensorAtItsPaceTimesTheSpeed) {
  const auto dir =
      std::filesystem::temp_directory_path() / "trimo_sources_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "sim.trec";
  Scenario scenario;
  scenario.rig = "thesis3";
  scenario.seconds = 2;
  scenario.people = {PersonScenario{"static"}};
  ASSERT_TRUE(WriteSimulation(scenario, path, true).ok());
  auto missing = FileSource::FromRecording(path, 9, 1);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no body frames of sensor 9"),
            std::string::npos);
  auto source = FileSource::FromRecording(path, 2, 4.0);
  ASSERT_TRUE(source.ok()) << source.status().message();
  FileSource& s = **source;
  s.OnConnected(0, 1'000'000'000);
  std::vector<wire::Envelope> out;
  // Two seconds of frames at 4x: all of them due within half a second.
  s.TakeDue(1'000'000'000 + 400'000'000, &out);
  const size_t early = out.size();
  EXPECT_GT(early, 40u);
  s.TakeDue(1'000'000'000 + 600'000'000, &out);
  EXPECT_TRUE(s.Done());
  EXPECT_GT(out.size(), 55u);  // ~60 frames at 30 Hz, a few dropped
  for (const auto& m : out) EXPECT_EQ(m.body_frame().sensor_id(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(SimSourceTest, StreamsFramesAndFindsTheWandWhenCalibrating) {
  SimSourceOptions o;
  o.rig = "thesis4";
  o.sensor_index = 1;
  o.seconds = 4;
  auto bad = o;
  bad.sensor_index = 7;
  EXPECT_FALSE(SimSource::Create(bad).ok());
  auto source = SimSource::Create(o);
  ASSERT_TRUE(source.ok()) << source.status().message();
  SimSource& s = **source;
  wire::Handshake hello;
  s.Describe(&hello);
  EXPECT_TRUE(hello.sensor().has_simulated_truth());
  const int64_t start = 5'000'000'000;
  s.OnConnected(start, start);
  wire::Command calibrate;
  calibrate.set_kind(wire::Command::START_CALIBRATION);
  calibrate.set_t_session_ns(0);
  calibrate.set_duration_s(3.5);
  s.OnCommand(calibrate, start);
  std::vector<wire::Envelope> out;
  int found = 0, bodies = 0;
  for (int64_t t = start; t < start + SecondsToNanos(3.5); t += 10'000'000) {
    out.clear();
    s.TakeDue(t, &out);
    for (const auto& m : out) {
      if (m.has_body_frame()) ++bodies;
      if (m.has_wand_observation() && m.wand_observation().found()) ++found;
    }
  }
  // 30 Hz body frames; 15 Hz depth frames, the wand in view from 1 s.
  EXPECT_GT(bodies, 90);
  EXPECT_GT(found, 20);
}

// ---- PipeSource ----

// A pipe whose write end the test plays the bridge on.
class BridgePipe {
 public:
  BridgePipe() {
    int fds[2];
    EXPECT_EQ(::pipe(fds), 0);
    read_fd_ = fds[0];
    write_fd_ = fds[1];
  }
  ~BridgePipe() {
    CloseWriteEnd();
    ::close(read_fd_);
  }
  int read_fd() const { return read_fd_; }
  void Write(const wire::Envelope& m) {
    std::string bytes;
    ASSERT_TRUE(EncodeFrame(m, &bytes).ok());
    WriteBytes(bytes);
  }
  void WriteBytes(const std::string& bytes) {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n =
          ::write(write_fd_, bytes.data() + done, bytes.size() - done);
      ASSERT_GT(n, 0);
      done += static_cast<size_t>(n);
    }
  }
  void CloseWriteEnd() {
    if (write_fd_ >= 0) ::close(write_fd_);
    write_fd_ = -1;
  }

 private:
  int read_fd_ = -1, write_fd_ = -1;
};

wire::Envelope BridgeHello() {
  wire::Envelope m;
  wire::Handshake* h = m.mutable_handshake();
  h->set_client_name("k4a-bridge");
  h->set_sends_depth(true);
  h->mutable_sensor()->set_model("azure_kinect");
  h->mutable_sensor()->set_depth_width(4);
  h->mutable_sensor()->set_depth_height(2);
  return m;
}

wire::Envelope BodyAt(int64_t t_ns) {
  wire::Envelope m;
  wire::BodyFrame* f = m.mutable_body_frame();
  f->set_sensor_id(99);  // the bridge's idea: the client's own id wins
  f->set_t_client_ns(t_ns);
  wire::Body* b = f->add_bodies();
  b->set_tracking_id(1);
  for (int k = 0; k < kJointCount; ++k) {
    wire::Joint* j = b->add_joints();
    j->mutable_position()->set_z(2.0);
    j->mutable_position()->set_y(0.05 * k);
    j->set_state(wire::TRACKED);
  }
  return m;
}

wire::Envelope DepthAt(int64_t t_ns) {
  wire::Envelope m;
  wire::DepthFrame* d = m.mutable_depth_frame();
  d->set_t_client_ns(t_ns);
  d->set_width(4);
  d->set_height(2);
  d->set_depth_mm(std::string(16, '\x01'));
  return m;
}

// Everything the source has queued once `n` messages have been read.
std::vector<wire::Envelope> TakeAfter(PipeSource& source, uint64_t n) {
  for (int i = 0; i < 500 && source.messages_read() < n; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(source.messages_read(), n);
  std::vector<wire::Envelope> out;
  source.TakeDue(SteadyNowNanos(), &out);
  return out;
}

TEST(SimSourceTest, OptionsNameTheBadValue) {
  SimSourceOptions o;
  EXPECT_TRUE(o.Check().ok());
  o.people = 7;  // Kinect v2 tracks six
  EXPECT_EQ(o.Check().message(), "option people is 7, not in [1, 6]");
  EXPECT_EQ(SimSource::Create(o).status().message(),
            "option people is 7, not in [1, 6]");
  o = SimSourceOptions();
  o.wand_rate_hz = 60;
  EXPECT_EQ(o.Check().message(), "option wand_rate_hz is 60, not in (0, 30]");
  o = SimSourceOptions();
  o.sensor_index = 4;  // thesis4 has sensors 0 to 3
  EXPECT_FALSE(SimSource::Create(o).ok());

  ClientOptions client;
  EXPECT_TRUE(client.Check().ok());
  client.timeout_s = 0.5;  // shorter than the heartbeat
  EXPECT_EQ(client.Check().message(),
            "option timeout_s is 0.5, not in (1, inf)");
  client = ClientOptions();
  client.host.clear();
  EXPECT_EQ(client.Check().message(), "option host is empty");
}

TEST(PipeSourceTest, DescribesTheBridgesSensorAndStampsItsFrames) {
  BridgePipe pipe;
  pipe.Write(BridgeHello());
  auto source = PipeSource::Create(pipe.read_fd(), 5);
  ASSERT_TRUE(source.ok()) << source.status().message();
  wire::Handshake hello;
  (*source)->Describe(&hello);
  EXPECT_EQ(hello.client_name(), "k4a-bridge");
  EXPECT_EQ(hello.sensor().model(), "azure_kinect");
  EXPECT_TRUE(hello.sends_depth());
  EXPECT_FALSE(hello.detects_wand());
  const int64_t now = SteadyNowNanos();
  pipe.Write(BodyAt(now - 20'000'000));  // its own stamp, 20 ms ago
  pipe.Write(BodyAt(0));                 // stamped on arrival
  pipe.Write(BodyAt(1'000'000'000));     // not this machine's monotonic
  const std::vector<wire::Envelope> out = TakeAfter(**source, 3);
  ASSERT_EQ(out.size(), 3u);
  for (const wire::Envelope& m : out) EXPECT_EQ(m.body_frame().sensor_id(), 5u);
  EXPECT_EQ(out[0].body_frame().t_client_ns(), now - 20'000'000);
  EXPECT_GE(out[1].body_frame().t_client_ns(), now);
  EXPECT_GE(out[2].body_frame().t_client_ns(), now);
  EXPECT_LT(out[2].body_frame().t_client_ns(), SteadyNowNanos());
  EXPECT_FALSE((*source)->Done());
  pipe.CloseWriteEnd();
  for (int i = 0; i < 500 && !(*source)->Done(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_TRUE((*source)->Done());
  EXPECT_TRUE((*source)->error().ok());
}

TEST(PipeSourceTest, SendsDepthOnlyWhileAskedAndAtTheRateAsked) {
  BridgePipe pipe;
  pipe.Write(BridgeHello());
  auto source = PipeSource::Create(pipe.read_fd(), 2);
  ASSERT_TRUE(source.ok()) << source.status().message();
  const int64_t t0 = SteadyNowNanos();
  // Not calibrating: depth frames are not sent.
  pipe.Write(DepthAt(t0));
  EXPECT_TRUE(TakeAfter(**source, 1).empty());
  EXPECT_EQ((*source)->messages_unwanted(), 1u);
  wire::Command start;
  start.set_kind(wire::Command::START_CALIBRATION);
  start.set_wand_input(wire::DEPTH_FRAMES);
  start.set_depth_rate_hz(10);
  // The server's instants: 45 ms after the bridge's first frame, then
  // every 100 ms.
  start.set_depth_grid_client_ns(t0 + 45'000'000);
  (*source)->OnCommand(start, t0);
  // 30 Hz from the bridge (frame i at 33.3 i ms), 10 Hz asked: for each
  // instant the first frame within half a frame period (16.7 ms) of it,
  // frames 1, 4, 7, ... 28. Written two at a time (at most two wait),
  // taken after each pair.
  std::vector<int64_t> sent;
  for (int i = 0; i < 30; i += 2) {
    pipe.Write(DepthAt(t0 + i * 33'333'333LL));
    pipe.Write(DepthAt(t0 + (i + 1) * 33'333'333LL));
    for (const wire::Envelope& m :
         TakeAfter(**source, static_cast<uint64_t>(i) + 3))
      sent.push_back(m.depth_frame().t_client_ns());
  }
  ASSERT_EQ(sent.size(), 10u);
  for (size_t k = 0; k < sent.size(); ++k)
    EXPECT_EQ(sent[k], t0 + static_cast<int64_t>(1 + 3 * k) * 33'333'333LL);
  wire::Command stop;
  stop.set_kind(wire::Command::STOP_CALIBRATION);
  (*source)->OnCommand(stop, t0);
  pipe.Write(DepthAt(t0 + 2'000'000'000LL));
  EXPECT_TRUE(TakeAfter(**source, 32).empty());
}

TEST(PipeSourceTest, SkipsABadMessageAndEndsOnABrokenFraming) {
  BridgePipe pipe;
  pipe.Write(BridgeHello());
  auto source = PipeSource::Create(pipe.read_fd(), 1);
  ASSERT_TRUE(source.ok()) << source.status().message();
  wire::Envelope short_depth = DepthAt(0);
  short_depth.mutable_depth_frame()->set_depth_mm("xyz");  // not 4 x 2 x 2
  pipe.Write(short_depth);
  pipe.Write(BridgeHello());  // a second handshake
  wire::Envelope sync;
  sync.mutable_time_sync_reply()->set_sequence(1);
  pipe.Write(sync);
  pipe.Write(BodyAt(0));
  const std::vector<wire::Envelope> out = TakeAfter(**source, 4);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].has_body_frame());
  EXPECT_EQ((*source)->messages_rejected(), 3u);
  // A length past the largest message: the framing is lost.
  pipe.WriteBytes(std::string("\xff\xff\xff\x7f", 4));
  for (int i = 0; i < 500 && !(*source)->Done(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_TRUE((*source)->Done());
  EXPECT_NE((*source)->error().message().find("framing"), std::string::npos)
      << (*source)->error().message();
}

TEST(PipeSourceTest, RefusesAPipeThatDoesNotBeginWithAHandshake) {
  {
    BridgePipe pipe;
    pipe.Write(BodyAt(0));
    auto source = PipeSource::Create(pipe.read_fd(), 1);
    ASSERT_FALSE(source.ok());
    EXPECT_NE(source.status().message().find("body_frame, not a handshake"),
              std::string::npos)
        << source.status().message();
  }
  {
    BridgePipe pipe;
    pipe.CloseWriteEnd();
    auto source = PipeSource::Create(pipe.read_fd(), 1);
    ASSERT_FALSE(source.ok());
    EXPECT_NE(source.status().message().find("ended before"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace trimo
