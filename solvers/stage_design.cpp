#include "solvers/stage_design.hpp"

#include <chrono>
#include <stdexcept>

#include "problems/direct_stage_nlp.hpp"
#include "problems/sca_stage_problem.hpp"
#include "solvers/ipopt_solver.hpp"

namespace isac {
namespace {

void check_setup(const StageSetup& setup) {
  if (setup.n_waypoints < 1) {
    throw std::invalid_argument("stage design: n_waypoints = " +
                                std::to_string(setup.n_waypoints) + ", must be at least 1");
  }
  if (!setup.initial_waypoints.empty() &&
      static_cast<int>(setup.initial_waypoints.size()) != setup.n_waypoints) {
    throw std::invalid_argument("stage design: " + std::to_string(setup.initial_waypoints.size()) +
                                " initial waypoints for a stage of " +
                                std::to_string(setup.n_waypoints));
  }
}

void record(StageDesign& d, const StageMetrics& m) {
  d.objective_history.push_back(m.objective);
  d.crb_history.push_back(m.crb_design_m2);
  d.rate_history.push_back(m.rate_avg_bps);
}

}  // namespace

SolverOptions DesignOptions::default_ipopt_options() {
  return {{"tol", 1e-8}, {"constr_viol_tol", 1e-9}, {"max_iter", 1000}};
}

std::vector<std::string> stage_designer_names() { return {"sca", "direct"}; }

std::unique_ptr<StageDesigner> make_stage_designer(const std::string& method,
                                                   const DesignOptions& options) {
  if (method == "direct") return std::make_unique<DirectDesigner>(options);
  if (method == "sca") return std::make_unique<ScaDesigner>(options);
  throw std::invalid_argument("unknown design method '" + method + "'; valid: sca, direct");
}

StageDesign DirectDesigner::design(const ModelConstants& k, const StageSetup& setup) const {
  check_setup(setup);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Vec2> start =
      setup.initial_waypoints.empty() ? initial_stage_path(k, setup) : setup.initial_waypoints;
  const StageData data = stage_data(k, setup);
  const DirectStageNlp problem(k, setup, start);
  const CompiledNlp compiled(problem.nlp(), {.hessian = options_.exact_hessian});
  const SolveResult s = IpoptSolver(options_.ipopt).solve(compiled, problem.variables(start));

  StageDesign d;
  d.method = name();
  const StageMetrics m0 = evaluate_stage(k, setup, data, start);
  record(d, m0);
  d.status = s.status;
  d.success = s.success;
  d.iterations = d.inner_iterations = s.iterations;
  d.waypoints = s.x.empty() ? start : problem.waypoints(s.x);
  d.metrics = evaluate_stage(k, setup, data, d.waypoints);
  if (!d.metrics.feasible && m0.feasible) {
    d.waypoints = start;
    d.metrics = m0;
    d.fell_back = true;
  }
  record(d, d.metrics);
  d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

StageDesign ScaDesigner::design(const ModelConstants& k, const StageSetup& setup) const {
  check_setup(setup);
  const auto t0 = std::chrono::steady_clock::now();
  const ScaStageProblem problem(k, setup);
  const ScaResult r = ScaSolver(options_.sca).solve(problem, IpoptSolver(options_.ipopt));

  StageDesign d;
  d.method = name();
  d.status = r.status;
  // Reaching the iteration cap is not a failure: every iterate is feasible and no worse than the
  // one before. Only an inner solver failure is.
  d.success = r.converged || r.status == "Iteration_Limit";
  d.iterations = r.iterations;
  for (const ScaIteration& it : r.history) {
    d.objective_history.push_back(it.objective);
    d.crb_history.push_back(it.metrics.at("crb_m2"));
    d.rate_history.push_back(it.metrics.at("rate_avg_bps"));
    d.inner_iterations += it.inner_iterations;
  }
  // Every SCA iterate passed the exact feasibility check of the line search (omega = 0 keeps
  // the previous iterate), so the final point is the last feasible iterate by construction.
  d.waypoints = problem.waypoints(r.point);
  d.metrics = evaluate_stage(k, setup, problem.data(), d.waypoints);
  d.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

}  // namespace isac
