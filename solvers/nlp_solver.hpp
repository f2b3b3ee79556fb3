// NlpSolver: the interface every NLP solver of the project implements (Ipopt today).
//
// Contract
//  - `solve` starts from `x0` (size n; the Nlp's start when empty), uses the CompiledNlp's
//    current parameter values, and never throws for a solver failure: the result says what
//    happened (`status` as readable text, `success`). It throws std::invalid_argument for
//    inputs of the wrong size.
//  - Options are name/value pairs passed through to the solver unchanged (for Ipopt: tol,
//    max_iter, print_level, hessian_approximation, ...). An unknown option is an error
//    reported in the result, not silently ignored.
#pragma once

#include <map>
#include <string>
#include <variant>
#include <vector>

#include "isac/problems/nlp.hpp"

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
  bool success = false;     // converged to the requested tolerance
  bool acceptable = false;  // stopped at the solver's "acceptable" level (reported as such)
  int iterations = 0;
  double objective = 0.0;
  std::vector<double> x;        // final point, size n
  std::vector<double> lambda;   // constraint multipliers, size m
  std::vector<double> z_lower;  // bound multipliers, size n
  std::vector<double> z_upper;
  double max_violation = 0.0;  // of constraints and bounds at x
  double wall_s = 0.0;         // wall time of the solve, s
  // Where the wall time went (s; 0 when the solver cannot tell): in this project's function
  // and derivative evaluations, and in the solver's linear algebra (for Ipopt: MUMPS's
  // symbolic and numeric factorisations and back-solves). The rest is the solver's own work.
  double evaluation_s = 0.0;
  double linear_solver_s = 0.0;
  EvaluationCounts evaluations;
};

// A primal-dual start: x and the multipliers of an earlier solve of a nearby problem (same
// sizes, the sign convention of SolveResult). A solver that cannot use multipliers starts from
// x alone.
struct WarmStart {
  std::vector<double> x;        // size n
  std::vector<double> lambda;   // size m
  std::vector<double> z_lower;  // size n
  std::vector<double> z_upper;  // size n
};

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual std::string name() const = 0;
  virtual SolveResult solve(const CompiledNlp& nlp, const std::vector<double>& x0) const = 0;
  // Starts from a primal-dual point; the default ignores the multipliers. Throws
  // std::invalid_argument when the sizes do not match the Nlp.
  virtual SolveResult solve_warm(const CompiledNlp& nlp, const WarmStart& start) const {
    return solve(nlp, start.x);
  }
};

}  // namespace isac
