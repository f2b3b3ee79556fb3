// Golden problems with known optima, written with the Nlp API, for solver regression tests.
//
// Each function builds a fresh Nlp; the constants next to it are its known solution.
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "isac/problems/nlp/nlp.hpp"
#include "isac/problems/testset/hock_schittkowski.hpp"

namespace isac::test_problems {

// The Hock-Schittkowski problems live in the library (problems/testset/hock_schittkowski.hpp, with
// their published optima); the tests reach them by these names.
inline Nlp hs(std::string_view name) { return hock_schittkowski_problem(name).build(); }
inline Nlp hs071() { return hs("hs071"); }
inline Nlp hs006() { return hs("hs006"); }
inline Nlp hs028() { return hs("hs028"); }
inline Nlp hs035() { return hs("hs035"); }
inline Nlp hs043() { return hs("hs043"); }
inline Nlp hs076() { return hs("hs076"); }
// HS071 as Ipopt 3.11 solves it at tol 1e-8 (the published f* = 17.0140173 has 9 digits).
inline constexpr double kHs071Objective = 17.014017145179164;
inline const std::vector<double> kHs071X = hock_schittkowski_problem("hs071").x_star;
inline constexpr const double (&kHs071Lambda)[2] = isac::kHs071Lambda;
inline constexpr double kHs071ZLower1 = isac::kHs071ZLower1;
inline const std::vector<double> kHs043X = hock_schittkowski_problem("hs043").x_star;
inline const std::vector<double> kHs076X = hock_schittkowski_problem("hs076").x_star;

// Rosenbrock's banana, unconstrained and unbounded:
//   minimise 100 (y - x^2)^2 + (1 - x)^2,  start (-1.2, 1);  optimum f* = 0 at (1, 1).
inline Nlp rosenbrock() {
  Nlp nlp("rosenbrock");
  const expr::Expr x = nlp.add_variable("x", -kInfinity, kInfinity, -1.2);
  const expr::Expr y = nlp.add_variable("y", -kInfinity, kInfinity, 1.0);
  nlp.minimize(100.0 * square(y - square(x)) + square(1.0 - x));
  return nlp;
}

// A parametric projection:  minimise (x - p)^2 + (y - 2p)^2  subject to  x + y <= 1.
// Closed form: the target (p, 2p) when 3p <= 1, otherwise its projection onto x + y = 1,
// (p, 2p) - (3p - 1)/2 (1, 1), with multiplier lambda = 3p - 1 (and 0 when 3p <= 1).
inline Nlp parametric_projection() {
  Nlp nlp("parametric_projection");
  const expr::Expr x = nlp.add_variable("x", -kInfinity, kInfinity, 0.0);
  const expr::Expr y = nlp.add_variable("y", -kInfinity, kInfinity, 0.0);
  const expr::Expr p = nlp.add_parameter("p", 0.0);
  nlp.minimize(square(x - p) + square(y - 2.0 * p));
  nlp.add_constraint(x + y, -kInfinity, 1.0, "budget");
  return nlp;
}
inline std::array<double, 2> parametric_projection_x(double p) {
  const double shift = std::max(0.0, (3.0 * p - 1.0) / 2.0);
  return {p - shift, 2.0 * p - shift};
}

// Infeasible: x >= 1 as a bound, x <= 0 as a constraint; minimise x^2.
inline Nlp infeasible() {
  Nlp nlp("infeasible");
  const expr::Expr x = nlp.add_variable("x", 1.0, kInfinity, 2.0);
  nlp.minimize(square(x));
  nlp.add_constraint(x, -kInfinity, 0.0, "x_nonpositive");
  return nlp;
}

// Unbounded below: minimise -(x + y) subject to x - y <= 1, x, y >= 0, start (0, 0): along
// x = y + 1 the objective falls without end (inequalities only, so every solver takes it).
inline Nlp unbounded() {
  Nlp nlp("unbounded");
  const expr::Expr x = nlp.add_variable("x", 0.0, kInfinity, 0.0);
  const expr::Expr y = nlp.add_variable("y", 0.0, kInfinity, 0.0);
  nlp.minimize(-(x + y));
  nlp.add_constraint(x - y, -kInfinity, 1.0, "band");
  return nlp;
}

// A two-sided range constraint: minimise (x - p)^2 + (y - p)^2 subject to
// 0.5 <= x + y <= 1 and -10 <= x, y <= 10, start (0, 0). The solution is the projection of
// (p, p) onto the band: x = y = clamp(p, 0.25, 0.5); the upper side is active for p > 0.5,
// the lower for p < 0.25.
inline Nlp two_sided_band() {
  Nlp nlp("two_sided_band");
  const expr::Expr x = nlp.add_variable("x", -10.0, 10.0, 0.0);
  const expr::Expr y = nlp.add_variable("y", -10.0, 10.0, 0.0);
  const expr::Expr p = nlp.add_parameter("p", 2.0);
  nlp.minimize(square(x - p) + square(y - p));
  nlp.add_constraint(x + y, 0.5, 1.0, "band");
  return nlp;
}

}  // namespace isac::test_problems
