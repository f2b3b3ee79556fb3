// IpoptSolver: the NlpSolver that hands a CompiledNlp to Ipopt 3.11 (interior point, MUMPS).
//
// Contract
//  - Ipopt gets the exact derivatives of the CompiledNlp: the gradient, the sparse Jacobian of g
//    and the lower triangle of the Hessian of the Lagrangian  sigma f + lambda^T g, with the
//    structures computed once when the CompiledNlp was built (Ipopt's own sign convention, so
//    `lambda` in the result is Ipopt's: for HS071, lambda = (-0.5523, 0.1615)). Bounds of
//    +-kInfinity become "no bound" (Ipopt's nlp_lower_bound_inf / nlp_upper_bound_inf).
//  - Options are Ipopt's own, passed through by name (see SolverOptions). An int is accepted
//    for a real-valued option, and an integral double for an integer option. This solver's
//    defaults, each overridden by setting the option:
//      print_level 0 and sb "yes" (silent: nothing on stdout, not even option errors; a
//                                   print_level above 0 brings Ipopt's log back on stdout;
//                                   Ipopt shows its banner at most once per process)
//      acceptable_iter 0          (Ipopt's "acceptable" stop ends flat problems early while the
//                                   objective still falls; off unless asked for)
//      hessian_approximation      "exact" when the CompiledNlp has its Hessian, otherwise
//                                   "limited-memory" (asking for "exact" without a Hessian is
//                                   an Invalid_Option error)
//    No options file is read unless the option "option_file_name" is given (a stray ipopt.opt
//    in the working directory does not change results).
//  - Result: `status` is Ipopt's ApplicationReturnStatus name ("Solve_Succeeded",
//    "Solved_To_Acceptable_Level", "Infeasible_Problem_Detected", "Maximum_Iterations_Exceeded",
//    "Restoration_Failed", ...). `success` is true for Solve_Succeeded only; `acceptable` is
//    true for Solved_To_Acceptable_Level. An option Ipopt rejects gives
//    "Invalid_Option: <why, naming the option>"; an exception thrown by an evaluation gives
//    "NonIpopt_Exception_Thrown: <what()>"; neither throws. When Ipopt never reached a
//    solution (invalid options), `x` is the start and the multipliers are zero.
//    `objective` is f at x, `max_violation` comes from CompiledNlp::max_violation at x,
//    `iterations` is Ipopt's iteration count, `evaluations` counts this adapter's calls and
//    `wall_s` is the wall time of the Ipopt run (not of waiting for the lock below).
//  - Threads: `solve` may be called from several threads at once (on different or the same
//    CompiledNlp). Ipopt 3.11 with Debian's sequential MUMPS is not thread-safe: MUMPS keeps
//    global state, and concurrent solves abort or crash (Ipopt 3.14 added its own lock for the
//    same reason). So every solve of the process holds one global mutex while Ipopt runs:
//    concurrent solves are correct but run one at a time. Parallel Monte Carlo gains only in
//    the work outside `solve`.
//  - Warm starts: solve_warm(nlp, WarmStart) hands Ipopt the multipliers too and sets, unless the
//    user set them, warm_start_init_point = yes, warm_start_bound_push = 1e-6,
//    warm_start_mult_bound_push = 1e-6 and mu_init = 1e-6 (the start is near the solution; a
//    large barrier parameter would push it away again). solve(nlp, x0) with
//    warm_start_init_point = yes is a failed solve (get_starting_point refuses: there are no
//    multipliers to start from).
#pragma once

#include <string>
#include <utility>

#include "isac/solvers/nlp_solver.hpp"

namespace isac {

class IpoptSolver : public NlpSolver {
 public:
  explicit IpoptSolver(SolverOptions options = {}) : options_(std::move(options)) {}

  std::string name() const override { return "ipopt"; }
  SolveResult solve(const CompiledNlp& nlp, const std::vector<double>& x0) const override;
  SolveResult solve_warm(const CompiledNlp& nlp, const WarmStart& start) const override;

  const SolverOptions& options() const { return options_; }
  SolverOptions& options() { return options_; }

 private:
  SolveResult run(const CompiledNlp& nlp, WarmStart start, const SolverOptions& options) const;

  SolverOptions options_;
};

// One line for logs: status, objective, iterations, violation, time and evaluation counts, e.g.
// "Solve_Succeeded: f = 17.0140173, 8 iterations, max violation 1.2e-09, 0.004 s
//  (evaluations: f 9, grad 9, g 9, jac 9, hess 8)".
std::string describe(const SolveResult& result);

}  // namespace isac
