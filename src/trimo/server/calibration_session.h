#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "trimo/server/capture_server.h"

namespace trimo {

struct CalibrationSessionOptions {
  int sensors = 1;      // connected sensors to wait for
  double settle_s = 0;  // then this long, for their clocks to converge
  double wave_s = 25;   // the planned waving
  // Waving goes on while a sensor has fewer wand positions than
  // `enough_positions`, or while the positions so far do not place every
  // sensor (too few shared with the others, or too few of those agreeing
  // on one pose: CheckCalibrationPlacement), up to `max_wave_s` (0: no
  // such checks; the waving ends at wave_s).
  int enough_positions = 0;
  double max_wave_s = 0;
  double connect_timeout_s = 0;  // 0: wait for the sensors for ever
  double progress_every_s = 1;   // how often a Progress event comes
  // Past wave_s, waving also goes on (up to max_wave_s) while the floor
  // marks are not found, and the clients' users are asked to set the wand
  // on them again (a FLOOR_MARKS command, every 12 s while they are
  // missing).
  bool ask_for_floor_marks = true;
  bool fuse_after = true;  // fusion on once calibrated

  // An error naming the first option out of its range.
  Status Check() const;
};

// A live wand calibration over the network, the one `trimo calibrate`,
// `trimo server --calibrate-seconds` and `trimo demo` run: it waits for
// the sensors, lets their clocks settle, has the clients look for the wand
// (fusion off meanwhile), follows how many wand positions each sensor has
// found and how much of its view they cover, keeps going while a sensor
// has too few (up to a limit), then solves, writes the calibration and
// gives fusion the poses. What it does is told as events; the commands
// print them their own way.
//
// Runs on the io_context's thread, as the server.
class CalibrationSession {
 public:
  struct Event {
    enum class Kind {
      kWaiting,   // fewer sensors than asked for are connected
      kSettling,  // all connected; clocks converging
      kStarted,   // the clients look for the wand
      kProgress,  // every progress_every_s while waving
      kExtended,  // past wave_s, a sensor has too few positions
      kSolving,   // the waving is over; the poses are being solved
      kSolved,
      kFailed,
    };
    Kind kind = Kind::kWaiting;
    int connected = 0;
    double elapsed_s = 0;  // since the waving started
    std::map<uint32_t, CaptureServer::SensorProgress> progress;
    int fewest_positions = 0;
    // kExtended: why the waving goes on, in the first such event only
    // (the progress tells how it goes on; a failure, what was missing).
    std::string why_extended;
    // kSolved: the calibration; kFailed: why (sensors missing, the solve).
    const StatusOr<Calibration>* result = nullptr;
  };
  using Handler = std::function<void(const Event&)>;

  CalibrationSession(boost::asio::io_context& io, CaptureServer& server,
                     CalibrationSessionOptions options, Handler on_event);
  void Start();
  void Cancel();
  bool done() const { return result_.has_value(); }
  const std::optional<StatusOr<Calibration>>& result() const { return result_; }
  // Simulated sensors' true poses when the solve began (for the error).
  const std::map<uint32_t, Rigid3>& simulated_poses() const {
    return simulated_poses_;
  }

 private:
  enum class Stage { kWaiting, kSettling, kWaving, kDone };
  void Step();
  void Finish(StatusOr<Calibration> result);
  // `why` when it differs from the last one told, else "".
  std::string WhyExtendedOnce(std::string why);

  CaptureServer& server_;
  CalibrationSessionOptions options_;
  Handler on_event_;
  boost::asio::steady_timer timer_;
  Stage stage_ = Stage::kWaiting;
  int64_t stage_start_ns_ = 0;
  int64_t last_progress_ns_ = 0;
  int last_connected_ = -1;
  // The last placement check while extending, and what it found missing.
  int64_t last_placement_check_ns_ = 0;
  std::string placement_problem_;
  std::string told_why_extended_;
  int64_t last_marks_asked_ns_ = 0;
  std::optional<StatusOr<Calibration>> result_;
  std::map<uint32_t, Rigid3> simulated_poses_;
};

}  // namespace trimo
