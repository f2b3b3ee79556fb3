// A registered variant: the worst-case CRB with a rate floor per UAV (issue 19, deliverable 8).
//
//   minimise    t                                              (m^2, the epigraph of max_j CRB~_j)
//   subject to  CRB~_j(S_1..S_U) <= t                for every target j
//               (Rbar_u(S_u) - R_min) / B >= 0       for EVERY UAV u (not the fleet mean R)
//               speed, box and energy limits of each UAV; ||s_a(i) - s_b(i)|| >= d_min (U > 1)
//
// Built from the blocks (TrajectoryBlock per UAV, one SensingBlock), solved by the solver
// registry from the straight start paths (or the paths the bound handling hands over), judged
// under the exact model; registered as "per-uav-floor". R_min is MultiUavStage::rate_floor_bps
// of a "rate-floor" stage (so missions and fronts pass it as for the built-in floor); other
// objectives (the weighted ends a mission's bound handling or a front asks for) go to the
// built-in direct designer. Moving users are refused (TrajectoryBlock::rate serves the user at
// time 0). For one UAV the per-UAV floor is the mean floor: the built-in designs are the check.
// Expected (measured; N = 25, default scenario, 35 kJ, design.horizon = stage; run from the
// project root; the mission line measured again 2026-12-25):
//   mission at R_min = 6.6 Mbit/s: 4 stages, CRB~ 0.0637 m^2 at stage 1 (the built-in floor's
//     0.0637, examples/crb_with_rate_floor.cpp), final CRB 0.002737 m^2 at the true target,
//     running rate 6.785 Mbit/s, 34842 J, error 0.095 m, no failure, no infeasible stage;
//   Monte Carlo, 4 runs: MSE 6.74e-4 m^2, CRB 2.34e-3 m^2, rate 6.72 Mbit/s, 34993 J;
//   stage-1 front (trace_stage_front, 5 points): CRB~ 0.0531, 0.0539, 0.0568, 0.0641, 0.0995 m^2
//     at 6.536 .. 6.622 Mbit/s, the floor active at each interior point;
//   two UAVs (scenarios/two-uav.toml, stage 1, R_min 6.6 Mbit/s): the built-in mean floor
//     leaves UAV 0 at 6.593 Mbit/s (CRB~ 0.004104 m^2); the per-UAV floor holds both at
//     6.600 Mbit/s for CRB~ 0.004112 m^2 (+0.2%). No fleet mission takes a floor yet
//     (validate_scenario), so the fleet is shown for one stage.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "isac/design/stage_design.hpp"
#include "isac/estimation/monte_carlo.hpp"
#include "isac/estimation/studies/pareto.hpp"
#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/solvers/solver_registry.hpp"

using namespace isac;
using Paths = std::vector<std::vector<Vec2>>;

// The exact model with the variant's floor: C the worst CRB~, the violation the worst UAV's.
MultiUavStageMetrics exact(MultiUavStage st, const Paths& paths) {
  st.target_objective = TargetObjective::worst;
  MultiUavStageMetrics m = evaluate_multi_uav_stage(st, paths);
  for (double r : m.rate_avg_bps)
    m.constraint_violation = std::max(m.constraint_violation, 1.0 - r / st.rate_floor_bps);
  m.constraint_met = m.constraint_violation <= kFeasibilityTolerance;
  m.max_relative_violation = std::max(m.max_relative_violation, m.constraint_violation);
  m.feasible = m.max_relative_violation <= kFeasibilityTolerance;
  return m;
}

class PerUavFloorDesigner : public StageDesigner {
 public:
  explicit PerUavFloorDesigner(DesignOptions o) : o_(o), ends_(make_stage_designer("direct", o)) {}
  std::string name() const override { return "per-uav-floor"; }
  StageDesign design(const MultiUavStage& st) const override {
    if (st.objective != DesignObjective::rate_floor) return ends_->design(st);
    if (!st.user_tracks.empty() || !(st.rate_floor_bps > 0.0))
      throw std::invalid_argument("per-uav-floor: needs fixed users and rate_floor_bps > 0");
    const auto t0 = std::chrono::steady_clock::now();
    const Paths start =
        st.initial_paths.empty() ? fleet_start_paths(st, "straight").paths : st.initial_paths;
    Nlp nlp("per_uav_floor");
    std::vector<TrajectoryBlock> uav;
    std::vector<HoverPoints> hovers;
    for (std::size_t u = 0; u < st.uavs.size(); ++u) {
      uav.push_back(TrajectoryBlock::add(nlp, st.scene, st.uavs[u], start[u], prefix_of(u)));
      hovers.push_back(uav[u].hovers());
    }
    const int targets = static_cast<int>(st.target_estimates.size());
    const SensingBlock sensing = SensingBlock::add(nlp, st.scene, targets);
    const VariableBlock worst = nlp.add_variables("worst_crb", {{"worst_crb", 0.0, kInfinity}});
    nlp.minimize(nlp.expr(worst)[0]);
    for (int j = 0; j < targets; ++j)
      nlp.add_constraint(sensing.crb(j, hovers) - nlp.expr(worst)[0], -kInfinity, 0.0);
    ParameterValues p = nlp.parameter_values();
    for (std::size_t u = 0; u < uav.size(); ++u) {
      uav[u].add_speed_limits(nlp), uav[u].add_energy_limit(nlp);
      nlp.add_constraint((uav[u].rate_avg() - st.rate_floor_bps) / st.scene.bandwidth_hz, 0.0,
                         kInfinity, prefix_of(u) + "rate_floor");
      for (std::size_t b = u + 1; b < uav.size() && st.min_separation_m > 0.0; ++b)
        for (int i = 0; i < st.n_waypoints; ++i)
          nlp.add_constraint(
              (square(uav[u].x(i) - uav[b].x(i)) + square(uav[u].y(i) - uav[b].y(i))) /
                  (st.min_separation_m * st.min_separation_m),
              1.0, kInfinity);
      uav[u].set(p, st.starts[u], st.energy_budgets_j[u],
                 st.earlier_rate_sums_bps.empty() ? 0.0 : st.earlier_rate_sums_bps[u],
                 st.earlier_waypoints);
    }
    for (int j = 0; j < targets; ++j)
      sensing.set(p, j, st.target_estimates[j],
                  with_design_prior(st.scene,
                                    st.earlier_fims.empty() ? Fim<double>{} : st.earlier_fims[j]));
    nlp.set_parameter_values(p);
    StageDesign d;
    d.method = name();
    d.paths = start;
    d.metrics = exact(st, start);
    SolveRequest request;
    request.start.x.resize(nlp.n_variables());
    for (std::size_t u = 0; u < uav.size(); ++u) uav[u].store(start[u], request.start.x);
    worst.of(request.start.x)[0] =
        *std::max_element(d.metrics.crb_m2.begin(), d.metrics.crb_m2.end());
    request.hints.objective_scale = direct_objective_scale(d.metrics.sensing_m2);
    const auto solver = make_solver(o_.solver, o_.solver_options);
    const SolveResult r = solver->solve_request(
        CompiledNlp(nlp, {.hessian = o_.exact_hessian && solver->uses_hessian()}), request);
    Paths end;
    for (const TrajectoryBlock& t : uav) end.push_back(t.waypoints(r.x));
    const MultiUavStageMetrics m = exact(st, end);
    d.fell_back = ranks_before(d.metrics, false, m, r.success);  // the start was better
    if (!d.fell_back) d.paths = end, d.metrics = m;
    d.success = r.success && !d.fell_back && d.metrics.feasible;
    d.infeasible = !d.metrics.constraint_met;
    d.status = r.status + (d.fell_back ? " (start kept)" : "") +
               (d.metrics.feasible || d.infeasible ? "" : " (limits violated)");
    if (d.infeasible) {
      char what[128];
      std::snprintf(
          what, sizeof what,
          "Infeasible_Constraint: per-UAV floor %.6g bit/s not met "
          "(worst UAV %.6g bit/s); ",
          st.rate_floor_bps,
          *std::min_element(d.metrics.rate_avg_bps.begin(), d.metrics.rate_avg_bps.end()));
      d.status = what + d.status;
    }
    d.iterations = d.inner_iterations = r.iterations;
    d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
  }

 private:
  static std::string prefix_of(std::size_t u) { return "uav" + std::to_string(u) + "."; }
  DesignOptions o_;
  std::unique_ptr<StageDesigner> ends_;
};

int main() {
  register_stage_designer("per-uav-floor", [](const DesignOptions& o) {
    return std::make_unique<PerUavFloorDesigner>(o);
  });
  Scenario sc = default_scenario();
  sc.design.horizon = DesignHorizon::stage;  // the greedy stages the numbers above measured
  sc.design.objective = DesignObjective::rate_floor;
  sc.design.rate_floor_bps = 6.6e6;
  MissionOptions mo;
  mo.method = "per-uav-floor";

  const MissionResult mission = run_mission(sc, mo);
  std::printf("mission, R_min %.3g bit/s\nstage  CRB~ (m^2)  rate (bit/s)  energy (J)  status\n",
              sc.design.rate_floor_bps);
  for (std::size_t i = 0; i < mission.stages.size(); ++i) {
    const StageDesign& d = mission.stages[i].design;
    std::printf("%5zu  %11.4g  %12.6g  %10.1f  %s\n", i + 1, d.metrics.sensing_m2,
                d.metrics.rate_mean_bps, mission.stages[i].energy_j[0],
                d.success ? "ok" : d.status.c_str());
  }
  std::printf(
      "mission: CRB %.4g m^2, rate %.6g bit/s, energy %.1f J, error %.3f m, %d infeasible,"
      " %s\n",
      mission.metrics.crb_sum_m2, mission.metrics.rate_mean_bps, mission.metrics.energy_j,
      std::sqrt(mission.metrics.error_sq_m2), mission.infeasible_stages,
      mission.solver_failure ? "solver failure" : "no failure");

  const MonteCarloSummary mc = run_monte_carlo(sc, mo, 4, 2, nullptr).summary;
  std::printf(
      "Monte Carlo, %d runs: MSE %.4g m^2, CRB %.4g m^2, rate %.6g bit/s, energy %.1f J, "
      "%d failures, %d infeasible\n",
      mc.runs, mc.mse_m2, mc.crb_m2_mean, mc.rate_avg_bps_mean, mc.energy_j_mean,
      mc.solver_failures, mc.infeasible_runs);

  ParetoOptions po;
  po.points = 5, po.bounds = {DesignObjective::rate_floor}, po.etas = {0.8},
  po.method = "per-uav-floor";
  const ParetoResult front = trace_stage_front(first_fleet_stage(sc), {sc.scene.target}, po);
  std::printf("stage-1 front\nR_min (bit/s)  CRB~ (m^2)  rate (bit/s)  energy (J)  status\n");
  for (const ParetoPoint& q : front.fronts[0].points) {
    char floor[32];
    std::snprintf(floor, sizeof floor, "%.6g", q.rate_floor_bps);
    std::printf("%13s  %10.4g  %12.6g  %10.1f  %s\n",
                std::isnan(q.eta) ? floor : (q.eta == 1.0 ? "sensing end" : "comm end"), q.crb_m2,
                q.rate_avg_bps, q.energy_j, q.success ? "ok" : q.status.c_str());
  }

  // Two UAVs (run from the project root): stage 1 here; a fleet mission takes the floor too.
  MultiUavStage two = first_fleet_stage(load_scenario_file("scenarios/two-uav.toml"));
  two.objective = DesignObjective::rate_floor, two.rate_floor_bps = 6.6e6;
  std::printf(
      "two-UAV stage 1, R_min %.3g bit/s\nmethod         CRB~ (m^2)  rate 0 (bit/s)  "
      "rate 1 (bit/s)  energy 0, 1 (J)    status\n",
      two.rate_floor_bps);
  for (const char* method : {"direct", "per-uav-floor"}) {  // direct: the floor on the mean R
    const StageDesign d = make_stage_designer(method)->design(two);
    std::printf("%-13s  %10.4g  %14.6g  %14.6g  %7.1f, %7.1f  %s\n", method, d.metrics.sensing_m2,
                d.metrics.rate_avg_bps[0], d.metrics.rate_avg_bps[1], d.metrics.energy_j[0],
                d.metrics.energy_j[1], d.success ? "ok" : d.status.c_str());
  }
  return 0;
}
