#include "trimo/server/offline_calibration.h"

#include <optional>
#include <utility>
#include <vector>

#include "trimo/calib/floor_plane.h"
#include "trimo/formats/recording_clocks.h"
#include "trimo/protocol/convert.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

struct RecordedSensor {
  PinholeCamera camera;
  std::optional<Rigid3> truth;
};

// What a recording holds for one method: recorded wand observations, or
// body landmarks, in the recording's time by its clocks; for the wand also
// what levels the world without floor marks (the floors the sensors' depth
// showed, and the people's landmarks meanwhile).
struct RecordedSamples {
  std::vector<PointSample> samples;
  std::map<uint32_t, RecordedSensor> sensors;
  std::map<uint32_t, FloorPlane> floor_planes;
  std::vector<PointSample> person_landmarks;
};

StatusOr<RecordedSamples> SamplesOf(const RecordingContents& rec,
                                    const std::string& path,
                                    CalibrationMethod method) {
  std::map<uint32_t, RecordedSensor> sensors;
  RecordingClocks clocks;
  for (const wire::RecordEntry& e : rec.entries) {
    clocks.Add(e);
    if (e.has_sensor_truth()) {
      RecordedSensor& s = sensors[e.sensor_truth().sensor_id()];
      s.truth = FromWire(e.sensor_truth().world_from_sensor());
      s.camera.fx = e.sensor_truth().intrinsics().fx();
      s.camera.fy = e.sensor_truth().intrinsics().fy();
      s.camera.cx = e.sensor_truth().intrinsics().cx();
      s.camera.cy = e.sensor_truth().intrinsics().cy();
    }
    if (!e.has_message()) continue;
    const wire::Envelope& m = e.message();
    if (m.has_handshake()) {
      RecordedSensor& s = sensors[m.handshake().sensor_id()];
      s.camera = CameraFromWire(m.handshake().sensor());
      if (m.handshake().sensor().has_simulated_truth()) {
        const wire::SensorTruth& t = m.handshake().sensor().simulated_truth();
        s.truth = FromWire(t.world_from_sensor());
      }
    }
  }
  if (sensors.empty())
    return FailedPreconditionError(path +
                                   " names no sensors (no handshakes or sensor "
                                   "truth records)");
  RecordedSamples out;
  std::vector<PointSample>& samples = out.samples;
  for (const wire::RecordEntry& e : rec.entries) {
    if (!e.has_message()) continue;
    const wire::Envelope& m = e.message();
    const bool skeleton = method == CalibrationMethod::kSkeleton;
    if (!skeleton && m.has_wand_observation()) {
      const wire::WandObservation& w = m.wand_observation();
      if (!sensors.count(w.sensor_id())) continue;
      if (w.has_floor()) {
        if (auto floor = FromWire(w.floor()))
          out.floor_planes[w.sensor_id()] = *floor;
      }
      if (!w.found()) continue;
      samples.push_back({w.sensor_id(),
                         NanosToSeconds(clocks.ToRecordingTime(
                             w.sensor_id(), w.t_client_ns())),
                         0, ToEigen(w.tip_in_sensor()),
                         std::clamp(w.quality(), 0.05, 1.0)});
    } else if (m.has_body_frame()) {
      auto f = FromWire(m.body_frame());
      if (!f.ok() || f->bodies.size() != 1) continue;
      if (!sensors.count(f->sensor_id.value)) continue;
      AppendSkeletonLandmarks(f->sensor_id.value,
                              NanosToSeconds(clocks.ToRecordingTime(
                                  f->sensor_id.value, f->t_client_ns)),
                              f->bodies[0],
                              skeleton ? &samples : &out.person_landmarks);
    }
  }
  if (samples.empty()) {
    return FailedPreconditionError(
        method == CalibrationMethod::kSkeleton
            ? path + " has no body frames with one person in them"
            : path +
                  " has no wand observations: record a wand calibration with "
                  "`trimo calibrate --port` or `trimo server "
                  "--calibrate-seconds`, or use --method skeleton");
  }
  out.sensors = std::move(sensors);
  return out;
}

}  // namespace

StatusOr<OfflineCalibration> CalibrateRecordingOffline(
    const RecordingContents& recording, const std::string& name,
    CalibrationMethod method, bool require_floor_marks) {
  TRIMO_ASSIGN_OR_RETURN(RecordedSamples got,
                         SamplesOf(recording, name, method));
  std::map<uint32_t, PinholeCamera> cameras;
  OfflineCalibration out;
  for (const auto& [id, s] : got.sensors) {
    cameras[id] = s.camera;
    if (s.truth) out.truth[id] = *s.truth;
  }
  TRIMO_ASSIGN_OR_RETURN(out.calibration,
                         method == CalibrationMethod::kWand
                             ? CalibrateWithWand(got.samples, cameras)
                         : method == CalibrationMethod::kTwoPosition
                             ? CalibrateTwoPosition(got.samples, cameras)
                             : CalibrateFromSkeletons(got.samples, cameras));
  if (require_floor_marks && method == CalibrationMethod::kWand)
    TRIMO_RETURN_IF_ERROR(RequireFloorMarks(out.calibration));
  if (method == CalibrationMethod::kWand)
    LevelWithoutFloorMarks(got.floor_planes, got.person_landmarks,
                           &out.calibration);
  return out;
}

}  // namespace trimo
