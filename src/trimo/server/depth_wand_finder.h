#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "trimo/calib/floor_plane.h"
#include "trimo/calib/wand_detect.h"
#include "trimo/geometry/camera.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/util/status.h"

namespace trimo {

// One depth frame a client sent while the server calibrates, as the io
// thread hands it over.
struct DepthWandJob {
  uint32_t sensor_id = 0;
  PinholeCamera camera;     // from the client's handshake
  int64_t t_server_ns = 0;  // capture instant, server_steady clock
  int64_t t_client_ns = 0;  // as the client stamped it
  uint64_t sequence = 0;
  int width = 0;
  int height = 0;
  std::string depth_mm;      // little-endian uint16, width * height
  std::vector<Body> people;  // the same sensor's newest body frame
};

// What the finder made of one job, handed to the result handler.
struct DepthWandResult {
  uint32_t sensor_id = 0;
  uint64_t calibration = 0;  // DepthWandFinder::Begin's count
  int64_t t_server_ns = 0;
  int64_t t_client_ns = 0;
  uint64_t sequence = 0;
  bool background = false;  // taken into the background model
  // The floor the first background frame of the sensor that shows one
  // shows (once per calibration and sensor).
  std::optional<FloorPlane> floor;
  WandDetection detection;  // when not background
  std::string unusable;     // why the frame could not be used, if so
};

// Finds the calibration wand in the depth frames of clients that cannot
// find it themselves (a bridge from a vendor's SDK sends depth frames),
// with trimo's detector (calib/wand_detect.h, one per sensor, as a client
// runs it), on a thread of its own: the io thread only queues frames, so
// no body frame waits for a detection. The frames captured in the first
// seconds after a calibration begins (the wand kept out of view, as
// docs/calibration.md asks) are each sensor's background; those after are
// searched. A sensor whose frames come faster than they are searched
// keeps only its newest `max_queued_per_sensor`: the older ones are
// dropped and counted, never queued without bound. The thread runs at a
// lower priority (nice 10) than the server's io thread.
//
// Submit, Begin and Stats are thread-safe; the handler runs on the
// finder's thread.
class DepthWandFinder {
 public:
  struct Options {
    int max_queued_per_sensor = 4;
    WandGeometry wand;
    WandDetector::Options detector;

    // OK, or an error naming the first option out of its range.
    Status Check() const;
  };
  struct Stats {
    uint64_t searched = 0;  // frames the wand was looked for in
    uint64_t found = 0;
    uint64_t background = 0;  // frames taken as background
    uint64_t dropped = 0;     // frames dropped behind newer ones
    uint64_t mismatched = 0;  // frames whose size is not the camera's
    double cpu_s = 0;         // the thread's CPU time on frames
  };
  using ResultHandler = std::function<void(const DepthWandResult&)>;

  DepthWandFinder(const Options& options, ResultHandler on_result);
  ~DepthWandFinder();  // waits for the frame in hand, drops the rest
  DepthWandFinder(const DepthWandFinder&) = delete;
  DepthWandFinder& operator=(const DepthWandFinder&) = delete;

  // A new calibration: every sensor's detector starts again, queued frames
  // of the last one are dropped, and frames captured before
  // `background_until_ns` (server time) are background. Returns its count
  // (the results' `calibration`).
  uint64_t Begin(int64_t background_until_ns);
  // No calibration: frames are no longer taken.
  void End();
  // Queues a frame (of the calibration begun last); false if none runs.
  bool Submit(DepthWandJob job);
  Stats stats() const;

 private:
  struct Sensor {
    std::unique_ptr<WandDetector> detector;
    PinholeCamera camera;
    bool floor_found = false;
  };
  void Run();
  DepthWandResult Process(const DepthWandJob& job, Sensor& sensor,
                          uint64_t calibration, int64_t background_until_ns);

  const Options options_;
  const ResultHandler on_result_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<DepthWandJob> queue_;
  std::map<uint32_t, int> queued_;  // per sensor
  uint64_t calibration_ = 0;
  bool active_ = false;
  bool stopping_ = false;
  int64_t background_until_ns_ = 0;
  Stats stats_;
  // The thread's own, reset when a calibration begins.
  std::map<uint32_t, Sensor> sensors_;
  uint64_t sensors_calibration_ = 0;
  std::thread thread_;
};

}  // namespace trimo
