#include "trimo/formats/k4abt_json.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "trimo/skeleton/k4abt_joints.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using nlohmann::json;

// A person's pelvis is nearer than this only in a file that is not in
// millimetres (or a wrong value); farther than kMaxJointRangeM never.
constexpr double kMinPelvisRangeMm = 100;

// Where in the file an error is: "NAME: frame 12 (frame_id 14)".
std::string FrameWhere(const std::string& name, size_t index,
                       const json& frame) {
  const auto id = frame.find("frame_id");
  if (id != frame.end() && id->is_number_integer())
    return fmt::format("{}: frame {} (frame_id {})", name, index,
                       id->get<long long>());
  return fmt::format("{}: frame {}", name, index);
}

// Which file joint each of the 32 K4ABT joints is, by the file's joint
// names where it has them.
StatusOr<std::array<int, kK4abtJointCount>> FileJointOrder(
    const json& root, const std::string& name) {
  std::array<int, kK4abtJointCount> order{};
  for (int i = 0; i < kK4abtJointCount; ++i) order[static_cast<size_t>(i)] = i;
  const auto names = root.find("joint_names");
  if (names == root.end()) return order;
  if (!names->is_array() || names->size() != kK4abtJointCount) {
    return InvalidArgumentError(fmt::format(
        "{}: joint_names has {} entries; an Azure Kinect skeleton has {}", name,
        names->is_array() ? names->size() : 0, kK4abtJointCount));
  }
  order.fill(-1);
  for (size_t f = 0; f < names->size(); ++f) {
    const json& n = (*names)[f];
    const std::optional<int> k =
        n.is_string() ? K4abtJointFromName(n.get<std::string>()) : std::nullopt;
    if (!k) {
      return InvalidArgumentError(fmt::format(
          "{}: joint_names[{}] is {}, not an Azure Kinect joint name", name, f,
          n.dump()));
    }
    order[static_cast<size_t>(*k)] = static_cast<int>(f);
  }
  for (int i = 0; i < kK4abtJointCount; ++i) {
    if (order[static_cast<size_t>(i)] < 0) {
      return InvalidArgumentError(
          fmt::format("{}: joint_names lacks {}", name,
                      K4abtJointNames()[static_cast<size_t>(i)]));
    }
  }
  return order;
}

StatusOr<Body> ParseBody(const json& b,
                         const std::array<int, kK4abtJointCount>& order,
                         const std::string& where) {
  Body body;
  const auto id = b.find("body_id");
  if (id == b.end() || !id->is_number_integer() || id->get<long long>() < 0)
    return InvalidArgumentError(where + ": a body without a body_id");
  body.tracking_id = id->get<uint64_t>();
  const std::string at = fmt::format("{}, body {}", where, body.tracking_id);
  const auto positions = b.find("joint_positions");
  if (positions == b.end() || !positions->is_array())
    return InvalidArgumentError(at + ": no joint_positions");
  if (positions->size() != kK4abtJointCount) {
    return InvalidArgumentError(
        fmt::format("{}: {} joint positions; an Azure Kinect body has {}", at,
                    positions->size(), kK4abtJointCount));
  }
  const auto levels = b.find("joint_confidence_levels");
  const bool has_levels = levels != b.end();
  if (has_levels &&
      (!levels->is_array() || levels->size() != kK4abtJointCount)) {
    return InvalidArgumentError(fmt::format(
        "{}: joint_confidence_levels is not {} levels", at, kK4abtJointCount));
  }
  for (JointType j : AllJoints()) {
    const int file_index = order[static_cast<size_t>(K4abtJointOf(j))];
    const json& p = (*positions)[static_cast<size_t>(file_index)];
    const std::string joint_at =
        fmt::format("{}, joint {}", at,
                    K4abtJointNames()[static_cast<size_t>(K4abtJointOf(j))]);
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() ||
        !p[1].is_number() || !p[2].is_number()) {
      return InvalidArgumentError(joint_at + ": the position " + p.dump() +
                                  " is not three numbers");
    }
    const Eigen::Vector3d mm(p[0].get<double>(), p[1].get<double>(),
                             p[2].get<double>());
    TrackingState state = TrackingState::kTracked;
    if (has_levels) {
      const json& l = (*levels)[static_cast<size_t>(file_index)];
      const std::optional<TrackingState> s =
          l.is_number_integer() ? TrackingStateOfK4abtConfidence(l.get<int>())
                                : std::nullopt;
      if (!s) {
        return InvalidArgumentError(joint_at + ": the confidence level " +
                                    l.dump() + " is not 0, 1, 2 or 3");
      }
      state = *s;
    }
    if (!mm.allFinite())
      return InvalidArgumentError(joint_at + ": the position is not finite");
    body.joints[j] = {KinectFromK4abt(mm), state};
  }
  const JointObservation& pelvis = body.joints[JointType::kSpineBase];
  const double range_mm = pelvis.position_in_sensor.norm() * 1000;
  if (pelvis.state != TrackingState::kNotTracked &&
      (range_mm < kMinPelvisRangeMm || range_mm > kMaxJointRangeM * 1000)) {
    return InvalidArgumentError(fmt::format(
        "{}: the pelvis is {:.4g} from the sensor, which is no person's "
        "distance in millimetres (the format's unit; is the file in "
        "metres?)",
        at, range_mm));
  }
  return body;
}

}  // namespace

StatusOr<SensorTrack> ParseK4abtJson(std::string_view text,
                                     const std::string& name,
                                     SensorId sensor_id) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    return InvalidArgumentError(fmt::format(
        "{}: not valid JSON at byte {} ({}): a cut or damaged file?", name,
        e.byte, e.what()));
  } catch (const json::exception& e) {
    // A number too large for a double, say.
    return InvalidArgumentError(fmt::format(
        "{}: not valid JSON ({}): a damaged file?", name, e.what()));
  }
  const auto frames = root.find("frames");
  if (!root.is_object() || frames == root.end() || !frames->is_array()) {
    return InvalidArgumentError(
        name +
        ": not an Azure Kinect body-tracking JSON (no `frames` array at the "
        "top level)");
  }
  TRIMO_ASSIGN_OR_RETURN(const auto order, FileJointOrder(root, name));
  SensorTrack track;
  track.format = "k4abt_json";
  track.model = "azure_kinect";
  if (const auto s = root.find("source_file");
      s != root.end() && s->is_string())
    track.device = s->get<std::string>();
  track.frames.reserve(frames->size());
  int64_t last_t = -1;
  for (size_t i = 0; i < frames->size(); ++i) {
    const json& f = (*frames)[i];
    const std::string where = FrameWhere(name, i, f);
    if (!f.is_object()) return InvalidArgumentError(where + ": not an object");
    const auto t = f.find("timestamp_usec");
    // Microseconds that fit in int64 nanoseconds (292 years).
    if (t == f.end() || !t->is_number_integer() || t->get<long long>() < 0 ||
        t->get<long long>() > INT64_MAX / 1000) {
      return InvalidArgumentError(where +
                                  ": no timestamp_usec (a whole number of "
                                  "microseconds, device time)");
    }
    const int64_t t_ns = t->get<int64_t>() * 1000;
    if (t_ns <= last_t) {
      return InvalidArgumentError(fmt::format(
          "{}: the clock does not rise (timestamp_usec {} after {})", where,
          t_ns / 1000, last_t / 1000));
    }
    last_t = t_ns;
    const auto bodies = f.find("bodies");
    if (bodies == f.end() || !bodies->is_array())
      return InvalidArgumentError(where + ": no bodies array");
    if (const auto n = f.find("num_bodies");
        n != f.end() &&
        (!n->is_number_integer() ||
         n->get<long long>() != static_cast<long long>(bodies->size()))) {
      return InvalidArgumentError(fmt::format(
          "{}: num_bodies {} but {} bodies", where, n->dump(), bodies->size()));
    }
    BodyFrame frame;
    frame.sensor_id = sensor_id;
    frame.t_client_ns = t_ns;
    frame.sequence = i;
    for (const json& b : *bodies) {
      if (!b.is_object())
        return InvalidArgumentError(where + ": a body is not an object");
      TRIMO_ASSIGN_OR_RETURN(Body body, ParseBody(b, order, where));
      frame.bodies.push_back(std::move(body));
    }
    const Status valid = ValidateBodyFrame(frame);
    if (!valid.ok())
      return InvalidArgumentError(where + ": " + valid.message());
    track.frames.push_back(std::move(frame));
  }
  return track;
}

StatusOr<SensorTrack> ReadK4abtJson(const std::filesystem::path& path,
                                    SensorId sensor_id) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot open " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return ParseK4abtJson(text.str(), path.string(), sensor_id);
}

std::string FormatK4abtJson(const std::vector<BodyFrame>& frames,
                            const std::string& source_file) {
  json root;
  root["k4abt_sdk_version"] = "trimo";
  root["source_file"] = source_file;
  root["joint_names"] = json::array();
  for (std::string_view n : K4abtJointNames())
    root["joint_names"].push_back(std::string(n));
  root["bone_list"] = json::array();
  for (const Bone& b : Bones()) {
    root["bone_list"].push_back(
        {std::string(
             K4abtJointNames()[static_cast<size_t>(K4abtJointOf(b.parent))]),
         std::string(
             K4abtJointNames()[static_cast<size_t>(K4abtJointOf(b.child))])});
  }
  // The K4ABT joints Kinect v2 has not: what each is made from.
  struct Made {
    int k4abt;
    JointType a, b;
    double t;
  };
  static constexpr Made kMade[] = {
      {4, JointType::kSpineShoulder, JointType::kShoulderLeft, 0.5},
      {11, JointType::kSpineShoulder, JointType::kShoulderRight, 0.5},
      {27, JointType::kHead, JointType::kHead, 0},
      {28, JointType::kHead, JointType::kHead, 0},
      {29, JointType::kHead, JointType::kHead, 0},
      {30, JointType::kHead, JointType::kHead, 0},
      {31, JointType::kHead, JointType::kHead, 0}};
  json out_frames = json::array();
  for (size_t i = 0; i < frames.size(); ++i) {
    const BodyFrame& f = frames[i];
    json jf;
    jf["frame_id"] = i;
    jf["timestamp_usec"] = (f.t_client_ns + 500) / 1000;
    jf["num_bodies"] = f.bodies.size();
    jf["bodies"] = json::array();
    for (const Body& body : f.bodies) {
      std::array<Eigen::Vector3d, kK4abtJointCount> mm;
      std::array<int, kK4abtJointCount> level{};
      for (JointType j : AllJoints()) {
        const auto k = static_cast<size_t>(K4abtJointOf(j));
        mm[k] = K4abtFromKinect(body.joints[j].position_in_sensor);
        level[k] = K4abtConfidenceOf(body.joints[j].state);
      }
      for (const Made& m : kMade) {
        const auto k = static_cast<size_t>(m.k4abt);
        mm[k] =
            K4abtFromKinect((1 - m.t) * body.joints[m.a].position_in_sensor +
                            m.t * body.joints[m.b].position_in_sensor);
        level[k] = std::min(K4abtConfidenceOf(body.joints[m.a].state),
                            K4abtConfidenceOf(body.joints[m.b].state));
      }
      json jb;
      jb["body_id"] = body.tracking_id;
      jb["joint_positions"] = json::array();
      jb["joint_orientations"] = json::array();
      for (size_t k = 0; k < mm.size(); ++k) {
        jb["joint_positions"].push_back({mm[k].x(), mm[k].y(), mm[k].z()});
        jb["joint_orientations"].push_back({1.0, 0.0, 0.0, 0.0});
      }
      jb["joint_confidence_levels"] = level;
      jf["bodies"].push_back(std::move(jb));
    }
    out_frames.push_back(std::move(jf));
  }
  root["frames"] = std::move(out_frames);
  return root.dump(1) + "\n";
}

}  // namespace trimo
