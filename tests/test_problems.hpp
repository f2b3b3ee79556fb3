// Golden problems with known optima, written with the Nlp API, for solver regression tests.
//
// Each function builds a fresh Nlp; the constants next to it are its known solution.
#pragma once

#include <algorithm>
#include <array>
#include <string>

#include "isac/problems/nlp.hpp"

namespace isac::test_problems {

// Hock & Schittkowski problem 71 (Ipopt's hs071_cpp example):
//   minimise    x1 x4 (x1 + x2 + x3) + x3
//   subject to  x1 x2 x3 x4 >= 25,  x1^2 + x2^2 + x3^2 + x4^2 = 40,  1 <= x_i <= 5
//   start (1, 5, 5, 1).
// Optimum f* = 17.0140173 at x* = (1, 4.7429994, 3.8211503, 1.3794082), with Ipopt's multipliers
// (L = f + lambda^T g) lambda = (-0.55229366, 0.16146857) and z_L = (1.0878712, 0, 0, 0).
inline Nlp hs071() {
  Nlp nlp("hs071");
  std::array<expr::Expr, 4> x;
  const std::array<double, 4> start = {1.0, 5.0, 5.0, 1.0};
  for (int i = 0; i < 4; ++i) {
    x[i] = nlp.add_variable(std::string("x").append(std::to_string(i + 1)), 1.0, 5.0, start[i]);
  }
  nlp.minimize(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]);
  nlp.add_constraint(x[0] * x[1] * x[2] * x[3], 25.0, kInfinity, "product");
  nlp.add_constraint(square(x[0]) + square(x[1]) + square(x[2]) + square(x[3]), 40.0, 40.0,
                     "sum_of_squares");
  return nlp;
}
inline constexpr double kHs071Objective = 17.014017145179164;  // Ipopt 3.11, tol 1e-8
inline constexpr std::array<double, 4> kHs071X = {1.0, 4.7429994, 3.8211503, 1.3794082};
inline constexpr std::array<double, 2> kHs071Lambda = {-0.55229366, 0.16146857};
inline constexpr double kHs071ZLower1 = 1.0878712;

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

// More Hock & Schittkowski problems (W. Hock, K. Schittkowski, Test Examples for Nonlinear
// Programming Codes, Springer 1981), with the optima published there.

// HS006: minimise (1 - x1)^2 subject to 10 (x2 - x1^2) = 0; start (-1.2, 1); f* = 0 at (1, 1).
inline Nlp hs006() {
  Nlp nlp("hs006");
  const expr::Expr x1 = nlp.add_variable("x1", -kInfinity, kInfinity, -1.2);
  const expr::Expr x2 = nlp.add_variable("x2", -kInfinity, kInfinity, 1.0);
  nlp.minimize(square(1.0 - x1));
  nlp.add_constraint(10.0 * (x2 - square(x1)), 0.0, 0.0, "parabola");
  return nlp;
}

// HS028: minimise (x1 + x2)^2 + (x2 + x3)^2 subject to x1 + 2 x2 + 3 x3 = 1; start (-4, 1, 1);
// f* = 0 at (0.5, -0.5, 0.5).
inline Nlp hs028() {
  Nlp nlp("hs028");
  const expr::Expr x1 = nlp.add_variable("x1", -kInfinity, kInfinity, -4.0);
  const expr::Expr x2 = nlp.add_variable("x2", -kInfinity, kInfinity, 1.0);
  const expr::Expr x3 = nlp.add_variable("x3", -kInfinity, kInfinity, 1.0);
  nlp.minimize(square(x1 + x2) + square(x2 + x3));
  nlp.add_constraint(x1 + 2.0 * x2 + 3.0 * x3, 1.0, 1.0, "plane");
  return nlp;
}

// HS035: minimise 9 - 8 x1 - 6 x2 - 4 x3 + 2 x1^2 + 2 x2^2 + x3^2 + 2 x1 x2 + 2 x1 x3
// subject to x1 + x2 + 2 x3 <= 3, x >= 0; start (0.5, 0.5, 0.5);
// f* = 1/9 at (4/3, 7/9, 4/9).
inline Nlp hs035() {
  Nlp nlp("hs035");
  const expr::Expr x1 = nlp.add_variable("x1", 0.0, kInfinity, 0.5);
  const expr::Expr x2 = nlp.add_variable("x2", 0.0, kInfinity, 0.5);
  const expr::Expr x3 = nlp.add_variable("x3", 0.0, kInfinity, 0.5);
  nlp.minimize(9.0 - 8.0 * x1 - 6.0 * x2 - 4.0 * x3 + 2.0 * square(x1) + 2.0 * square(x2) +
               square(x3) + 2.0 * x1 * x2 + 2.0 * x1 * x3);
  nlp.add_constraint(x1 + x2 + 2.0 * x3, -kInfinity, 3.0, "budget");
  return nlp;
}

// HS043 (Rosen-Suzuki): minimise x1^2 + x2^2 + 2 x3^2 + x4^2 - 5 x1 - 5 x2 - 21 x3 + 7 x4
// subject to three quadratic inequalities; start 0; f* = -44 at (0, 1, 2, -1).
inline Nlp hs043() {
  Nlp nlp("hs043");
  std::array<expr::Expr, 4> x;
  for (int i = 0; i < 4; ++i) {
    x[i] = nlp.add_variable(std::string("x").append(std::to_string(i + 1)), -kInfinity, kInfinity,
                            0.0);
  }
  nlp.minimize(square(x[0]) + square(x[1]) + 2.0 * square(x[2]) + square(x[3]) - 5.0 * x[0] -
               5.0 * x[1] - 21.0 * x[2] + 7.0 * x[3]);
  nlp.add_constraint(
      8.0 - square(x[0]) - square(x[1]) - square(x[2]) - square(x[3]) - x[0] + x[1] - x[2] + x[3],
      0.0, kInfinity, "c1");
  nlp.add_constraint(
      10.0 - square(x[0]) - 2.0 * square(x[1]) - square(x[2]) - 2.0 * square(x[3]) + x[0] + x[3],
      0.0, kInfinity, "c2");
  nlp.add_constraint(
      5.0 - 2.0 * square(x[0]) - square(x[1]) - square(x[2]) - 2.0 * x[0] + x[1] + x[3], 0.0,
      kInfinity, "c3");
  return nlp;
}
inline constexpr std::array<double, 4> kHs043X = {0.0, 1.0, 2.0, -1.0};

// HS076: a quadratic with three linear inequalities and x >= 0; start 0.5;
// f* = -4.681818181 at (0.2727273, 2.090909, 0, 0.5454545).
inline Nlp hs076() {
  Nlp nlp("hs076");
  std::array<expr::Expr, 4> x;
  for (int i = 0; i < 4; ++i) {
    x[i] = nlp.add_variable(std::string("x").append(std::to_string(i + 1)), 0.0, kInfinity, 0.5);
  }
  nlp.minimize(square(x[0]) + 0.5 * square(x[1]) + square(x[2]) + 0.5 * square(x[3]) - x[0] * x[2] +
               x[2] * x[3] - x[0] - 3.0 * x[1] + x[2] - x[3]);
  nlp.add_constraint(x[0] + 2.0 * x[1] + x[2] + x[3], -kInfinity, 5.0, "c1");
  nlp.add_constraint(3.0 * x[0] + x[1] + 2.0 * x[2] - x[3], -kInfinity, 4.0, "c2");
  nlp.add_constraint(x[1] + 4.0 * x[2], 1.5, kInfinity, "c3");
  return nlp;
}
inline constexpr std::array<double, 4> kHs076X = {0.2727273, 2.090909, 0.0, 0.5454545};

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
