#include "trimo/formats/trc.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace trimo {

double TrcUnitScale(const std::string& units) {
  if (units == "mm") return 0.001;
  if (units == "cm") return 0.01;
  if (units == "m") return 1.0;
  return 0;
}

StatusOr<TrcData> ParseTrc(const TextFile& file) {
  if (file.line_count() < 5) {
    return file.ErrorAt(file.line_count() ? file.line_count() - 1 : 0,
                        "a TRC file needs 5 header lines");
  }
  if (SplitWhitespace(file.line(0)).empty() ||
      SplitWhitespace(file.line(0))[0] != "PathFileType") {
    return file.ErrorAt(0, "expected 'PathFileType' (not a TRC file?)");
  }
  // Line 2 names the fields of line 3.
  const auto keys = SplitOn(file.line(1), '\t');
  const auto values = SplitOn(file.line(2), '\t');
  TrcData trc;
  long long frame_count = -1, marker_count = -1;
  for (size_t k = 0; k < keys.size() && k < values.size(); ++k) {
    const std::string_view key = Trim(keys[k]);
    const std::string_view value = Trim(values[k]);
    bool ok = true;
    if (key == "DataRate") {
      ok = ParseDouble(value, &trc.data_rate_hz) && trc.data_rate_hz > 0;
    } else if (key == "CameraRate") {
      ok = ParseDouble(value, &trc.camera_rate_hz);
    } else if (key == "NumFrames") {
      ok = ParseInt(value, &frame_count) && frame_count >= 0;
    } else if (key == "NumMarkers") {
      ok = ParseInt(value, &marker_count) && marker_count >= 0 &&
           marker_count < 100000;
    } else if (key == "Units") {
      trc.units = std::string(value);
      ok = TrcUnitScale(trc.units) > 0;
    }
    if (!ok) {
      return file.ErrorAt(
          2, fmt::format("{} is '{}', which is not valid", key, value));
    }
  }
  for (const char* required :
       {"DataRate", "NumFrames", "NumMarkers", "Units"}) {
    bool found = false;
    for (auto k : keys) found = found || Trim(k) == required;
    if (!found)
      return file.ErrorAt(1, fmt::format("header lacks {}", required));
  }
  const double scale = TrcUnitScale(trc.units);

  // Line 4: "Frame#", "Time", then each marker name followed by two empty
  // cells (its Y and Z columns).
  const auto names = SplitOn(file.line(3), '\t');
  if (names.size() < 2 || Trim(names[0]) != "Frame#") {
    return file.ErrorAt(3, "expected 'Frame#' and 'Time' column names");
  }
  for (size_t k = 2; k < names.size(); ++k) {
    const std::string_view n = Trim(names[k]);
    if (!n.empty()) trc.markers.emplace_back(n);
  }
  if (static_cast<long long>(trc.markers.size()) != marker_count) {
    return file.ErrorAt(3, fmt::format("{} marker names, but NumMarkers is {}",
                                       trc.markers.size(), marker_count));
  }
  const size_t columns = 2 + 3 * trc.markers.size();
  size_t at = 5;
  for (long long f = 0; f < frame_count; ++f) {
    // Skip separator lines (blank or only tabs) before the data rows.
    while (at < file.line_count() && SplitWhitespace(file.line(at)).empty())
      ++at;
    if (at >= file.line_count()) {
      return file.ErrorAt(
          file.line_count() - 1,
          fmt::format("file ends after {} of {} frames", f, frame_count));
    }
    const auto cells = SplitOn(file.line(at), '\t');
    long long number = 0;
    double time = 0;
    if (cells.size() < 2 || !ParseInt(Trim(cells[0]), &number) ||
        !ParseDouble(Trim(cells[1]), &time) || !std::isfinite(time)) {
      return file.ErrorAt(
          at,
          fmt::format("expected frame {}: a frame number and a time", f + 1));
    }
    std::vector<Eigen::Vector3d> row(trc.markers.size());
    for (size_t m = 0; m < trc.markers.size(); ++m) {
      Eigen::Vector3d p;
      int present = 0;
      for (int k = 0; k < 3; ++k) {
        const size_t c = 2 + 3 * m + static_cast<size_t>(k);
        const std::string_view cell =
            c < cells.size() ? Trim(cells[c]) : std::string_view();
        if (cell.empty()) continue;
        if (!ParseDouble(cell, &p[k]) || !std::isfinite(p[k])) {
          return file.ErrorAt(
              at, fmt::format("marker {} ({}) {} is '{}', expected a number",
                              m + 1, trc.markers[m], "XYZ"[k], cell));
        }
        ++present;
      }
      if (present == 3) {
        row[m] = p * scale;
      } else if (present == 0) {
        row[m].setConstant(std::numeric_limits<double>::quiet_NaN());
      } else {
        return file.ErrorAt(
            at, fmt::format("marker {} ({}) has {} of 3 coordinates", m + 1,
                            trc.markers[m], present));
      }
    }
    if (cells.size() > columns) {
      for (size_t c = columns; c < cells.size(); ++c) {
        if (!Trim(cells[c]).empty()) {
          return file.ErrorAt(
              at,
              fmt::format("row has values beyond the {} columns of {} markers",
                          columns, trc.markers.size()));
        }
      }
    }
    trc.frame_numbers.push_back(static_cast<int>(number));
    trc.times_s.push_back(time);
    trc.positions_m.push_back(std::move(row));
    ++at;
  }
  return trc;
}

StatusOr<TrcData> ReadTrc(const std::filesystem::path& path) {
  TRIMO_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(path));
  return ParseTrc(file);
}

}  // namespace trimo
