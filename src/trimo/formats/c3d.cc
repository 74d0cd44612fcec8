#include "trimo/formats/c3d.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

#include "trimo/formats/kinect_mapping.h"
#include "trimo/util/file_check.h"

namespace trimo {
namespace {

constexpr size_t kBlock = 512;
constexpr uint8_t kKey = 0x50;
constexpr uint8_t kIntel = 84, kDec = 85, kMips = 86;
constexpr int kMaxFrames = 65535;

// Little-endian (Intel) words.
void PutI16(std::string* b, size_t at, int v) {
  const uint16_t u = static_cast<uint16_t>(v);
  (*b)[at] = static_cast<char>(u & 0xFF);
  (*b)[at + 1] = static_cast<char>(u >> 8);
}
void PutF32(std::string* b, size_t at, float v) {
  uint32_t u = 0;
  std::memcpy(&u, &v, 4);
  for (int k = 0; k < 4; ++k)
    (*b)[at + static_cast<size_t>(k)] =
        static_cast<char>((u >> (8 * k)) & 0xFF);
}
void AppendF32(std::string* b, float v) {
  b->append(4, '\0');
  PutF32(b, b->size() - 4, v);
}
uint8_t U8(const std::string& b, size_t at) {
  return static_cast<uint8_t>(b[at]);
}
int I8(const std::string& b, size_t at) {
  return static_cast<int8_t>(static_cast<uint8_t>(b[at]));
}
int I16(const std::string& b, size_t at) {
  return static_cast<int16_t>(
      static_cast<uint16_t>(U8(b, at) | (U8(b, at + 1) << 8)));
}
int U16(const std::string& b, size_t at) {
  return U8(b, at) | (U8(b, at + 1) << 8);
}
float F32(const std::string& b, size_t at) {
  uint32_t u = 0;
  for (int k = 0; k < 4; ++k)
    u |= static_cast<uint32_t>(U8(b, at + static_cast<size_t>(k))) << (8 * k);
  float v = 0;
  std::memcpy(&v, &u, 4);
  return v;
}

// The parameter section's items: groups and parameters, each with the
// offset word that points (relative to itself) to the next item.
class ParameterWriter {
 public:
  void Group(int id, const std::string& name, const std::string& description) {
    Begin(name, -id);
    Describe(description);
  }
  // type: -1 char, 1 byte, 2 int16, 4 float; `data` already encoded.
  void Parameter(int group, const std::string& name, int type,
                 const std::vector<int>& dims, const std::string& data,
                 const std::string& description) {
    Begin(name, group);
    items_.push_back(static_cast<char>(static_cast<int8_t>(type)));
    items_.push_back(static_cast<char>(dims.size()));
    for (int d : dims) items_.push_back(static_cast<char>(d));
    items_ += data;
    Describe(description);
  }
  void Int(int group, const std::string& name, int value,
           const std::string& description) {
    std::string d(2, '\0');
    PutI16(&d, 0, value);
    Parameter(group, name, 2, {}, d, description);
  }
  void Ints(int group, const std::string& name, const std::vector<int>& values,
            const std::string& description) {
    std::string d(2 * values.size(), '\0');
    for (size_t i = 0; i < values.size(); ++i) PutI16(&d, 2 * i, values[i]);
    Parameter(group, name, 2, {static_cast<int>(values.size())}, d,
              description);
  }
  void Float(int group, const std::string& name, float value,
             const std::string& description) {
    std::string d;
    AppendF32(&d, value);
    Parameter(group, name, 4, {}, d, description);
  }
  // A char array of `strings.size()` entries, each padded to `width`.
  void Strings(int group, const std::string& name,
               const std::vector<std::string>& strings, int width,
               const std::string& description) {
    std::string d;
    for (const std::string& s : strings) {
      std::string cell = s.substr(0, static_cast<size_t>(width));
      cell.resize(static_cast<size_t>(width), ' ');
      d += cell;
    }
    Parameter(group, name, -1, {width, static_cast<int>(strings.size())}, d,
              description);
  }
  void String(int group, const std::string& name, const std::string& value,
              const std::string& description) {
    Parameter(group, name, -1, {static_cast<int>(value.size())}, value,
              description);
  }
  // The items, the last one's offset 0 (the end).
  std::string Finish() {
    if (offset_at_ != std::string::npos) PutI16(&items_, offset_at_, 0);
    return items_;
  }

 private:
  void Begin(const std::string& name, int id) {
    const size_t start = items_.size();
    if (offset_at_ != std::string::npos)
      PutI16(&items_, offset_at_, static_cast<int>(start - offset_at_));
    items_.push_back(static_cast<char>(name.size()));
    items_.push_back(static_cast<char>(static_cast<int8_t>(id)));
    items_ += name;
    offset_at_ = items_.size();
    items_.append(2, '\0');
  }
  void Describe(const std::string& description) {
    items_.push_back(static_cast<char>(description.size()));
    items_ += description;
  }
  std::string items_;
  size_t offset_at_ = std::string::npos;
};

struct RawParameter {
  int type = 0;
  std::vector<int> dims;
  std::string data;
};

}  // namespace

std::string FormatC3d(const UniformTrack& track) {
  const int points = kJointCount;
  const int frames = static_cast<int>(track.frames.size());
  const float scale = -1.0f;  // float data; residuals in whole mm
  std::vector<std::string> labels;
  for (JointType j : AllJoints()) labels.emplace_back(JointName(j));
  // Filled in one go: GCC 12 at -O3 takes a push_back of a string literal
  // for an out-of-bounds copy (-Warray-bounds, a false positive).
  const std::vector<std::string> descriptions(
      labels.size(), std::string("Kinect v2 joint, fused by trimo"));
  // The parameter section's size does not depend on DATA_START's value:
  // write it once to learn its length, then with the real value.
  auto parameters = [&](int data_start) {
    ParameterWriter w;
    w.Group(1, "POINT", "3D point parameters");
    w.Int(1, "USED", points, "number of points");
    w.Float(1, "SCALE", scale, "negative: floating-point data");
    w.Float(1, "RATE", static_cast<float>(track.rate_hz), "frames per second");
    w.Int(1, "DATA_START", data_start, "first block of the point data");
    w.Int(1, "FRAMES", frames, "number of frames");
    w.Strings(1, "LABELS", labels, 16, "point labels");
    w.Strings(1, "DESCRIPTIONS", descriptions, 32, "point descriptions");
    w.String(1, "UNITS", "mm", "units of the point data");
    w.String(1, "X_SCREEN", "+X", "screen x axis");
    w.String(1, "Y_SCREEN", "+Y", "screen y axis: up");
    w.Group(2, "ANALOG", "analog data parameters");
    w.Int(2, "USED", 0, "number of analog channels");
    w.Float(2, "RATE", static_cast<float>(track.rate_hz), "samples per second");
    w.Group(3, "TRIAL", "trial parameters");
    w.Ints(3, "ACTUAL_START_FIELD", {1, 0}, "first frame");
    w.Ints(3, "ACTUAL_END_FIELD", {frames & 0xFFFF, frames >> 16},
           "last frame");
    return w.Finish();
  };
  const size_t section = 4 + parameters(0).size();
  const int parameter_blocks =
      static_cast<int>((section + kBlock - 1) / kBlock);
  const int data_start = 2 + parameter_blocks;

  std::string out(kBlock, '\0');
  out[0] = 2;  // the parameter section starts at block 2
  out[1] = static_cast<char>(kKey);
  PutI16(&out, 2, points);
  PutI16(&out, 4, 0);  // analog measurements per frame
  PutI16(&out, 6, 1);  // first frame
  PutI16(&out, 8, frames);
  PutI16(&out, 10, 0);  // interpolation gap
  PutF32(&out, 12, scale);
  PutI16(&out, 16, data_start);
  PutI16(&out, 18, 0);  // analog samples per frame
  PutF32(&out, 20, static_cast<float>(track.rate_hz));

  std::string params(4, '\0');
  params[0] = 1;
  params[1] = static_cast<char>(kKey);
  params[2] = static_cast<char>(parameter_blocks);
  params[3] = static_cast<char>(kIntel);
  params += parameters(data_start);
  params.resize(static_cast<size_t>(parameter_blocks) * kBlock, '\0');
  out += params;

  for (size_t f = 0; f < track.frames.size(); ++f) {
    for (size_t j = 0; j < kJointCount; ++j) {
      const auto& p = track.frames[f][j];
      if (!p) {
        for (int k = 0; k < 3; ++k) AppendF32(&out, 0.0f);
        AppendF32(&out, -1.0f);  // invalid
        continue;
      }
      const Eigen::Vector3d mm = *p * 1000.0;
      for (int k = 0; k < 3; ++k) AppendF32(&out, static_cast<float>(mm[k]));
      const double sigma_mm =
          f < track.sigma_m.size() ? track.sigma_m[f][j] * 1000.0 : 0.0;
      const int residual =
          std::clamp(static_cast<int>(std::lround(sigma_mm)), 1, 255);
      const int views = f < track.views.size() ? track.views[f][j] : 0;
      const int cameras = (1 << std::clamp(views, 0, 7)) - 1;
      AppendF32(&out, static_cast<float>((cameras << 8) | residual));
    }
  }
  out.resize((out.size() + kBlock - 1) / kBlock * kBlock, '\0');
  return out;
}

Status WriteC3d(const UniformTrack& track, const std::filesystem::path& path) {
  if (track.frames.size() > static_cast<size_t>(kMaxFrames)) {
    return InvalidArgumentError(fmt::format(
        "{} frames: a C3D header holds at most {} (export a shorter span or "
        "a lower --rate)",
        track.frames.size(), kMaxFrames));
  }
  std::ofstream file(path, std::ios::binary);
  if (!file)
    return InvalidArgumentError(path.string() + ": cannot open for writing");
  const std::string bytes = FormatC3d(track);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.close();
  if (!file) return InternalError(path.string() + ": write failed");
  return Status::Ok();
}

bool LooksLikeC3d(const std::filesystem::path& path) {
  // The header's key, and the parameter section's key and processor type
  // where the header says it starts: a text file whose second character
  // is 'P' is not taken for one.
  std::ifstream file(path, std::ios::binary);
  char head[2] = {};
  if (!file.read(head, 2)) return false;
  const uint8_t block = static_cast<uint8_t>(head[0]);
  if (static_cast<uint8_t>(head[1]) != kKey || block < 2) return false;
  file.seekg(static_cast<std::streamoff>((block - 1) * kBlock));
  char section[4] = {};
  if (!file.read(section, 4)) return false;
  const uint8_t processor = static_cast<uint8_t>(section[3]);
  return processor >= kIntel && processor <= kMips;
}

StatusOr<C3dPoints> ParseC3d(const std::string& b, const std::string& name) {
  auto error = [&](const std::string& what) {
    return InvalidArgumentError(fmt::format("{}: {}", name, what));
  };
  if (b.size() < kBlock)
    return error("not a C3D file: shorter than its 512-byte header");
  if (U8(b, 1) != kKey) {
    return error(fmt::format(
        "not a C3D file: the header's second byte is 0x{:02x}, not 0x50",
        U8(b, 1)));
  }
  const size_t param_at = (static_cast<size_t>(U8(b, 0)) - 1) * kBlock;
  if (U8(b, 0) < 2 || param_at + 4 > b.size())
    return error(fmt::format(
        "the parameter section (block {}) lies outside the file", U8(b, 0)));
  const uint8_t processor = U8(b, param_at + 3);
  if (processor == kDec || processor == kMips) {
    return error(fmt::format(
        "{} byte order is not supported (only Intel, processor type 84)",
        processor == kDec ? "DEC" : "MIPS"));
  }
  if (processor != kIntel)
    return error(fmt::format(
        "unknown processor type {} in the parameter section", processor));

  // The parameters, by "GROUP:NAME".
  std::map<int, std::string> groups;
  std::map<std::string, RawParameter> raw;
  std::vector<std::pair<int, std::pair<std::string, RawParameter>>> pending;
  size_t at = param_at + 4;
  const size_t section_end = std::min(
      b.size(), param_at + std::max<size_t>(1, U8(b, param_at + 2)) * kBlock);
  for (int items = 0; items < 100000; ++items) {
    if (at + 2 > section_end) break;
    const int name_len = std::abs(I8(b, at));
    const int id = I8(b, at + 1);
    if (name_len == 0 || id == 0) break;
    const size_t offset_at = at + 2 + static_cast<size_t>(name_len);
    if (offset_at + 2 > section_end)
      return error(fmt::format(
          "parameter section: the item at byte {} runs past its end", at));
    const std::string item_name =
        b.substr(at + 2, static_cast<size_t>(name_len));
    const int offset = I16(b, offset_at);
    if (id < 0) {
      groups[-id] = item_name;
    } else {
      size_t p = offset_at + 2;
      if (p + 2 > section_end)
        return error(fmt::format("parameter {} runs past the parameter section",
                                 item_name));
      RawParameter r;
      r.type = I8(b, p);
      const int ndims = U8(b, p + 1);
      p += 2;
      if (p + static_cast<size_t>(ndims) > section_end)
        return error(fmt::format("parameter {} runs past the parameter section",
                                 item_name));
      size_t count = 1;
      for (int d = 0; d < ndims; ++d) {
        r.dims.push_back(U8(b, p + static_cast<size_t>(d)));
        count *= static_cast<size_t>(r.dims.back());
      }
      p += static_cast<size_t>(ndims);
      const size_t size = count * static_cast<size_t>(std::abs(r.type));
      if (r.type != -1 && r.type != 1 && r.type != 2 && r.type != 4)
        return error(
            fmt::format("parameter {} has data type {}, not -1, 1, 2 or 4",
                        item_name, r.type));
      if (p + size > section_end)
        return error(fmt::format(
            "parameter {}'s data runs past the parameter section", item_name));
      r.data = b.substr(p, size);
      pending.push_back({id, {item_name, r}});
    }
    if (offset <= 0) break;
    at = offset_at + static_cast<size_t>(offset);
  }
  for (auto& [gid, item] : pending) {
    auto g = groups.find(gid);
    if (g != groups.end()) raw[g->second + ":" + item.first] = item.second;
  }
  auto number = [&](const std::string& key) -> std::optional<double> {
    auto it = raw.find(key);
    if (it == raw.end() || it->second.data.empty()) return std::nullopt;
    const RawParameter& r = it->second;
    if (r.type == 2 && r.data.size() >= 2) return I16(r.data, 0);
    if (r.type == 4 && r.data.size() >= 4) return F32(r.data, 0);
    if (r.type == 1) return U8(r.data, 0);
    return std::nullopt;
  };

  C3dPoints out;
  const int points = U16(b, 2);
  out.analog_per_frame = U16(b, 4);
  out.first_frame = U16(b, 6);
  const int last_frame = U16(b, 8);
  out.scale = F32(b, 12);
  out.float_format = out.scale < 0;
  const int data_start = U16(b, 16);
  out.rate_hz = F32(b, 20);
  if (auto r = number("POINT:RATE"); r && *r > 0) out.rate_hz = *r;
  if (auto s = number("POINT:SCALE")) {
    out.scale = *s;
    out.float_format = *s < 0;
  }
  if (!(out.rate_hz > 0 && std::isfinite(out.rate_hz)))
    return error(
        fmt::format("frame rate {} is not a positive number", out.rate_hz));
  if (auto it = raw.find("POINT:UNITS"); it != raw.end()) {
    out.units = it->second.data;
    out.units.erase(out.units.find_last_not_of(' ') + 1);
  }
  auto text = [&](const std::string& key) {
    auto it = raw.find(key);
    if (it == raw.end() || it->second.type != -1) return std::string();
    std::string v = it->second.data;
    v.erase(v.find_last_not_of(' ') + 1);
    return v;
  };
  out.x_screen = text("POINT:X_SCREEN");
  out.y_screen = text("POINT:Y_SCREEN");
  if (auto it = raw.find("POINT:LABELS");
      it != raw.end() && it->second.type == -1 && !it->second.dims.empty()) {
    const size_t width = static_cast<size_t>(it->second.dims[0]);
    for (size_t k = 0; width > 0 && (k + 1) * width <= it->second.data.size();
         ++k) {
      std::string label = it->second.data.substr(k * width, width);
      label.erase(label.find_last_not_of(' ') + 1);
      out.labels.push_back(label);
    }
  }
  out.labels.resize(static_cast<size_t>(points));
  for (size_t k = 0; k < out.labels.size(); ++k) {
    if (out.labels[k].empty()) out.labels[k] = fmt::format("point{}", k + 1);
  }
  const int frames =
      last_frame >= out.first_frame ? last_frame - out.first_frame + 1 : 0;
  const size_t word = out.float_format ? 4 : 2;
  const size_t frame_bytes = (static_cast<size_t>(points) * 4 +
                              static_cast<size_t>(out.analog_per_frame)) *
                             word;
  if (data_start < 2)
    return error(
        fmt::format("data start block {} is not after the header", data_start));
  const size_t data_at = (static_cast<size_t>(data_start) - 1) * kBlock;
  if (data_at > b.size() ||
      (frame_bytes > 0 &&
       static_cast<size_t>(frames) > (b.size() - data_at) / frame_bytes)) {
    const size_t have = data_at > b.size() || frame_bytes == 0
                            ? 0
                            : (b.size() - data_at) / frame_bytes;
    return error(
        fmt::format("the file ends after {} of its {} frames", have, frames));
  }
  const double unit_scale = std::abs(out.scale);
  out.frames.resize(static_cast<size_t>(frames));
  out.residuals.resize(static_cast<size_t>(frames));
  size_t p = data_at;
  for (int f = 0; f < frames; ++f) {
    auto& row = out.frames[static_cast<size_t>(f)];
    auto& res = out.residuals[static_cast<size_t>(f)];
    row.resize(static_cast<size_t>(points));
    res.assign(static_cast<size_t>(points), -1.0);
    for (int k = 0; k < points; ++k) {
      double xyz[3];
      int fourth = 0;
      if (out.float_format) {
        for (int a = 0; a < 3; ++a)
          xyz[a] = F32(b, p + 4 * static_cast<size_t>(a));
        const float w = F32(b, p + 12);
        fourth = std::isfinite(w) ? static_cast<int>(std::lround(w)) : -1;
      } else {
        for (int a = 0; a < 3; ++a)
          xyz[a] = I16(b, p + 2 * static_cast<size_t>(a)) * unit_scale;
        fourth = I16(b, p + 6);
      }
      p += 4 * word;
      if (fourth < 0) continue;  // invalid point
      const Eigen::Vector3d v(xyz[0], xyz[1], xyz[2]);
      if (!v.allFinite()) continue;
      row[static_cast<size_t>(k)] = v;
      res[static_cast<size_t>(k)] = (fourth & 0xFF) * unit_scale;
    }
    p += static_cast<size_t>(out.analog_per_frame) * word;
  }
  return out;
}

StatusOr<C3dPoints> ReadC3d(const std::filesystem::path& path) {
  TRIMO_RETURN_IF_ERROR(CheckRegularFile(path));
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFoundError(path.string() + ": cannot open");
  const std::string bytes((std::istreambuf_iterator<char>(file)),
                          std::istreambuf_iterator<char>());
  return ParseC3d(bytes, path.string());
}

namespace {

// "+Y", "-z", ... as a unit vector; nothing for anything else.
std::optional<Eigen::Vector3d> ScreenAxis(const std::string& s) {
  if (s.size() != 2 || (s[0] != '+' && s[0] != '-')) return std::nullopt;
  const int axis = std::toupper(static_cast<unsigned char>(s[1])) - 'X';
  if (axis < 0 || axis > 2) return std::nullopt;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v[axis] = s[0] == '+' ? 1 : -1;
  return v;
}

}  // namespace

StatusOr<MotionClip> C3dToMotion(const C3dPoints& c3d, std::string name,
                                 const MotionReadOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  auto error = [&](const std::string& what) {
    return InvalidArgumentError(fmt::format("{}: {}", name, what));
  };
  // Vicon and Qualisys prefix labels with the subject ("Anna:HeadTop").
  std::vector<std::string> labels;
  for (const std::string& l : c3d.labels)
    labels.push_back(
        l.substr(l.find(':') == std::string::npos ? 0 : l.find(':') + 1));
  auto mapper = KinectMapper::ForSkeleton(labels);
  if (!mapper.ok())
    return error(fmt::format(
        "its {} points ({}{}) are not joint centres trimo "
        "can map: {}",
        labels.size(),
        fmt::join(labels.begin(),
                  labels.begin() + static_cast<std::ptrdiff_t>(
                                       std::min<size_t>(labels.size(), 6)),
                  ", "),
        labels.size() > 6 ? ", ..." : "", mapper.status().message()));
  double metres = options.metres_per_unit;
  if (metres <= 0) {
    std::string u = c3d.units;
    std::transform(u.begin(), u.end(), u.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (u == "mm") {
      metres = 0.001;
    } else if (u == "cm") {
      metres = 0.01;
    } else if (u == "m") {
      metres = 1;
    } else {
      return error(
          fmt::format("POINT:UNITS is '{}', not mm, cm or m", c3d.units));
    }
  }
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  if (!c3d.y_screen.empty()) {
    auto axis = ScreenAxis(c3d.y_screen);
    if (!axis)
      return error(
          fmt::format("POINT:Y_SCREEN is '{}', not an axis such as "
                      "+Y or +Z",
                      c3d.y_screen));
    up = *axis;
  }
  const Eigen::Matrix3d to_world =
      (metres * Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitY())
                    .toRotationMatrix());

  if (c3d.frames.size() < 2)
    return error(
        fmt::format("{} frames: a motion needs at least 2", c3d.frames.size()));

  // Each point's track with its gaps filled linearly (held at the ends).
  const size_t n = c3d.frames.size();
  std::vector<std::vector<Eigen::Vector3d>> filled(
      labels.size(), std::vector<Eigen::Vector3d>(n));
  std::vector<bool> present(labels.size(), false);
  for (size_t k = 0; k < labels.size(); ++k) {
    std::optional<size_t> last;
    for (size_t f = 0; f < n; ++f) {
      const auto& p = c3d.frames[f][k];
      if (!p) continue;
      filled[k][f] = to_world * *p;
      if (!last) {
        for (size_t g = 0; g < f; ++g) filled[k][g] = filled[k][f];
      } else {
        for (size_t g = *last + 1; g < f; ++g) {
          const double t =
              static_cast<double>(g - *last) / static_cast<double>(f - *last);
          filled[k][g] = (1 - t) * filled[k][*last] + t * filled[k][f];
        }
      }
      last = f;
    }
    if (last) {
      for (size_t g = *last + 1; g < n; ++g) filled[k][g] = filled[k][*last];
      present[k] = true;
    }
  }
  MotionClip clip;
  clip.name = std::move(name);
  clip.frame_rate_hz = c3d.rate_hz;
  std::vector<Eigen::Vector3d> points(labels.size());
  for (size_t f = 0; f < n; ++f) {
    for (size_t k = 0; k < labels.size(); ++k) points[k] = filled[k][f];
    clip.frames.push_back(mapper->Map(points));
  }
  // A point the mapping uses but the file never has would put a joint on
  // the origin: name it. The mapping is linear in the points, so a point is
  // used if moving it alone moves a joint.
  for (size_t k = 0; k < labels.size(); ++k) {
    if (present[k]) continue;
    points.assign(labels.size(), Eigen::Vector3d::Zero());
    const JointPositions still = mapper->Map(points);
    points[k] = Eigen::Vector3d::Ones();
    const JointPositions moved = mapper->Map(points);
    for (JointType j : AllJoints()) {
      if (still[Index(j)] != moved[Index(j)])
        return error(
            fmt::format("point {} (for the Kinect joint {}) has no "
                        "valid sample in any frame",
                        c3d.labels[k], JointName(j)));
    }
  }
  const double height = HeadToFootHeight(clip.frames.front());
  if (!(height > 0.8 && height < 2.4))
    return error(fmt::format(
        "head to foot {:.2f} m in the first frame: not a person standing "
        "upright in {} (check POINT:UNITS and POINT:Y_SCREEN)",
        height, c3d.units.empty() ? "the given units" : c3d.units));
  return clip;
}

StatusOr<MotionClip> ReadC3dMotion(const std::filesystem::path& path,
                                   const MotionReadOptions& options) {
  TRIMO_ASSIGN_OR_RETURN(C3dPoints c3d, ReadC3d(path));
  return C3dToMotion(c3d, path.filename().string(), options);
}

}  // namespace trimo
