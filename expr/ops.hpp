// The table of operations: one place for each operation's name, arity, printing, C spelling,
// value and partial derivatives.
//
// ISAC_EXPR_OPS below is the one list of operations, a row per op in the order of enum class Op.
// The enum, kOpCount, the descriptors (op_info) and the interpreter's dispatch (function.hpp)
// are expanded from it, so they cannot drift apart. Value and partials are exhaustive switches
// over Op without `default:`; expr/ compiles with -Werror=switch -Werror=switch-enum, so an op
// added to the list and missing from a switch does not compile. docs/FRAMEWORK.md, "The op
// table", says how to add one.
//
// Every entry of `op_value` and `op_partials` is written once, templated on the scalar, so
// the same rule serves numbers (double), Eigen's forward-mode AutoDiffScalar (the derivative
// checker) and expressions (Expr: symbolic differentiation builds the partials as graphs).
// Conventions: a unary operation uses `a` only; `r` is the operation's value at (a, b); the
// partials are d r / d a and d r / d b.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace isac::expr {

// What an op is, which decides who may use it.
enum class OpKind : std::uint8_t {
  constant,   // a number (a leaf of expressions; in a Function, w = constants()[a])
  symbol,     // a decision variable or a parameter (a leaf; in a Function, w = inputs[a][b])
  operation,  // an expression node over one or two arguments: value and partials
  fused,      // an arithmetic instruction of a compiled Function only, never an expression node
  output,     // an instruction copying a work value to an output entry
};

// How the printers (to_string, Function::print) write an op over its operands.
enum class Notation : std::uint8_t {
  atom,         // a number or a name, no operands
  infix,        // a SYM b, associative: a SYM b SYM c either way round (+, *)
  infix_left,   // a SYM b, left-associative: a - b - c is (a - b) - c
  infix_right,  // a SYM b, right-associative: a^b^c is a^(b^c)
  prefix,       // SYM a, the operand binding tighter than the op (-(a + b), -a^b)
  call,         // name(a, b, ...)
  none,         // not printed as an expression (the output copy)
};

// The ops, a row each:
//  - name: the enumerator, and op_name() (function calls print it: sqrt(x), muladd(w1, w2, w3));
//  - kind, arity (operands: arguments of an expression node, work values of an instruction),
//    whether a op b = b op a (hash-consing then stores the arguments in creation order);
//  - notation, precedence (higher binds tighter: + 1, * 2, unary - 3, ^ 4, atoms and calls 5),
//    symbol (infix and prefix: as to_string writes it);
//  - C spelling (codegen.cpp): the operands are $a, $b, $c, $d; null where codegen writes the
//    instruction from its indices (leaves and the output copy).
// The ops: constant, variable (input x of a Function), parameter (input p), add, sub, mul,
// div, neg, pow (a^b, b constant or symbolic), square, sqrt, exp, log (natural), log2, sin,
// cos, tanh, abs, sign (-1, 0 or 1; its derivative is zero), and the instructions of a
// compiled Function only: output (copy a value to an output), muladd (a * b + c, as
// add(mul(a, b), c) computes it: the product rounded, then the sum) and dot2 (a * b + c * d,
// as add(mul(a, b), mul(c, d)) computes it). log2's C spelling divides by ln 2 written exactly
// (0x1.62e42fefa39efp-1 is M_LN2), as op_value does, so generated code is bit-equal.
// clang-format off
#define ISAC_EXPR_OPS(X)                                                                       \
  /* name       kind       arity commutes notation    prec symbol C spelling */               \
  X(constant,   constant,  0,    false,   atom,        5,  "",    nullptr)                     \
  X(variable,   symbol,    0,    false,   atom,        5,  "",    nullptr)                     \
  X(parameter,  symbol,    0,    false,   atom,        5,  "",    nullptr)                     \
  X(add,        operation, 2,    true,    infix,       1,  " + ", "$a + $b")                   \
  X(sub,        operation, 2,    false,   infix_left,  1,  " - ", "$a - $b")                   \
  X(mul,        operation, 2,    true,    infix,       2,  " * ", "$a * $b")                   \
  X(div,        operation, 2,    false,   infix_left,  2,  " / ", "$a / $b")                   \
  X(neg,        operation, 1,    false,   prefix,      3,  "-",   "-$a")                       \
  X(pow,        operation, 2,    false,   infix_right, 4,  "^",   "pow($a, $b)")               \
  X(square,     operation, 1,    false,   call,        5,  "",    "$a * $a")                   \
  X(sqrt,       operation, 1,    false,   call,        5,  "",    "sqrt($a)")                  \
  X(exp,        operation, 1,    false,   call,        5,  "",    "exp($a)")                   \
  X(log,        operation, 1,    false,   call,        5,  "",    "log($a)")                   \
  X(log2,       operation, 1,    false,   call,        5,  "",    "log($a) / 0x1.62e42fefa39efp-1") \
  X(sin,        operation, 1,    false,   call,        5,  "",    "sin($a)")                   \
  X(cos,        operation, 1,    false,   call,        5,  "",    "cos($a)")                   \
  X(tanh,       operation, 1,    false,   call,        5,  "",    "tanh($a)")                  \
  X(abs,        operation, 1,    false,   call,        5,  "",    "fabs($a)")                  \
  X(sign,       operation, 1,    false,   call,        5,  "",    "($a > 0) - ($a < 0)")       \
  X(output,     output,    1,    false,   none,        0,  "",    nullptr)                     \
  X(muladd,     fused,     3,    false,   call,        5,  "",    "$a * $b + $c")              \
  X(dot2,       fused,     4,    false,   call,        5,  "",    "$a * $b + $c * $d")
// clang-format on

enum class Op : std::uint8_t {
#define ISAC_EXPR_OP_ENUMERATOR(name, ...) name,
  ISAC_EXPR_OPS(ISAC_EXPR_OP_ENUMERATOR)
#undef ISAC_EXPR_OP_ENUMERATOR
};

// The number of ops: Op(0) ... Op(kOpCount - 1) are all of them.
#define ISAC_EXPR_OP_ONE(...) +1
inline constexpr int kOpCount = 0 ISAC_EXPR_OPS(ISAC_EXPR_OP_ONE);
#undef ISAC_EXPR_OP_ONE

struct OpInfo {
  Op op;
  const char* name;  // "add", "sqrt", ...
  OpKind kind;
  int arity;
  bool commutative;
  Notation notation;
  int precedence;
  const char* symbol;      // infix and prefix ops: " + ", "-", "^"; "" otherwise
  const char* c_spelling;  // over $a .. $d; null for leaves and the output copy
};

inline constexpr OpInfo kOpInfo[] = {
#define ISAC_EXPR_OP_INFO(name, kind, arity, commutes, notation, prec, symbol, c) \
  {Op::name, #name, OpKind::kind, arity, commutes, Notation::notation, prec, symbol, c},
    ISAC_EXPR_OPS(ISAC_EXPR_OP_INFO)
#undef ISAC_EXPR_OP_INFO
};

constexpr const OpInfo& op_info(Op op) { return kOpInfo[static_cast<std::size_t>(op)]; }
constexpr const char* op_name(Op op) { return op_info(op).name; }
constexpr int op_arity(Op op) { return op_info(op).arity; }
constexpr bool op_is_commutative(Op op) { return op_info(op).commutative; }

namespace detail {

// Whether a C spelling names the operands $a .. of an op of arity n, each at least once, and no
// other.
constexpr bool c_spelling_fits(const char* c, int n) {
  bool used[4] = {false, false, false, false};
  for (; *c; ++c) {
    if (*c != '$') continue;
    const int k = c[1] - 'a';
    if (k < 0 || k >= n) return false;
    used[k] = true;
  }
  for (int k = 0; k < n; ++k) {
    if (!used[k]) return false;
  }
  return true;
}

// The rules every row must follow; checked when this header compiles.
constexpr bool op_table_is_consistent() {
  for (int i = 0; i < kOpCount; ++i) {
    const OpInfo& o = kOpInfo[i];
    if (static_cast<int>(o.op) != i) return false;  // rows in enum order
    const bool arithmetic = o.kind == OpKind::operation || o.kind == OpKind::fused;
    if (arithmetic != (o.c_spelling != nullptr)) return false;
    if (arithmetic && !c_spelling_fits(o.c_spelling, o.arity)) return false;
    if ((o.kind == OpKind::constant || o.kind == OpKind::symbol) &&
        (o.arity != 0 || o.notation != Notation::atom)) {
      return false;
    }
    if (o.kind == OpKind::operation && o.arity != 1 && o.arity != 2) return false;
    if (o.kind == OpKind::fused && (o.arity < 3 || o.arity > 4)) return false;
    if (o.commutative && o.arity != 2) return false;
    const bool infix = o.notation == Notation::infix || o.notation == Notation::infix_left ||
                       o.notation == Notation::infix_right;
    if (infix && o.arity != 2) return false;
    if (o.notation == Notation::prefix && o.arity != 1) return false;
    if ((infix || o.notation == Notation::prefix) != (o.symbol[0] != '\0')) return false;
  }
  return true;
}

}  // namespace detail

static_assert(sizeof(kOpInfo) / sizeof(kOpInfo[0]) == static_cast<std::size_t>(kOpCount));
static_assert(detail::op_table_is_consistent(), "a row of ISAC_EXPR_OPS breaks the table's rules");

// Throws std::invalid_argument: `op` is not one that `what` takes ("op_value takes an operation
// or a fused instruction").
[[noreturn]] void throw_wrong_op(Op op, const char* what);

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

// Value of an arithmetic op (kind operation or fused) over its operands; operands beyond its
// arity are not read.
template <class T>
T op_value(Op op, const T& a, const T& b, const T& c, const T& d) {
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
    case Op::muladd: {  // a b + c, as add(mul(a, b), c): the product rounded, then the sum
      const T p = a * b;
      return p + c;
    }
    case Op::dot2: {  // a b + c d, as add(mul(a, b), mul(c, d)): the products rounded, then the sum
      const T p = a * b;
      const T q = c * d;
      return p + q;
    }
    case Op::constant:
    case Op::variable:
    case Op::parameter:
    case Op::output:
      break;
  }
  throw_wrong_op(op, "op_value takes an operation or a fused instruction");
}

// Value of an operation (kind operation: arity 1 or 2).
template <class T>
T op_value(Op op, const T& a, const T& b) {
  if (op_info(op).kind == OpKind::fused)
    throw_wrong_op(op, "op_value(op, a, b) takes an operation");
  return op_value<T>(op, a, b, a, a);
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
    case Op::constant:
    case Op::variable:
    case Op::parameter:
    case Op::output:
    case Op::muladd:
    case Op::dot2:
      break;
  }
  throw_wrong_op(op, "op_partials takes an operation");
}

}  // namespace isac::expr
