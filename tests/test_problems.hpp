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

}  // namespace isac::test_problems
