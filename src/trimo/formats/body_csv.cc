#include "trimo/formats/body_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "trimo/skeleton/k4abt_joints.h"

namespace trimo {
namespace {

// Lower case, without the spaces around (a header cell " Time ").
std::string LowerTrimmed(std::string_view s) {
  std::string out(Trim(s));
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return out;
}

// The Kinect v2 joint a column's joint name names, and whether the name is
// the Azure Kinect's.
struct NamedJoint {
  std::optional<JointType> joint;  // none: a K4ABT joint Kinect v2 lacks
  bool k4abt = false;
};
std::optional<NamedJoint> JointOfColumnName(const std::string& lower_name) {
  for (JointType j : AllJoints())
    if (LowerTrimmed(JointName(j)) == lower_name) return NamedJoint{j, false};
  if (const std::optional<int> k = K4abtJointFromName(lower_name)) {
    for (JointType j : AllJoints())
      if (K4abtJointOf(j) == *k) return NamedJoint{j, true};
    return NamedJoint{std::nullopt, true};
  }
  return std::nullopt;
}

struct JointColumns {
  int x = -1, y = -1, z = -1, state = -1;
};

double NanosPer(BodyCsvLayout::TimeUnit unit) {
  switch (unit) {
    case BodyCsvLayout::TimeUnit::kSeconds:
      return 1e9;
    case BodyCsvLayout::TimeUnit::kMilliseconds:
      return 1e6;
    case BodyCsvLayout::TimeUnit::kMicroseconds:
      return 1e3;
    case BodyCsvLayout::TimeUnit::kNanoseconds:
      return 1;
  }
  return 1e9;
}

std::optional<BodyCsvLayout::TimeUnit> TimeUnitOfColumn(
    const std::string& name) {
  if (name == "time" || name == "t" || name == "timestamp" || name == "time_s")
    return BodyCsvLayout::TimeUnit::kSeconds;
  if (name == "time_ms") return BodyCsvLayout::TimeUnit::kMilliseconds;
  if (name == "time_us" || name == "timestamp_usec")
    return BodyCsvLayout::TimeUnit::kMicroseconds;
  if (name == "time_ns") return BodyCsvLayout::TimeUnit::kNanoseconds;
  return std::nullopt;
}

}  // namespace

Status ParseBodyCsvLayoutOption(const std::string& option,
                                const std::string& value,
                                BodyCsvLayout* layout) {
  using L = BodyCsvLayout;
  if (option == "units") {
    if (value == "m") return layout->units = L::Units::kMetres, Status::Ok();
    if (value == "mm")
      return layout->units = L::Units::kMillimetres, Status::Ok();
  } else if (option == "axes") {
    if (value == "kinect")
      return layout->axes = L::Axes::kKinectV2, Status::Ok();
    if (value == "k4a") return layout->axes = L::Axes::kK4a, Status::Ok();
  } else if (option == "time-unit") {
    static const std::map<std::string, L::TimeUnit> units = {
        {"s", L::TimeUnit::kSeconds},
        {"ms", L::TimeUnit::kMilliseconds},
        {"us", L::TimeUnit::kMicroseconds},
        {"ns", L::TimeUnit::kNanoseconds}};
    if (auto it = units.find(value); it != units.end())
      return layout->time_unit = it->second, Status::Ok();
  } else {
    return InvalidArgumentError("no CSV layout option " + option);
  }
  static const std::map<std::string, std::string> allowed = {
      {"units", "m or mm"},
      {"axes", "kinect or k4a"},
      {"time-unit", "s, ms, us or ns"}};
  return InvalidArgumentError(fmt::format("--csv-{} {}: expected {}", option,
                                          value, allowed.at(option)));
}

bool LooksLikeBodyCsv(std::string_view first_line) {
  bool time = false, x = false;
  for (std::string_view f : SplitOn(first_line, ',')) {
    const std::string n = LowerTrimmed(f);
    time = time || TimeUnitOfColumn(n).has_value();
    x = x || (n.size() > 2 && n.substr(n.size() - 2) == "_x");
  }
  return time && x;
}

StatusOr<SensorTrack> ParseBodyCsv(const TextFile& file,
                                   const BodyCsvLayout& layout,
                                   SensorId sensor_id) {
  if (file.line_count() == 0)
    return InvalidArgumentError(file.name() + ": empty, no header row");
  const std::vector<std::string_view> header = SplitOn(file.line(0), ',');
  int time_col = -1, body_col = -1;
  std::optional<BodyCsvLayout::TimeUnit> column_unit;
  JointArray<JointColumns> joints{};
  int k4abt_names = 0, kinect_names = 0;
  for (size_t c = 0; c < header.size(); ++c) {
    const std::string n = LowerTrimmed(header[c]);
    const int col = static_cast<int>(c);
    if (const auto unit = TimeUnitOfColumn(n)) {
      if (time_col >= 0)
        return file.ErrorAt(0, "two time columns ('" + n + "')");
      time_col = col;
      column_unit = unit;
      continue;
    }
    if (n == "body" || n == "body_id") {
      body_col = col;
      continue;
    }
    const size_t cut = n.rfind('_');
    if (cut == std::string::npos) continue;  // a column trimo does not use
    const std::string part = n.substr(cut + 1);
    const std::optional<NamedJoint> named = JointOfColumnName(n.substr(0, cut));
    if (!named || !(part == "x" || part == "y" || part == "z" ||
                    part == "state" || part == "confidence"))
      continue;
    (named->k4abt ? k4abt_names : kinect_names) += 1;
    if (!named->joint) continue;  // clavicles, face
    JointColumns& jc = joints[*named->joint];
    int& slot = part == "x"   ? jc.x
                : part == "y" ? jc.y
                : part == "z" ? jc.z
                              : jc.state;
    if (slot >= 0)
      return file.ErrorAt(0,
                          "two columns for " + n.substr(0, cut) + "_" + part);
    slot = col;
  }
  if (time_col < 0) {
    return file.ErrorAt(0,
                        "no time column (time, time_s, time_ms, time_us, "
                        "time_ns or timestamp_usec): not a body CSV?");
  }
  if (k4abt_names > 0 && kinect_names > 0) {
    return file.ErrorAt(0,
                        "joint columns named both as Kinect v2 does and as "
                        "the Azure Kinect does; use one naming");
  }
  int joint_count = 0;
  for (JointType j : AllJoints()) {
    const JointColumns& jc = joints[j];
    const int have = (jc.x >= 0) + (jc.y >= 0) + (jc.z >= 0);
    if (have != 0 && have != 3) {
      return file.ErrorAt(0, fmt::format("{} has {} of its _x, _y, _z columns",
                                         JointName(j), have));
    }
    if (have == 0 && jc.state >= 0)
      return file.ErrorAt(0, fmt::format("{} has a state column but no "
                                         "position columns",
                                         JointName(j)));
    joint_count += have == 3;
  }
  if (joint_count == 0)
    return file.ErrorAt(0, "no joint columns (JOINT_x, JOINT_y, JOINT_z)");
  const bool k4abt = k4abt_names > 0;
  const BodyCsvLayout::Units units =
      layout.units.value_or(k4abt ? BodyCsvLayout::Units::kMillimetres
                                  : BodyCsvLayout::Units::kMetres);
  const BodyCsvLayout::Axes axes = layout.axes.value_or(
      k4abt ? BodyCsvLayout::Axes::kK4a : BodyCsvLayout::Axes::kKinectV2);
  const double ns_per_unit = NanosPer(layout.time_unit.value_or(
      column_unit.value_or(BodyCsvLayout::TimeUnit::kSeconds)));
  const double metres_per_unit =
      units == BodyCsvLayout::Units::kMillimetres ? 1e-3 : 1.0;
  const double axis_sign = axes == BodyCsvLayout::Axes::kK4a ? -1.0 : 1.0;

  SensorTrack track;
  track.format = "csv";
  track.model = k4abt ? "azure_kinect" : "kinect_v2";
  auto cell_number = [&](const std::vector<std::string_view>& row, int col,
                         size_t line, const char* what,
                         double* out) -> StatusOr<bool> {
    const std::string_view cell = Trim(row[static_cast<size_t>(col)]);
    if (cell.empty()) return false;
    if (!ParseDouble(cell, out) || !std::isfinite(*out)) {
      return file.ErrorAt(line, fmt::format("{} '{}' (column {}) is not a "
                                            "finite number",
                                            what, cell, col + 1));
    }
    return true;
  };
  for (size_t line = 1; line < file.line_count(); ++line) {
    if (Trim(file.line(line)).empty()) continue;
    const std::vector<std::string_view> row = SplitOn(file.line(line), ',');
    if (row.size() != header.size()) {
      return file.ErrorAt(line, fmt::format("{} fields; the header has {}",
                                            row.size(), header.size()));
    }
    double t = 0;
    TRIMO_ASSIGN_OR_RETURN(const bool has_t,
                           cell_number(row, time_col, line, "the time", &t));
    if (!has_t) return file.ErrorAt(line, "no time");
    const double t_ns_d = std::round(t * ns_per_unit);
    if (std::abs(t_ns_d) > 9e18)
      return file.ErrorAt(line, "the time is out of range");
    const auto t_ns = static_cast<int64_t>(t_ns_d);
    if (!track.frames.empty() && t_ns < track.frames.back().t_client_ns) {
      return file.ErrorAt(
          line,
          fmt::format("the clock runs backwards ({} after {})",
                      Trim(row[static_cast<size_t>(time_col)]),
                      static_cast<double>(track.frames.back().t_client_ns) /
                          ns_per_unit));
    }
    if (track.frames.empty() || t_ns > track.frames.back().t_client_ns) {
      BodyFrame f;
      f.sensor_id = sensor_id;
      f.t_client_ns = t_ns;
      f.sequence = track.frames.size();
      track.frames.push_back(std::move(f));
    }
    BodyFrame& frame = track.frames.back();
    Body body;
    bool any_joint = false;
    for (JointType j : AllJoints()) {
      const JointColumns& jc = joints[j];
      if (jc.x < 0) continue;
      Eigen::Vector3d p;
      int cells = 0;
      for (int a = 0; a < 3; ++a) {
        const int col = a == 0 ? jc.x : a == 1 ? jc.y : jc.z;
        TRIMO_ASSIGN_OR_RETURN(
            const bool has, cell_number(row, col, line, "a coordinate", &p[a]));
        cells += has;
      }
      if (cells == 0) continue;
      if (cells != 3) {
        return file.ErrorAt(line, fmt::format("{} has {} of its 3 coordinates",
                                              JointName(j), cells));
      }
      TrackingState state = TrackingState::kTracked;
      if (jc.state >= 0) {
        double s = 0;
        TRIMO_ASSIGN_OR_RETURN(const bool has,
                               cell_number(row, jc.state, line, "a state", &s));
        if (has) {
          // (Converted only once known to be small: a huge double does not
          // fit an int.)
          const int level = s >= 0 && s <= 3 ? static_cast<int>(s) : -1;
          const std::optional<TrackingState> st =
              s != level ? std::nullopt
              : k4abt    ? TrackingStateOfK4abtConfidence(level)
                         : TrackingStateFromInt(level);
          if (!st) {
            return file.ErrorAt(
                line, fmt::format("{}'s {} {} is not {}", JointName(j),
                                  k4abt ? "confidence level" : "state", s,
                                  k4abt ? "0, 1, 2 or 3" : "0, 1 or 2"));
          }
          state = *st;
        }
      }
      p *= metres_per_unit;
      p.x() *= axis_sign;
      p.y() *= axis_sign;
      body.joints[j] = {p, state};
      any_joint = true;
    }
    const std::string_view id_cell =
        body_col >= 0 ? Trim(row[static_cast<size_t>(body_col)]) : "0";
    if (id_cell.empty()) {
      if (any_joint)
        return file.ErrorAt(line, "joint positions but no body id");
      continue;  // a frame with no body
    }
    long long id = 0;
    if (!ParseInt(id_cell, &id) || id < 0)
      return file.ErrorAt(line, fmt::format("body id '{}' is not a whole "
                                            "number 0 or more",
                                            id_cell));
    if (!any_joint) continue;  // a body with no joint: not seen
    body.tracking_id = static_cast<uint64_t>(id);
    // A person's pelvis (or first joint) metres away, not millimetres or
    // kilometres: catches a wrong --csv-units and files of mixed units.
    for (JointType j : AllJoints()) {
      if (body.joints[j].state == TrackingState::kNotTracked) continue;
      const double r = body.joints[j].position_in_sensor.norm();
      if (r < 0.1 || r > kMaxJointRangeM) {
        return file.ErrorAt(
            line,
            fmt::format("{} is {:.4g} m from the sensor, which is no "
                        "person's distance: are the units right "
                        "(--csv-units; here {})?",
                        JointName(j), r,
                        units == BodyCsvLayout::Units::kMetres ? "m" : "mm"));
      }
      break;
    }
    frame.bodies.push_back(std::move(body));
    const Status valid = ValidateBodyFrame(frame);
    if (!valid.ok()) return file.ErrorAt(line, valid.message());
  }
  return track;
}

StatusOr<SensorTrack> ReadBodyCsv(const std::filesystem::path& path,
                                  const BodyCsvLayout& layout,
                                  SensorId sensor_id) {
  TRIMO_ASSIGN_OR_RETURN(const TextFile file, TextFile::Read(path));
  return ParseBodyCsv(file, layout, sensor_id);
}

std::string FormatBodyCsv(const std::vector<BodyFrame>& frames) {
  std::string out = "time_s,body";
  for (JointType j : AllJoints()) {
    const std::string_view n = JointName(j);
    out += fmt::format(",{0}_x,{0}_y,{0}_z,{0}_state", n);
  }
  out += '\n';
  for (const BodyFrame& f : frames) {
    // Seconds with nine decimals: the nanosecond stamp exactly.
    const int64_t t = f.t_client_ns;
    const std::string time =
        fmt::format("{}{}.{:09d}", t < 0 ? "-" : "",
                    std::abs(t / 1'000'000'000), std::abs(t % 1'000'000'000));
    if (f.bodies.empty()) {
      out += time + ",";
      for (int i = 0; i < kJointCount; ++i) out += ",,,,";
      out += '\n';
    }
    for (const Body& b : f.bodies) {
      out += fmt::format("{},{}", time, b.tracking_id);
      for (JointType j : AllJoints()) {
        const JointObservation& o = b.joints[j];
        if (o.state == TrackingState::kNotTracked) {
          out += ",,,,0";
          continue;
        }
        out += fmt::format(",{},{},{},{}", o.position_in_sensor.x(),
                           o.position_in_sensor.y(), o.position_in_sensor.z(),
                           static_cast<int>(o.state));
      }
      out += '\n';
    }
  }
  return out;
}

}  // namespace trimo
