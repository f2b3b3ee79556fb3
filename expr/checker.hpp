// The derivative checker: compares a compiled derivative with two independent references.
//
// A derivative Function (a gradient, a Jacobian, a Hessian) claims D = d y / d x, where y is an
// output of the Function it derives from and x one of that Function's inputs. The checker
// computes D again, densely (every entry, structural zeros included), in one of two ways:
//
//  - Finite differences: central differences D(h) = (y(x + h e_j) - y(x - h e_j)) / (2 h),
//    with h = cbrt(eps) * max(1, |x_j|), at h and h/2, combined by Richardson extrapolation
//    (4 D(h/2) - D(h)) / 3, which cancels the h^2 term of the truncation error. What remains
//    is rounding, O(eps |y| / h) ~ eps^(2/3) ~ 4e-11 times the scale of y, and a truncation
//    error of about (h / s)^4 relative where y varies on a scale s shorter than
//    max(1, |x_j|) (a division by 1e-3, sqrt at 1e-3). The divisor is the distance between
//    the two representable points evaluated. Near the edge of a domain (sqrt or log at
//    1e-6), where x +- h would leave it, h shrinks until both points are inside, then
//    1000-fold more. Costs 4 evaluations per column. Use tolerances of about 1e-5.
//  - AutoDiff: Eigen's forward-mode AutoDiffScalar<VectorXd> (dual numbers
//    a + sum_k a_k e_k with e_k e_l = 0) replays the very instruction list of the function,
//    through Function::eval_generic, seeding one direction per column of x. This is exact up
//    to rounding and independent of the symbolic rules in derivatives.cpp (it takes its rules
//    from Eigen, through op_value), so tolerances of about 1e-9 are right.
//
// Errors. For every entry, abs_error = |a - b| and rel_error = max(0, |a - b| - u) / max(1, |b|),
// where a is the claimed value (0 outside the sparsity pattern), b the reference and u the
// reference's own uncertainty: absolute for entries below 1, relative above, so neither tiny
// nor huge entries dominate. u is 0 for AutoDiff; for finite differences it bounds their
// error, |D(h/2) - D(h)| + 4 eps |y| / h, which is negligible for a well-scaled y and keeps
// the rounding of a large y with a small variation (a CRB near the prior's 1/p ~ 2e6 m^2,
// whose differences carry 4e-5) from being reported as a wrong derivative. Such a reference
// cannot resolve smaller errors (3e-4 at |y| = 2e6): AutoDiff, which has no such floor, can. A
// check passes when every rel_error is <= tolerance; a NaN or infinite entry never passes. An entry
// outside the claimed sparsity pattern whose reference is not (near) zero is counted in
// `pattern_errors`: that is how a wrong (too sparse) pattern is caught.
//
// Layouts of the derivative output (output `derivative_output` of the derivative Function):
//  - gradient: dense with n values, or sparse with n_rows * n_cols == n (1 x n or n x 1);
//  - Jacobian (m x n, y of size m): sparse with shape m x n, or dense with m * n values in
//    row-major order (entry (i, j) at i * n + j);
//  - Hessian (n x n): sparse lower triangle (row >= col; an entry above the diagonal is an
//    error) as hessian() and hessian_lagrangian() make it, mirrored before the comparison;
//    or dense with n * n values, row-major (the full matrix). The Hessian is checked as the
//    Jacobian of the gradient it derives from: differences of first derivatives, far more
//    accurate than second differences of f, and comparing both (i, j) and (j, i) with the
//    mirrored entry also checks symmetry.
// Duplicated sparse entries add up (as Ipopt does).
//
// The checks evaluate the Functions given (their work vectors): not concurrently with other
// evaluations of the same Function objects. Example:
//
//   const std::vector<Expr> x = variables("x", 2);
//   const Expr f = sin(x[0]) * x[1];
//   const Function fn("f", {{"x", x}}, {FunctionOutput::scalar("f", f)});
//   const Function grad("grad_f", {{"x", x}}, {FunctionOutput::dense("g", gradient(f, x))});
//   print_reports(std::cout, {check_gradient(fn, grad, 0, {{0.3, 2.0}}),
//                             check_gradient(fn, grad, 0, {{0.3, 2.0}},
//                                            Reference::finite_differences)});
#pragma once

#include <Eigen/Core>  // before AutoDiff, which relies on it
#include <unsupported/Eigen/AutoDiff>

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "isac/expr/function.hpp"

namespace isac::expr {

// Forward-mode dual numbers with a run-time number of directions.
using AutoDiff = Eigen::AutoDiffScalar<Eigen::VectorXd>;

// The two rules of the table that depend on the scalar type, for AutoDiff.
template <>
struct ScalarOps<AutoDiff> {
  // a^b. With a constant exponent (no derivative), Eigen's pow(a, b): d = b a^(b-1) da, valid
  // for a < 0 and integer b. Otherwise d = b a^(b-1) da + ln(a) a^b db, the table's rule with
  // its ln(a) factor taken as 0 at a = 0 (log_or_zero: d(0^b)/db = 0 for b > 0); the value is
  // std::pow's, as in Function::eval. The da term is left out when a has no derivative, so that
  // a constant base 0 does not make 0 * inf.
  static AutoDiff pow(const AutoDiff& a, const AutoDiff& b) {
    if ((b.derivatives().array() == 0.0).all()) return Eigen::pow(a, b.value());
    const double r = std::pow(a.value(), b.value());
    Eigen::VectorXd d = (log_or_zero(a.value()) * r) * b.derivatives();
    if (a.derivatives().size() != 0 && !(a.derivatives().array() == 0.0).all()) {
      d += (b.value() * std::pow(a.value(), b.value() - 1.0)) * a.derivatives();
    }
    return AutoDiff(r, d);
  }
  // sgn a, from the value; its derivative is zero.
  static AutoDiff sign(const AutoDiff& a) {
    return AutoDiff(ScalarOps<double>::sign(a.value()),
                    Eigen::VectorXd::Zero(a.derivatives().size()));
  }
};

enum class Reference { finite_differences, autodiff };
const char* reference_name(Reference reference);  // "finite differences", "AutoDiff"
// 1e-5 against finite differences, 1e-9 against AutoDiff (see the error model above).
double default_tolerance(Reference reference);

// One entry of a derivative matrix. value: the claimed derivative; reference: the checker's.
struct CheckEntry {
  int row = -1, col = -1;
  double value = 0.0, reference = 0.0, abs_error = 0.0, rel_error = 0.0;
  bool in_pattern = true;  // false: a structural zero of the claimed sparsity pattern
};

// The outcome of one check.
struct CheckReport {
  std::string what;  // "<derivative function> vs <reference> of <function>"
  double max_abs_error = 0.0;
  double max_rel_error = 0.0;
  CheckEntry worst;  // the entry with the largest rel_error (row = col = -1 if none)
  int entries_checked = 0;
  int pattern_errors = 0;  // entries outside the pattern with rel_error > tolerance
  bool passed = true;
  double tolerance = 0.0;
  // One table row: what, max abs err, max rel err, worst entry, passed.
  void print(std::ostream& os) const;
};

// A header, one row per report, and a summary line.
void print_reports(std::ostream& os, const std::vector<CheckReport>& reports);

struct CheckOptions {
  // NOLINTNEXTLINE(google-explicit-constructor): check_gradient(f, g, 0, x, Reference::...)
  CheckOptions(Reference ref = Reference::autodiff, std::optional<double> tol = std::nullopt)
      : reference(ref), tolerance(tol) {}
  Reference reference;
  std::optional<double> tolerance;  // unset: default_tolerance(reference)
  int output = 0;                   // which output of the function derived
  int derivative_output = 0;        // which output of the derivative function
};

// All three take the point `inputs` (one vector per input, as Function::operator()), used for
// both Functions, which must therefore have the same inputs (count and sizes); `wrt` is the
// index of the input differentiated. They throw std::invalid_argument, naming the Function,
// when the sizes or layouts do not fit.
//
// grad claims the gradient of f's (scalar) output with respect to input wrt.
CheckReport check_gradient(const Function& f, const Function& grad, int wrt,
                           const std::vector<std::vector<double>>& inputs,
                           const CheckOptions& options = {});
// jac claims the Jacobian of g's output (size m) with respect to input wrt (size n).
CheckReport check_jacobian(const Function& g, const Function& jac, int wrt,
                           const std::vector<std::vector<double>>& inputs,
                           const CheckOptions& options = {});
// hess claims the Hessian with respect to input wrt of the function whose gradient is grad's
// output: the reference is the Jacobian of that gradient.
CheckReport check_hessian(const Function& grad, const Function& hess, int wrt,
                          const std::vector<std::vector<double>>& inputs,
                          const CheckOptions& options = {});

// The building blocks, for derivatives that are not one Function's output (the Hessian of a
// Lagrangian, say: see problems/nlp_checker.hpp).
//
// A map y = F(x) from R^n to R^m, evaluable with doubles and with AutoDiff (whose x carry
// seeded derivatives; y's derivatives may be empty, meaning zero).
struct VectorMap {
  int n = 0;
  int m = 0;
  std::function<void(const double* x, double* y)> eval;
  std::function<void(const AutoDiff* x, AutoDiff* y)> eval_autodiff;
};

// A claimed m x n derivative in coordinate form; duplicated entries add up.
struct Triplets {
  int n_rows = 0;
  int n_cols = 0;
  std::vector<int> rows, cols;
  std::vector<double> values;
};

// The full symmetric matrix of a lower triangle (row >= col): off-diagonal entries mirrored.
// Throws std::invalid_argument, naming `what`, for an entry above the diagonal.
Triplets mirror_lower_triangle(const Triplets& lower, const std::string& what);

// Compares `claimed` with the reference Jacobian dF/dx at x, entry by entry (m x n).
CheckReport check_derivative(std::string what, const VectorMap& map, const std::vector<double>& x,
                             const Triplets& claimed, Reference reference, double tolerance);

}  // namespace isac::expr
