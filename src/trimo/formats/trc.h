#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "trimo/formats/text_file.h"
#include "trimo/util/status.h"

namespace trimo {

// Marker trajectories in OpenSim's TRC format (tab-separated text).
struct TrcData {
  double data_rate_hz = 0;
  double camera_rate_hz = 0;
  std::string units;                 // as the file says ("mm", "m")
  std::vector<std::string> markers;  // names, in column order
  std::vector<int> frame_numbers;
  std::vector<double> times_s;
  // frames x markers, in metres; a marker missing from a row is NaN.
  std::vector<std::vector<Eigen::Vector3d>> positions_m;

  size_t frame_count() const { return times_s.size(); }
};

// Reads the header's NumFrames numbered rows; anything below them (stray
// cells, as in OpenSim's own example files) is ignored.
StatusOr<TrcData> ParseTrc(const TextFile& file);
StatusOr<TrcData> ReadTrc(const std::filesystem::path& path);

// Metres per unit for a TRC "Units" value (mm, cm, m), or 0.
double TrcUnitScale(const std::string& units);

}  // namespace trimo
