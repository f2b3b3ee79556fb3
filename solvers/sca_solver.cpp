#include "isac/solvers/sca_solver.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace isac {
namespace {

std::vector<double> along(const std::vector<double>& from, const std::vector<double>& to,
                          double omega) {
  std::vector<double> z(from.size());
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = from[i] + omega * (to[i] - from[i]);
  return z;
}

struct Step {
  double omega = 0.0;
  double objective = 0.0;
};

// The best feasible step on [0, 1]: a uniform grid, then golden-section search in the
// bracket around the best grid point (the objective along the segment is smooth but need not
// be unimodal, hence the grid first).
Step line_search(const ScaProblem& problem, const std::vector<double>& from,
                 const std::vector<double>& to, double j0, const ScaOptions& o) {
  const auto value = [&](double omega) {
    const std::vector<double> z = along(from, to, omega);
    if (problem.violation(z) > o.feasibility_tolerance) {
      return std::numeric_limits<double>::infinity();
    }
    const double j = problem.objective(z);
    return std::isnan(j) ? std::numeric_limits<double>::infinity() : j;
  };
  Step best{0.0, j0};
  const int grid = std::max(1, o.line_search_grid);
  for (int k = 1; k <= grid; ++k) {
    const double omega = static_cast<double>(k) / grid;
    const double j = value(omega);
    if (j < best.objective) best = {omega, j};
  }
  double lo = std::max(0.0, best.omega - 1.0 / grid);
  double hi = std::min(1.0, best.omega + 1.0 / grid);
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = hi - r * (hi - lo), d = lo + r * (hi - lo);
  double jc = value(c), jd = value(d);
  for (int k = 0; k < o.line_search_refinements; ++k) {
    if (jc < jd) {
      hi = d, d = c, jd = jc, c = hi - r * (hi - lo), jc = value(c);
    } else {
      lo = c, c = d, jc = jd, d = lo + r * (hi - lo), jd = value(d);
    }
  }
  if (jc < best.objective) best = {c, jc};
  if (jd < best.objective) best = {d, jd};
  return best;
}

// What an inner solve cost, added to the result's totals and to the iteration's count.
void add_cost(ScaResult& result, ScaIteration& it, const SolveResult& s) {
  EvaluationCounts& total = result.inner_evaluations;
  total.objective += s.evaluations.objective;
  total.gradient += s.evaluations.gradient;
  total.constraints += s.evaluations.constraints;
  total.jacobian += s.evaluations.jacobian;
  total.hessian += s.evaluations.hessian;
  result.inner_wall_s += s.wall_s;
  result.inner_evaluation_s += s.evaluation_s;
  result.inner_linear_solver_s += s.linear_solver_s;
  it.inner_iterations += s.iterations;
}

}  // namespace

ScaResult ScaSolver::solve(const ScaProblem& problem, const NlpSolver& inner,
                           const SolveHints& hints) const {
  const auto t0 = std::chrono::steady_clock::now();
  ScaResult result;
  result.status = "Iteration_Limit";
  // Compiled once; iterations only set parameters.
  CompiledNlp sub(problem.subproblem(), {.hessian = inner.uses_hessian()});
  const auto cold = [&](const std::vector<double>& x0) {
    SolveRequest request;
    request.start.x = x0;
    request.hints = hints;
    return inner.solve_request(sub, request);
  };
  std::vector<double> z = problem.initial_point();
  double j = problem.objective(z);
  result.history.push_back({j, 0.0, problem.metrics(z), "", 0, 0.0});
  WarmStart warm;  // multipliers of the last subproblem that succeeded
  bool have_warm = false;
  for (int l = 1; l <= options_.max_iterations; ++l) {
    sub.set_parameters(problem.subproblem_parameters(z));
    ScaIteration it;
    SolveResult s;
    if (options_.warm_start && have_warm) {
      warm.x = z;
      s = inner.solve_request(sub, {warm, hints});
      // A warm start that fails must not fail where a cold one would not: retry cold once.
      if (!s.success && !s.acceptable) {
        add_cost(result, it, s);
        s = cold(z);
        s.status += " (after a failed warm start)";
      }
    } else {
      s = cold(z);
    }
    add_cost(result, it, s);
    it.inner_status = s.status;
    it.inner_objective = s.objective;
    // An inner point that is not usable (solver failure without a point) ends the loop; an
    // inexact one is still a direction to search along, and the line search keeps J monotone.
    if (s.x.size() != z.size()) {
      result.status = "Inner_Solver_Failed: " + s.status;
      break;
    }
    have_warm = s.success || s.acceptable;  // no stale multipliers after a failure
    if (have_warm) {
      warm.lambda = s.lambda;
      warm.z_lower = s.z_lower;
      warm.z_upper = s.z_upper;
    }
    const Step step = line_search(problem, z, s.x, j, options_);
    const double j_old = j;
    z = along(z, s.x, step.omega);
    j = step.objective;
    it.objective = j;
    it.omega = step.omega;
    it.metrics = problem.metrics(z);
    result.history.push_back(it);
    result.iterations = l;
    if (!s.success && !s.acceptable && step.omega == 0.0) {
      result.status = "Inner_Solver_Failed: " + s.status;
      break;
    }
    if (std::abs(j - j_old) <= options_.relative_tolerance * std::abs(j_old)) {
      result.converged = true;
      result.status = "Converged";
      break;
    }
  }
  result.point = z;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace isac
