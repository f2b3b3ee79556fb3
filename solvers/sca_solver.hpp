// Successive convex approximation (the paper's Section IV, generic over ScaProblem).
//
//   z(0) = problem.initial_point()
//   repeat l = 1, 2, ...
//     set the subproblem's parameters to the linearisation at z(l-1) (no rebuild)
//     z*   = argmin of the convex subproblem, by the inner NLP solver, started at z(l-1)
//     omega* = argmin over omega in [0, max_step] of the true objective at
//              z(l-1) + omega (z* - z(l-1)) among feasible points (eqs. 54-55, there [0, 1]; the
//              default max_step 2 extrapolates, ScaOptions): a grid, then golden-section refinement
//     z(l) = z(l-1) + omega* (z* - z(l-1))
//   until |J(l) - J(l-1)| <= rel_tol |J(l-1)| or l = max_iterations.
// omega = 0 is always a candidate, so J never increases once an iterate is feasible. From an
// infeasible start (a rate floor or CRB cap its start path misses) the line search ranks
// points by violation first, so the iterates move towards feasibility; the relative-change test
// applies only between feasible iterates, and an infeasible iterate that no step improves ends
// the loop ("Infeasible: ...", feasible false). An inner solve that fails is
// reported in the iteration record and in the result; SCA then stops at its last iterate.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "isac/problems/nlp/sca_problem.hpp"
#include "isac/solvers/nlp_solver.hpp"

namespace isac {

struct ScaOptions {
  int max_iterations = 30;
  // The stop |J(l) - J(l-1)| <= relative_tolerance |J(l-1)|. 1e-6 (the paper and 910c651:
  // 1e-4): measured on `isac montecarlo --runs 40 --seed 3` (default scenario, eta 0.8), the
  // mean mission objective eta CRB - (1 - eta) Rbar / B is -1.63884 at 1e-4, -1.64114 at 1e-5,
  // -1.64171 at 1e-6 (910c651: -1.64145), for 33% (1e-5) and 52% (1e-6) more CPU time; SCA's
  // steps shrink near its fixed point, so 1e-4 stopped while J still fell (docs/METHODS.md).
  double relative_tolerance = 1e-6;
  // The step omega is searched in [0, max_step] (the paper, eqs. 54-55: [0, 1]). Beyond 1 the
  // step extrapolates past the subproblem's solution. The subproblem's models are global
  // bounds that are tight only at their point (the CRB's, the rate's, the liftings'), so near
  // SCA's fixed point its steps are too short: on the default scenario the line search picked
  // omega = 1, the end of the segment, in every iteration, and J converged linearly with
  // ratio ~0.7. A candidate beyond 1 must be feasible under the exact model without
  // feasibility_tolerance (nothing else vouches for it), so J still never increases and
  // every iterate is feasible. Measured (issue 20; docs/PERFORMANCE.md), isac montecarlo
  // --runs 40 --seed 2: mean mission objective -1.3697186 -> -1.3697783 at 20 kJ,
  // -1.6416758 -> -1.6419344 at 35 kJ, -1.8476836 -> -1.8477035 at 50 kJ, in fewer SCA
  // iterations; 0 failures before and after.
  double max_step = 2.0;
  int line_search_grid = 20;            // omega = 0, max_step/grid, ..., max_step, then refined
  int line_search_refinements = 20;     // golden-section steps around the best grid point
  double feasibility_tolerance = 1e-6;  // relative, for candidate points
  // Start every subproblem after the first from the new iterate with the previous
  // subproblem's multipliers (NlpSolver::solve_warm(nlp, WarmStart)). The subproblems change little
  // from one iteration to the next; a cold start re-estimates the multipliers by least
  // squares, often with the wrong signs on the concave liftings, and Ipopt then spends its
  // iterations on regularisation (docs/METHODS.md).
  bool warm_start = true;
  // The initial barrier parameter of every warm-started subproblem (> 0: it replaces the hints'
  // SolveHints::initial_barrier for them; 0: the hints' value). The previous subproblem's
  // primal-dual point is near the new solution, and a larger barrier first pushes it back into
  // the interior. Measured (issue 20) on stage_solve_bench --sizes 25 --seeds 2 --methods sca
  // with the designer's 1e-3 for all subproblems: 134.4 Ipopt iterations per stage solve; with
  // 1e-6 / 1e-7 / 1e-8 for the warm ones: 98.9 / 91.8 / 89.1, all 37 solved; isac montecarlo
  // --runs 40 --method sca --seed 3 at 1e-7: mean J -1.6417099 (1e-3: -1.6417098), 0 failures.
  double warm_barrier = 1e-7;
};

struct ScaIteration {
  double objective = 0.0;  // true objective after the step
  double omega = 0.0;      // step taken
  std::map<std::string, double> metrics;
  std::string inner_status;
  int inner_iterations = 0;
  double inner_objective = 0.0;  // the subproblem's optimum
};

struct ScaResult {
  std::vector<double> point;
  bool converged = false;  // the relative-change test was met
  bool feasible = true;    // the final point meets the constraints (violation <= tolerance)
  // "Converged", "Iteration_Limit", "Inner_Solver_Failed: <status>", "Infeasible: <...>"
  std::string status;
  int iterations = 0;
  double wall_s = 0.0;
  std::vector<ScaIteration> history;  // entry 0: the initial point (omega 0, no inner solve)
  EvaluationCounts inner_evaluations;
  double inner_wall_s = 0.0;           // in the inner solver, summed over iterations
  double inner_evaluation_s = 0.0;     // of which in evaluations
  double inner_linear_solver_s = 0.0;  // of which in its linear algebra
};

class ScaSolver {
 public:
  explicit ScaSolver(ScaOptions options = {}) : options_(options) {}
  // `hints` go to every inner solve. The subproblem is compiled with its Hessian only when
  // inner.uses_hessian().
  ScaResult solve(const ScaProblem& problem, const NlpSolver& inner,
                  const SolveHints& hints = {}) const;
  // The same on a subproblem compiled by the caller (one compiled problem reused for many
  // stages: design/stage_nlp_cache.hpp): `subproblem` must be compiled from
  // problem.subproblem() or an Nlp built the same way, with a Hessian exactly when
  // inner.uses_hessian() (else std::invalid_argument). Every parameter is set from
  // problem.subproblem_parameters before each inner solve, so its earlier values do not
  // matter; the result is the one the overload above gives.
  ScaResult solve(const ScaProblem& problem, CompiledNlp& subproblem, const NlpSolver& inner,
                  const SolveHints& hints = {}) const;
  const ScaOptions& options() const { return options_; }

 private:
  ScaOptions options_;
};

}  // namespace isac
