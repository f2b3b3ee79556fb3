// Solver comparisons: problems of the problem set (problems/testset/problem_set.hpp) through NLP
// solvers of the registry (solvers/solver_registry.hpp) and the SCA method, from several
// starts, every result certified (solvers/kkt_certificate.hpp); compare.csv and Dolan-More
// performance profiles (`isac compare`, docs/SOLVERS.md).
//
// Contract
//  - Contenders: every solver name of the catalog, and "sca" (the SCA stage designer of
//    design/stage_design.hpp with its inner solver ipopt), which runs on the stage and fleet
//    problems only (it is a method for P2(m), not a general NLP solver); compare_contenders() lists
//    them.
//  - Starts: start 0 is the problem's standard start; start k >= 1 moves each coordinate by
//    0.1 max(1, |x0_i|) u_i, u_i uniform in [-1, 1] from a generator seeded by the problem's
//    name and k (the same starts in every run and for every solver), then clamps into the
//    bounds. The SCA method starts from the same point, as a path.
//  - Budget (so that no solve hangs): each solve gets max_evaluations as the solver's
//    max_iterations (NLopt counts evaluations, Ipopt iterations: about one evaluation each)
//    and time_limit_s as its time limit (Ipopt max_cpu_time, NLopt max_time_s; for sca, per
//    inner solve, at most 30 SCA iterations). A solve stopped by either is a failure, as the
//    solver reports it.
//  - Objective scale: the solver gets the hint the direct stage designer gives it
//    (design_objective_scale of design/stage_design.hpp) on the stage problems, none on the
//    HS problems; the certificate is computed at the problem's objective_scale.
//  - Solved (for the profiles): the certificate's verdict (at kkt_tolerance) is
//    strict-local-minimum or first-order-point, and, where f* is published, |f - f*| <=
//    objective_tolerance max(1, |f*|). A solver's own "success" is reported beside it, never used
//    for it.
//  - wall_s is the solver's (or the method's) solve time, without compiling the problem or
//    the certificate; evaluations are objective evaluations (each solver evaluates f with its
//    constraints at every trial point; for sca those of its inner solves, on the convex
//    subproblems).
//  - run_comparison throws std::invalid_argument (naming the allowed names) for an unknown
//    problem or contender, for one this build lacks, and for a selection with nothing to run
//    (sca alone on HS problems), before any solve.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace isac {

struct CompareOptions {
  std::vector<std::string> problems;  // problem_set() names; empty: all
  std::vector<std::string> solvers;   // compare_contenders() names; empty: all available
  int starts = 1;                     // the standard start and starts - 1 perturbed ones
  double time_limit_s = 60.0;         // per solve
  int max_evaluations = 3000;         // per solve
  double objective_tolerance = 1e-5;  // relative, for "solved" where f* is known
  // The certificate's tolerance on its scaled KKT residuals, for "solved". Looser than the
  // certificate's default 1e-6: NLopt's tests are on changes of f and x (ftol_rel = xtol_rel =
  // 1e-8), and its results on the HS problems end with stationarity 1e-6 to 3e-4 at objectives
  // within 1e-7 of f* (measured: docs/SOLVERS.md).
  double kkt_tolerance = 1e-4;
};

struct CompareRow {
  std::string problem;
  std::string family;  // "hock-schittkowski", "stage" or "fleet"
  std::string solver;
  int start = 0;
  std::string status;  // the solver's (method's) own status text
  bool success = false;
  double objective = 0.0;
  double f_star = std::numeric_limits<double>::quiet_NaN();          // NaN: not known
  double relative_error = std::numeric_limits<double>::quiet_NaN();  // |f - f*| / max(1, |f*|)
  std::string verdict;                                               // the certificate's
  double stationarity = 0.0;
  double max_violation = 0.0;
  int iterations = 0;
  int evaluations = 0;
  double wall_s = 0.0;
  bool solved = false;  // see the contract
};

std::vector<std::string> compare_contenders();
// True for a contender that is a method over the stage problems (sca), not an NLP solver.
bool compare_is_method(const std::string& contender);

// Checks the names (see the contract), then runs every selected problem through every
// selected contender from every start; `progress` (if set) gets each row as it is made.
std::vector<CompareRow> run_comparison(
    const CompareOptions& options,
    const std::function<void(const CompareRow&)>& progress = nullptr);

// The start k of a problem (see the contract), size n.
std::vector<double> compare_start(const std::string& problem, const std::vector<double>& x0,
                                  const std::vector<double>& lower,
                                  const std::vector<double>& upper, int k);

// compare.csv: a header of compare_columns(), one line per row; text fields holding a comma,
// quote or line break are quoted (RFC 4180), control bytes become spaces.
const std::vector<std::string>& compare_columns();
std::string compare_csv(const std::vector<CompareRow>& rows);

// A Dolan-More performance profile: over the instances (problem, start) of a family, the
// fraction rho_s(tau) that solver s solved within tau times the least cost any solver needed
// on that instance. Piecewise constant: fraction[i] holds from tau[i] on; tau[0] = 1.
struct PerformanceProfile {
  std::string family;
  std::string metric;  // "wall_s" or "evaluations"
  std::string solver;
  int instances = 0;
  std::vector<double> tau;
  std::vector<double> fraction;
};
// For every family in the rows and both metrics, one profile per solver that has rows there.
// Costs below a floor (1e-6 s, 1 evaluation) are raised to it.
std::vector<PerformanceProfile> performance_profiles(const std::vector<CompareRow>& rows);
// profiles.csv: family, metric, solver, instances, tau, fraction; one line per breakpoint.
std::string profiles_csv(const std::vector<PerformanceProfile>& profiles);

}  // namespace isac
