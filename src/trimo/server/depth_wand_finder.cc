#include "trimo/server/depth_wand_finder.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include "trimo/protocol/convert.h"
#include "trimo/util/option_check.h"
#include "trimo/util/time.h"

namespace trimo {

Status DepthWandFinder::Options::Check() const {
  TRIMO_RETURN_IF_ERROR(CheckOptions({
      {"max_queued_per_sensor", static_cast<double>(max_queued_per_sensor),
       OptionRange::AtLeast(1)},
      {"wand.tip_radius_m", wand.tip_radius_m, OptionRange::Positive()},
  }));
  return detector.Check();
}

DepthWandFinder::DepthWandFinder(const Options& options,
                                 ResultHandler on_result)
    : options_(options), on_result_(std::move(on_result)) {
  thread_ = std::thread([this]() { Run(); });
}

DepthWandFinder::~DepthWandFinder() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  thread_.join();
}

uint64_t DepthWandFinder::Begin(int64_t background_until_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++calibration_;
  active_ = true;
  background_until_ns_ = background_until_ns;
  stats_.dropped += queue_.size();
  queue_.clear();
  queued_.clear();
  return calibration_;
}

void DepthWandFinder::End() {
  std::lock_guard<std::mutex> lock(mutex_);
  active_ = false;
  stats_.dropped += queue_.size();
  queue_.clear();
  queued_.clear();
}

bool DepthWandFinder::Submit(DepthWandJob job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!active_ || stopping_) return false;
    int& queued = queued_[job.sensor_id];
    if (queued >= options_.max_queued_per_sensor) {
      // The oldest of this sensor's frames makes room: the wand has moved
      // on since, and the newest frames say where it is now.
      for (auto it = queue_.begin(); it != queue_.end(); ++it) {
        if (it->sensor_id != job.sensor_id) continue;
        queue_.erase(it);
        --queued;
        ++stats_.dropped;
        break;
      }
    }
    ++queued;
    queue_.push_back(std::move(job));
  }
  wake_.notify_one();
  return true;
}

DepthWandFinder::Stats DepthWandFinder::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void DepthWandFinder::Run() {
  // Below the io thread: on a machine whose cores are all busy, the
  // scheduler runs a body frame's handling before a wand search, never
  // after it. Failing to lower it costs nothing but that preference.
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
  while (true) {
    DepthWandJob job;
    uint64_t calibration = 0;
    int64_t background_until_ns = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this]() { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      --queued_[job.sensor_id];
      calibration = calibration_;
      background_until_ns = background_until_ns_;
    }
    if (sensors_calibration_ != calibration) {
      sensors_.clear();
      sensors_calibration_ = calibration;
    }
    Sensor& sensor = sensors_[job.sensor_id];
    const double cpu_before_s = ThreadCpuSeconds();
    const DepthWandResult result =
        Process(job, sensor, calibration, background_until_ns);
    const double cpu_s = ThreadCpuSeconds() - cpu_before_s;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.cpu_s += cpu_s;
      if (result.background) {
        ++stats_.background;
      } else if (!result.unusable.empty()) {
        ++stats_.mismatched;
      } else {
        ++stats_.searched;
        if (result.detection.found) ++stats_.found;
      }
    }
    on_result_(result);
  }
}

DepthWandResult DepthWandFinder::Process(const DepthWandJob& job,
                                         Sensor& sensor, uint64_t calibration,
                                         int64_t background_until_ns) {
  DepthWandResult r;
  r.sensor_id = job.sensor_id;
  r.calibration = calibration;
  r.t_server_ns = job.t_server_ns;
  r.t_client_ns = job.t_client_ns;
  r.sequence = job.sequence;
  if (job.width != job.camera.width || job.height != job.camera.height) {
    r.unusable = fmt::format(
        "depth frame of {} x {} pixels, but the sensor's handshake says "
        "{} x {}",
        job.width, job.height, job.camera.width, job.camera.height);
    return r;
  }
  if (!sensor.detector) {
    sensor.camera = job.camera;
    sensor.detector = std::make_unique<WandDetector>(job.camera, options_.wand,
                                                     options_.detector);
  }
  const std::vector<uint16_t> depth = DepthFromWireBytes(job.depth_mm);
  const DepthMapView view{job.width, job.height, depth};
  if (job.t_server_ns < background_until_ns) {
    sensor.detector->AddBackground(view);
    r.background = true;
    if (!sensor.floor_found) {
      if (auto floor = FitFloorPlane(view, job.camera); floor.ok()) {
        r.floor = *floor;
        sensor.floor_found = true;
      }
    }
    return r;
  }
  sensor.detector->SetPeople(job.people);
  r.detection = sensor.detector->Detect(view);
  return r;
}

}  // namespace trimo
