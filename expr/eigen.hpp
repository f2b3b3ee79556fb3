// Eigen matrices and vectors of Exprs: Eigen's NumTraits for isac::expr::Expr.
//
// Include this header (not only <Eigen/Core>) where an `Eigen::Matrix<Expr, ...>` is used:
// expr.hpp declares the specialisation without Eigen, so that its many includers do not compile
// Eigen; a matrix of Exprs without this header does not compile.
#pragma once

#include <Eigen/Core>
#include <limits>

#include "isac/expr/expr.hpp"

namespace Eigen {
template <>
struct NumTraits<isac::expr::Expr> : GenericNumTraits<isac::expr::Expr> {
  using Real = isac::expr::Expr;
  using NonInteger = isac::expr::Expr;
  using Nested = isac::expr::Expr;
  using Literal = isac::expr::Expr;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 3,
    MulCost = 3
  };
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(1e-12); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
};
}  // namespace Eigen
