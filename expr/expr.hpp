// Expr: a scalar expression, a value-type handle over an immutable node of a hash-consed DAG.
//
// Contract
//  - An Expr is a constant, a symbol (a decision variable or a parameter), or an operation of
//    the table in ops.hpp over one or two Exprs. Copying an Expr copies a pointer; nodes are
//    reference counted and freed iteratively, so a million-node chain is destroyed without
//    deep recursion.
//  - Nodes are simplified and hash-consed where they are made: building the same
//    subexpression twice yields the same node (`same_node`), constants fold, and the identities
//    x+0, 0+x, x-0, x*1, x*0, x/1, x-x, x/x, -(-x), x*x -> square(x), pow(x, 1), pow(x, 0),
//    pow(x, 2) -> square(x) apply. Symbols are never merged: each `variable()` or `parameter()`
//    call makes a new symbol, whatever its name (the name is for printing and error messages).
//  - Building and destroying expressions is thread-safe (one global table behind a mutex,
//    atomic reference counts).
//  - `Eigen::Matrix<Expr, ...>` works with "isac/expr/eigen.hpp" (Eigen's NumTraits for Expr),
//    so models can be written with Eigen vectors and matrices. This header does not include
//    Eigen (<Eigen/Core> alone takes seconds to compile, and ~40 files of the library include
//    this header without using Eigen); it declares the NumTraits so that a matrix of Exprs without
//    eigen.hpp is a compile error, not Eigen's generic traits.
#pragma once

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "isac/expr/ops.hpp"

namespace isac::expr {

struct Node {
  std::atomic<std::uint32_t> refs{0};
  Op op = Op::constant;
  std::uint64_t id = 0;  // creation order: unique, used for ordering and hashing
  double value = 0.0;    // the number, for Op::constant
  Node* a = nullptr;     // first argument (arity >= 1)
  Node* b = nullptr;     // second argument (arity 2)
  std::string name;      // the symbol's name, for variables and parameters
};

class Expr {
 public:
  Expr();              // the constant 0
  Expr(double value);  // NOLINT(google-explicit-constructor): a constant, as in x + 1.0
  Expr(const Expr& other);
  Expr(Expr&& other) noexcept;
  Expr& operator=(const Expr& other);
  Expr& operator=(Expr&& other) noexcept;
  ~Expr();

  static Expr variable(const std::string& name);   // a new decision variable
  static Expr parameter(const std::string& name);  // a new parameter
  // A binary or unary operation (arity 1 ignores b), simplified and hash-consed.
  static Expr make(Op op, const Expr& a, const Expr& b = Expr());

  Op op() const { return node_->op; }
  bool is_constant() const { return node_->op == Op::constant; }
  bool is_constant(double v) const { return is_constant() && node_->value == v; }
  bool is_symbol() const { return op() == Op::variable || op() == Op::parameter; }
  double constant_value() const { return node_->value; }   // meaningful for constants only
  const std::string& name() const { return node_->name; }  // symbols only
  std::uint64_t id() const { return node_->id; }
  Expr arg(int i) const;  // i = 0 or 1, for operations
  const Node* node() const { return node_; }

  bool same_node(const Expr& other) const { return node_ == other.node_; }

  Expr& operator+=(const Expr& o) { return *this = make(Op::add, *this, o); }
  Expr& operator-=(const Expr& o) { return *this = make(Op::sub, *this, o); }
  Expr& operator*=(const Expr& o) { return *this = make(Op::mul, *this, o); }
  Expr& operator/=(const Expr& o) { return *this = make(Op::div, *this, o); }

  // Internal: adopt a node whose reference the caller already owns / take a new reference.
  static Expr adopt(Node* n);
  static Expr from_node(const Node* n);

 private:
  Node* node_;
};

// Vectors of symbols named name_0, name_1, ...
std::vector<Expr> variables(const std::string& name, int n);
std::vector<Expr> parameters(const std::string& name, int n);

inline Expr operator+(const Expr& a, const Expr& b) { return Expr::make(Op::add, a, b); }
inline Expr operator-(const Expr& a, const Expr& b) { return Expr::make(Op::sub, a, b); }
inline Expr operator*(const Expr& a, const Expr& b) { return Expr::make(Op::mul, a, b); }
inline Expr operator/(const Expr& a, const Expr& b) { return Expr::make(Op::div, a, b); }
inline Expr operator-(const Expr& a) { return Expr::make(Op::neg, a); }
inline Expr operator+(const Expr& a) { return a; }
inline Expr pow(const Expr& a, const Expr& b) { return Expr::make(Op::pow, a, b); }
inline Expr square(const Expr& a) { return Expr::make(Op::square, a); }
inline Expr sqrt(const Expr& a) { return Expr::make(Op::sqrt, a); }
inline Expr exp(const Expr& a) { return Expr::make(Op::exp, a); }
inline Expr log(const Expr& a) { return Expr::make(Op::log, a); }
inline Expr log2(const Expr& a) { return Expr::make(Op::log2, a); }
inline Expr sin(const Expr& a) { return Expr::make(Op::sin, a); }
inline Expr cos(const Expr& a) { return Expr::make(Op::cos, a); }
inline Expr tanh(const Expr& a) { return Expr::make(Op::tanh, a); }
inline Expr abs(const Expr& a) { return Expr::make(Op::abs, a); }
inline Expr sign(const Expr& a) { return Expr::make(Op::sign, a); }
// Eigen's reductions call these; an Expr has no real/imaginary split.
inline Expr abs2(const Expr& a) { return square(a); }
inline const Expr& conj(const Expr& a) { return a; }
inline const Expr& real(const Expr& a) { return a; }
inline Expr imag(const Expr&) { return Expr(0.0); }

template <>
struct ScalarOps<Expr> {
  static Expr pow(const Expr& a, const Expr& b) { return isac::expr::pow(a, b); }
  static Expr sign(const Expr& a) { return isac::expr::sign(a); }
};

// Sum of many terms as a balanced tree: depth log2(n) instead of n.
Expr sum(const std::vector<Expr>& terms);

// Readable infix, with the fewest parentheses precedence allows. Iterative.
std::string to_string(const Expr& e);
std::ostream& operator<<(std::ostream& os, const Expr& e);

// Number of distinct nodes reachable from the roots (constants and symbols included).
std::size_t count_nodes(const std::vector<Expr>& roots);
inline std::size_t count_nodes(const Expr& e) { return count_nodes(std::vector<Expr>{e}); }
// Number of live nodes in the global table (hash-consed operations and constants).
std::size_t live_node_count();

// The distinct nodes reachable from the roots, children before parents (a topological order).
// Iterative: safe on deep graphs.
std::vector<const Node*> topological_order(const std::vector<Expr>& roots);

}  // namespace isac::expr

// Defined in "isac/expr/eigen.hpp".
namespace Eigen {
template <typename T>
struct NumTraits;
template <>
struct NumTraits<isac::expr::Expr>;
}  // namespace Eigen
