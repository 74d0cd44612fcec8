#include "trimo/report/session_report.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "trimo/formats/export.h"
#include "trimo/formats/ground_truth.h"
#include "trimo/protocol/convert.h"
#include "trimo/sync/clock_sync.h"
#include "trimo/util/atomic_file.h"
#include "trimo/util/option_check.h"
#include "trimo/util/quantile.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using C = Coordinate;

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        // Control characters from a damaged file never reach the page.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t')
          out += "?";
        else
          out += c;
    }
  }
  return out;
}

StatusOr<std::string> ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return NotFoundError(fmt::format(
        "{} is missing: the report's charts come from uPlot, which "
        "scripts/install-deps.sh installs (npm) and the package ships",
        path.string()));
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

double AngleBetween(const Rigid3& a, const Rigid3& b) {
  return a.rotation.angularDistance(b.rotation);
}

// The gait's numbers as a JSON object for the page.
nlohmann::json GaitJson(const GaitAnalysis& g) {
  const GaitParameters& p = g.parameters;
  nlohmann::json j = {{"strides", p.strides},
                      {"cadence_steps_per_min", p.cadence_steps_per_min},
                      {"stride_time_s", p.stride_time_s},
                      {"stride_length_m", p.stride_length_m},
                      {"step_length_m", p.step_length_m},
                      {"stance_share", p.stance_share},
                      {"walking_speed_mps", p.walking_speed_mps}};
  nlohmann::json curves = nlohmann::json::array();
  for (const CycleCurve& c : g.curves) {
    curves.push_back({{"coordinate", CoordinateName(c.coordinate)},
                      {"side", BodySideName(c.side)},
                      {"strides", c.strides},
                      {"mean", c.mean_deg},
                      {"std", c.std_deg}});
  }
  j["curves"] = curves;
  return j;
}

}  // namespace

Status SessionReportOptions::Check() const {
  return CheckOption("rate_hz", rate_hz, {0, 1000, true, false});
}

StatusOr<SessionReport> AnalyseSession(const RecordingContents& recording,
                                       const std::string& file,
                                       const SessionReportOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  SessionReport r;
  r.file = file;
  r.description = recording.header.description();
  r.tail_problem = recording.tail_problem;
  r.rate_hz = options.rate_hz;
  const RecordingSummary summary = Summarize(recording);
  r.records = summary.records;
  r.duration_s = summary.duration_s;
  r.world_frame = summary.world_frame;
  r.world_frame_description = summary.world_frame_description;

  std::map<uint32_t, SensorReport> sensors;
  std::map<uint32_t, std::vector<double>> latencies;
  std::map<uint32_t, ClockSync> clocks;
  int64_t last_t_ns = 0;
  GroundTruthTrack truth;
  std::set<std::string> methods;
  for (const wire::RecordEntry& e : recording.entries) {
    last_t_ns = std::max(last_t_ns, e.t_server_ns());
    if (e.has_message() && e.message().has_time_sync_reply()) {
      const wire::TimeSyncReply& t = e.message().time_sync_reply();
      clocks[e.sensor_id()].Add({t.t1_server_ns(), t.t2_client_ns(),
                                 t.t3_client_ns(), e.t_server_ns()});
      ++sensors[e.sensor_id()].sync_exchanges;
    } else if (e.has_sensor_truth()) {
      SensorReport& s = sensors[e.sensor_truth().sensor_id()];
      s.true_pose = FromWire(e.sensor_truth().world_from_sensor());
    } else if (e.has_sensor_pose()) {
      SensorReport& s = sensors[e.sensor_pose().sensor_id()];
      if (!e.sensor_pose().removed())
        s.pose = FromWire(e.sensor_pose().world_from_sensor());
    } else if (e.has_ground_truth()) {
      truth.Add(e.ground_truth());
    } else if (e.has_fused()) {
      methods.insert(e.fused().method());
    } else if (e.has_message() && e.message().has_handshake()) {
      const wire::Handshake& h = e.message().handshake();
      if (h.sensor().has_simulated_truth()) {
        sensors[h.sensor_id()].true_pose =
            FromWire(h.sensor().simulated_truth().world_from_sensor());
      }
    } else if (e.has_message() && e.message().has_body_frame() &&
               e.t_capture_server_ns() != 0) {
      latencies[e.sensor_id()].push_back(
          NanosToSeconds(e.t_server_ns() - e.t_capture_server_ns()));
    }
  }
  for (const auto& [id, n] : summary.body_frames_by_sensor) {
    sensors[id].body_frames = n;
    if (r.duration_s > 0)
      sensors[id].frame_rate_hz = static_cast<double>(n) / r.duration_s;
  }
  for (auto& [id, s] : sensors) {
    s.id = id;
    if (s.pose && s.true_pose) {
      s.position_error_m =
          (s.pose->translation - s.true_pose->translation).norm();
      s.angle_error_rad = AngleBetween(*s.pose, *s.true_pose);
    }
    if (auto it = clocks.find(id); it != clocks.end() && it->second.ready()) {
      s.clock_offset_s = it->second.OffsetAt(last_t_ns) * 1e-9;
      s.clock_drift = it->second.drift();
      s.sync_bound_s = static_cast<double>(it->second.ErrorBoundNs()) * 1e-9;
    }
    if (auto it = latencies.find(id); it != latencies.end()) {
      s.latency_p50_s = Quantile(it->second, 0.5);
      s.latency_p95_s = Quantile(it->second, 0.95);
    }
    r.sensors.push_back(s);
  }

  TRIMO_ASSIGN_OR_RETURN(const std::vector<ExportFrame> frames,
                         FusedFramesOf(recording, options.method));
  r.method = !options.method.empty() ? options.method
             : methods.size() == 1   ? *methods.begin()
                                   : fmt::format("{} methods", methods.size());
  r.fused_frames = frames.size();
  // A fused recording (trimo fuse's output) holds no body frames: its
  // span is its fused frames'.
  if (r.duration_s <= 0 && frames.size() > 1)
    r.duration_s = frames.back().t_s - frames.front().t_s;
  std::set<uint64_t> ids;
  double error_sum = 0;
  uint64_t error_n = 0;
  for (const ExportFrame& f : frames) {
    const std::vector<JointPositions> people =
        truth.empty() ? std::vector<JointPositions>{} : truth.At(f.t_s);
    for (const ExportPerson& p : f.people) {
      ids.insert(p.id);
      if (!p.joints[0].valid) continue;
      const JointPositions* best =
          NearestByPelvis(people, p.joints[0].position);
      if (!best) continue;
      for (int j = 0; j < kJointCount; ++j) {
        if (!p.joints[j].valid) continue;
        error_sum += (p.joints[j].position - (*best)[j]).norm();
        ++error_n;
      }
    }
  }
  r.people = ids.size();
  if (error_n) r.fused_mae_m = error_sum / static_cast<double>(error_n);

  TRIMO_ASSIGN_OR_RETURN(
      const UniformTrack track,
      ResampleTrack(frames, options.rate_hz, options.person));
  r.person_id = track.person_id;
  std::vector<double> t_s;
  std::vector<SkeletonSample> samples;
  SkeletonSamplesOf(track, &t_s, &samples);
  TRIMO_ASSIGN_OR_RETURN(r.angles,
                         SolveTrack(t_s, samples, InverseKinematicsOptions{}));
  auto gait = AnalyseGait(t_s, samples, &r.angles, GaitOptions{});
  if (gait.ok()) {
    r.gait = *std::move(gait);
  } else {
    r.gait_problem = gait.status().message();
  }
  if (!truth.empty()) {
    // The true person nearest the reported one, frame by frame.
    std::vector<SkeletonSample> true_samples;
    std::vector<double> true_t;
    for (size_t i = 0; i < samples.size(); ++i) {
      const JointSample& pelvis = samples[i][0];
      const std::vector<JointPositions> people = truth.At(track.t0_s + t_s[i]);
      if (!pelvis.valid) continue;
      const JointPositions* best = NearestByPelvis(people, pelvis.position);
      if (!best) continue;
      SkeletonSample s{};
      for (int j = 0; j < kJointCount; ++j) {
        s[j].valid = true;
        s[j].position = (*best)[j];
        s[j].sigma_m = 0.01;
      }
      true_samples.push_back(s);
      true_t.push_back(t_s[i]);
    }
    auto true_angles =
        SolveTrack(true_t, true_samples, InverseKinematicsOptions{});
    if (true_angles.ok()) {
      auto g = AnalyseGait(true_t, true_samples, &*true_angles, GaitOptions{});
      if (g.ok()) r.true_gait = *std::move(g);
    }
  }
  return r;
}

Status WriteSessionReportHtml(const SessionReport& r,
                              const std::filesystem::path& web_dir,
                              const std::filesystem::path& path) {
  const std::filesystem::path uplot = web_dir / "node_modules/uplot/dist";
  TRIMO_ASSIGN_OR_RETURN(const std::string script,
                         ReadText(uplot / "uPlot.iife.min.js"));
  TRIMO_ASSIGN_OR_RETURN(const std::string style,
                         ReadText(uplot / "uPlot.min.css"));

  nlohmann::json data;
  // The angles over time, in degrees, for the time-series plot.
  nlohmann::json series = {{"t", r.angles.t_s}};
  for (C c :
       {C::kHipFlexionL, C::kHipFlexionR, C::kKneeAngleL, C::kKneeAngleR,
        C::kAnkleAngleL, C::kAnkleAngleR, C::kElbowFlexL, C::kElbowFlexR}) {
    std::vector<double> v;
    v.reserve(r.angles.q.size());
    for (const Coordinates& q : r.angles.q)
      v.push_back(DisplayValue(c, q[Index(c)]));
    series[std::string(CoordinateName(c))] = v;
  }
  data["series"] = series;
  if (r.gait) data["gait"] = GaitJson(*r.gait);
  if (r.true_gait) data["true_gait"] = GaitJson(*r.true_gait);
  // A "</script>" inside the data would end the script element early.
  std::string json = data.dump();
  for (size_t at = json.find("</"); at != std::string::npos;
       at = json.find("</", at + 2))
    json.replace(at, 2, "<\\/");

  std::ostringstream h;
  h << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
    << "<title>trimo session report: " << HtmlEscape(r.file)
    << "</title>\n<style>\n"
    << style << "\n"
    << "body{font-family:sans-serif;margin:1.5em;max-width:1100px;color:#222}"
       "table{border-collapse:collapse;margin:.5em 0 1em}"
       "td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}"
       "th{background:#f2f2f2}td:first-child,th:first-child{text-align:left}"
       ".plots{display:flex;flex-wrap:wrap;gap:1em}"
       ".note{color:#666;font-size:90%}\n</style></head><body>\n";
  h << "<h1>Session report</h1>\n<table>\n";
  auto row = [&](const std::string& k, const std::string& v) {
    h << "<tr><th>" << HtmlEscape(k) << "</th><td>" << HtmlEscape(v)
      << "</td></tr>\n";
  };
  row("recording", r.file);
  if (!r.description.empty()) row("description", r.description);
  row("duration", fmt::format("{:.1f} s", r.duration_s));
  row("records", std::to_string(r.records));
  row("fused frames", fmt::format("{} ({})", r.fused_frames, r.method));
  row("people", std::to_string(r.people));
  // A frame the user did not choose (a camera's, a fallback's) is said as
  // plainly as the one they did.
  row("world frame",
      r.world_frame.empty()
          ? std::string("not recorded (no sensor was placed, or the file "
                        "was written by an older trimo)")
          : fmt::format("{}: {}", r.world_frame, r.world_frame_description));
  if (r.fused_mae_m)
    row("fused joints against ground truth (MAE)",
        fmt::format("{:.2f} cm", *r.fused_mae_m * 100));
  if (!r.tail_problem.empty()) row("damaged end", r.tail_problem);
  h << "</table>\n";

  h << "<h2>Sensors</h2>\n<table><tr><th>sensor</th><th>body frames</th>"
       "<th>rate (Hz)</th><th>position (m)</th><th>pose error (mm)</th>"
       "<th>pose error (deg)</th><th>clock offset (s)</th><th>drift "
       "(ppm)</th><th>sync bound (ms)</th><th>capture to arrival, median / "
       "p95 (ms)</th></tr>\n";
  for (const SensorReport& s : r.sensors) {
    const std::optional<Rigid3>& shown = s.pose ? s.pose : s.true_pose;
    h << "<tr><td>" << s.id << "</td><td>"
      << (s.body_frames ? std::to_string(s.body_frames) : "-") << "</td><td>"
      << (s.frame_rate_hz > 0 ? fmt::format("{:.1f}", s.frame_rate_hz) : "-")
      << "</td><td>"
      << (shown ? fmt::format("{:.2f}, {:.2f}, {:.2f}", shown->translation.x(),
                              shown->translation.y(), shown->translation.z())
                : "-")
      << "</td><td>"
      << (s.position_error_m ? fmt::format("{:.1f}", *s.position_error_m * 1000)
                             : "-")
      << "</td><td>"
      << (s.angle_error_rad ? fmt::format("{:.2f}", *s.angle_error_rad * 180 /
                                                        std::numbers::pi)
                            : "-")
      << "</td><td>"
      << (s.sync_exchanges ? fmt::format("{:.6f}", s.clock_offset_s) : "-")
      << "</td><td>"
      << (s.sync_exchanges ? fmt::format("{:.1f}", s.clock_drift * 1e6) : "-")
      << "</td><td>"
      << (s.sync_exchanges ? fmt::format("{:.3f}", s.sync_bound_s * 1000) : "-")
      << "</td><td>"
      << (s.latency_p50_s
              ? fmt::format("{:.1f} / {:.1f}", *s.latency_p50_s * 1000,
                            *s.latency_p95_s * 1000)
              : "-")
      << "</td></tr>\n";
  }
  h << "</table>\n<p class=\"note\">Pose error: the pose the fusion used "
       "against the simulator's true pose (simulated sensors only). Clock: "
       "the client's clock minus the server's at the end of the session, "
       "its drift and how far the offset can be off, from the recorded "
       "time-sync exchanges. Capture to arrival: each body frame's capture "
       "instant in server time, by the clock sync, to its arrival. (Both "
       "live sessions only.)</p>\n";

  h << "<h2>How well the views agree</h2>\n";
  if (r.consistency) {
    const ViewConsistency& v = *r.consistency;
    h << "<table><tr><th>sensors</th><th>points</th><th>median (mm)</th>"
         "<th>p90 (mm)</th><th>best fit median (mm)</th><th>best fit p90 "
         "(mm)</th><th>ratio</th></tr>\n";
    for (const PairAgreement& p : v.pairs) {
      h << fmt::format(
          "<tr><td>{}-{}</td><td>{}</td><td>{:.1f}</td><td>{:.1f}</td>"
          "<td>{:.1f}</td><td>{:.1f}</td><td>{}</td></tr>\n",
          p.a, p.b, p.pairs, p.median_m * 1000, p.p90_m * 1000,
          p.fit_median_m * 1000, p.fit_p90_m * 1000,
          p.fit_median_m > 0
              ? fmt::format("{:.2f}", p.median_m / p.fit_median_m)
              : "-");
    }
    h << "</table>\n<table><tr><th>joint</th><th>median (mm)</th><th>p90 "
         "(mm)</th><th>best fit median (mm)</th></tr>\n";
    for (const PairAgreement& p : v.joints) {
      h << fmt::format(
          "<tr><td>{}</td><td>{:.1f}</td><td>{:.1f}</td><td>{:.1f}</td></tr>\n",
          HtmlEscape(p.joint), p.median_m * 1000, p.p90_m * 1000,
          p.fit_median_m * 1000);
    }
    h << "</table>\n<table><tr><th>sensor</th><th>in view</th><th>fused "
         "into</th><th>position +- (mm)</th><th>rotation +- "
         "(deg)</th></tr>\n";
    for (const SensorConsistency& s : v.sensors) {
      h << fmt::format(
          "<tr><td>sensor {}</td><td>{:.0f} %</td><td>{}</td><td>{}</td>"
          "<td>{}</td></tr>\n",
          s.id, s.in_view_share * 100,
          s.fused_share ? fmt::format("{:.0f} %", *s.fused_share * 100)
                        : std::string("-"),
          s.position_uncertainty_m
              ? fmt::format("{:.0f}", *s.position_uncertainty_m * 1000)
              : "-",
          s.rotation_uncertainty_deg
              ? fmt::format("{:.2f}", *s.rotation_uncertainty_deg)
              : "-");
    }
    h << "</table>\n<p class=\"note\">The same joint seen by two sensors "
         "at the same instant (frames within 1/60 s, one person each), with "
         "the poses of "
      << HtmlEscape(v.poses)
      << ", beside what the best rigid fit between the two views over the "
         "whole session leaves: the trackers' own disagreement, which no "
         "calibration removes. A calibration that fits leaves at most about "
         "1.1 times it. In view: of the instants any sensor saw a body, the "
         "share this one saw one too. Fused into: of the fused people's "
         "frames, the share this sensor's view was fused into.</p>\n";
  } else {
    h << "<p class=\"note\">" << HtmlEscape(r.consistency_problem) << "</p>\n";
  }

  h << "<h2>Gait</h2>\n";
  if (r.gait) {
    const GaitParameters& p = r.gait->parameters;
    const GaitParameters* t = r.true_gait ? &r.true_gait->parameters : nullptr;
    h << "<table><tr><th></th><th>measured</th>"
      << (t ? "<th>true joints</th>" : "") << "</tr>\n";
    auto gait_row = [&](const char* name, double a, double b,
                        const char* format) {
      h << "<tr><td>" << name << "</td><td>"
        << fmt::format(fmt::runtime(format), a) << "</td>";
      if (t) h << "<td>" << fmt::format(fmt::runtime(format), b) << "</td>";
      h << "</tr>\n";
    };
    gait_row("strides", p.strides, t ? t->strides : 0, "{:.0f}");
    gait_row("cadence (steps/min)", p.cadence_steps_per_min,
             t ? t->cadence_steps_per_min : 0, "{:.1f}");
    gait_row("stride time (s)", p.stride_time_s, t ? t->stride_time_s : 0,
             "{:.3f}");
    gait_row("stride length (m)", p.stride_length_m, t ? t->stride_length_m : 0,
             "{:.3f}");
    gait_row("step length (m)", p.step_length_m, t ? t->step_length_m : 0,
             "{:.3f}");
    gait_row("stance (% of stride)", 100 * p.stance_share,
             t ? 100 * t->stance_share : 0, "{:.1f}");
    gait_row("walking speed (m/s)", p.walking_speed_mps,
             t ? t->walking_speed_mps : 0, "{:.2f}");
    h << "</table>\n<div class=\"plots\" id=\"cycle\"></div>\n"
      << "<p class=\"note\">Over the gait cycle, from heel strike (0 %) to the "
         "next of the same foot (100 %): the mean over the strides, and the "
         "mean plus and minus one standard deviation (dashed).</p>\n";
  } else {
    h << "<p>No gait: " << HtmlEscape(r.gait_problem) << "</p>\n";
  }
  h << fmt::format("<h2>Joint angles, person {}</h2>\n", r.person_id)
    << "<div class=\"plots\" id=\"series\"></div>\n"
    << "<p class=\"note\">From trimo's inverse kinematics of the fused joints "
       "(OpenSim's coordinate names, degrees; knee and elbow flexion "
       "positive). `trimo export --format mot` writes every coordinate.</p>\n";

  h << "<script>\n" << script << "\n</script>\n";
  h << "<script id=\"data\" type=\"application/json\">" << json
    << "</script>\n";
  h << R"JS(<script>
(function () {
  const data = JSON.parse(document.getElementById('data').textContent);
  const colours = {left: '#1f77b4', right: '#d62728'};
  const plots = [];
  function plot(parent, title, x, ys, xlabel) {
    const div = document.createElement('div');
    parent.appendChild(div);
    const series = [{label: xlabel}].concat(ys.map((s) => ({
      label: s.label, stroke: s.stroke, dash: s.dash, width: s.dash ? 1 : 2,
      value: (u, v) => v == null ? '-' : v.toFixed(1),
    })));
    plots.push(new uPlot({
      title: title, width: 520, height: 300, series: series,
      scales: {x: {time: false}},
      axes: [{label: xlabel}, {label: 'degrees'}],
    }, [x].concat(ys.map((s) => s.values)), div));
  }
  if (data.gait) {
    const x = Array.from({length: 101}, (_, i) => i);
    for (const name of ['hip_flexion', 'knee_angle', 'ankle_angle']) {
      const ys = [];
      for (const c of data.gait.curves) {
        if (c.coordinate !== name + '_' + c.side[0]) continue;
        const label = c.side + ' (' + c.strides + ' strides)';
        ys.push({label: label, stroke: colours[c.side], values: c.mean});
        ys.push({label: c.side + ' + sd', stroke: colours[c.side], dash: [4, 4],
                 values: c.mean.map((m, i) => m + c.std[i])});
        ys.push({label: c.side + ' - sd', stroke: colours[c.side], dash: [4, 4],
                 values: c.mean.map((m, i) => m - c.std[i])});
      }
      if (ys.length) plot(document.getElementById('cycle'), name, x, ys, '% of gait cycle');
    }
  }
  const s = data.series;
  for (const [name, coords] of [['hip flexion', ['hip_flexion_l', 'hip_flexion_r']],
                                ['knee angle', ['knee_angle_l', 'knee_angle_r']],
                                ['elbow flexion', ['elbow_flex_l', 'elbow_flex_r']]]) {
    plot(document.getElementById('series'), name, s.t, coords.map((c) => ({
      label: c, stroke: c.endsWith('_l') ? colours.left : colours.right, values: s[c],
    })), 'time (s)');
  }
  window.trimoReport = {plots: plots.length};
})();
</script>
)JS";
  h << "</body></html>\n";

  return WriteFileAtomically(path, h.str());
}

}  // namespace trimo
