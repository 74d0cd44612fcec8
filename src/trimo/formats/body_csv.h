#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trimo/formats/sensor_track.h"
#include "trimo/formats/text_file.h"
#include "trimo/util/status.h"

namespace trimo {

// A CSV of one sensor's bodies (docs/formats.md): a header row, then one
// row per body per frame. Columns, in any order, named case-insensitively:
//   time (or time_s, time_ms, time_us, time_ns, timestamp_usec): when the
//     frame was captured, on the sensor's clock;
//   body (or body_id): the body's tracking id; an empty cell with every
//     joint cell empty is a frame with no body;
//   JOINT_x, JOINT_y, JOINT_z and optionally JOINT_state or
//     JOINT_confidence, per joint.
// Joints are named as Kinect v2 names them (SpineBase, HandTipLeft) or as
// the Azure Kinect SDK does (PELVIS, HANDTIP_LEFT). A joint without columns
// or with empty cells is NotTracked. Rows of one time stamp are one frame.
struct BodyCsvLayout {
  enum class Units { kMetres, kMillimetres };
  enum class Axes {
    kKinectV2,  // +x to the sensor's left, +y up, +z forward
    kK4a,       // +x right, +y down, +z forward (Azure Kinect, Orbbec)
  };
  enum class TimeUnit { kSeconds, kMilliseconds, kMicroseconds, kNanoseconds };
  // Unset: metres, Kinect v2 axes and tracking states 0-2 for Kinect v2
  // joint names; millimetres, K4A axes and confidence levels 0-3 for the
  // Azure Kinect's. The time unit, unset, is the time column's suffix, or
  // seconds.
  std::optional<Units> units;
  std::optional<Axes> axes;
  std::optional<TimeUnit> time_unit;
};

// The layout's option values as `trimo import` spells them: m, mm;
// kinect, k4a; s, ms, us, ns. Fails naming the value and what is allowed.
Status ParseBodyCsvLayoutOption(const std::string& option,
                                const std::string& value,
                                BodyCsvLayout* layout);

StatusOr<SensorTrack> ParseBodyCsv(const TextFile& file,
                                   const BodyCsvLayout& layout,
                                   SensorId sensor_id);
StatusOr<SensorTrack> ReadBodyCsv(const std::filesystem::path& path,
                                  const BodyCsvLayout& layout,
                                  SensorId sensor_id);

// True if the first line is a header with a time column and an _x column.
bool LooksLikeBodyCsv(std::string_view first_line);

// One sensor's frames as that CSV with Kinect v2 joint names, metres,
// Kinect v2 axes, states and time in seconds (the shortest text that reads
// back to the same nanosecond).
std::string FormatBodyCsv(const std::vector<BodyFrame>& frames);

}  // namespace trimo
