// Exact symbolic derivatives: gradients, sparse Jacobians and sparse Hessians of Lagrangians.
//
// All derivatives are Exprs built by reverse-mode accumulation over the graph (the partials
// come from the table in ops.hpp), so they are exact, share subexpressions with the function
// (hash-consing) and can be compiled into a Function like any other expression.
//  - The gradient of f has O(size of f) nodes: one reverse sweep.
//  - Sparsity is structural after simplification: an entry is present when the derivative is
//    not the constant 0. A separable function has a diagonal Hessian, a chain a banded one.
//  - Every traversal is iterative: safe on deep graphs.
#pragma once

#include <vector>

#include "isac/expr/expr.hpp"

namespace isac::expr {

// A sparse matrix of expressions in coordinate form: entry k is (rows[k], cols[k], values[k]),
// sorted by row, then column. Indices are 0-based.
struct SparseExpr {
  int n_rows = 0;
  int n_cols = 0;
  std::vector<int> rows;
  std::vector<int> cols;
  std::vector<Expr> values;
  std::size_t nnz() const { return values.size(); }
};

// d f / d x_j for every j (zero constants where f does not depend on x_j). The x_j must be
// symbols (variables or parameters).
std::vector<Expr> gradient(const Expr& f, const std::vector<Expr>& x);

// Indices j of the symbols x_j that f depends on structurally, ascending.
std::vector<int> dependencies(const Expr& f, const std::vector<Expr>& x);

// The sparse Jacobian d g_i / d x_j.
SparseExpr jacobian(const std::vector<Expr>& g, const std::vector<Expr>& x);

// The lower triangle (row >= col) of the Hessian of  sigma f + sum_i lambda_i g_i  with
// respect to x. sigma and lambda are given symbols (usually parameters of the Function).
SparseExpr hessian_lagrangian(const Expr& f, const std::vector<Expr>& g, const std::vector<Expr>& x,
                              const Expr& sigma, const std::vector<Expr>& lambda);

// The lower triangle of the Hessian of a single expression.
SparseExpr hessian(const Expr& f, const std::vector<Expr>& x);

}  // namespace isac::expr
