#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "trimo/formats/body_csv.h"
#include "trimo/formats/sensor_track.h"
#include "trimo/sync/motion_offset.h"
#include "trimo/util/status.h"

namespace trimo {

// One body tracker's file of any format `trimo import` takes: an Azure
// Kinect (or Orbbec) body-tracking JSON, an NTU RGB+D .skeleton or a body
// CSV, told apart by their content. Fails naming the file if it is none.
StatusOr<SensorTrack> ReadSensorTrack(const std::filesystem::path& path,
                                      const BodyCsvLayout& csv_layout,
                                      SensorId sensor_id);

struct SessionImportOptions {
  // The files' clocks are one (hardware-synchronised devices): their
  // stamps are used as they are. Otherwise each file's offset to the first
  // is found from the motion the sensors saw.
  bool shared_clock = false;
  // Offsets known otherwise (sensor id: reference time = the file's time
  // + offset), used as they are; the others found as above.
  std::map<uint32_t, int64_t> given_offsets_ns;
  BodyCsvLayout csv_layout;
  MotionOffsetOptions motion;
  bool overwrite = false;
  std::function<void(const std::string&)> progress;  // a line per step
};

struct ImportedSensor {
  uint32_t sensor_id = 0;
  std::string file, format, model;
  uint64_t frames = 0;
  uint64_t frames_with_bodies = 0;
  uint32_t max_bodies = 0;
  double duration_s = 0;
  // reference time = the file's time + offset_ns (0 for the first file).
  int64_t offset_ns = 0;
  int64_t uncertainty_ns = 0;
  std::string clock;       // "reference", "shared", "motion"
  double correlation = 0;  // "motion": of the motion at the offset
};

struct SessionImportSummary {
  std::vector<ImportedSensor> sensors;
  uint64_t records = 0;
  double overlap_s = 0;  // all sensors at once, in the reference's time
};

// Reads one file per sensor (sensor ids 1, 2, ... in the order given),
// puts every file on the first file's clock, and writes one trimo
// recording: per sensor a handshake with what the file says of the sensor
// and a SensorClock record of its offset, then every body frame, on its
// own file's clock, in the order of the reference time. The recording is
// written beside `out` and renamed when whole: a failure leaves nothing.
// Fails naming the file (and frame): a file of no known format or a
// malformed one, a file with no body, two files of one device, files that
// do not overlap in time, or motion that cannot tell the offset.
StatusOr<SessionImportSummary> ImportSession(
    const std::vector<std::filesystem::path>& files,
    const std::filesystem::path& out, const SessionImportOptions& options);

}  // namespace trimo
