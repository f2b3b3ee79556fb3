#include "isac/problems/testset/hock_schittkowski.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace isac {
namespace {

using expr::Expr;

// Variables x1..xn (the collection's names) with common bounds and the given start.
std::vector<Expr> variables(Nlp& nlp, const std::vector<double>& start, double lower = -kInfinity,
                            double upper = kInfinity) {
  std::vector<Expr> x;
  for (std::size_t i = 0; i < start.size(); ++i) {
    x.push_back(
        nlp.add_variable(std::string("x").append(std::to_string(i + 1)), lower, upper, start[i]));
  }
  return x;
}

// c(x) >= 0, the collection's form of an inequality.
void at_least_zero(Nlp& nlp, const Expr& c, const std::string& name) {
  nlp.add_constraint(c, 0.0, kInfinity, name);
}
void equal_zero(Nlp& nlp, const Expr& c, const std::string& name) {
  nlp.add_constraint(c, 0.0, 0.0, name);
}

// HS001 (Rosenbrock with a bound): min 100 (x2 - x1^2)^2 + (1 - x1)^2, x2 >= -1.5;
// x0 = (-2, 1); f* = 0 at (1, 1).
Nlp hs001() {
  Nlp nlp("hs001");
  const Expr x1 = nlp.add_variable("x1", -kInfinity, kInfinity, -2.0);
  const Expr x2 = nlp.add_variable("x2", -1.5, kInfinity, 1.0);
  nlp.minimize(100.0 * square(x2 - square(x1)) + square(1.0 - x1));
  return nlp;
}

// HS005: min sin(x1 + x2) + (x1 - x2)^2 - 1.5 x1 + 2.5 x2 + 1, -1.5 <= x1 <= 4,
// -3 <= x2 <= 3; x0 = (0, 0); f* = -sqrt(3)/2 - pi/3 at (1/2 - pi/3, -1/2 - pi/3).
Nlp hs005() {
  Nlp nlp("hs005");
  const Expr x1 = nlp.add_variable("x1", -1.5, 4.0, 0.0);
  const Expr x2 = nlp.add_variable("x2", -3.0, 3.0, 0.0);
  nlp.minimize(sin(x1 + x2) + square(x1 - x2) - 1.5 * x1 + 2.5 * x2 + 1.0);
  return nlp;
}

// HS006: min (1 - x1)^2 s.t. 10 (x2 - x1^2) = 0; x0 = (-1.2, 1); f* = 0 at (1, 1).
Nlp hs006() {
  Nlp nlp("hs006");
  const std::vector<Expr> x = variables(nlp, {-1.2, 1.0});
  nlp.minimize(square(1.0 - x[0]));
  equal_zero(nlp, 10.0 * (x[1] - square(x[0])), "parabola");
  return nlp;
}

// HS010: min x1 - x2 s.t. -3 x1^2 + 2 x1 x2 - x2^2 + 1 >= 0; x0 = (-10, 10) (infeasible);
// f* = -1 at (0, 1).
Nlp hs010() {
  Nlp nlp("hs010");
  const std::vector<Expr> x = variables(nlp, {-10.0, 10.0});
  nlp.minimize(x[0] - x[1]);
  at_least_zero(nlp, -3.0 * square(x[0]) + 2.0 * x[0] * x[1] - square(x[1]) + 1.0, "ellipse");
  return nlp;
}

// HS014: min (x1 - 2)^2 + (x2 - 1)^2 s.t. x1 - 2 x2 + 1 = 0, -x1^2/4 - x2^2 + 1 >= 0;
// x0 = (2, 2); f* = 9 - 23 sqrt(7)/8 at ((sqrt(7) - 1)/2, (sqrt(7) + 1)/4).
Nlp hs014() {
  Nlp nlp("hs014");
  const std::vector<Expr> x = variables(nlp, {2.0, 2.0});
  nlp.minimize(square(x[0] - 2.0) + square(x[1] - 1.0));
  equal_zero(nlp, x[0] - 2.0 * x[1] + 1.0, "line");
  at_least_zero(nlp, -0.25 * square(x[0]) - square(x[1]) + 1.0, "ellipse");
  return nlp;
}

// HS021: min 0.01 x1^2 + x2^2 - 100 s.t. 10 x1 - x2 - 10 >= 0, 2 <= x1 <= 50,
// -50 <= x2 <= 50; x0 = (-1, -1) (outside the bounds); f* = -99.96 at (2, 0).
Nlp hs021() {
  Nlp nlp("hs021");
  const Expr x1 = nlp.add_variable("x1", 2.0, 50.0, -1.0);
  const Expr x2 = nlp.add_variable("x2", -50.0, 50.0, -1.0);
  nlp.minimize(0.01 * square(x1) + square(x2) - 100.0);
  at_least_zero(nlp, 10.0 * x1 - x2 - 10.0, "c1");
  return nlp;
}

// HS028: min (x1 + x2)^2 + (x2 + x3)^2 s.t. x1 + 2 x2 + 3 x3 - 1 = 0; x0 = (-4, 1, 1);
// f* = 0 at (0.5, -0.5, 0.5).
Nlp hs028() {
  Nlp nlp("hs028");
  const std::vector<Expr> x = variables(nlp, {-4.0, 1.0, 1.0});
  nlp.minimize(square(x[0] + x[1]) + square(x[1] + x[2]));
  equal_zero(nlp, x[0] + 2.0 * x[1] + 3.0 * x[2] - 1.0, "plane");
  return nlp;
}

// HS035: min 9 - 8 x1 - 6 x2 - 4 x3 + 2 x1^2 + 2 x2^2 + x3^2 + 2 x1 x2 + 2 x1 x3
// s.t. 3 - x1 - x2 - 2 x3 >= 0, x >= 0; x0 = (0.5, 0.5, 0.5); f* = 1/9 at (4/3, 7/9, 4/9).
Nlp hs035() {
  Nlp nlp("hs035");
  const std::vector<Expr> x = variables(nlp, {0.5, 0.5, 0.5}, 0.0);
  nlp.minimize(9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2] + 2.0 * square(x[0]) +
               2.0 * square(x[1]) + square(x[2]) + 2.0 * x[0] * x[1] + 2.0 * x[0] * x[2]);
  at_least_zero(nlp, 3.0 - x[0] - x[1] - 2.0 * x[2], "budget");
  return nlp;
}

// HS039: min -x1 s.t. x2 - x1^3 - x3^2 = 0, x1^2 - x2 - x4^2 = 0; x0 = (2, 2, 2, 2);
// f* = -1 at (1, 1, 0, 0).
Nlp hs039() {
  Nlp nlp("hs039");
  const std::vector<Expr> x = variables(nlp, {2.0, 2.0, 2.0, 2.0});
  nlp.minimize(-x[0]);
  equal_zero(nlp, x[1] - x[0] * square(x[0]) - square(x[2]), "c1");
  equal_zero(nlp, square(x[0]) - x[1] - square(x[3]), "c2");
  return nlp;
}

// HS040: min -x1 x2 x3 x4 s.t. x1^3 + x2^2 - 1 = 0, x1^2 x4 - x3 = 0, x4^2 - x2 = 0;
// x0 = (0.8, 0.8, 0.8, 0.8); f* = -0.25 at (2^(-1/3), 2^(-1/2), 2^(-11/12), 2^(-1/4)).
Nlp hs040() {
  Nlp nlp("hs040");
  const std::vector<Expr> x = variables(nlp, {0.8, 0.8, 0.8, 0.8});
  nlp.minimize(-(x[0] * x[1] * x[2] * x[3]));
  equal_zero(nlp, x[0] * square(x[0]) + square(x[1]) - 1.0, "c1");
  equal_zero(nlp, square(x[0]) * x[3] - x[2], "c2");
  equal_zero(nlp, square(x[3]) - x[1], "c3");
  return nlp;
}

// HS043 (Rosen-Suzuki): min x1^2 + x2^2 + 2 x3^2 + x4^2 - 5 x1 - 5 x2 - 21 x3 + 7 x4
// s.t. three quadratic inequalities; x0 = 0; f* = -44 at (0, 1, 2, -1).
Nlp hs043() {
  Nlp nlp("hs043");
  const std::vector<Expr> x = variables(nlp, {0.0, 0.0, 0.0, 0.0});
  nlp.minimize(square(x[0]) + square(x[1]) + 2.0 * square(x[2]) + square(x[3]) - 5.0 * x[0] -
               5.0 * x[1] - 21.0 * x[2] + 7.0 * x[3]);
  at_least_zero(
      nlp,
      8.0 - square(x[0]) - square(x[1]) - square(x[2]) - square(x[3]) - x[0] + x[1] - x[2] + x[3],
      "c1");
  at_least_zero(
      nlp,
      10.0 - square(x[0]) - 2.0 * square(x[1]) - square(x[2]) - 2.0 * square(x[3]) + x[0] + x[3],
      "c2");
  at_least_zero(
      nlp, 5.0 - 2.0 * square(x[0]) - square(x[1]) - square(x[2]) - 2.0 * x[0] + x[1] + x[3], "c3");
  return nlp;
}

// HS044: min x1 - x2 - x3 - x1 x3 + x1 x4 + x2 x3 - x2 x4 s.t. six linear inequalities,
// x >= 0; x0 = 0; f* = -15 at (0, 3, 0, 4) (the collection notes several local minima: an
// indefinite bilinear objective over a polytope, minima at vertices).
Nlp hs044() {
  Nlp nlp("hs044");
  const std::vector<Expr> x = variables(nlp, {0.0, 0.0, 0.0, 0.0}, 0.0);
  nlp.minimize(x[0] - x[1] - x[2] - x[0] * x[2] + x[0] * x[3] + x[1] * x[2] - x[1] * x[3]);
  at_least_zero(nlp, 8.0 - x[0] - 2.0 * x[1], "c1");
  at_least_zero(nlp, 12.0 - 4.0 * x[0] - x[1], "c2");
  at_least_zero(nlp, 12.0 - 3.0 * x[0] - 4.0 * x[1], "c3");
  at_least_zero(nlp, 8.0 - 2.0 * x[2] - x[3], "c4");
  at_least_zero(nlp, 8.0 - x[2] - 2.0 * x[3], "c5");
  at_least_zero(nlp, 5.0 - x[2] - x[3], "c6");
  return nlp;
}

// HS048: min (x1 - 1)^2 + (x2 - x3)^2 + (x4 - x5)^2 s.t. x1 + ... + x5 - 5 = 0,
// x3 - 2 (x4 + x5) + 3 = 0; x0 = (3, 5, -3, 2, -2); f* = 0 at (1, 1, 1, 1, 1).
Nlp hs048() {
  Nlp nlp("hs048");
  const std::vector<Expr> x = variables(nlp, {3.0, 5.0, -3.0, 2.0, -2.0});
  nlp.minimize(square(x[0] - 1.0) + square(x[1] - x[2]) + square(x[3] - x[4]));
  equal_zero(nlp, x[0] + x[1] + x[2] + x[3] + x[4] - 5.0, "c1");
  equal_zero(nlp, x[2] - 2.0 * (x[3] + x[4]) + 3.0, "c2");
  return nlp;
}

// HS051: min (x1 - x2)^2 + (x2 + x3 - 2)^2 + (x4 - 1)^2 + (x5 - 1)^2 s.t. x1 + 3 x2 - 4 = 0,
// x3 + x4 - 2 x5 = 0, x2 - x5 = 0; x0 = (2.5, 0.5, 2, -1, 0.5); f* = 0 at (1, 1, 1, 1, 1).
Nlp hs051() {
  Nlp nlp("hs051");
  const std::vector<Expr> x = variables(nlp, {2.5, 0.5, 2.0, -1.0, 0.5});
  nlp.minimize(square(x[0] - x[1]) + square(x[1] + x[2] - 2.0) + square(x[3] - 1.0) +
               square(x[4] - 1.0));
  equal_zero(nlp, x[0] + 3.0 * x[1] - 4.0, "c1");
  equal_zero(nlp, x[2] + x[3] - 2.0 * x[4], "c2");
  equal_zero(nlp, x[1] - x[4], "c3");
  return nlp;
}

// HS065: min (x1 - x2)^2 + (x1 + x2 - 10)^2 / 9 + (x3 - 5)^2 s.t. 48 - x1^2 - x2^2 - x3^2 >= 0,
// -4.5 <= x1, x2 <= 4.5, -5 <= x3 <= 5; x0 = (-5, 5, 0) (x1 outside its bounds);
// f* = 0.9535288567 at (3.650461821, 3.650461821, 4.620417050).
Nlp hs065() {
  Nlp nlp("hs065");
  const Expr x1 = nlp.add_variable("x1", -4.5, 4.5, -5.0);
  const Expr x2 = nlp.add_variable("x2", -4.5, 4.5, 5.0);
  const Expr x3 = nlp.add_variable("x3", -5.0, 5.0, 0.0);
  nlp.minimize(square(x1 - x2) + square(x1 + x2 - 10.0) / 9.0 + square(x3 - 5.0));
  at_least_zero(nlp, 48.0 - square(x1) - square(x2) - square(x3), "ball");
  return nlp;
}

// HS071 (Ipopt's hs071_cpp example): min x1 x4 (x1 + x2 + x3) + x3 s.t. x1 x2 x3 x4 >= 25,
// x1^2 + x2^2 + x3^2 + x4^2 = 40, 1 <= x <= 5; x0 = (1, 5, 5, 1);
// f* = 17.0140173 at (1, 4.7429994, 3.8211503, 1.3794082).
Nlp hs071() {
  Nlp nlp("hs071");
  const std::vector<Expr> x = variables(nlp, {1.0, 5.0, 5.0, 1.0}, 1.0, 5.0);
  nlp.minimize(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]);
  nlp.add_constraint(x[0] * x[1] * x[2] * x[3], 25.0, kInfinity, "product");
  nlp.add_constraint(square(x[0]) + square(x[1]) + square(x[2]) + square(x[3]), 40.0, 40.0,
                     "sum_of_squares");
  return nlp;
}

// HS076: min x1^2 + 0.5 x2^2 + x3^2 + 0.5 x4^2 - x1 x3 + x3 x4 - x1 - 3 x2 + x3 - x4
// s.t. 5 - x1 - 2 x2 - x3 - x4 >= 0, 4 - 3 x1 - x2 - 2 x3 + x4 >= 0, x2 + 4 x3 - 1.5 >= 0,
// x >= 0; x0 = (0.5, 0.5, 0.5, 0.5); f* = -4.681818181 at (0.2727273, 2.090909, 0, 0.5454545).
Nlp hs076() {
  Nlp nlp("hs076");
  const std::vector<Expr> x = variables(nlp, {0.5, 0.5, 0.5, 0.5}, 0.0);
  nlp.minimize(square(x[0]) + 0.5 * square(x[1]) + square(x[2]) + 0.5 * square(x[3]) - x[0] * x[2] +
               x[2] * x[3] - x[0] - 3.0 * x[1] + x[2] - x[3]);
  nlp.add_constraint(x[0] + 2.0 * x[1] + x[2] + x[3], -kInfinity, 5.0, "c1");
  nlp.add_constraint(3.0 * x[0] + x[1] + 2.0 * x[2] - x[3], -kInfinity, 4.0, "c2");
  nlp.add_constraint(x[1] + 4.0 * x[2], 1.5, kInfinity, "c3");
  return nlp;
}

// HS100: min (x1 - 10)^2 + 5 (x2 - 12)^2 + x3^4 + 3 (x4 - 11)^2 + 10 x5^6 + 7 x6^2 + x7^4
//            - 4 x6 x7 - 10 x6 - 8 x7
// s.t.  127 - 2 x1^2 - 3 x2^4 - x3 - 4 x4^2 - 5 x5 >= 0
//       282 - 7 x1 - 3 x2 - 10 x3^2 - x4 + x5 >= 0
//       196 - 23 x1 - x2^2 - 6 x6^2 + 8 x7 >= 0
//       -4 x1^2 - x2^2 + 3 x1 x2 - 2 x3^2 - 5 x6 + 11 x7 >= 0
// x0 = (1, 2, 0, 4, 0, 1, 1); f* = 680.6300573 at (2.330499, 1.951372, -0.4775414, 4.365726,
// -0.6244870, 1.038131, 1.594227).
Nlp hs100() {
  Nlp nlp("hs100");
  const std::vector<Expr> x = variables(nlp, {1.0, 2.0, 0.0, 4.0, 0.0, 1.0, 1.0});
  const Expr x5sq = square(x[4]);
  nlp.minimize(square(x[0] - 10.0) + 5.0 * square(x[1] - 12.0) + square(square(x[2])) +
               3.0 * square(x[3] - 11.0) + 10.0 * x5sq * x5sq * x5sq + 7.0 * square(x[5]) +
               square(square(x[6])) - 4.0 * x[5] * x[6] - 10.0 * x[5] - 8.0 * x[6]);
  at_least_zero(nlp,
                127.0 - 2.0 * square(x[0]) - 3.0 * square(square(x[1])) - x[2] -
                    4.0 * square(x[3]) - 5.0 * x[4],
                "c1");
  at_least_zero(nlp, 282.0 - 7.0 * x[0] - 3.0 * x[1] - 10.0 * square(x[2]) - x[3] + x[4], "c2");
  at_least_zero(nlp, 196.0 - 23.0 * x[0] - square(x[1]) - 6.0 * square(x[5]) + 8.0 * x[6], "c3");
  at_least_zero(nlp,
                -4.0 * square(x[0]) - square(x[1]) + 3.0 * x[0] * x[1] - 2.0 * square(x[2]) -
                    5.0 * x[5] + 11.0 * x[6],
                "c4");
  return nlp;
}

// HS113 (Wong 2): min x1^2 + x2^2 + x1 x2 - 14 x1 - 16 x2 + (x3 - 10)^2 + 4 (x4 - 5)^2
//   + (x5 - 3)^2 + 2 (x6 - 1)^2 + 5 x7^2 + 7 (x8 - 11)^2 + 2 (x9 - 10)^2 + (x10 - 7)^2 + 45
// s.t.  105 - 4 x1 - 5 x2 + 3 x7 - 9 x8 >= 0
//       -10 x1 + 8 x2 + 17 x7 - 2 x8 >= 0
//       8 x1 - 2 x2 - 5 x9 + 2 x10 + 12 >= 0
//       -3 (x1 - 2)^2 - 4 (x2 - 3)^2 - 2 x3^2 + 7 x4 + 120 >= 0
//       -5 x1^2 - 8 x2 - (x3 - 6)^2 + 2 x4 + 40 >= 0
//       -x1^2 - 2 (x2 - 2)^2 + 2 x1 x2 - 14 x5 + 6 x6 >= 0
//       -0.5 (x1 - 8)^2 - 2 (x2 - 4)^2 - 3 x5^2 + x6 + 30 >= 0
//       3 x1 - 6 x2 - 12 (x9 - 8)^2 + 7 x10 >= 0
// x0 = (2, 3, 5, 5, 1, 2, 7, 3, 6, 10); f* = 24.3062091 at (2.171996, 2.363683, 8.773926,
// 5.095984, 0.9906548, 1.430574, 1.321644, 9.828726, 8.280092, 8.375927).
Nlp hs113() {
  Nlp nlp("hs113");
  const std::vector<Expr> x = variables(nlp, {2.0, 3.0, 5.0, 5.0, 1.0, 2.0, 7.0, 3.0, 6.0, 10.0});
  nlp.minimize(square(x[0]) + square(x[1]) + x[0] * x[1] - 14.0 * x[0] - 16.0 * x[1] +
               square(x[2] - 10.0) + 4.0 * square(x[3] - 5.0) + square(x[4] - 3.0) +
               2.0 * square(x[5] - 1.0) + 5.0 * square(x[6]) + 7.0 * square(x[7] - 11.0) +
               2.0 * square(x[8] - 10.0) + square(x[9] - 7.0) + 45.0);
  at_least_zero(nlp, 105.0 - 4.0 * x[0] - 5.0 * x[1] + 3.0 * x[6] - 9.0 * x[7], "c1");
  at_least_zero(nlp, -10.0 * x[0] + 8.0 * x[1] + 17.0 * x[6] - 2.0 * x[7], "c2");
  at_least_zero(nlp, 8.0 * x[0] - 2.0 * x[1] - 5.0 * x[8] + 2.0 * x[9] + 12.0, "c3");
  at_least_zero(nlp,
                -3.0 * square(x[0] - 2.0) - 4.0 * square(x[1] - 3.0) - 2.0 * square(x[2]) +
                    7.0 * x[3] + 120.0,
                "c4");
  at_least_zero(nlp, -5.0 * square(x[0]) - 8.0 * x[1] - square(x[2] - 6.0) + 2.0 * x[3] + 40.0,
                "c5");
  at_least_zero(
      nlp, -square(x[0]) - 2.0 * square(x[1] - 2.0) + 2.0 * x[0] * x[1] - 14.0 * x[4] + 6.0 * x[5],
      "c6");
  at_least_zero(
      nlp, -0.5 * square(x[0] - 8.0) - 2.0 * square(x[1] - 4.0) - 3.0 * square(x[4]) + x[5] + 30.0,
      "c7");
  at_least_zero(nlp, 3.0 * x[0] - 6.0 * x[1] - 12.0 * square(x[8] - 8.0) + 7.0 * x[9], "c8");
  return nlp;
}

}  // namespace

const std::vector<HsProblem>& hock_schittkowski_problems() {
  using std::numbers::pi;
  const double sqrt7 = std::sqrt(7.0);
  static const std::vector<HsProblem> problems = {
      {"hs001", "2 variables, a bound (Rosenbrock)", hs001, 0.0, {1.0, 1.0}},
      {"hs005",
       "2 variables, bounds, sin",
       hs005,
       -std::sqrt(3.0) / 2.0 - pi / 3.0,
       {0.5 - pi / 3.0, -0.5 - pi / 3.0}},
      {"hs006", "2 variables, 1 equality", hs006, 0.0, {1.0, 1.0}},
      {"hs010", "2 variables, 1 inequality, infeasible start", hs010, -1.0, {0.0, 1.0}},
      {"hs014",
       "2 variables, 1 equality, 1 inequality",
       hs014,
       9.0 - 23.0 * sqrt7 / 8.0,
       {(sqrt7 - 1.0) / 2.0, (sqrt7 + 1.0) / 4.0}},
      {"hs021", "2 variables, 1 inequality, bounds, start outside them", hs021, -99.96, {2.0, 0.0}},
      {"hs028", "3 variables, 1 linear equality", hs028, 0.0, {0.5, -0.5, 0.5}},
      {"hs035",
       "3 variables, 1 linear inequality, x >= 0",
       hs035,
       1.0 / 9.0,
       {4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0}},
      {"hs039", "4 variables, 2 equalities", hs039, -1.0, {1.0, 1.0, 0.0, 0.0}},
      {"hs040",
       "4 variables, 3 equalities",
       hs040,
       -0.25,
       {std::pow(2.0, -1.0 / 3.0), std::pow(2.0, -0.5), std::pow(2.0, -11.0 / 12.0),
        std::pow(2.0, -0.25)}},
      {"hs043",
       "4 variables, 3 quadratic inequalities (Rosen-Suzuki)",
       hs043,
       -44.0,
       {0.0, 1.0, 2.0, -1.0}},
      {"hs044",
       "4 variables, 6 linear inequalities, x >= 0, several local minima",
       hs044,
       -15.0,
       {0.0, 3.0, 0.0, 4.0}},
      {"hs048", "5 variables, 2 linear equalities", hs048, 0.0, {1.0, 1.0, 1.0, 1.0, 1.0}},
      {"hs051", "5 variables, 3 linear equalities", hs051, 0.0, {1.0, 1.0, 1.0, 1.0, 1.0}},
      {"hs065",
       "3 variables, 1 inequality, bounds, start outside them",
       hs065,
       0.9535288567,
       {3.650461821, 3.650461821, 4.620417050}},
      {"hs071",
       "4 variables, 1 inequality, 1 equality, bounds",
       hs071,
       17.0140173,
       {1.0, 4.7429994, 3.8211503, 1.3794082}},
      {"hs076",
       "4 variables, 3 linear inequalities, x >= 0",
       hs076,
       -4.681818181,
       {0.2727273, 2.090909, 0.0, 0.5454545}},
      {"hs100",
       "7 variables, 4 nonlinear inequalities",
       hs100,
       680.6300573,
       {2.330499, 1.951372, -0.4775414, 4.365726, -0.6244870, 1.038131, 1.594227}},
      {"hs113",
       "10 variables, 3 linear and 5 nonlinear inequalities",
       hs113,
       24.3062091,
       {2.171996, 2.363683, 8.773926, 5.095984, 0.9906548, 1.430574, 1.321644, 9.828726, 8.280092,
        8.375927}},
  };
  return problems;
}

const HsProblem& hock_schittkowski_problem(std::string_view name) {
  std::string valid;
  for (const HsProblem& p : hock_schittkowski_problems()) {
    if (p.name == name) return p;
    valid += (valid.empty() ? "" : ", ") + std::string(p.name);
  }
  throw std::invalid_argument("unknown Hock-Schittkowski problem '" + std::string(name) +
                              "'; valid: " + valid);
}

}  // namespace isac
