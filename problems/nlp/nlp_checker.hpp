// check_nlp: the derivative checker (expr/checker.hpp) over every derivative of a CompiledNlp.
//
// At a point x with multipliers (sigma, lambda), and the CompiledNlp's current parameters, it
// checks, each against central finite differences and against Eigen's forward-mode AutoDiff:
//  - the objective gradient, against the compiled objective f;
//  - the constraint Jacobian, against the compiled constraints g;
//  - (if compiled) the lower triangle of the Hessian of the Lagrangian
//    sigma f + lambda^T g, against the Jacobian of its gradient sigma grad f + J^T lambda.
// Every entry of each matrix is compared, structural zeros included: a reference entry outside
// the claimed sparsity pattern is an error, which catches a pattern that is too sparse. See
// expr/checker.hpp for the error model (rel_error = |a - b| / max(1, |b|)).
//
// Returns the reports in that order (4 or 6); all checks use `tol` (1e-5 suits finite
// differences of a well-scaled problem). Throws std::invalid_argument when x has not n
// entries or lambda not m.
#pragma once

#include <iosfwd>
#include <vector>

#include "isac/expr/checker.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

using expr::CheckReport;
using expr::print_reports;  // print_reports(std::ostream&, const std::vector<CheckReport>&)

std::vector<CheckReport> check_nlp(const CompiledNlp& nlp, const std::vector<double>& x,
                                   const std::vector<double>& lambda, double sigma, double tol);

}  // namespace isac
