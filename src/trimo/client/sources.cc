#include "trimo/client/sources.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>

#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/recording.h"
#include "trimo/protocol/convert.h"
#include "trimo/protocol/framing.h"
#include "trimo/sim/simulation_writer.h"
#include "trimo/util/logging.h"
#include "trimo/util/option_check.h"
#include "trimo/util/time.h"

namespace trimo {

// ---- SimSource ----

Status SimSourceOptions::Check() const {
  return CheckOptions({
      {"sensor_index", static_cast<double>(sensor_index),
       OptionRange::NotNegative()},
      // Kinect v2 tracks six people.
      {"people", static_cast<double>(people), OptionRange::Within(1, 6)},
      {"seconds", seconds, OptionRange::Positive()},
      {"wand_rate_hz", wand_rate_hz, {0, 30, true, false}},
      {"clock_jump_at_s", clock_jump_at_s, OptionRange::NotNegative()},
  });
}

StatusOr<std::unique_ptr<SimSource>> SimSource::Create(
    const SimSourceOptions& o) {
  TRIMO_RETURN_IF_ERROR(o.Check());
  TRIMO_ASSIGN_OR_RETURN(const Rig rig, LoadRig(o.rig));
  if (o.sensor_index < 0 ||
      o.sensor_index >= static_cast<int>(rig.sensors.size())) {
    return InvalidArgumentError(
        fmt::format("sensor index {} is not in 0..{} of rig {}", o.sensor_index,
                    rig.sensors.size() - 1, rig.name));
  }
  Scenario scenario;
  scenario.rig = o.rig;
  scenario.seed = o.seed;
  if (o.clock_max_offset_s >= 0)
    scenario.params.clock.max_offset_s = o.clock_max_offset_s;
  if (o.clock_drift_sigma_ppm >= 0)
    scenario.params.clock.drift_sigma_ppm = o.clock_drift_sigma_ppm;
  scenario.params.timing.triggered = o.triggered;
  scenario.people = {PersonScenario{o.motion}};
  for (int k = 1; k < o.people; ++k) {
    PersonScenario p{o.motion};
    const double a = 2 * M_PI * k / (o.people - 1 + 1e-9);
    p.position_xz = {1.5 * std::sin(a), 1.5 * std::cos(a)};
    p.heading_deg = 60.0 * k;
    p.time_offset_s = 1.7 * k;
    scenario.people.push_back(p);
  }
  TRIMO_ASSIGN_OR_RETURN(Scene scene, BuildScene(scenario));
  return std::unique_ptr<SimSource>(
      new SimSource(o, std::move(scenario), std::move(scene),
                    rig.sensors[static_cast<size_t>(o.sensor_index)]));
}

SimSource::SimSource(SimSourceOptions options, Scenario scenario, Scene scene,
                     VirtualSensor sensor)
    : options_(std::move(options)),
      scenario_(std::move(scenario)),
      scene_(std::move(scene)),
      sensor_(std::move(sensor)),
      sim_(std::make_unique<SensorSimulator>(sensor_, scenario_.params,
                                             scenario_.seed)),
      depth_rng_(scenario_.seed * 0x2545F4914F6CDD1DULL + sensor_.id) {}

void SimSource::Describe(wire::Handshake* hello) const {
  hello->set_client_name(fmt::format("sim-client-{}", sensor_.id));
  DescribeSimulatedSensor(sensor_, scenario_.params.timing.frame_rate_hz,
                          hello->mutable_sensor());
  DescribeSensorTruth(sensor_, sim_->clock(),
                      hello->mutable_sensor()->mutable_simulated_truth());
  hello->set_detects_wand(options_.detects_wand);
  hello->set_sends_depth(true);
}

int64_t SimSource::ClientNow(int64_t steady_ns) const {
  const int64_t t_session = steady_ns - session_start_ns_;
  return sim_->clock().ToClient(t_session) + JumpNs(t_session);
}

int64_t SimSource::JumpNs(int64_t t_session_ns) const {
  return options_.clock_jump_s != 0 &&
                 t_session_ns >= SecondsToNanos(options_.clock_jump_at_s)
             ? SecondsToNanos(options_.clock_jump_s)
             : 0;
}

void SimSource::OnConnected(int64_t session_start_server_ns,
                            int64_t steady_now_ns) {
  session_start_ns_ = session_start_server_ns;
  const int64_t now_session = steady_now_ns - session_start_ns_;
  if (end_session_ns_ < 0)
    end_session_ns_ = now_session + SecondsToNanos(options_.seconds);
  if (now_session < simulated_until_ns_) {
    // Another server (its session began later): start the sensor again.
    sim_ = std::make_unique<SensorSimulator>(sensor_, scenario_.params,
                                             scenario_.seed);
    simulated_until_ns_ = 0;
    end_session_ns_ = now_session + SecondsToNanos(options_.seconds);
  }
  // Frames captured while disconnected are not sent.
  std::vector<SimulatedBodyFrame> skipped;
  if (now_session > simulated_until_ns_) {
    sim_->RunUntil(scene_, now_session, &skipped);
    simulated_until_ns_ = now_session;
  }
  frames_.clear();
}

void SimSource::Fill() {
  // Simulate a second ahead at a time.
  if (frames_.empty() && simulated_until_ns_ < end_session_ns_) {
    const int64_t until =
        std::min(end_session_ns_, simulated_until_ns_ + kNanosPerSecond);
    std::vector<SimulatedBodyFrame> more;
    sim_->RunUntil(scene_, until, &more);
    simulated_until_ns_ = until;
    for (auto& f : more) frames_.push_back(std::move(f));
  }
}

std::optional<int64_t> SimSource::NextDue() {
  Fill();
  std::optional<int64_t> due;
  if (!frames_.empty()) due = session_start_ns_ + frames_.front().t_true_ns;
  if (calibrating_) {
    const int64_t wand_due = session_start_ns_ + next_wand_ns_;
    due = due ? std::min(*due, wand_due) : wand_due;
  }
  if (!due && simulated_until_ns_ < end_session_ns_)
    due = session_start_ns_ + simulated_until_ns_;
  return due;
}

void SimSource::TakeDue(int64_t steady_now_ns,
                        std::vector<wire::Envelope>* out) {
  const int64_t now_session = steady_now_ns - session_start_ns_;
  Fill();
  while (!frames_.empty() && frames_.front().t_true_ns <= now_session) {
    if (frames_.size() == 1) Fill();
    wire::Envelope m;
    ToWire(frames_.front().frame, m.mutable_body_frame());
    // The truth at the capture instant, for scoring the live session.
    const int64_t t_true_ns = frames_.front().t_true_ns;
    m.mutable_body_frame()->set_t_client_ns(m.body_frame().t_client_ns() +
                                            JumpNs(t_true_ns));
    wire::GroundTruthFrame* truth =
        m.mutable_body_frame()->mutable_simulated_truth();
    truth->set_t_true_ns(t_true_ns);
    const double t_s = NanosToSeconds(t_true_ns);
    for (size_t k = 0; k < scene_.person_count(); ++k) {
      if (!scene_.Present(k, t_s)) continue;
      wire::PersonTruth* p = truth->add_people();
      p->set_person_id(static_cast<uint32_t>(k));
      for (const Eigen::Vector3d& q : scene_.PoseInWorld(k, t_s))
        SetVec3(q, p->add_joints());
    }
    out->push_back(std::move(m));
    last_bodies_ = std::move(frames_.front().frame.bodies);
    frames_.pop_front();
  }
  if (calibrating_ && next_wand_ns_ <= now_session) {
    const double t = NanosToSeconds(next_wand_ns_);
    const DepthImage img = renderer_->Render(scene_, t, depth_rng_);
    const DepthMapView view{img.width, img.height, img.depth_mm};
    const int64_t t_client_ns =
        sim_->clock().ToClient(next_wand_ns_) + JumpNs(next_wand_ns_);
    if (send_depth_) {
      wire::Envelope m;
      wire::DepthFrame* d = m.mutable_depth_frame();
      d->set_sensor_id(sensor_.id);
      d->set_t_client_ns(t_client_ns);
      d->set_sequence(++wand_sequence_);
      d->set_width(static_cast<uint32_t>(img.width));
      d->set_height(static_cast<uint32_t>(img.height));
      d->set_depth_mm(DepthToWireBytes(img.depth_mm));
      out->push_back(std::move(m));
    } else if (!scene_.WandPresent(t)) {
      detector_->AddBackground(view);
      // The floor, once per calibration, from a frame without the wand:
      // the server levels the world by it if the floor marks are missed.
      if (!floor_sent_) {
        if (auto floor = FitFloorPlane(view, sensor_.camera); floor.ok()) {
          wire::Envelope m;
          wire::WandObservation* w = m.mutable_wand_observation();
          w->set_sensor_id(sensor_.id);
          w->set_t_client_ns(t_client_ns);
          w->set_sequence(++wand_sequence_);
          w->set_found(false);
          ToWire(*floor, w->mutable_floor());
          out->push_back(std::move(m));
          floor_sent_ = true;
        }
      }
    } else {
      // Where this sensor's body tracker last saw people: not the wand.
      detector_->SetPeople(last_bodies_);
      const WandDetection d = detector_->Detect(view);
      wire::Envelope m;
      wire::WandObservation* w = m.mutable_wand_observation();
      w->set_sensor_id(sensor_.id);
      w->set_t_client_ns(t_client_ns);
      w->set_sequence(++wand_sequence_);
      ToWire(d, w);
      out->push_back(std::move(m));
    }
    const int64_t period_ns = SecondsToNanos(1.0 / calibration_rate_hz_);
    next_wand_ns_ += period_ns;
    // Behind (rendering is slow): the instants already past are skipped,
    // not queued up, and the next ones are the same instants as every
    // other sensor's (their views of the wand are matched in time).
    if (next_wand_ns_ < now_session)
      next_wand_ns_ +=
          (now_session - next_wand_ns_ + period_ns - 1) / period_ns * period_ns;
    const std::optional<WandSpec>& wand = scene_.wand();
    if (wand && NanosToSeconds(next_wand_ns_) >= wand->leave_s)
      calibrating_ = false;
  }
}

void SimSource::OnCommand(const wire::Command& c, int64_t steady_now_ns) {
  if (c.kind() == wire::Command::START_CALIBRATION) {
    const double t0 = NanosToSeconds(c.t_session_ns());
    const double duration = c.duration_s() > 0 ? c.duration_s() : 20;
    const double background_s = c.background_s() > 0 ? c.background_s() : 1.0;
    // The simulated user: wand out of view for a second (the background),
    // the floor marks (unless told not to), then waving it through the
    // volume.
    WandSpec wand;
    wand.waved = true;
    wand.tip_centre = {0, 1.1, 0};
    wand.enter_s = t0 + background_s;
    if (options_.floor_marks == SimSourceOptions::FloorMarking::kAtStart)
      wand.AddFloorMarks(t0 + background_s + 0.5);
    wand.leave_s = t0 + duration;
    scene_.SetWand(wand);
    if (!renderer_) {
      renderer_ = std::make_unique<DepthRenderer>(
          sensor_, RoomSpec::WithClutter(), scenario_.params.depth);
    }
    detector_ = std::make_unique<WandDetector>(sensor_.camera, WandGeometry());
    floor_sent_ = false;
    send_depth_ = c.wand_input() == wire::DEPTH_FRAMES;
    calibration_rate_hz_ =
        send_depth_ && c.depth_rate_hz() > 0
            ? std::min(c.depth_rate_hz(), scenario_.params.timing.frame_rate_hz)
            : options_.wand_rate_hz;
    if (c.wand_input() == wire::NO_WAND_INPUT) {
      spdlog::warn("sensor {}: the server wants no wand input from it",
                   sensor_.id);
      return;
    }
    calibrating_ = true;
    next_wand_ns_ =
        std::max(c.t_session_ns(), steady_now_ns - session_start_ns_);
    spdlog::info("sensor {}: calibrating for {:.0f} s ({})", sensor_.id,
                 duration,
                 send_depth_ ? fmt::format("sending depth frames at {:g} Hz",
                                           calibration_rate_hz_)
                             : "finding the wand");
  } else if (c.kind() == wire::Command::STOP_CALIBRATION) {
    calibrating_ = false;
  } else if (c.kind() == wire::Command::FLOOR_MARKS && scene_.wand() &&
             options_.floor_marks != SimSourceOptions::FloorMarking::kNever) {
    // The user does as asked: the three marks again, 2 s on each, from
    // the time the server gave every client.
    WandSpec wand = *scene_.wand();
    const double start_s = NanosToSeconds(c.marks_from_session_ns());
    wand.AddFloorMarks(start_s, 2.0);
    wand.leave_s = std::max(wand.leave_s, start_s + 3 * 2.5);
    scene_.SetWand(wand);
    spdlog::info("sensor {}: the floor marks again from {:.1f} s", sensor_.id,
                 start_s);
  }
}

bool SimSource::Done() const {
  return end_session_ns_ >= 0 && frames_.empty() && !calibrating_ &&
         simulated_until_ns_ >= end_session_ns_;
}

// ---- FileSource ----

StatusOr<std::unique_ptr<FileSource>> FileSource::FromRecording(
    const std::filesystem::path& path, uint32_t sensor_id, double speed) {
  if (!(speed > 0 && speed <= 1000))
    return InvalidArgumentError("--speed must be in (0, 1000]");
  TRIMO_ASSIGN_OR_RETURN(const RecordingContents rec, ReadRecording(path));
  auto s = std::unique_ptr<FileSource>(new FileSource());
  s->sensor_id_ = sensor_id;
  s->speed_ = speed;
  s->name_ = fmt::format("replay-{}-{}", path.filename().string(), sensor_id);
  std::set<uint32_t> seen;
  for (const wire::RecordEntry& e : rec.entries) {
    if (!e.has_message()) continue;
    const wire::Envelope& m = e.message();
    if (m.has_handshake() && m.handshake().sensor_id() == sensor_id) {
      s->description_ = m.handshake().sensor();
      s->description_.clear_simulated_truth();
    }
    if (!m.has_body_frame()) continue;
    seen.insert(m.body_frame().sensor_id());
    if (m.body_frame().sensor_id() != sensor_id) continue;
    auto f = FromWire(m.body_frame());
    if (!f.ok()) continue;
    s->frames_.push_back(std::move(*f));
  }
  if (s->frames_.empty()) {
    std::string ids;
    for (uint32_t id : seen)
      ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    return NotFoundError(
        fmt::format("{} has no body frames of sensor {} (it has sensors: {})",
                    path.string(), sensor_id, ids.empty() ? "none" : ids));
  }
  return s;
}

StatusOr<std::unique_ptr<FileSource>> FileSource::FromNtu(
    const std::filesystem::path& path, uint32_t sensor_id, double speed) {
  if (!(speed > 0 && speed <= 1000))
    return InvalidArgumentError("--speed must be in (0, 1000]");
  TRIMO_ASSIGN_OR_RETURN(NtuRecording ntu,
                         ReadNtuSkeleton(path, SensorId{sensor_id}));
  auto s = std::unique_ptr<FileSource>(new FileSource());
  s->sensor_id_ = sensor_id;
  s->speed_ = speed;
  s->name_ = fmt::format("ntu-{}", path.filename().string());
  s->description_.set_model("kinect_v2");
  s->description_.set_frame_rate_hz(30);
  for (BodyFrame& f : ntu.frames) {
    f.sensor_id = SensorId{sensor_id};
    s->frames_.push_back(std::move(f));
  }
  if (s->frames_.empty())
    return InvalidArgumentError(path.string() + " has no frames");
  return s;
}

void FileSource::Describe(wire::Handshake* hello) const {
  hello->set_client_name(name_);
  *hello->mutable_sensor() = description_;
}

void FileSource::OnConnected(int64_t, int64_t steady_now_ns) {
  // Resume where the stream was, now.
  base_steady_ns_ = steady_now_ns;
  base_index_ = next_;
}

std::optional<int64_t> FileSource::NextDue() {
  if (next_ >= frames_.size()) return std::nullopt;
  const double dt = NanosToSeconds(frames_[next_].t_client_ns -
                                   frames_[base_index_].t_client_ns) /
                    speed_;
  return base_steady_ns_ + SecondsToNanos(std::max(0.0, dt));
}

void FileSource::TakeDue(int64_t steady_now_ns,
                         std::vector<wire::Envelope>* out) {
  while (next_ < frames_.size()) {
    const auto due = NextDue();
    if (!due || *due > steady_now_ns) break;
    BodyFrame f = frames_[next_++];
    f.t_client_ns = *due;  // this client's clock: when it is sent
    wire::Envelope m;
    ToWire(f, m.mutable_body_frame());
    out->push_back(std::move(m));
  }
}

// ---- StdinSource ----

StdinSource::StdinSource(uint32_t sensor_id)
    : sensor_id_(sensor_id), shared_(std::make_shared<Shared>()) {
  auto shared = shared_;
  std::thread([shared, sensor_id]() {
    std::string line;
    uint64_t number = 0;
    while (std::getline(std::cin, line)) {
      ++number;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      auto frame = ParseLine(line, sensor_id);
      if (!frame.ok()) {
        spdlog::error("stdin line {}: {} (line skipped)", number,
                      frame.status().message());
        continue;
      }
      // Woken under the lock: once SetWake(nullptr) has returned, the
      // client that set it is never called again.
      std::lock_guard<std::mutex> lock(shared->mutex);
      shared->queue.push_back(std::move(*frame));
      if (shared->wake) shared->wake();
    }
    std::lock_guard<std::mutex> lock(shared->mutex);
    shared->eof = true;
    if (shared->wake) shared->wake();
  }).detach();
}

void StdinSource::Describe(wire::Handshake* hello) const {
  hello->set_client_name(fmt::format("stdin-{}", sensor_id_));
  hello->mutable_sensor()->set_model("stdin");
}

std::optional<int64_t> StdinSource::NextDue() {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  if (shared_->queue.empty()) return std::nullopt;
  return 0;  // now
}

void StdinSource::TakeDue(int64_t steady_now_ns,
                          std::vector<wire::Envelope>* out) {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  while (!shared_->queue.empty()) {
    BodyFrame f = std::move(shared_->queue.front());
    shared_->queue.pop_front();
    if (f.t_client_ns == 0) f.t_client_ns = steady_now_ns;
    wire::Envelope m;
    ToWire(f, m.mutable_body_frame());
    out->push_back(std::move(m));
  }
}

void StdinSource::SetWake(const std::function<void()>& wake) {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  shared_->wake = wake;
}

bool StdinSource::Done() const {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return shared_->eof && shared_->queue.empty();
}

StatusOr<BodyFrame> StdinSource::ParseLine(const std::string& line,
                                           uint32_t sensor_id) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    return InvalidArgumentError(std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) return InvalidArgumentError("not a JSON object");
  BodyFrame f;
  f.sensor_id = SensorId{sensor_id};
  if (j.contains("t_s")) {
    if (!j["t_s"].is_number())
      return InvalidArgumentError("\"t_s\" must be a number (seconds)");
    f.t_client_ns = SecondsToNanos(j["t_s"].get<double>());
  }
  if (j.contains("sequence") && j["sequence"].is_number_unsigned())
    f.sequence = j["sequence"].get<uint64_t>();
  if (!j.contains("bodies") || !j["bodies"].is_array())
    return InvalidArgumentError("\"bodies\" must be an array");
  for (size_t b = 0; b < j["bodies"].size(); ++b) {
    const nlohmann::json& jb = j["bodies"][b];
    Body body;
    if (!jb.is_object() || !jb.contains("joints") || !jb["joints"].is_array())
      return InvalidArgumentError(
          fmt::format("bodies[{}] needs a \"joints\" array", b));
    body.tracking_id = jb.value("tracking_id", static_cast<uint64_t>(b + 1));
    const nlohmann::json& joints = jb["joints"];
    if (joints.size() != kJointCount)
      return InvalidArgumentError(fmt::format(
          "bodies[{}] has {} joints, not {}", b, joints.size(), kJointCount));
    for (int k = 0; k < kJointCount; ++k) {
      const nlohmann::json& q = joints[static_cast<size_t>(k)];
      if (!q.is_array() || q.size() != 4 || !q[0].is_number() ||
          !q[1].is_number() || !q[2].is_number() || !q[3].is_number_integer())
        return InvalidArgumentError(fmt::format(
            "bodies[{}].joints[{}] ({}) must be [x, y, z, state] with state 0, "
            "1 or 2",
            b, k, JointName(JointAt(k))));
      const int state = q[3].get<int>();
      if (state < 0 || state > 2)
        return InvalidArgumentError(
            fmt::format("bodies[{}].joints[{}] ({}): state {} is not 0, 1 or 2",
                        b, k, JointName(JointAt(k)), state));
      JointObservation& o = body.joints[static_cast<size_t>(k)];
      o.position_in_sensor = {q[0].get<double>(), q[1].get<double>(),
                              q[2].get<double>()};
      o.state = static_cast<TrackingState>(state);
    }
    f.bodies.push_back(body);
  }
  TRIMO_RETURN_IF_ERROR(ValidateBodyFrame(f));
  return f;
}

// ---- PipeSource ----

namespace {

constexpr int64_t kMaxStampOffsetNs = int64_t{5} * kNanosPerSecond;

// This client's sensor id and a capture time on its clock for one message
// off the pipe; ok, or why the message is rejected.
Status AdmitPipeMessage(wire::Envelope& m, uint32_t sensor_id, int64_t now_ns,
                        bool* restamped) {
  auto stamp = [&](int64_t t) {
    if (t == 0) return now_ns;
    if (t > now_ns + kMaxStampOffsetNs || t < now_ns - kMaxStampOffsetNs) {
      *restamped = true;
      return now_ns;
    }
    return t;
  };
  switch (m.kind_case()) {
    case wire::Envelope::kBodyFrame: {
      wire::BodyFrame* f = m.mutable_body_frame();
      f->set_sensor_id(sensor_id);
      f->set_t_client_ns(stamp(f->t_client_ns()));
      return FromWire(*f).status();
    }
    case wire::Envelope::kDepthFrame: {
      wire::DepthFrame* f = m.mutable_depth_frame();
      f->set_sensor_id(sensor_id);
      f->set_t_client_ns(stamp(f->t_client_ns()));
      return ValidateDepthFrame(*f);
    }
    case wire::Envelope::kWandObservation: {
      wire::WandObservation* w = m.mutable_wand_observation();
      w->set_sensor_id(sensor_id);
      w->set_t_client_ns(stamp(w->t_client_ns()));
      if (w->found() && !ToEigen(w->tip_in_sensor()).allFinite())
        return InvalidArgumentError("a wand observation's tip is not finite");
      return Status::Ok();
    }
    case wire::Envelope::kHandshake:
      return InvalidArgumentError(
          "a second handshake (the first one describes the sensor for the "
          "whole session)");
    default:
      return InvalidArgumentError(fmt::format(
          "a {} message; the pipe carries body_frame, depth_frame and "
          "wand_observation messages after the handshake",
          MessageKindName(m)));
  }
}

}  // namespace

StatusOr<std::unique_ptr<PipeSource>> PipeSource::Create(int fd,
                                                         uint32_t sensor_id) {
  auto decoder = std::make_shared<FrameDecoder>();
  std::vector<uint8_t> buffer(size_t{64} * 1024);
  wire::Envelope first;
  while (true) {
    auto got = decoder->Next(&first);
    if (!got.ok())
      return InvalidArgumentError("the pipe's first message: " +
                                  got.status().message());
    if (*got) break;
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n == 0)
      return InvalidArgumentError(
          "the pipe ended before its first message (a Handshake describing "
          "the sensor; docs/bridges.md)");
    if (n < 0) {
      if (errno == EINTR) continue;
      return UnavailableError(std::string("reading the pipe: ") +
                              std::strerror(errno));
    }
    decoder->Feed(
        std::span<const uint8_t>(buffer.data(), static_cast<size_t>(n)));
  }
  if (!first.has_handshake())
    return InvalidArgumentError(fmt::format(
        "the pipe's first message is a {}, not a handshake (the sensor's "
        "description comes first; docs/bridges.md)",
        MessageKindName(first)));
  auto source = std::unique_ptr<PipeSource>(
      new PipeSource(sensor_id, std::move(*first.mutable_handshake())));
  auto shared = source->shared_;
  std::thread([fd, decoder, shared, sensor_id]() {
    std::vector<uint8_t> chunk(size_t{256} * 1024);
    bool said_restamped = false;
    Status ended = Status::Ok();
    while (true) {
      wire::Envelope m;
      auto got = decoder->Next(&m);
      if (!got.ok()) {
        ended = InvalidArgumentError(
            "the pipe's framing is broken, nothing more is read: " +
            got.status().message());
        break;
      }
      if (!*got) {
        const ssize_t n = ::read(fd, chunk.data(), chunk.size());
        if (n == 0) break;
        if (n < 0) {
          if (errno == EINTR) continue;
          ended = UnavailableError(std::string("reading the pipe: ") +
                                   std::strerror(errno));
          break;
        }
        decoder->Feed(
            std::span<const uint8_t>(chunk.data(), static_cast<size_t>(n)));
        continue;
      }
      const uint64_t number = decoder->messages_decoded();
      bool restamped = false;
      const Status ok =
          AdmitPipeMessage(m, sensor_id, SteadyNowNanos(), &restamped);
      if (restamped && !said_restamped) {
        spdlog::warn(
            "pipe message {}: its time stamp is more than 5 s from this "
            "machine's CLOCK_MONOTONIC; it and every other such message is "
            "stamped on arrival instead (docs/bridges.md)",
            number);
        said_restamped = true;
      }
      std::lock_guard<std::mutex> lock(shared->mutex);
      ++shared->read;
      if (!ok.ok()) {
        ++shared->rejected;
        if (WorthLogging(shared->rejected, 100))
          spdlog::error("pipe message {}: {} (skipped; {} so far)", number,
                        ok.message(), shared->rejected);
        continue;
      }
      // Waiting for a connection: the oldest frames make room.
      const bool body = m.has_body_frame(), depth = m.has_depth_frame();
      size_t& queued = body ? shared->body_frames : shared->depth_frames;
      const size_t cap = body ? kMaxQueuedBodyFrames : kMaxQueuedDepthFrames;
      if ((body || depth) && queued >= cap) {
        for (auto it = shared->queue.begin(); it != shared->queue.end(); ++it) {
          if (it->kind_case() != m.kind_case()) continue;
          shared->queue.erase(it);
          --queued;
          ++shared->unwanted;
          break;
        }
      }
      if (body || depth) ++queued;
      shared->queue.push_back(std::move(m));
      if (shared->wake) shared->wake();
    }
    if (!ended.ok()) spdlog::error("{}", ended.message());
    std::lock_guard<std::mutex> lock(shared->mutex);
    shared->eof = true;
    shared->error = ended;
    if (shared->wake) shared->wake();
  }).detach();
  return source;
}

PipeSource::PipeSource(uint32_t sensor_id, wire::Handshake hello)
    : sensor_id_(sensor_id),
      hello_(std::move(hello)),
      shared_(std::make_shared<Shared>()) {}

void PipeSource::Describe(wire::Handshake* hello) const {
  hello->set_client_name(hello_.client_name().empty()
                             ? fmt::format("pipe-{}", sensor_id_)
                             : hello_.client_name());
  *hello->mutable_sensor() = hello_.sensor();
  hello->set_detects_wand(hello_.detects_wand());
  hello->set_sends_depth(hello_.sends_depth());
}

std::optional<int64_t> PipeSource::NextDue() {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  if (shared_->queue.empty()) return std::nullopt;
  return 0;  // now
}

void PipeSource::TakeDue(int64_t, std::vector<wire::Envelope>* out) {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  while (!shared_->queue.empty()) {
    wire::Envelope m = std::move(shared_->queue.front());
    shared_->queue.pop_front();
    if (m.has_body_frame()) --shared_->body_frames;
    if (m.has_depth_frame()) {
      --shared_->depth_frames;
      const int64_t t = m.depth_frame().t_client_ns();
      const bool wanted = calibrating_ && wand_input_ == wire::DEPTH_FRAMES &&
                          depth_rate_hz_ > 0;
      if (wanted && depth_grid_origin_ns_ == 0) {
        // No instants given: this client's own, from its first frame.
        depth_grid_origin_ns_ = next_depth_slot_ns_ = t;
      }
      if (!wanted || t < next_depth_slot_ns_ - depth_tolerance_ns_) {
        ++shared_->unwanted;
        continue;
      }
      const double period_ns = 1e9 / depth_rate_hz_;
      const double slot = std::floor(
          static_cast<double>(t - depth_grid_origin_ns_ + depth_tolerance_ns_) /
          period_ns);
      next_depth_slot_ns_ =
          depth_grid_origin_ns_ + static_cast<int64_t>((slot + 1) * period_ns);
    }
    if (m.has_wand_observation() && !calibrating_) {
      ++shared_->unwanted;
      continue;
    }
    out->push_back(std::move(m));
  }
}

void PipeSource::OnCommand(const wire::Command& c, int64_t) {
  if (c.kind() == wire::Command::START_CALIBRATION) {
    calibrating_ = true;
    wand_input_ = c.wand_input();
    depth_rate_hz_ = c.depth_rate_hz();
    depth_grid_origin_ns_ = next_depth_slot_ns_ = c.depth_grid_client_ns();
    const double frame_rate_hz = hello_.sensor().frame_rate_hz() > 0
                                     ? hello_.sensor().frame_rate_hz()
                                     : 30.0;
    depth_tolerance_ns_ = static_cast<int64_t>(0.5e9 / frame_rate_hz);
    spdlog::info("sensor {}: calibrating ({})", sensor_id_,
                 wand_input_ == wire::DEPTH_FRAMES
                     ? fmt::format("the bridge's depth frames at {:g} a second",
                                   depth_rate_hz_)
                     : std::string("the bridge's wand observations"));
  } else if (c.kind() == wire::Command::STOP_CALIBRATION) {
    calibrating_ = false;
  }
}

bool PipeSource::Done() const {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return shared_->eof && shared_->queue.empty();
}

void PipeSource::SetWake(const std::function<void()>& wake) {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  shared_->wake = wake;
}

Status PipeSource::error() const {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return shared_->error;
}

uint64_t PipeSource::messages_read() const {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return shared_->read;
}

uint64_t PipeSource::messages_rejected() const {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return shared_->rejected;
}

uint64_t PipeSource::messages_unwanted() const {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return shared_->unwanted;
}

}  // namespace trimo
