// `trimo eval consistency REC`: how well a session's views agree.
#include <fmt/format.h>

#include "trimo/calib/calibration_file.h"
#include "trimo/eval/evals.h"
#include "trimo/report/view_consistency.h"

namespace trimo {

StatusOr<EvalTable> EvalConsistency(const EvalOptions& options) {
  if (options.files.size() != 1)
    return InvalidArgumentError("give one recording to measure");
  TRIMO_ASSIGN_OR_RETURN(const RecordingContents rec,
                         ReadRecording(options.files[0]));
  std::optional<Calibration> calibration;
  if (!options.calibration.empty()) {
    TRIMO_ASSIGN_OR_RETURN(calibration,
                           ReadCalibrationFile(options.calibration));
  }
  TRIMO_ASSIGN_OR_RETURN(ViewConsistency v,
                         MeasureViewConsistency(rec, calibration));
  AddFusedShares(rec, &v);
  EvalTable table;
  table.name = "consistency";
  table.title = fmt::format(
      "How well the views of {} agree (poses: {}): the same joint seen by "
      "two sensors, after the calibration and after the best rigid fit "
      "between the two views",
      options.files[0], v.poses);
  table.columns = {{"part", "part"},
                   {"which", "sensors / joint"},
                   {"pairs", "points", 1, 0},
                   {"median_m", "median mm", 1000, 1},
                   {"p90_m", "p90 mm", 1000, 1},
                   {"fit_median_m", "best fit median mm", 1000, 1},
                   {"fit_p90_m", "best fit p90 mm", 1000, 1},
                   {"ratio", "median ratio", 1, 2},
                   {"mirrored_share", "mirrored %", 100, 0},
                   {"in_view_share", "in view %", 100, 0},
                   {"fused_share", "fused %", 100, 0},
                   {"position_uncertainty_m", "+- mm", 1000, 1},
                   {"rotation_uncertainty_deg", "+- deg", 1, 2}};
  auto row = [](const std::string& part, const std::string& which,
                const PairAgreement& p) {
    nlohmann::json r = {{"part", part},
                        {"which", which},
                        {"pairs", p.pairs},
                        {"median_m", p.median_m},
                        {"p90_m", p.p90_m},
                        {"fit_median_m", p.fit_median_m},
                        {"fit_p90_m", p.fit_p90_m}};
    if (p.fit_median_m > 0) r["ratio"] = p.median_m / p.fit_median_m;
    return r;
  };
  for (const PairAgreement& p : v.pairs) {
    table.rows.push_back(row("pair", fmt::format("{}-{}", p.a, p.b), p));
    table.rows.back()["mirrored_share"] = p.mirrored_share;
  }
  for (const PairAgreement& p : v.joints)
    table.rows.push_back(row("joint", p.joint, p));
  for (const SensorConsistency& s : v.sensors) {
    nlohmann::json r = {{"part", "sensor"},
                        {"which", std::to_string(s.id)},
                        {"pairs", s.body_frames},
                        {"in_view_share", s.in_view_share}};
    if (s.fused_share) r["fused_share"] = *s.fused_share;
    if (s.position_uncertainty_m)
      r["position_uncertainty_m"] = *s.position_uncertainty_m;
    if (s.rotation_uncertainty_deg)
      r["rotation_uncertainty_deg"] = *s.rotation_uncertainty_deg;
    table.rows.push_back(r);
  }
  table.notes.push_back(fmt::format(
      "Worst pair: the calibration leaves {:.2f} times the median the best "
      "rigid fit between its two views leaves (target on real recordings: "
      "at most 1.1). Pairs: frames of two sensors within 1/60 s with one "
      "body each, joints both track; where one saw the person's back "
      "(mirrored), the other's left and right swapped. A sensor's points "
      "are its frames with one body. Fused: of the fused people's frames "
      "in the recording (a server's), the share this sensor's view was "
      "fused into.",
      v.worst_ratio));
  return table;
}

}  // namespace trimo
