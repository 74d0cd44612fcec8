// Thesis Table 3.1 and 4.2: fusion of one point from synthetic views.

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <random>

#include "trimo/eval/error_stats.h"
#include "trimo/eval/evals.h"
#include "trimo/fusion/fuser.h"
#include "trimo/fusion/trilateration.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/test_scenes.h"

namespace trimo {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<Eigen::Vector3d> SensorPositions(const Rig& rig, size_t count) {
  std::vector<Eigen::Vector3d> s;
  for (size_t i = 0; i < count && i < rig.sensors.size(); ++i)
    s.push_back(rig.sensors[i].position());
  return s;
}

}  // namespace

StatusOr<EvalTable> EvalSolver(const EvalOptions& options) {
  // Four sensors at different heights: at one height (thesis4) the ranges
  // leave the vertical undetermined near the sensors' plane.
  TRIMO_ASSIGN_OR_RETURN(const Rig rig,
                         LoadRig(options.rig.empty() ? "ring4" : options.rig));
  if (rig.sensors.size() < 4)
    return InvalidArgumentError(
        "eval solver needs a rig of at least 4 sensors");
  const std::vector<Eigen::Vector3d> sensors = SensorPositions(rig, 4);
  const int sets = options.sets > 0 ? options.sets : 5000;
  EvalTable t;
  t.name = "solver";
  t.title = fmt::format(
      "Table 3.1: propagation error and time per solve against C_threshold ({} "
      "sensors of rig {}, {} "
      "sets per row; range errors of either sign with magnitudes uniform in "
      "the range)",
      sensors.size(), rig.name, sets);
  t.columns = {{"method", "method"},
               {"error_range", "error range (cm)"},
               {"c_threshold", "C_threshold", 1, 6},
               {"mae_m", "propagation MAE (cm)", 100, 2},
               {"rmse_m", "RMSE (cm)", 100, 2},
               {"iterations", "iterations", 1, 2},
               {"time_us", "time (us)", 1, 2}};
  struct Range {
    const char* name;
    double lo, hi;
  };
  const Range ranges[] = {
      {"(15, 30]", 0.15, 0.30}, {"[5, 15]", 0.05, 0.15}, {"[0, 5)", 0.0, 0.05}};
  for (const Range& range : ranges) {
    // The same sets for every row of this range.
    std::mt19937_64 rng(options.seed);
    std::uniform_real_distribution<double> u(0, 1);
    struct Set {
      Eigen::Vector3d truth;
      std::array<JointView, 4> views;
      std::array<double, 4> r;
      Eigen::Vector3d reference;
    };
    std::vector<Set> data(static_cast<size_t>(sets));
    for (Set& s : data) {
      s.truth = Eigen::Vector3d(u(rng) - 0.5, 0.6 + 1.1 * u(rng), u(rng) - 0.5);
      s.reference.setZero();
      for (size_t i = 0; i < 4; ++i) {
        // The thesis perturbs the trilateration input, the ranges: each
        // view's point moves along its line of sight by the range error.
        const double mag = (u(rng) < 0.5 ? -1 : 1) *
                           (range.lo + (range.hi - range.lo) * u(rng));
        const Eigen::Vector3d p =
            s.truth + mag * (s.truth - sensors[i]).normalized();
        s.views[i] = {p, sensors[i], TrackingState::kTracked};
        s.r[i] = (p - sensors[i]).norm();
        s.reference += p / 4;
      }
    }
    // One row: every set solved by `solve` (position, iterations), timed
    // together, then scored against the truth.
    auto add_row = [&](const char* method, nlohmann::json c_threshold,
                       auto&& solve) {
      ErrorStats err;
      double iterations = 0;
      std::vector<Eigen::Vector3d> out(data.size());
      const auto start = Clock::now();
      for (size_t k = 0; k < data.size(); ++k) {
        const auto [position, its] = solve(data[k]);
        out[k] = position;
        iterations += its;
      }
      const double us =
          std::chrono::duration<double, std::micro>(Clock::now() - start)
              .count() /
          sets;
      for (size_t k = 0; k < data.size(); ++k)
        err.Add((out[k] - data[k].truth).norm());
      t.rows.push_back({{"method", method},
                        {"error_range", range.name},
                        {"c_threshold", c_threshold},
                        {"sensors", 4},
                        {"mae_m", err.Mae()},
                        {"std_m", err.Std()},
                        {"rmse_m", err.Rmse()},
                        {"iterations", iterations / sets},
                        {"time_us", us}});
    };
    for (double c : {1.0, 1e-2, 1e-4, 1e-6}) {
      add_row("nls", c, [&](const Set& set) {
        TrilaterationSummary summary;
        const Eigen::Vector3d x =
            TrilaterateNls(sensors, set.r, set.reference, {c, 1000}, &summary);
        return std::pair{x, summary.iterations};
      });
    }
    // trimo on the same views. Its error model does not match these
    // synthetic errors (no depth bias), so switch the bias off.
    FusionOptions fo;
    fo.depth_bias_m = {0, 0, 0};
    add_row("trimo", nullptr, [&](const Set& set) {
      const FusedJoint f = FuseJoint(JointType::kSpineMid, set.views, fo);
      return std::pair{f.position, f.summary.iterations};
    });
  }
  t.notes.push_back(
      "C_threshold is in m^2 (the cost F is a sum of squared range errors in "
      "metres). The thesis "
      "reports 21.4/15.7/14.2/13.7 cm for (15, 30], 17.2/12.0/7.3/6.6 for [5, "
      "15], 9.3/7.5/3.9/3.6 "
      "for [0, 5) and 1040 us at 1e-6 on a 2013 laptop.");
  return t;
}

StatusOr<EvalTable> EvalMethods(const EvalOptions& options) {
  const int trials = options.sets > 0 ? options.sets : 2000;
  EvalTable t;
  t.name = "methods";
  t.title = fmt::format(
      "Table 4.2: a static point 2 m from every sensor ({} trials per row); "
      "CRLB = Cramer-Rao bound "
      "of the RMSE, efficiency = CRLB / RMSE",
      trials);
  t.columns = {{"noise", "errors"},
               {"method", "method"},
               {"sensors", "sensors", 1, 0},
               {"mae_m", "MAE (cm)", 100, 2},
               {"std_m", "std (cm)", 100, 2},
               {"rmse_m", "RMSE (cm)", 100, 2},
               {"crlb_m", "CRLB (cm)", 100, 2},
               {"efficiency", "efficiency", 1, 2}};
  const Eigen::Vector3d target(0, 1.0, 0);
  for (const std::string noise : {"gaussian", "kinect"}) {
    for (int n : {3, 4, 8, 16}) {
      // n sensors 2 m around the point; 3 and 4 at its height (the
      // thesis's layout), 8 and 16 alternating 0.6 m above and below.
      Rig rig = RingRig(fmt::format("ring{}x2m", n), n, 2.0, 1.0, 45, target);
      if (n >= 8) {
        for (size_t i = 0; i < rig.sensors.size(); ++i) {
          Eigen::Vector3d p = rig.sensors[i].position();
          p.y() = i % 2 == 0 ? 0.4 : 1.6;
          // Keep 2 m to the point.
          Eigen::Vector3d flat(p.x(), 0, p.z());
          flat *= std::sqrt(4.0 - 0.36) / flat.norm();
          p = Eigen::Vector3d(flat.x(), p.y(), flat.z());
          rig.sensors[i].world_from_sensor = LookAt(p, target);
        }
      }
      const FusionOptions fo;
      // The CRLB of the configuration under trimo's view model.
      std::vector<Eigen::Matrix3d> info;
      for (const VirtualSensor& s : rig.sensors) {
        info.push_back(
            ModelView(JointType::kSpineMid,
                      {target, s.position(), TrackingState::kTracked}, fo)
                .information);
      }
      const double crlb = CramerRaoRmse(info);
      std::mt19937_64 rng(options.seed * 7919 + static_cast<uint64_t>(n));
      std::normal_distribution<double> n01(0, 1);
      ErrorStats geometric, linear, nls, trimo_stats;
      Scene scene;
      PersonSpec person;
      JointPositions pose = StandingPose();
      const Eigen::Vector3d shift = target - pose[Index(JointType::kSpineMid)];
      for (auto& q : pose) q += shift;
      person.motion = std::make_shared<testing::FixedPose>(pose);
      scene.AddPerson(person);
      for (int trial = 0; trial < trials; ++trial) {
        std::vector<JointView> views;
        std::vector<Eigen::Vector3d> sensors;
        std::vector<double> r;
        Eigen::Vector3d reference = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < rig.sensors.size(); ++i) {
          const VirtualSensor& s = rig.sensors[i];
          Eigen::Vector3d p;
          if (noise == "gaussian") {
            // Exactly trimo's view model: bias toward the sensor, then
            // ray-aligned Gaussian noise.
            const ViewModel m =
                ModelView(JointType::kSpineMid,
                          {target, s.position(), TrackingState::kTracked}, fo);
            const Eigen::Matrix3d l = m.information.inverse().llt().matrixL();
            p = target -
                fo.depth_bias_m[0] * (target - s.position()).normalized() +
                l * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
          } else {
            // The simulator's Kinect model, a new session (new viewpoint
            // biases) every trial.
            SensorSimulator sim(
                s, SimulationParams(),
                options.seed * 1000003 + static_cast<uint64_t>(trial));
            const BodyFrame f = sim.Measure(scene, 0.0);
            if (f.bodies.empty()) continue;
            const JointObservation& o =
                f.bodies[0].joints[Index(JointType::kSpineMid)];
            if (o.state == TrackingState::kNotTracked) continue;
            p = s.world_from_sensor * o.position_in_sensor;
          }
          views.push_back({p, s.position(), TrackingState::kTracked});
          sensors.push_back(s.position());
          r.push_back((p - s.position()).norm());
          reference += p;
        }
        if (views.size() < 3) continue;
        reference /= static_cast<double>(views.size());
        geometric.Add(
            (TrilaterateGeometric(sensors, r, reference) - target).norm());
        linear.Add((TrilaterateLinear(sensors, r, reference) - target).norm());
        nls.Add((TrilaterateNls(sensors, r, reference) - target).norm());
        trimo_stats.Add(
            (FuseJoint(JointType::kSpineMid, views, fo).position - target)
                .norm());
      }
      for (auto [name, s] :
           {std::pair<const char*, ErrorStats*>{"geometric", &geometric},
            {"linear", &linear},
            {"nls", &nls},
            {"trimo", &trimo_stats}}) {
        t.rows.push_back(
            {{"noise", noise},
             {"method", name},
             {"sensors", n},
             {"mae_m", s->Mae()},
             {"std_m", s->Std()},
             {"rmse_m", s->Rmse()},
             {"crlb_m", crlb},
             {"efficiency", s->Rmse() > 0 ? crlb / s->Rmse() : 0}});
      }
    }
  }
  t.notes.push_back(
      "gaussian: each view is the point moved toward its sensor by trimo's "
      "modelled depth bias plus "
      "ray-aligned Gaussian noise, exactly trimo's error model, so the CRLB "
      "applies. kinect: the "
      "simulator's full Kinect v2 model (per-view offsets, drifts, jitter; the "
      "SpineMid joint of a standing person), where "
      "the CRLB is only a "
      "reference. Thesis (real Kinects): geometric 11.6/11.6, linear 11.6/8.2, "
      "nls 11.8/6.5 cm MAE "
      "with 3/4 sensors.");
  return t;
}

}  // namespace trimo
