// NlpSolver: the interface every NLP solver of the project implements (Ipopt, NLopt's
// algorithms); solvers are made by name in solvers/solver_registry.hpp.
//
// Conventions every implementation keeps (so that a caller, the certificate of
// solvers/kkt_certificate.hpp and the comparison tools need not know which solver ran)
//  - Multipliers: the Lagrangian is  L = f + lambda^T g - z_lower^T (x - x_lower)
//    + z_upper^T (x - x_upper), so at a KKT point  grad f + J^T lambda - z_lower + z_upper = 0,
//    lambda_i <= 0 where g_i is at its lower bound, >= 0 at its upper bound, free for an
//    equality; z_lower, z_upper >= 0 (Ipopt's own convention: for HS071 lambda = (-0.5523,
//    0.1615)). A solver that computes no multipliers leaves the three vectors empty
//    (`has_multipliers` false); the certificate then estimates them by least squares.
//  - `success` means: the solver's own convergence test at its requested tolerances was met
//    (a first-order point for the local solvers here, not a certificate of optimality).
//    `acceptable` means it stopped at a looser level it reports as such. Neither is set on
//    an iteration or evaluation limit, an infeasibility verdict, or a refused problem.
//  - `solve*` never throws for a solver failure (the result's `status` says what happened, as
//    "<Solver_Status>: <why>" when there is a why); it throws std::invalid_argument for inputs
//    of the wrong size.
//  - `uses_hessian()`: false when the solver never evaluates the Hessian of the Lagrangian;
//    build the CompiledNlp with CompileOptions{.hessian = solver.uses_hessian()} to skip
//    deriving and compiling it (a solver that uses it also runs without it, on its own
//    approximation, when the CompiledNlp has none).
//  - Threads: `thread_safe()` says whether one instance may run solves from several threads at
//    once (different CompiledNlps, or copies of one: a CompiledNlp is one thread's). Every
//    solver of this project is const during solves; those whose library keeps global state
//    serialise their solves with a process-wide lock and still say true.
#pragma once

#include <map>
#include <string>
#include <variant>
#include <vector>

#include "isac/problems/nlp/nlp.hpp"

namespace isac {

using OptionValue = std::variant<int, double, std::string>;
using SolverOptions = std::map<std::string, OptionValue>;

struct EvaluationCounts {
  int objective = 0;
  int gradient = 0;
  int constraints = 0;
  int jacobian = 0;
  int hessian = 0;
};

struct SolveResult {
  std::string status;       // the solver's own status name, e.g. "Solve_Succeeded"
  bool success = false;     // converged to the requested tolerance (see the conventions)
  bool acceptable = false;  // stopped at the solver's looser "acceptable" level
  int iterations = 0;       // the solver's iterations (evaluations for NLopt, which has none)
  double objective = 0.0;
  std::vector<double> x;        // final point, size n
  std::vector<double> lambda;   // constraint multipliers, size m (empty: none computed)
  std::vector<double> z_lower;  // bound multipliers, size n (empty: none computed)
  std::vector<double> z_upper;
  double max_violation = 0.0;  // of constraints and bounds at x
  double wall_s = 0.0;         // wall time of the solve, s
  // Where the wall time went (s; 0 when the solver cannot tell): in this project's function
  // and derivative evaluations, and in the solver's linear algebra (for Ipopt: MUMPS's
  // symbolic and numeric factorisations and back-solves). The rest is the solver's own work.
  double evaluation_s = 0.0;
  double linear_solver_s = 0.0;
  EvaluationCounts evaluations;

  bool has_multipliers() const { return !lambda.empty() || !z_lower.empty(); }
};

// A primal-dual start: x and the multipliers of an earlier solve of a nearby problem (same
// sizes, the sign convention above). A solver that cannot use multipliers starts from x alone.
struct WarmStart {
  std::vector<double> x;        // size n
  std::vector<double> lambda;   // size m
  std::vector<double> z_lower;  // size n
  std::vector<double> z_upper;  // size n
};

// What a caller knows about a solve, stated as intents; each solver maps them onto its own
// settings and ignores those it has no use for. An option the user set on the solver by name
// always wins over the intent that would set it.
struct SolveHints {
  // Multiply the objective by this inside the solver (0: no scaling). Absolute tolerances
  // then apply to a problem of order one.
  double objective_scale = 0.0;
  // Interior-point solvers: the initial barrier parameter (0: the solver's default; small
  // when the start is near a solution and a large barrier would push it away).
  double initial_barrier = 0.0;
  // Cold starts: start the constraint multipliers at 0 instead of a least-squares estimate
  // (keeps the Hessian of the Lagrangian of a convex problem semidefinite at the start).
  bool zero_initial_multipliers = false;
  // A retry after a failed solve: the solver's more robust strategy (Ipopt: the adaptive
  // barrier update). See NlpSolver::has_robust_strategy.
  bool robust = false;
};

struct SolveRequest {
  WarmStart start;  // x empty: the Nlp's start; multipliers empty: a cold start
  SolveHints hints;
};

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual std::string name() const = 0;
  virtual bool uses_hessian() const = 0;
  virtual bool thread_safe() const = 0;
  // True when SolveHints::robust changes what this solver does (a retry is worth it).
  virtual bool has_robust_strategy() const { return false; }
  // False when `success` is no first-order test: NLopt's tests are on changes of f and x, and
  // SLSQP reports FTOL_REACHED at a start its first steps do not move from. The stage
  // designers certify such a solver's results (solvers/kkt_certificate.hpp) before they count.
  virtual bool tests_first_order() const { return true; }

  // The one entry point. Multipliers given (any of the three non-empty) make a warm start and
  // must all have their sizes; throws std::invalid_argument otherwise.
  virtual SolveResult solve_request(const CompiledNlp& nlp, const SolveRequest& request) const = 0;

  // A cold start from x0 (the Nlp's start when empty).
  SolveResult solve(const CompiledNlp& nlp, const std::vector<double>& x0) const {
    SolveRequest r;
    r.start.x = x0;
    return solve_request(nlp, r);
  }
  // Starts from a primal-dual point (all three multiplier vectors sized).
  SolveResult solve_warm(const CompiledNlp& nlp, const WarmStart& start) const;
};

// One line for logs: status, objective, iterations, violation, time and evaluation counts, e.g.
// "Solve_Succeeded: f = 17.0140173, 8 iterations, max violation 1.2e-09, 0.004 s
//  (evaluations: f 9, grad 9, g 9, jac 9, hess 8)".
std::string describe(const SolveResult& result);

// Throws std::invalid_argument unless a warm start's multipliers have the Nlp's sizes (or are
// all empty, with `allow_empty`); `who` names the caller in the message.
void check_warm_start(const CompiledNlp& nlp, const WarmStart& start, const std::string& who,
                      bool allow_empty);

}  // namespace isac
