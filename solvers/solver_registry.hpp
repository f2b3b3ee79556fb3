// The solver registry: NLP solvers made by name (solvers/solver_catalog.hpp) with a table of
// options, checked per solver when the solver is made.
//
// Contract
//  - make_solver(name, options) returns a ready NlpSolver, or throws std::invalid_argument
//    naming what is wrong: an unknown solver (and the known ones), a solver this build lacks
//    (and the CMake option that brings it), or an option the solver does not take (naming the
//    option, the solver and the allowed names). Values are checked by the solver itself and
//    reported in the SolveResult's status (Invalid_Option), as Ipopt does.
//  - Every solver takes the generic names of solver_generic_options(): tolerance (the solver's
//    own convergence test), constraint_tolerance (absolute, on g and the bounds) and
//    max_iterations (for NLopt, which counts evaluations, the evaluation limit). Beside those:
//    ipopt and ipopt-lbfgs take every Ipopt option by Ipopt's name; the nlopt-* solvers take
//    the names of solver_option_names(name).
//  - Every solve has a time limit: without the solver's own time option (Ipopt's max_cpu_time,
//    which this program's Ipopt clock makes wall-clock time; NLopt's max_time_s) make_solver
//    sets it to kDefaultSolveTimeLimitS. NLopt's mma and ccsaq took more than 10 minutes on a
//    10-waypoint stage without one; a solve that hits the limit ends without success.
//  - Solvers are const and may be shared between threads (NlpSolver::thread_safe).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "isac/solvers/nlp_solver.hpp"

namespace isac {

std::unique_ptr<NlpSolver> make_solver(const std::string& name, const SolverOptions& options = {});

// The default time limit of one solve, s, and the most a user may ask (--time-limit).
constexpr double kDefaultSolveTimeLimitS = 300.0;
constexpr double kMaxSolveTimeLimitS = 86400.0;
// The option that holds `name`'s time limit: "max_cpu_time" (Ipopt) or "max_time_s" (NLopt).
std::string solver_time_limit_option(const std::string& name);

// The catalog's names, in its order.
std::vector<std::string> solver_names();
// False for a catalog name whose library this build was configured without.
bool solver_available(const std::string& name);
// The generic option names every solver takes.
const std::vector<std::string>& solver_generic_options();
// The option names `name` takes (generic ones first); for Ipopt the generic ones and
// "any Ipopt option". Throws std::invalid_argument for an unknown solver.
std::vector<std::string> solver_option_names(const std::string& name);

}  // namespace isac
