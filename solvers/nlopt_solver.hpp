// NloptSolver: the NlpSolver that hands a CompiledNlp to one of NLopt's gradient-based local
// algorithms (Debian's libnlopt-cxx-dev; built when ISAC_WITH_NLOPT is ON).
//
// Contract
//  - Algorithms by registry name: nlopt-slsqp (LD_SLSQP), nlopt-mma (LD_MMA), nlopt-ccsaq
//    (LD_CCSAQ), nlopt-auglag (AUGLAG with an LD_LBFGS local solver). None uses the Hessian
//    (uses_hessian() is false): give it a CompiledNlp built with {.hessian = false}.
//  - The problem NLopt sees: the variable bounds as bounds (+-kInfinity as NLopt's +-HUGE_VAL);
//    each constraint g_lower <= g <= g_upper split into c(x) <= 0 form, g - g_upper <= 0 for a
//    finite upper bound and g_lower - g <= 0 for a finite lower bound, except that equal bounds
//    make one equality g - g_upper = 0 (slsqp, auglag). mma and ccsaq take no equality: a
//    problem with one is refused before any evaluation, status "Invalid_Problem: <why>".
//    Measured caveat: NLopt 2.7.1's MMA on unbounded variables from an infeasible start can
//    stop with XTOL_REACHED at a feasible point that is not stationary (the band problem of
//    tests/test_problems.hpp without its bounds: x = 0.309 for the optimum 0.4); such a
//    "success" is caught by the certificate (solvers/kkt_certificate.hpp), not here.
//    The start is clamped into the bounds (NLopt refuses one outside).
//  - Options (make_solver checks the names): tolerance (NLopt's ftol_rel and xtol_rel unless
//    those are given; default 1e-8), constraint_tolerance (each c's tolerance and the
//    feasibility test of `success`; default 1e-8, 1e-5 for mma and ccsaq, which approach the
//    boundary from outside and end 1e-7 to 2e-6 outside it on HS043 and HS076),
//    max_iterations (NLopt's maxeval, default 10000: NLopt counts evaluations, not
//    iterations), xtol_rel, ftol_rel, ftol_abs, max_time_s. Hints: objective_scale multiplies
//    f inside the solver; the others have no meaning here and are ignored.
//  - Result: `status` is NLopt's result name ("NLOPT_SUCCESS", "NLOPT_FTOL_REACHED",
//    "NLOPT_XTOL_REACHED", "NLOPT_MAXEVAL_REACHED", "NLOPT_ROUNDOFF_LIMITED", ...), with
//    " (infeasible: max violation V)" appended when NLopt stopped normally at a point that
//    violates the constraints by more than constraint_tolerance (its tests are on f and x
//    only). `success`: a normal stop (SUCCESS, FTOL, XTOL, STOPVAL) at a feasible point.
//    `iterations` is NLopt's evaluation count; NLopt returns no multipliers (lambda, z_lower,
//    z_upper empty: the certificate estimates them). Warm starts use x only.
//  - Threads: an nlopt_opt object must not be used by two threads at once (users of NLopt.jl
//    who shared one saw crashes), so this adapter makes one per solve; NLopt's process-wide
//    state (its timer, and the random generator only the stochastic algorithms use) is
//    thread-local (NLopt's THREADLOCAL, since 2010). Solves therefore run concurrently without
//    a lock (thread_safe(); tests/solver_registry_test.cpp runs four at once and compares).
#pragma once

#include <string>
#include <vector>

#include "isac/solvers/nlp_solver.hpp"

namespace isac {

// True when this build has NLopt (ISAC_WITH_NLOPT).
bool nlopt_available();

class NloptSolver : public NlpSolver {
 public:
  // `name`: one of nlopt-slsqp, nlopt-mma, nlopt-ccsaq, nlopt-auglag; throws
  // std::invalid_argument otherwise, or when the build has no NLopt.
  NloptSolver(std::string name, SolverOptions options = {});

  std::string name() const override { return name_; }
  bool uses_hessian() const override { return false; }
  bool thread_safe() const override { return true; }
  bool tests_first_order() const override { return false; }
  SolveResult solve_request(const CompiledNlp& nlp, const SolveRequest& request) const override;

  // The option names beside the generic ones.
  static const std::vector<std::string>& own_option_names();

 private:
  std::string name_;
  SolverOptions options_;
};

}  // namespace isac
