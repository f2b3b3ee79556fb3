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

#include "problems/nlp.hpp"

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
  EvaluationCounts evaluations;
};

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual std::string name() const = 0;
  virtual SolveResult solve(const CompiledNlp& nlp, const std::vector<double>& x0) const = 0;
};

}  // namespace isac
