// IpoptSolver: the NlpSolver that hands a CompiledNlp to Ipopt 3.11 (interior point; its
// linear systems on the project's KKT factorisation, or MUMPS).
//
// Contract
//  - Ipopt gets the exact derivatives of the CompiledNlp: the gradient, the sparse Jacobian of g
//    and the lower triangle of the Hessian of the Lagrangian  sigma f + lambda^T g, with the
//    structures computed once when the CompiledNlp was built (Ipopt's own sign convention, so
//    `lambda` in the result is Ipopt's: for HS071, lambda = (-0.5523, 0.1615)). Bounds of
//    +-kInfinity become "no bound" (Ipopt's nlp_lower_bound_inf / nlp_upper_bound_inf).
//  - Options are Ipopt's own, passed through by name (see SolverOptions), plus the names every
//    registered solver takes (solver_registry.hpp): tolerance -> tol, constraint_tolerance ->
//    constr_viol_tol, max_iterations -> max_iter (giving both spellings is an Invalid_Option).
//    An int is accepted for a real-valued option, and an integral double for an integer
//    option. This solver's defaults, each overridden by setting the option:
//      print_level 0 and sb "yes" (silent: nothing on stdout, not even option errors; a
//                                   print_level above 0 brings Ipopt's log back on stdout;
//                                   Ipopt shows its banner at most once per process)
//      acceptable_iter 0          (Ipopt's "acceptable" stop ends flat problems early while the
//                                   objective still falls; off unless asked for)
//      hessian_approximation      "exact" when the CompiledNlp has its Hessian, otherwise
//                                   "limited-memory" (asking for "exact" without a Hessian is
//                                   an Invalid_Option error)
//      linear_solver "ldl"        (the project's KKT factorisation, libisac_ldl_kkt.so,
//                                   solvers/ldl_kkt/ldl_kkt.h: a threshold-certified sparse
//                                   LDL^T with the delayed pivots' Schur complement factorised
//                                   by Bunch-Kaufman, so its inertia is trustworthy; Ipopt runs
//                                   it through its MA27 interface, handed over by HSLLoader.h's
//                                   LSL_setMA27, never under HSL's name; with it
//                                   linear_system_scaling "none", ma27_pivtol 1e-8 and
//                                   ma27_pivtolmax 1e-4 unless set). It applies to KKT systems
//                                   of at most ldl_max_kkt_rows rows (this solver's own option,
//                                   default 1000: n + m + the inequalities), larger ones run on
//                                   MUMPS. "mumps" (or any Ipopt linear solver, e.g. a real
//                                   HSL's "ma27" / "ma57" from libhsl.so on the library path,
//                                   exactly as without this project) by name. Without the
//                                   factorisation in the program (SuiteSparse's LDL or LAPACK
//                                   missing at build time), "ldl" means MUMPS.
//    With "ldl", a solve whose attempt on the factorisation ends in Restoration_Failed,
//    Search_Direction_Becomes_Too_Small, Error_In_Step_Computation or Diverging_Iterates, or
//    hits the attempt's limit (this solver's own option ldl_attempt_max_iter, default 300,
//    applied only when the caller's limit is higher), or succeeds while a solve of its last
//    factorisation stayed above a backward error of 1e-10 (an inaccurate success), is solved
//    again with MUMPS from the same start: the result is MUMPS's, its status gets " (MUMPS,
//    after <status> with the LDL^T)", and iterations, times and evaluations count both runs;
//    mumps_retries() counts how often, by reason. No options file is read unless the
//    option "option_file_name" is given (a stray ipopt.opt in the working directory does not change
//    results). `uses_hessian()` is false when the options ask for hessian_approximation =
//    "limited-memory" (the registry's ipopt-lbfgs).
//  - Hints (SolveHints), each applied only when the user did not set the option it maps to:
//    objective_scale -> obj_scaling_factor, initial_barrier -> mu_init,
//    zero_initial_multipliers -> constr_mult_init_max = 0, robust -> mu_strategy = adaptive
//    (has_robust_strategy() is false when the user set mu_strategy).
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
//    CompiledNlp). Solves on the project's factorisation are reentrant and run concurrently:
//    they hold a process-wide lock shared. Everything else holds it exclusively: Ipopt 3.11
//    with Debian's sequential MUMPS is not thread-safe (MUMPS keeps global state, and
//    concurrent solves abort or crash; Ipopt 3.14 added its own lock for the same reason), HSL's
//    routines keep COMMON blocks, and Ipopt's HSL loader rewrites process-wide pointers. So a
//    MUMPS solve runs alone, LDL^T solves beside each other (tests/ipopt_concurrency_test.cpp).
//    Ipopt's registered options are made once per thread (its reference counts are not atomic).
//  - Ipopt's own timers are Ipopt's: this solver replaces no Ipopt function (Ipopt 3.11 reads
//    getrusage twice per timed task, ~100-190 times per iteration; the cost is measured in
//    docs/PERFORMANCE.md), and max_cpu_time means CPU time, as Ipopt documents.
//  - Warm starts (a SolveRequest with multipliers, or solve_warm) hand Ipopt the multipliers too
//    and set, unless the user set them, warm_start_init_point = yes, warm_start_bound_push =
//    1e-6, warm_start_mult_bound_push = 1e-6 and mu_init = 1e-6 (or the initial_barrier hint;
//    the start is near the solution; a large barrier parameter would push it away again). A
//    cold solve with warm_start_init_point = yes is a failed solve (get_starting_point
//    refuses: there are no multipliers to start from).
#pragma once

#include <string>
#include <utility>

#include "isac/solvers/nlp_solver.hpp"

namespace isac {

class IpoptSolver : public NlpSolver {
 public:
  // `name` is what name() reports (the registry's "ipopt" or "ipopt-lbfgs").
  explicit IpoptSolver(SolverOptions options = {}, std::string name = "ipopt")
      : options_(std::move(options)), name_(std::move(name)) {}

  std::string name() const override { return name_; }
  bool uses_hessian() const override;
  bool thread_safe() const override { return true; }  // see Threads above
  bool has_robust_strategy() const override { return !options_.count("mu_strategy"); }
  SolveResult solve_request(const CompiledNlp& nlp, const SolveRequest& request) const override;

  // True when `name` is one of Ipopt's registered options, a generic name it maps, or one of
  // this solver's own ldl_attempt_max_iter and ldl_max_kkt_rows.
  static bool is_option(const std::string& name);
  // True when linear_solver "ldl" runs the project's factorisation (it is linked into this
  // program).
  static bool ldl_available();

  // How often, in this process, a solve on the project's factorisation was solved again with
  // MUMPS: after a failure status, and after an inaccurate success (a solve of the final
  // factorisation that refinement could not bring to a backward error of 1e-10). Counters only
  // grow; take differences around a piece of work. A retried solve's status also says so.
  struct MumpsRetries {
    long long after_failure = 0;
    long long after_inaccurate_success = 0;
  };
  static MumpsRetries mumps_retries();
  // The same for the solves of the calling thread only (a Monte Carlo run solves in one
  // thread: the difference around the run is that run's count, whatever other threads do).
  static MumpsRetries thread_mumps_retries();

  const SolverOptions& options() const { return options_; }
  SolverOptions& options() { return options_; }

 private:
  SolveResult run(const CompiledNlp& nlp, WarmStart start, const SolverOptions& options) const;

  SolverOptions options_;
  std::string name_;
};

}  // namespace isac
