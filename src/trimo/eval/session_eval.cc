// Thesis Tables 4.1 and 4.3: whole simulated sessions fused frame by frame.

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "trimo/eval/error_stats.h"
#include "trimo/eval/evals.h"
#include "trimo/eval/simulated_session.h"
#include "trimo/fusion/body_fusion.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/util/data_dir.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using J = JointType;

struct JointGroup {
  const char* name;
  std::vector<J> joints;
};

}  // namespace

StatusOr<Scenario> BaseScenario(const EvalOptions& options) {
  Scenario scenario;
  if (!options.scenario.empty()) {
    TRIMO_ASSIGN_OR_RETURN(scenario, ReadScenario(options.scenario));
  } else {
    scenario.rig = "thesis4";
    scenario.people.clear();
  }
  scenario.seed = options.seed;
  if (!options.rig.empty()) scenario.rig = options.rig;
  return scenario;
}

StatusOr<EvalTable> EvalTracking(const EvalOptions& options) {
  TRIMO_ASSIGN_OR_RETURN(Scenario scenario, BaseScenario(options));
  scenario.seconds =
      options.seconds > 0 ? options.seconds : 35;  // thesis: 35 s
  if (scenario.people.empty() || !options.motion.empty()) {
    scenario.people = {PersonScenario{
        options.motion.empty() ? (DataDir() / "mocap/cmu/35_01.amc").string()
                               : options.motion}};
  }
  TRIMO_ASSIGN_OR_RETURN(const SimulatedSession s, SimulateSession(scenario));
  if (s.rig.sensors.size() < 3)
    return InvalidArgumentError("eval tracking needs at least 3 sensors");
  const std::vector<JointGroup> groups = {
      {"head", {J::kHead}},
      {"shoulder", {J::kShoulderLeft, J::kShoulderRight}},
      {"elbow", {J::kElbowLeft, J::kElbowRight}},
      {"wrist", {J::kWristLeft, J::kWristRight}},
      {"hip", {J::kHipLeft, J::kHipRight}},
      {"knee", {J::kKneeLeft, J::kKneeRight}},
      {"ankle", {J::kAnkleLeft, J::kAnkleRight}}};
  const std::vector<std::string> methods = {"geometric", "linear", "nls",
                                            "trimo, as captured", "trimo"};
  std::map<std::string, std::map<std::string, ErrorStats>> stats;
  const FusionOptions fo;
  auto score = [&](const std::string& method,
                   const JointArray<std::optional<Eigen::Vector3d>>& joints,
                   const JointPositions& truth) {
    for (const JointGroup& g : groups) {
      for (J j : g.joints) {
        if (joints[Index(j)])
          stats[method][g.name].Add(
              (*joints[Index(j)] - truth[Index(j)]).norm());
      }
    }
  };
  auto trimo = [&](const std::vector<BodyView>& views,
                   std::optional<JointPositions>* previous) {
    const FusedBody fused =
        FuseBody(views, fo, *previous ? &**previous : nullptr);
    JointArray<std::optional<Eigen::Vector3d>> out;
    JointPositions now;
    for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j) {
      if (fused.joints[j].valid) out[j] = fused.joints[j].position;
      now[j] = fused.joints[j].position;
    }
    *previous = now;
    return out;
  };
  // The thesis's methods as the thesis ran them: each sensor's newest
  // frame as captured (algorithm 5); trimo on the same views.
  std::optional<JointPositions> previous;
  ForEachTick(
      s, scenario.seconds,
      [&](double tick, const std::vector<BodyView>& views) {
        const JointPositions truth = s.scene.PoseInWorld(0, tick);
        ThesisOptions to;
        // The thesis's geometric system runs on 3 sensors (section 4.5).
        std::vector<BodyView> three;
        for (const BodyView& v : views) {
          if (v.sensor_id <= 3) three.push_back(v);
        }
        to.method = ThesisMethod::kGeometric;
        if (three.size() >= 2)
          score("geometric", FuseBodyThesis(three, to), truth);
        to.method = ThesisMethod::kLinear;
        score("linear", FuseBodyThesis(views, to), truth);
        to.method = ThesisMethod::kNls;
        score("nls", FuseBodyThesis(views, to), truth);
        score("trimo, as captured", trimo(views, &previous), truth);
      },
      /*align=*/false);
  // trimo as its pipeline runs: every view brought to the tick.
  previous.reset();
  ForEachTick(s, scenario.seconds,
              [&](double tick, const std::vector<BodyView>& views) {
                score("trimo", trimo(views, &previous),
                      s.scene.PoseInWorld(0, tick));
              });
  EvalTable t;
  t.name = "tracking";
  t.title = fmt::format(
      "Table 4.3: joint MAE on walking ({}, {:.0f} s, rig {}, fused at 30 Hz; "
      "geometric on 3 sensors)",
      std::filesystem::path(scenario.people[0].motion).filename().string(),
      scenario.seconds, s.rig.name);
  t.columns = {{"joint", "joint"},
               {"method", "method"},
               {"sensors", "sensors", 1, 0},
               {"mae_m", "MAE (cm)", 100, 2},
               {"std_m", "std (cm)", 100, 2},
               {"rmse_m", "RMSE (cm)", 100, 2},
               {"vs_nls", "MAE / nls", 1, 2}};
  auto add_row = [&](const std::string& joint, const std::string& method,
                     double mae, double std_m, double rmse, double nls_mae) {
    t.rows.push_back(
        {{"joint", joint},
         {"method", method},
         {"sensors",
          method == "geometric" ? 3 : static_cast<int>(s.rig.sensors.size())},
         {"mae_m", mae},
         {"std_m", std_m},
         {"rmse_m", rmse},
         {"vs_nls", nls_mae > 0 ? mae / nls_mae : 0}});
  };
  for (const JointGroup& g : groups) {
    const double nls_mae = stats["nls"][g.name].Mae();
    for (const std::string& m : methods) {
      const ErrorStats& st = stats[m][g.name];
      add_row(g.name, m, st.Mae(), st.Std(), st.Rmse(), nls_mae);
    }
  }
  // Averages over joints, as the thesis's "Average" row (its four upper
  // body joints) and over all seven.
  for (const auto& [label, names] :
       {std::pair<std::string, std::vector<std::string>>{
            "average (head..wrist)", {"head", "shoulder", "elbow", "wrist"}},
        {"average (all 7)",
         {"head", "shoulder", "elbow", "wrist", "hip", "knee", "ankle"}}}) {
    std::map<std::string, double> mean;
    for (const std::string& m : methods) {
      for (const std::string& n : names)
        mean[m] += stats[m][n].Mae() / static_cast<double>(names.size());
    }
    for (const std::string& m : methods) {
      t.rows.push_back({{"joint", label},
                        {"method", m},
                        {"mae_m", mean[m]},
                        {"vs_nls", mean[m] / mean["nls"]}});
    }
  }
  t.notes.push_back(
      "Thesis (real Kinects, Optitrack truth), MAE cm, linear / geometric / "
      "nls: head 5.3/5.5/5.3, "
      "shoulder 10.5/11.8/7.6, elbow 8.6/13.9/7.3, wrist 18.3/25.0/14.2, "
      "average 10.8/14.1/8.7. "
      "Errors are against the truth at the tick. The thesis's methods and "
      "'trimo, as captured' fuse each sensor's newest frame as captured "
      "(algorithm 5); 'trimo' brings each view to the tick by its motion, "
      "as the live pipeline does, in real time.");
  return t;
}

StatusOr<EvalTable> EvalOcclusion(const EvalOptions& options) {
  EvalTable t;
  t.name = "occlusion";
  t.columns = {{"joints", "joints"},
               {"motion", "motion"},
               {"method", "method"},
               {"sensors", "sensors", 1, 0},
               {"mae_m", "MAE occluded (cm)", 100, 2},
               {"std_m", "std (cm)", 100, 2},
               {"rmse_m", "RMSE (cm)", 100, 2},
               {"mae_all_m", "MAE all (cm)", 100, 2},
               {"occluded_fraction", "occluded share", 1, 2}};
  struct Experiment {
    const char* joints_name;
    const char* motion;
    std::vector<J> joints;
  };
  const std::vector<Experiment> experiments = {
      {"arm (shoulder, elbow, wrist)",
       "arm_swing",
       {J::kShoulderLeft, J::kElbowLeft, J::kWristLeft, J::kShoulderRight,
        J::kElbowRight, J::kWristRight}},
      {"leg (hip, knee, ankle)",
       "crossed_legs",
       {J::kHipLeft, J::kKneeLeft, J::kAnkleLeft, J::kHipRight, J::kKneeRight,
        J::kAnkleRight}}};
  std::string rig_name;
  for (const Experiment& e : experiments) {
    TRIMO_ASSIGN_OR_RETURN(Scenario scenario, BaseScenario(options));
    scenario.seconds =
        options.seconds > 0 ? options.seconds : 15;  // thesis: 15 s
    PersonScenario person;
    person.motion = options.motion.empty() ? e.motion : options.motion;
    scenario.people = {person};
    TRIMO_ASSIGN_OR_RETURN(const SimulatedSession s, SimulateSession(scenario));
    rig_name = s.rig.name;
    const std::vector<std::string> methods = {
        "nls, no compensation", "nls, algorithm 8", "trimo, no compensation",
        "trimo"};
    std::map<std::string, ErrorStats> occluded, all;
    int samples = 0, occluded_samples = 0;
    FusionOptions plain;
    plain.inferred_sigma_m = 0;  // inferred views count as tracked ones
    const FusionOptions ours;
    std::optional<JointPositions> prev_plain, prev_ours;
    ForEachTick(s, scenario.seconds,
                [&](double tick, const std::vector<BodyView>& views) {
                  const JointPositions truth = s.scene.PoseInWorld(0, tick);
                  ThesisOptions to;
                  to.occlusion_compensation = false;
                  const auto nls_plain = FuseBodyThesis(views, to);
                  to.occlusion_compensation = true;
                  const auto nls_alg8 = FuseBodyThesis(views, to);
                  const FusedBody trimo_plain = FuseBody(
                      views, plain, prev_plain ? &*prev_plain : nullptr);
                  const FusedBody trimo_ours =
                      FuseBody(views, ours, prev_ours ? &*prev_ours : nullptr);
                  JointPositions a, b;
                  for (int j = 0; j < kJointCount; ++j) {
                    a[j] = trimo_plain.joints[j].position;
                    b[j] = trimo_ours.joints[j].position;
                  }
                  prev_plain = a;
                  prev_ours = b;
                  for (J j : e.joints) {
                    const size_t k = static_cast<size_t>(Index(j));
                    bool hidden = false;
                    for (size_t i = 0; i < views.size(); ++i) {
                      // The joint as fused, whatever label a swapped view gave
                      // it.
                      const JointType label =
                          trimo_ours.swapped[i] ? MirrorJoint(j) : j;
                      hidden = hidden || views[i].body->joints[label].state ==
                                             TrackingState::kInferred;
                    }
                    ++samples;
                    occluded_samples += hidden ? 1 : 0;
                    const std::pair<std::string, std::optional<Eigen::Vector3d>>
                        results[] = {
                            {methods[0], nls_plain[k]},
                            {methods[1], nls_alg8[k]},
                            {methods[2],
                             trimo_plain.joints[k].valid
                                 ? std::optional(trimo_plain.joints[k].position)
                                 : std::nullopt},
                            {methods[3],
                             trimo_ours.joints[k].valid
                                 ? std::optional(trimo_ours.joints[k].position)
                                 : std::nullopt}};
                    for (const auto& [m, p] : results) {
                      if (!p) continue;
                      const double err = (*p - truth[k]).norm();
                      all[m].Add(err);
                      if (hidden) occluded[m].Add(err);
                    }
                  }
                });
    for (const std::string& m : methods) {
      t.rows.push_back(
          {{"joints", e.joints_name},
           {"motion", person.motion},
           {"method", m},
           {"sensors", static_cast<int>(s.rig.sensors.size())},
           {"mae_m", occluded[m].Mae()},
           {"std_m", occluded[m].Std()},
           {"rmse_m", occluded[m].Rmse()},
           {"mae_all_m", all[m].Mae()},
           {"occluded_fraction",
            samples ? static_cast<double>(occluded_samples) / samples : 0}});
    }
  }
  t.title = fmt::format(
      "Table 4.1: tracking error with and without occlusion compensation (rig "
      "{}, 15 s each, fused at "
      "30 Hz; 'occluded' = a sample where at least one sensor reports the "
      "joint Inferred)",
      rig_name);
  t.notes.push_back(
      "Thesis (real Kinects), MAE of occluded samples: arm joints 13.3 cm with "
      "its compensation, 18.5 "
      "without; leg joints 19.4 and 23.2 cm.");
  return t;
}

}  // namespace trimo
