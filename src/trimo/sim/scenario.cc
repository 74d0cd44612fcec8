#include "trimo/sim/scenario.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>

#include "trimo/formats/asf_amc.h"
#include "trimo/formats/bvh.h"
#include "trimo/formats/c3d.h"
#include "trimo/util/option_check.h"

namespace trimo {
namespace {

using nlohmann::json;

// Reads typed fields out of a JSON object, remembering which keys were
// used so leftovers can be reported.
class Fields {
 public:
  Fields(const json& j, std::string path) : j_(j), path_(std::move(path)) {}

  Status Number(const char* key, double* out) {
    used_.insert(key);
    if (!j_.contains(key)) return Status::Ok();
    const json& v = j_.at(key);
    if (!v.is_number()) return Error(key, "expected a number");
    *out = v.get<double>();
    if (!std::isfinite(*out)) return Error(key, "expected a finite number");
    return Status::Ok();
  }
  Status Integer(const char* key, long long* out) {
    used_.insert(key);
    if (!j_.contains(key)) return Status::Ok();
    const json& v = j_.at(key);
    if (!v.is_number_integer()) return Error(key, "expected an integer");
    *out = v.get<long long>();
    return Status::Ok();
  }
  Status Bool(const char* key, bool* out) {
    used_.insert(key);
    if (!j_.contains(key)) return Status::Ok();
    if (!j_.at(key).is_boolean()) return Error(key, "expected true or false");
    *out = j_.at(key).get<bool>();
    return Status::Ok();
  }
  Status String(const char* key, std::string* out) {
    used_.insert(key);
    if (!j_.contains(key)) return Status::Ok();
    if (!j_.at(key).is_string()) return Error(key, "expected a string");
    *out = j_.at(key).get<std::string>();
    return Status::Ok();
  }
  template <size_t N>
  Status Array(const char* key, std::array<double, N>* out) {
    used_.insert(key);
    if (!j_.contains(key)) return Status::Ok();
    const json& v = j_.at(key);
    if (!v.is_array() || v.size() != N)
      return Error(key, fmt::format("expected an array of {} numbers", N));
    for (size_t i = 0; i < N; ++i) {
      if (!v[i].is_number())
        return Error(key, fmt::format("expected an array of {} numbers", N));
      (*out)[i] = v[i].get<double>();
    }
    return Status::Ok();
  }
  Status Vector3(const char* key, Eigen::Vector3d* out) {
    std::array<double, 3> a{out->x(), out->y(), out->z()};
    TRIMO_RETURN_IF_ERROR(Array(key, &a));
    *out = {a[0], a[1], a[2]};
    return Status::Ok();
  }
  const json* Object(const char* key) {
    used_.insert(key);
    return j_.contains(key) ? &j_.at(key) : nullptr;
  }
  // The object under `key`, if there is one, read by `read(Fields&)` with
  // fields of its own, whose unknown keys are then an error.
  template <class Read>
  Status Section(const char* key, Read read) {
    const json* j = Object(key);
    if (j == nullptr) return Status::Ok();
    if (!j->is_object()) return Error(key, "expected an object");
    Fields g(*j, path_ + key + ".");
    TRIMO_RETURN_IF_ERROR(read(g));
    return g.CheckNoUnknownKeys();
  }
  Status Error(const std::string& key, const std::string& what) const {
    return InvalidArgumentError(fmt::format("{}{}: {}", path_, key, what));
  }
  const std::string& path() const { return path_; }
  Status CheckNoUnknownKeys() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!used_.count(it.key())) {
        return InvalidArgumentError(
            fmt::format("{}{}: unknown key", path_, it.key()));
      }
    }
    return Status::Ok();
  }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

Status ParseSkeleton(Fields& f, SkeletonErrorParams* e) {
  TRIMO_RETURN_IF_ERROR(f.Array("jitter_sigma_m", &e->jitter_sigma_m));
  TRIMO_RETURN_IF_ERROR(
      f.Number("reference_distance_m", &e->reference_distance_m));
  TRIMO_RETURN_IF_ERROR(f.Number("jitter_per_metre", &e->jitter_per_metre));
  TRIMO_RETURN_IF_ERROR(f.Number("jitter_per_speed_s", &e->jitter_per_speed_s));
  TRIMO_RETURN_IF_ERROR(
      f.Array("bias_toward_sensor_m", &e->bias_toward_sensor_m));
  TRIMO_RETURN_IF_ERROR(f.Number("view_bias_sigma_m", &e->view_bias_sigma_m));
  TRIMO_RETURN_IF_ERROR(
      f.Number("view_bone_angle_sigma_deg", &e->view_bone_angle_sigma_deg));
  TRIMO_RETURN_IF_ERROR(
      f.Array("jitter_tail_probability", &e->jitter_tail_probability));
  TRIMO_RETURN_IF_ERROR(f.Number("jitter_tail_scale", &e->jitter_tail_scale));
  TRIMO_RETURN_IF_ERROR(
      f.Number("end_jitter_shared_share", &e->end_jitter_shared_share));
  TRIMO_RETURN_IF_ERROR(f.Number("body_drift_sigma_m", &e->body_drift_sigma_m));
  TRIMO_RETURN_IF_ERROR(
      f.Number("body_drift_time_constant_s", &e->body_drift_time_constant_s));
  TRIMO_RETURN_IF_ERROR(
      f.Array("joint_drift_sigma_m", &e->joint_drift_sigma_m));
  TRIMO_RETURN_IF_ERROR(
      f.Number("joint_drift_time_constant_s", &e->joint_drift_time_constant_s));
  TRIMO_RETURN_IF_ERROR(f.Array("glitch_rate_hz", &e->glitch_rate_hz));
  TRIMO_RETURN_IF_ERROR(
      f.Array("bone_wobble_sigma_deg", &e->bone_wobble_sigma_deg));
  TRIMO_RETURN_IF_ERROR(
      f.Array("bone_wobble_correlation_s", &e->bone_wobble_correlation_s));
  TRIMO_RETURN_IF_ERROR(f.Number("glitch_min_m", &e->glitch_min_m));
  TRIMO_RETURN_IF_ERROR(f.Number("glitch_max_m", &e->glitch_max_m));
  TRIMO_RETURN_IF_ERROR(
      f.Number("glitch_mean_duration_s", &e->glitch_mean_duration_s));
  for (const auto& [key, value] :
       {std::pair<const char*, double*>{"facing_bias_shoulders_deg",
                                        &e->facing_bias_shoulders_deg},
        {"facing_bias_hips_deg", &e->facing_bias_hips_deg},
        {"facing_bias_exponent", &e->facing_bias_exponent},
        {"shoulder_twist_gain", &e->shoulder_twist_gain},
        {"hip_twist_gain", &e->hip_twist_gain},
        {"failure_rate_hz", &e->failure_rate_hz},
        {"failure_hard_rate_hz", &e->failure_hard_rate_hz},
        {"failure_min_m", &e->failure_min_m},
        {"failure_max_m", &e->failure_max_m},
        {"failure_min_s", &e->failure_min_s},
        {"failure_max_s", &e->failure_max_s}}) {
    TRIMO_RETURN_IF_ERROR(f.Number(key, value));
  }
  TRIMO_RETURN_IF_ERROR(
      f.Number("inferred_error_min_m", &e->inferred_error_min_m));
  TRIMO_RETURN_IF_ERROR(
      f.Number("inferred_error_max_m", &e->inferred_error_max_m));
  TRIMO_RETURN_IF_ERROR(f.Bool("swap_when_behind", &e->swap_when_behind));
  double behind_deg = e->behind_angle_rad * 180 / M_PI;
  TRIMO_RETURN_IF_ERROR(f.Number("behind_angle_deg", &behind_deg));
  e->behind_angle_rad = behind_deg * M_PI / 180;
  long long min_joints = e->min_joints_in_view;
  TRIMO_RETURN_IF_ERROR(f.Integer("min_joints_in_view", &min_joints));
  e->min_joints_in_view =
      static_cast<int>(std::clamp<long long>(min_joints, -1, 1000));
  TRIMO_RETURN_IF_ERROR(f.Number("occlusion_margin_m", &e->occlusion_margin_m));
  return Status::Ok();
}

Status ParseParams(Fields& f, SimulationParams* p) {
  TRIMO_RETURN_IF_ERROR(f.Section(
      "skeleton", [&](Fields& g) { return ParseSkeleton(g, &p->skeleton); }));
  TRIMO_RETURN_IF_ERROR(f.Section("timing", [&](Fields& g) -> Status {
    TimingParams& t = p->timing;
    TRIMO_RETURN_IF_ERROR(g.Number("frame_rate_hz", &t.frame_rate_hz));
    TRIMO_RETURN_IF_ERROR(g.Number("capture_jitter_s", &t.capture_jitter_s));
    TRIMO_RETURN_IF_ERROR(g.Number("drop_probability", &t.drop_probability));
    return g.Bool("triggered", &t.triggered);
  }));
  TRIMO_RETURN_IF_ERROR(f.Section("clock", [&](Fields& g) -> Status {
    TRIMO_RETURN_IF_ERROR(g.Number("max_offset_s", &p->clock.max_offset_s));
    return g.Number("drift_sigma_ppm", &p->clock.drift_sigma_ppm);
  }));
  TRIMO_RETURN_IF_ERROR(f.Section("network", [&](Fields& g) -> Status {
    NetworkParams& n = p->network;
    TRIMO_RETURN_IF_ERROR(g.Number("delay_s", &n.delay_s));
    TRIMO_RETURN_IF_ERROR(g.Number("delay_jitter_s", &n.delay_jitter_s));
    TRIMO_RETURN_IF_ERROR(g.Number("stall_probability", &n.stall_probability));
    return g.Number("stall_s", &n.stall_s);
  }));
  return f.Section("depth_noise", [&](Fields& g) -> Status {
    DepthNoiseParams& d = p->depth;
    TRIMO_RETURN_IF_ERROR(g.Number("axial_a_mm", &d.axial_a_mm));
    TRIMO_RETURN_IF_ERROR(g.Number("axial_b_mm", &d.axial_b_mm));
    TRIMO_RETURN_IF_ERROR(g.Number("axial_c_mm", &d.axial_c_mm));
    TRIMO_RETURN_IF_ERROR(g.Number("lateral_sigma_px", &d.lateral_sigma_px));
    TRIMO_RETURN_IF_ERROR(
        g.Number("dropout_probability", &d.dropout_probability));
    TRIMO_RETURN_IF_ERROR(
        g.Number("flying_pixel_edge_m", &d.flying_pixel_edge_m));
    return g.Number("flying_pixel_probability", &d.flying_pixel_probability);
  });
}

std::string Lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

Status Scenario::Check() const {
  TRIMO_RETURN_IF_ERROR(
      CheckOption("seconds", seconds, {0, 24 * 3600, true, false}));
  if (people.empty())
    return InvalidArgumentError("a scenario needs at least one person");
  for (size_t i = 0; i < people.size(); ++i) {
    const PersonScenario& p = people[i];
    TRIMO_RETURN_IF_ERROR(
        CheckOption(fmt::format("people[{}].leave_s", i), p.leave_s,
                    {p.enter_s, OptionRange::kInf, true, false}));
  }
  TRIMO_RETURN_IF_ERROR(CheckOption("depth.every_n_frames",
                                    static_cast<double>(depth.every_n_frames),
                                    OptionRange::NotNegative()));
  TRIMO_RETURN_IF_ERROR(CheckOption(
      "ground_truth_rate_hz", ground_truth_rate_hz, {0, 1000, true, false}));
  return params.Check();
}

StatusOr<Scenario> ParseScenario(const std::string& json_text,
                                 const std::string& name) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    return InvalidArgumentError(
        fmt::format("{}: not valid JSON: {}", name, e.what()));
  }
  if (!j.is_object())
    return InvalidArgumentError(name + ": expected a JSON object");
  Scenario s;
  Fields f(j, name + ": ");
  TRIMO_RETURN_IF_ERROR(f.Number("seconds", &s.seconds));
  long long seed = static_cast<long long>(s.seed);
  TRIMO_RETURN_IF_ERROR(f.Integer("seed", &seed));
  if (seed < 0) return f.Error("seed", "expected a non-negative integer");
  s.seed = static_cast<uint64_t>(seed);
  TRIMO_RETURN_IF_ERROR(f.String("rig", &s.rig));
  std::string model(SensorModelName(s.sensor_model));
  TRIMO_RETURN_IF_ERROR(f.String("sensor_model", &model));
  if (const auto m = SensorModelFromName(model)) {
    s.sensor_model = *m;
    s.params = SimulationParamsFor(*m);  // "params" below change it
  } else {
    return f.Error("sensor_model", "expected kinect_v2 or azure_kinect");
  }
  TRIMO_RETURN_IF_ERROR(
      f.Number("ground_truth_rate_hz", &s.ground_truth_rate_hz));
  if (const json* people = f.Object("people")) {
    if (!people->is_array())
      return f.Error("people", "expected an array of people");
    s.people.clear();
    for (size_t i = 0; i < people->size(); ++i) {
      const std::string path = fmt::format("{}: people[{}]", name, i);
      if (!(*people)[i].is_object())
        return InvalidArgumentError(path + ": expected an object");
      Fields g((*people)[i], path + ".");
      PersonScenario p;
      TRIMO_RETURN_IF_ERROR(g.String("motion", &p.motion));
      std::array<double, 2> pos{0, 0};
      TRIMO_RETURN_IF_ERROR(g.Array("position_xz", &pos));
      p.position_xz = {pos[0], pos[1]};
      TRIMO_RETURN_IF_ERROR(g.Number("heading_deg", &p.heading_deg));
      TRIMO_RETURN_IF_ERROR(g.Number("time_offset_s", &p.time_offset_s));
      TRIMO_RETURN_IF_ERROR(g.Number("enter_s", &p.enter_s));
      TRIMO_RETURN_IF_ERROR(g.Number("leave_s", &p.leave_s));
      TRIMO_RETURN_IF_ERROR(g.CheckNoUnknownKeys());
      s.people.push_back(p);
    }
  }
  TRIMO_RETURN_IF_ERROR(f.Section("wand", [&](Fields& g) -> Status {
    WandSpec wand;
    TRIMO_RETURN_IF_ERROR(g.Bool("waved", &wand.waved));
    TRIMO_RETURN_IF_ERROR(g.Vector3("tip_centre", &wand.tip_centre));
    TRIMO_RETURN_IF_ERROR(g.Vector3("wave_extent", &wand.wave_extent));
    TRIMO_RETURN_IF_ERROR(g.Number("shaft_diameter_m", &wand.shaft_diameter_m));
    TRIMO_RETURN_IF_ERROR(g.Number("shaft_length_m", &wand.shaft_length_m));
    TRIMO_RETURN_IF_ERROR(g.Number("tip_radius_m", &wand.tip_radius_m));
    TRIMO_RETURN_IF_ERROR(g.Number("enter_s", &wand.enter_s));
    TRIMO_RETURN_IF_ERROR(g.Number("leave_s", &wand.leave_s));
    double floor_marks_s = -1;
    TRIMO_RETURN_IF_ERROR(g.Number("floor_marks_at_s", &floor_marks_s));
    if (floor_marks_s >= 0) wand.AddFloorMarks(floor_marks_s);
    s.wand = wand;
    return Status::Ok();
  }));
  TRIMO_RETURN_IF_ERROR(f.Section("depth", [&](Fields& g) -> Status {
    long long every = s.depth.every_n_frames;
    TRIMO_RETURN_IF_ERROR(g.Integer("every_n_frames", &every));
    s.depth.every_n_frames =
        static_cast<int>(std::clamp<long long>(every, -1, 1 << 30));
    TRIMO_RETURN_IF_ERROR(g.Bool("clutter", &s.depth.clutter));
    return g.Bool("people", &s.depth.people);
  }));
  TRIMO_RETURN_IF_ERROR(f.Section(
      "params", [&](Fields& g) { return ParseParams(g, &s.params); }));
  TRIMO_RETURN_IF_ERROR(f.CheckNoUnknownKeys());
  if (const Status why = s.Check(); !why.ok())
    return InvalidArgumentError(fmt::format("{}: {}", name, why.message()));
  return s;
}

StatusOr<Scenario> ReadScenario(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path.string() + ": cannot open scenario file");
  const std::string text((std::istreambuf_iterator<char>(in)),
                         std::istreambuf_iterator<char>());
  return ParseScenario(text, path.string());
}

StatusOr<Rig> RigOf(const Scenario& scenario) {
  TRIMO_ASSIGN_OR_RETURN(Rig rig, LoadRig(scenario.rig));
  const bool file =
      Lower(std::filesystem::path(scenario.rig).extension().string()) ==
      ".json";
  for (VirtualSensor& v : rig.sensors) {
    if (file) {
      v.model = scenario.sensor_model;
    } else {
      SetSensorModel(scenario.sensor_model, &v);
    }
  }
  return rig;
}

StatusOr<Rig> LoadRig(const std::string& preset_or_path) {
  if (Lower(std::filesystem::path(preset_or_path).extension().string()) !=
      ".json") {
    return MakeRigPreset(preset_or_path);
  }
  std::ifstream in(preset_or_path, std::ios::binary);
  if (!in) return NotFoundError(preset_or_path + ": cannot open rig file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    return InvalidArgumentError(
        fmt::format("{}: not valid JSON: {}", preset_or_path, e.what()));
  }
  if (!j.is_object())
    return InvalidArgumentError(preset_or_path + ": expected a JSON object");
  Rig rig;
  Fields f(j, preset_or_path + ": ");
  rig.name = std::filesystem::path(preset_or_path).stem().string();
  TRIMO_RETURN_IF_ERROR(f.String("name", &rig.name));
  const json* sensors = f.Object("sensors");
  if (sensors == nullptr || !sensors->is_array() || sensors->empty()) {
    return f.Error("sensors", "expected a non-empty array of sensors");
  }
  TRIMO_RETURN_IF_ERROR(f.CheckNoUnknownKeys());
  std::set<uint32_t> ids;
  for (size_t i = 0; i < sensors->size(); ++i) {
    const std::string path = fmt::format("{}: sensors[{}]", preset_or_path, i);
    if (!(*sensors)[i].is_object())
      return InvalidArgumentError(path + ": expected an object");
    Fields g((*sensors)[i], path + ".");
    VirtualSensor s;
    long long id = static_cast<long long>(i) + 1;
    TRIMO_RETURN_IF_ERROR(g.Integer("id", &id));
    if (id < 1 || id > 65535)
      return g.Error("id", "expected an integer 1 to 65535");
    s.id = static_cast<uint32_t>(id);
    if (!ids.insert(s.id).second)
      return g.Error("id", fmt::format("sensor id {} used twice", id));
    Eigen::Vector3d pos(std::nan(""), 0, 0), look(0, 1.0, 0);
    TRIMO_RETURN_IF_ERROR(g.Vector3("position", &pos));
    if (std::isnan(pos.x()))
      return g.Error("position", "required: [x, y, z] in metres");
    TRIMO_RETURN_IF_ERROR(g.Vector3("look_at", &look));
    if ((look - pos).norm() < 1e-6)
      return g.Error("look_at", "must differ from position");
    double roll_deg = 0;
    TRIMO_RETURN_IF_ERROR(g.Number("roll_deg", &roll_deg));
    const Rigid3 l = LookAt(pos, look);
    s.world_from_sensor = Rigid3(
        l.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(
                         roll_deg * M_PI / 180, Eigen::Vector3d::UnitZ())),
        pos);
    TRIMO_RETURN_IF_ERROR(g.Number("min_range_m", &s.min_range_m));
    TRIMO_RETURN_IF_ERROR(g.Number("max_range_m", &s.max_range_m));
    TRIMO_RETURN_IF_ERROR(g.Section("intrinsics", [&](Fields& h) -> Status {
      TRIMO_RETURN_IF_ERROR(h.Number("fx", &s.camera.fx));
      TRIMO_RETURN_IF_ERROR(h.Number("fy", &s.camera.fy));
      TRIMO_RETURN_IF_ERROR(h.Number("cx", &s.camera.cx));
      TRIMO_RETURN_IF_ERROR(h.Number("cy", &s.camera.cy));
      long long w = s.camera.width, hgt = s.camera.height;
      TRIMO_RETURN_IF_ERROR(h.Integer("width", &w));
      TRIMO_RETURN_IF_ERROR(h.Integer("height", &hgt));
      if (w < 16 || w > 8192 || hgt < 16 || hgt > 8192) {
        return h.Error("width",
                       "image size must be 16 to 8192 pixels each way");
      }
      if (!(s.camera.fx > 0 && s.camera.fy > 0))
        return h.Error("fx", "focal lengths must be positive");
      s.camera.width = static_cast<int>(w);
      s.camera.height = static_cast<int>(hgt);
      return Status::Ok();
    }));
    if (!(s.min_range_m >= 0 && s.max_range_m > s.min_range_m)) {
      return g.Error("max_range_m", "need 0 <= min_range_m < max_range_m");
    }
    TRIMO_RETURN_IF_ERROR(g.CheckNoUnknownKeys());
    rig.sensors.push_back(s);
  }
  return rig;
}

StatusOr<std::shared_ptr<const MotionSource>> LoadMotion(
    const std::string& name_or_path) {
  if (auto m = MakeParametricMotion(name_or_path))
    return std::shared_ptr<const MotionSource>(std::move(m));
  const std::string ext =
      Lower(std::filesystem::path(name_or_path).extension().string());
  if (ext == ".bvh") {
    TRIMO_ASSIGN_OR_RETURN(MotionClip clip, ReadBvhMotion(name_or_path));
    return std::shared_ptr<const MotionSource>(
        std::make_shared<ClipMotion>(clip));
  }
  if (ext == ".c3d") {
    TRIMO_ASSIGN_OR_RETURN(MotionClip clip, ReadC3dMotion(name_or_path));
    return std::shared_ptr<const MotionSource>(
        std::make_shared<ClipMotion>(clip));
  }
  if (ext == ".amc") {
    TRIMO_ASSIGN_OR_RETURN(MotionClip clip, ReadAsfAmcMotion(name_or_path));
    return std::shared_ptr<const MotionSource>(
        std::make_shared<ClipMotion>(clip));
  }
  return InvalidArgumentError(fmt::format(
      "unknown motion '{}' (parametric: {}; or a .bvh, .amc or .c3d "
      "file)",
      name_or_path, fmt::join(ParametricMotionNames(), ", ")));
}

StatusOr<Scene> BuildScene(const Scenario& scenario) {
  Scene scene;
  for (size_t i = 0; i < scenario.people.size(); ++i) {
    const PersonScenario& p = scenario.people[i];
    auto motion = LoadMotion(p.motion);
    if (!motion.ok())
      return motion.status().WithContext(fmt::format("people[{}]", i));
    PersonSpec spec;
    spec.motion = *motion;
    spec.position_xz = p.position_xz;
    spec.heading_rad = p.heading_deg * M_PI / 180;
    spec.time_offset_s = p.time_offset_s;
    spec.enter_s = p.enter_s;
    spec.leave_s = p.leave_s;
    scene.AddPerson(spec);
  }
  if (scenario.wand) scene.SetWand(*scenario.wand);
  return scene;
}

}  // namespace trimo
