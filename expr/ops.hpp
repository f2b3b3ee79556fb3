// The table of operations: one place for each operation's value and partial derivatives.
//
// Every entry of `op_value` and `op_partials` is written once, templated on the scalar, so
// the same rule serves numbers (double), Eigen's forward-mode AutoDiffScalar (the derivative
// checker) and expressions (Expr: symbolic differentiation builds the partials as graphs).
// Conventions: a unary operation uses `a` only; `r` is the operation's value at (a, b); the
// partials are d r / d a and d r / d b.
#pragma once

#include <cmath>
#include <cstdint>

namespace isac::expr {

enum class Op : std::uint8_t {
  constant,   // a number
  variable,   // a decision variable (input x of a Function)
  parameter,  // a parameter (input p of a Function)
  add,
  sub,
  mul,
  div,
  neg,
  pow,  // a^b, b constant or symbolic
  square,
  sqrt,
  exp,
  log,
  log2,
  sin,
  cos,
  tanh,
  abs,
  sign,  // -1, 0 or 1; its derivative is zero
  // Not expressions: instructions of a compiled Function only.
  output,  // copy a value to an output
  muladd,  // a * b + c, as add(mul(a, b), c) computes it: the product rounded, then the sum
  dot2,    // a * b + c * d, as add(mul(a, b), mul(c, d)) computes it
};

constexpr int op_arity(Op op) {
  switch (op) {
    case Op::constant:
    case Op::variable:
    case Op::parameter:
      return 0;
    case Op::add:
    case Op::sub:
    case Op::mul:
    case Op::div:
    case Op::pow:
      return 2;
    default:
      return 1;
  }
}

constexpr bool op_is_commutative(Op op) { return op == Op::add || op == Op::mul; }

const char* op_name(Op op);  // "add", "sqrt", ...

// The two rules that differ between scalar types: a^b and sgn a. Each scalar type used with
// the table specialises this (double here, Expr in expr.hpp, AutoDiffScalar in checker.hpp).
template <class T>
struct ScalarOps;

template <>
struct ScalarOps<double> {
  static double pow(double a, double b) { return std::pow(a, b); }
  static double sign(double a) { return a > 0.0 ? 1.0 : (a < 0.0 ? -1.0 : 0.0); }
};

// ln a for a != 0, and 0 at a = 0: the factor of d(a^b)/db = ln(a) a^b, whose limit at a = 0
// (b > 0, where a^b is flat at 0) is 0 while ln(0) * 0 is NaN. Written with the table's own
// operations so that it is one rule for every scalar type: a + (1 - |sgn a|) is exactly a for
// a != 0 (a + 0) and 1 at a = 0 (either sign of zero).
template <class T>
T log_or_zero(const T& a) {
  using std::abs, std::log;
  return log(a + (T(1.0) - abs(ScalarOps<T>::sign(a))));
}

// Value of an operation with arity >= 1.
template <class T>
T op_value(Op op, const T& a, const T& b) {
  using std::abs, std::cos, std::exp, std::log, std::sin, std::sqrt, std::tanh;
  switch (op) {
    case Op::add:
      return a + b;  // a + b
    case Op::sub:
      return a - b;  // a - b
    case Op::mul:
      return a * b;  // a b
    case Op::div:
      return a / b;  // a / b
    case Op::neg:
      return -a;  // -a
    case Op::pow:
      return ScalarOps<T>::pow(a, b);  // a^b
    case Op::square:
      return a * a;  // a^2
    case Op::sqrt:
      return sqrt(a);  // sqrt(a)
    case Op::exp:
      return exp(a);  // e^a
    case Op::log:
      return log(a);  // ln a
    case Op::log2:
      return log(a) / M_LN2;  // log2 a = ln a / ln 2
    case Op::sin:
      return sin(a);  // sin a
    case Op::cos:
      return cos(a);  // cos a
    case Op::tanh:
      return tanh(a);  // tanh a
    case Op::abs:
      return abs(a);  // |a|
    case Op::sign:
      return ScalarOps<T>::sign(a);  // sgn a
    default:
      return a;  // leaves never reach here
  }
}

// Partial derivatives of an operation; `need_b` is false when b is a constant.
template <class T>
void op_partials(Op op, const T& a, const T& b, const T& r, T& da, T& db, bool need_b = true) {
  using std::cos, std::log, std::sin, std::sqrt;
  switch (op) {
    case Op::add:
      da = T(1.0);
      db = T(1.0);
      return;  // d(a+b) = da + db
    case Op::sub:
      da = T(1.0);
      db = T(-1.0);
      return;  // d(a-b) = da - db
    case Op::mul:
      da = b;
      db = a;
      return;  // d(ab) = b da + a db
    case Op::div:
      da = T(1.0) / b;
      db = -(r / b);
      return;  // d(a/b) = da/b - a/b^2 db
    case Op::neg:
      da = T(-1.0);
      return;                                     // d(-a) = -da
    case Op::pow:                                 // d(a^b) = b a^(b-1) da
      da = b * ScalarOps<T>::pow(a, b - T(1.0));  //        + ln(a) a^b db
      if (need_b) db = log_or_zero(a) * r;
      return;
    case Op::square:
      da = T(2.0) * a;
      return;  // d(a^2) = 2a da
    case Op::sqrt:
      da = T(0.5) / r;
      return;  // d sqrt(a) = da / (2 sqrt a)
    case Op::exp:
      da = r;
      return;  // d e^a = e^a da
    case Op::log:
      da = T(1.0) / a;
      return;  // d ln a = da / a
    case Op::log2:
      da = T(1.0 / M_LN2) / a;
      return;  // d log2 a = da / (a ln 2)
    case Op::sin:
      da = cos(a);
      return;  // d sin a = cos a da
    case Op::cos:
      da = -sin(a);
      return;  // d cos a = -sin a da
    case Op::tanh:
      da = T(1.0) - r * r;
      return;  // d tanh a = (1 - tanh^2 a) da
    case Op::abs:
      da = ScalarOps<T>::sign(a);
      return;  // d|a| = sgn(a) da
    case Op::sign:
      da = T(0.0);
      return;  // d sgn a = 0
    default:
      return;
  }
}

}  // namespace isac::expr
