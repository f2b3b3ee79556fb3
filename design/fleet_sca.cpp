#include "isac/design/fleet_sca.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/multi_uav_sca_problem.hpp"
#include "isac/solvers/kkt_certificate.hpp"
#include "isac/solvers/solver_registry.hpp"

namespace isac {

FleetStageDesign design_fleet_stage_sca(const MultiUavStage& stage,
                                        const std::vector<std::vector<Vec2>>& start_paths,
                                        const DesignOptions& options, ScaResult* trace) {
  const auto t0 = std::chrono::steady_clock::now();
  const MultiUavScaProblem problem(
      stage, start_paths,
      {.proximal = options.sca_proximal, .crb_curvature = options.sca_crb_curvature});
  // The single-UAV ScaDesigner's hints (design/stage_design.cpp, where each is measured):
  // the convex subproblem's objective scaled to order one at the start, a small initial
  // barrier (each subproblem starts at the previous iterate, near its solution) and zero
  // initial multipliers on cold starts (the concave liftings' multipliers must not start
  // with the wrong sign).
  SolveHints hints;
  const double magnitude = problem.objective_magnitude();
  if (std::isfinite(magnitude) && magnitude > 0.0) {
    hints.objective_scale = std::clamp(1.0 / magnitude, 1e-4, 1e6);
  }
  hints.initial_barrier = 1e-3;
  hints.zero_initial_multipliers = true;
  const std::unique_ptr<NlpSolver> solver = make_solver(options.solver, options.solver_options);
  const ScaResult r = ScaSolver(options.sca).solve(problem, *solver, hints);

  FleetStageDesign d;
  d.method = "sca";
  d.start = "given";
  d.status = r.status;
  // Reaching the iteration cap is not a failure: every iterate is feasible and no worse than
  // the one before. An inner failure or an infeasible end is.
  d.success = r.feasible && (r.converged || r.status == "Iteration_Limit");
  if (d.success && !solver->tests_first_order()) {
    // At a fixed point the subproblem linearised at z has the exact problem's values and
    // gradients at z: its KKT conditions are the stage's (with the liftings).
    CompiledNlp sub(problem.subproblem());
    sub.set_parameters(problem.subproblem_parameters(r.point));
    CertificateOptions o;
    if (hints.objective_scale > 0.0) o.objective_scale = hints.objective_scale;
    o.kkt_tolerance = 1e-4;  // the single-UAV designs' kDesignKktTolerance
    const Certificate c = certify(sub, r.point, {}, {}, {}, o);
    if (c.verdict == "not-kkt") {
      char note[96];
      std::snprintf(note, sizeof note, " (not a KKT point: stationarity %.2g)", c.stationarity);
      d.status += note;
      d.success = false;
    }
  }
  d.waypoints = problem.waypoints(r.point);
  const MultiUavStageMetrics m = problem.evaluate(d.waypoints);
  d.objective = m.objective;
  d.crb_m2 = m.crb_m2;
  d.rate_avg_bps = m.rate_avg_bps;
  d.energy_j = m.energy_j;
  d.min_distance_m = m.min_distance_m;
  d.feasible = m.feasible;
  d.max_relative_violation = m.max_relative_violation;
  d.iterations = r.iterations;
  for (const ScaIteration& it : r.history) d.inner_iterations += it.inner_iterations;
  d.fell_back = false;
  if (trace) *trace = r;
  d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

namespace {

// Lower is better: feasible successes, then feasible designs, then the rest by violation.
int rank(const FleetStageDesign& d) { return d.feasible ? (d.success ? 0 : 1) : 2; }

bool better(const FleetStageDesign& a, const FleetStageDesign& b) {
  if (rank(a) != rank(b)) return rank(a) < rank(b);
  if (rank(a) == 2) return a.max_relative_violation < b.max_relative_violation;
  return a.objective < b.objective;
}

}  // namespace

FleetStageDesign design_fleet_stage_sca(const MultiUavStage& stage, const DesignOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  check_multi_uav_stage(stage);
  const std::vector<std::string> families =
      options.starts.empty() ? std::vector<std::string>{"straight"} : options.starts;
  const std::vector<std::string>& known = fleet_start_families();
  for (const std::string& f : families) {
    if (std::find(known.begin(), known.end(), f) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument("fleet stage design: start family '" + f +
                                  "' is not one of: " + list);
    }
  }
  FleetStageDesign best;
  bool have = false;
  int iterations = 0, inner_iterations = 0;
  std::string status;
  for (const std::string& family : families) {
    const FleetStartPaths start = fleet_start_paths(stage, family);
    FleetStageDesign d = design_fleet_stage_sca(stage, start.paths, options);
    d.start = family;
    iterations += d.iterations;
    inner_iterations += d.inner_iterations;
    status += (status.empty() ? "" : "; ") + family + ": " +
              (start.note.empty() ? "" : start.note + "; ") + d.status;
    if (!have || better(d, best)) {
      best = std::move(d);
      have = true;
    }
  }
  best.iterations = iterations;
  best.inner_iterations = inner_iterations;
  if (families.size() > 1) {
    best.status = "kept " + best.start + (best.feasible ? "" : " (no feasible point met)") + " (" +
                  status + ")";
  } else {
    best.status = status;
  }
  best.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return best;
}

}  // namespace isac
