#include "trimo/server/calibration_session.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <utility>

#include "trimo/util/time.h"

namespace trimo {
namespace {

// How often the session looks at the server: finer than any progress
// period and any stage's length a user would give.
constexpr auto kTick = std::chrono::milliseconds(100);
// How often, while the waving is extended, the positions so far are
// checked for placing every sensor: a closed-form solve takes a few
// milliseconds (more under load), and 2 s more of waving adds about 30
// positions per sensor at 15 depth frames a second.
constexpr double kPlacementCheckEveryS = 2;
// Asked for the floor marks again, the user begins this long after the
// request (every client has it by then), takes about 7.5 s for the three,
// and is asked again after this long if they are still not found.
constexpr double kMarksLeadS = 1.0;
constexpr double kAskForMarksEveryS = 12;

}  // namespace

Status CalibrationSessionOptions::Check() const {
  if (sensors < 1)
    return InvalidArgumentError(
        fmt::format("calibration needs at least 1 sensor, got {}", sensors));
  if (!(wave_s > 0))
    return InvalidArgumentError(
        fmt::format("waving time {} s is not positive", wave_s));
  if (!(settle_s >= 0) || !(connect_timeout_s >= 0) || !(max_wave_s >= 0))
    return InvalidArgumentError(
        "settling, connection and waving limits must not be negative");
  if (enough_positions < 0)
    return InvalidArgumentError("enough wand positions must not be negative");
  if (!(progress_every_s > 0))
    return InvalidArgumentError("the progress period must be positive");
  return Status::Ok();
}

CalibrationSession::CalibrationSession(boost::asio::io_context& io,
                                       CaptureServer& server,
                                       CalibrationSessionOptions options,
                                       Handler on_event)
    : server_(server),
      options_(options),
      on_event_(std::move(on_event)),
      timer_(io) {}

void CalibrationSession::Start() {
  if (Status s = options_.Check(); !s.ok()) return Finish(s);
  stage_ = Stage::kWaiting;
  stage_start_ns_ = SteadyNowNanos();
  Step();
}

void CalibrationSession::Cancel() { timer_.cancel(); }

void CalibrationSession::Finish(StatusOr<Calibration> result) {
  stage_ = Stage::kDone;
  result_ = std::move(result);
  Event e;
  e.kind = result_->ok() ? Event::Kind::kSolved : Event::Kind::kFailed;
  e.connected = server_.connected_sensors();
  e.result = &*result_;
  on_event_(e);
}

std::string CalibrationSession::WhyExtendedOnce(std::string why) {
  if (why.empty() || why == told_why_extended_) return "";
  told_why_extended_ = why;
  return why;
}

void CalibrationSession::Step() {
  const int64_t now = SteadyNowNanos();
  const double in_stage = NanosToSeconds(now - stage_start_ns_);
  Event e;
  e.connected = server_.connected_sensors();
  switch (stage_) {
    case Stage::kWaiting:
      if (e.connected >= options_.sensors) {
        stage_ = Stage::kSettling;
        stage_start_ns_ = now;
        e.kind = Event::Kind::kSettling;
        on_event_(e);
        return Step();
      }
      if (options_.connect_timeout_s > 0 &&
          in_stage > options_.connect_timeout_s) {
        return Finish(UnavailableError(fmt::format(
            "only {} of {} sensors connected within {:.0f} s", e.connected,
            options_.sensors, options_.connect_timeout_s)));
      }
      if (e.connected != last_connected_) {
        last_connected_ = e.connected;
        e.kind = Event::Kind::kWaiting;
        on_event_(e);
      }
      break;
    case Stage::kSettling:
      if (in_stage >= options_.settle_s) {
        server_.set_fuse(false);
        // The clients plan their waving for the longest it may take.
        server_.StartCalibration(
            std::max(options_.wave_s, options_.max_wave_s));
        stage_ = Stage::kWaving;
        stage_start_ns_ = now;
        last_progress_ns_ = now;
        e.kind = Event::Kind::kStarted;
        on_event_(e);
      }
      break;
    case Stage::kWaving: {
      e.elapsed_s = in_stage;
      e.progress = server_.CalibrationProgress();
      e.fewest_positions =
          e.progress.empty() ? 0 : std::numeric_limits<int>::max();
      for (const auto& [id, p] : e.progress)
        e.fewest_positions = std::min(e.fewest_positions, p.wand_positions);
      const bool enough = options_.enough_positions == 0 ||
                          e.fewest_positions >= options_.enough_positions;
      const double limit = std::max(options_.wave_s, options_.max_wave_s);
      bool ready = in_stage >= options_.wave_s && enough;
      if (ready && in_stage < limit) {
        // Enough positions per sensor, but they may not be shared enough
        // between sensors, and the floor marks may be missing: only a
        // solve tells, and waving on (and asking for the marks) can help.
        if (last_placement_check_ns_ == 0 ||
            NanosToSeconds(now - last_placement_check_ns_) >=
                kPlacementCheckEveryS) {
          last_placement_check_ns_ = now;
          const Status placed = options_.ask_for_floor_marks
                                    ? server_.CheckCalibrationFloorMarks()
                                    : server_.CheckCalibrationPlacement();
          if (placed.code() == StatusCode::kNotFound &&
              (last_marks_asked_ns_ == 0 ||
               NanosToSeconds(now - last_marks_asked_ns_) >=
                   kAskForMarksEveryS)) {
            last_marks_asked_ns_ = now;
            server_.AskForFloorMarks(kMarksLeadS);
          }
          placement_problem_ =
              placed.code() == StatusCode::kFailedPrecondition ||
                      placed.code() == StatusCode::kNotFound
                  ? placed.message()
                  : "";
          if (!placement_problem_.empty()) {
            last_progress_ns_ = now;
            e.kind = Event::Kind::kExtended;
            e.why_extended = WhyExtendedOnce(placement_problem_);
            on_event_(e);
          }
        }
        ready = placement_problem_.empty();
      }
      if (ready || in_stage >= limit) {
        e.kind = Event::Kind::kSolving;
        on_event_(e);
        simulated_poses_ = server_.SimulatedPoses();
        StatusOr<Calibration> result = server_.FinishCalibration();
        if (result.ok() && options_.fuse_after) server_.set_fuse(true);
        return Finish(std::move(result));
      }
      if (NanosToSeconds(now - last_progress_ns_) >=
          options_.progress_every_s) {
        last_progress_ns_ = now;
        e.kind = in_stage >= options_.wave_s ? Event::Kind::kExtended
                                             : Event::Kind::kProgress;
        if (e.kind == Event::Kind::kExtended)
          e.why_extended = WhyExtendedOnce(
              !enough ? fmt::format("a sensor has fewer than {} wand positions",
                                    options_.enough_positions)
                      : placement_problem_);
        on_event_(e);
      }
      break;
    }
    case Stage::kDone:
      return;
  }
  timer_.expires_after(kTick);
  timer_.async_wait([this](boost::system::error_code ec) {
    if (!ec) Step();
  });
}

}  // namespace trimo
