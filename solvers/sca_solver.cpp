#include "isac/solvers/sca_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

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
  double excess = 0.0;  // violation beyond the tolerance (0: feasible)
};

// Feasible points first, then the smaller violation, then the smaller objective. From a
// feasible iterate this is "the least objective among feasible points"; from an infeasible one
// (a rate floor or CRB cap the start path misses) it moves towards feasibility first.
bool better(const Step& a, const Step& b) {
  if (a.excess != b.excess) return a.excess < b.excess;
  return a.objective < b.objective;
}

// The best step on [0, max_step] by `better`: a uniform grid, then golden-section search in the
// bracket around the best grid point (the objective along the segment is smooth but need not
// be unimodal, hence the grid first).
Step line_search(const ScaProblem& problem, const std::vector<double>& from,
                 const std::vector<double>& to, const Step& start, const ScaOptions& o) {
  const auto value = [&](double omega) {
    const std::vector<double> z = along(from, to, omega);
    const double v = problem.violation(z);
    const double j = problem.objective(z);
    if (std::isnan(v) || std::isnan(j)) {
      return Step{omega, std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
    }
    // On the segment (omega <= 1) every point lies in the subproblem's conservative set, and
    // the tolerance only absorbs rounding. Beyond it nothing vouches for a point but this check,
    // so it must be feasible without the tolerance: an extrapolated step could otherwise ride
    // the energy constraint 1e-6 above its budget.
    const double tolerance = omega <= 1.0 ? o.feasibility_tolerance : 0.0;
    return Step{omega, j, std::max(0.0, v - tolerance)};
  };
  Step best = start;
  const int grid = std::max(1, o.line_search_grid);
  const double top = o.max_step > 0.0 ? o.max_step : 1.0;
  const double spacing = top / grid;
  for (int k = 1; k <= grid; ++k) {
    const Step c = value(top * k / grid);  // top 1: the paper's grid exactly
    if (better(c, best)) best = c;
  }
  double lo = std::max(0.0, best.omega - spacing);
  double hi = std::min(top, best.omega + spacing);
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  Step c = value(hi - r * (hi - lo)), d = value(lo + r * (hi - lo));
  for (int k = 0; k < o.line_search_refinements; ++k) {
    if (better(c, d)) {
      hi = d.omega, d = c, c = value(hi - r * (hi - lo));
    } else {
      lo = c.omega, c = d, d = value(lo + r * (hi - lo));
    }
  }
  if (better(c, best)) best = c;
  if (better(d, best)) best = d;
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
  // Compiled once; iterations only set parameters.
  CompiledNlp sub(problem.subproblem(), {.hessian = inner.uses_hessian()});
  ScaResult result = solve(problem, sub, inner, hints);
  // The compilation is part of this solve's time, as it always was.
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

ScaResult ScaSolver::solve(const ScaProblem& problem, CompiledNlp& sub, const NlpSolver& inner,
                           const SolveHints& hints) const {
  const auto t0 = std::chrono::steady_clock::now();
  if (sub.has_hessian() != inner.uses_hessian() || sub.n() != problem.subproblem().n_variables() ||
      sub.m() != problem.subproblem().n_constraints()) {
    throw std::invalid_argument(
        "ScaSolver: the compiled subproblem (" + std::to_string(sub.n()) + " variables, " +
        std::to_string(sub.m()) + " constraints, Hessian " + (sub.has_hessian() ? "yes" : "no") +
        ") does not match the problem's (" + std::to_string(problem.subproblem().n_variables()) +
        ", " + std::to_string(problem.subproblem().n_constraints()) + ", the inner solver " +
        (inner.uses_hessian() ? "uses" : "does not use") + " a Hessian)");
  }
  ScaResult result;
  result.status = "Iteration_Limit";
  const auto cold = [&](const std::vector<double>& x0) {
    SolveRequest request;
    request.start.x = x0;
    request.hints = hints;
    return inner.solve_request(sub, request);
  };
  std::vector<double> z = problem.initial_point();
  double j = problem.objective(z);
  double excess = std::max(0.0, problem.violation(z) - options_.feasibility_tolerance);
  if (std::isnan(excess)) excess = std::numeric_limits<double>::infinity();
  result.history.push_back({j, 0.0, problem.metrics(z), "", 0, 0.0});
  WarmStart warm;  // multipliers of the last subproblem that succeeded
  bool have_warm = false;
  for (int l = 1; l <= options_.max_iterations; ++l) {
    sub.set_parameters(problem.subproblem_parameters(z));
    ScaIteration it;
    SolveResult s;
    if (options_.warm_start && have_warm) {
      warm.x = z;
      SolveHints warm_hints = hints;
      if (options_.warm_barrier > 0.0) warm_hints.initial_barrier = options_.warm_barrier;
      s = inner.solve_request(sub, {warm, warm_hints});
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
    const Step step = line_search(problem, z, s.x, {0.0, j, excess}, options_);
    const double j_old = j;
    const bool was_feasible = excess == 0.0;
    z = along(z, s.x, step.omega);
    j = step.objective;
    excess = step.excess;
    it.objective = j;
    it.omega = step.omega;
    it.metrics = problem.metrics(z);
    result.history.push_back(it);
    result.iterations = l;
    if (!s.success && !s.acceptable && step.omega == 0.0) {
      result.status = "Inner_Solver_Failed: " + s.status;
      break;
    }
    if (excess > 0.0 && step.omega == 0.0) {
      result.status = "Infeasible: no step reduces the violation";
      break;
    }
    if (was_feasible && std::abs(j - j_old) <= options_.relative_tolerance * std::abs(j_old)) {
      result.converged = true;
      result.status = "Converged";
      break;
    }
  }
  result.point = z;
  result.feasible = excess == 0.0;
  if (!result.feasible && result.status.rfind("Infeasible", 0) != 0) {
    result.status = "Infeasible: " + result.status;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace isac
