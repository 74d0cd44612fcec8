#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trimo/formats/recording.h"
#include "trimo/geometry/rigid3.h"
#include "trimo/kinematics/gait.h"
#include "trimo/kinematics/inverse_kinematics.h"
#include "trimo/report/view_consistency.h"
#include "trimo/util/status.h"

namespace trimo {

// What a session report says of one sensor.
struct SensorReport {
  uint32_t id = 0;
  uint64_t body_frames = 0;
  double frame_rate_hz = 0;
  // The pose the fusion used (a server recording's last one), and the
  // simulator's true pose where the recording has it; the error between.
  std::optional<Rigid3> pose;
  std::optional<Rigid3> true_pose;
  std::optional<double> position_error_m;
  std::optional<double> angle_error_rad;
  // A live session: from each frame's capture (in server time, by the
  // clock sync) to its arrival at the server, median and 95th percentile.
  std::optional<double> latency_p50_s;
  std::optional<double> latency_p95_s;
  // A live session: the client's clock as the recorded time-sync
  // exchanges give it at the end (client minus server, the drift, how far
  // the offset can be off) and how many exchanges there were.
  int sync_exchanges = 0;
  double clock_offset_s = 0;
  double clock_drift = 0;
  double sync_bound_s = 0;
};

struct SessionReport {
  std::string file;
  std::string description;  // the recording's header
  double duration_s = 0;
  uint64_t records = 0;
  std::string tail_problem;  // a damaged end, as the reader found it
  // The frame the fused joints are in (RecordingSummary::world_frame):
  // empty when the recording does not say.
  std::string world_frame;
  std::string world_frame_description;
  std::vector<SensorReport> sensors;
  std::string method;  // of the fused frames reported
  uint64_t fused_frames = 0;
  uint64_t people = 0;
  // Against the recording's ground truth (simulated sessions): every fused
  // joint against the nearest true person's.
  std::optional<double> fused_mae_m;
  // The person the angles and the gait are of, and their coordinates at
  // `rate_hz` from the first fused frame.
  uint64_t person_id = 0;
  double rate_hz = 30;
  CoordinateTrack angles;
  std::optional<GaitAnalysis> gait;
  std::string gait_problem;  // why there is no gait (a person standing)
  // The same analysis of the true joints, where the recording has them.
  std::optional<GaitAnalysis> true_gait;
  // How well the views agree (report/view_consistency.h), where the
  // sensors' own frames and poses are known; else why not.
  std::optional<ViewConsistency> consistency;
  std::string consistency_problem;
};

struct SessionReportOptions {
  std::string method;   // fused frames of this method; empty: any
  uint64_t person = 0;  // 0: in each frame the person with most joints
  double rate_hz = 30;
  // OK, or an error naming the first option out of its range.
  Status Check() const;
};

// Reads everything a report shows out of a recording with fused frames
// (a server's, or `trimo fuse`'s output): the sessions's counts, each
// sensor's pose and timing, the accuracy against ground truth, one
// person's joint angles by the inverse kinematics and their gait.
StatusOr<SessionReport> AnalyseSession(const RecordingContents& recording,
                                       const std::string& file,
                                       const SessionReportOptions& options);

// One self-contained HTML page of the report: tables, and plots drawn by
// uPlot, whose script and style (from `web_dir`'s
// node_modules/uplot/dist) are copied into the page, so that it opens
// from disk and fetches nothing.
Status WriteSessionReportHtml(const SessionReport& report,
                              const std::filesystem::path& web_dir,
                              const std::filesystem::path& path);

}  // namespace trimo
