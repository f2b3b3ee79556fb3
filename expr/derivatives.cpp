#include "expr/derivatives.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace isac::expr {
namespace {

using SymbolIndex = std::unordered_map<const Node*, int>;

SymbolIndex index_symbols(const std::vector<Expr>& x) {
  SymbolIndex index;
  index.reserve(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    if (!x[j].is_symbol()) {
      throw std::invalid_argument("derivative with respect to entry " + std::to_string(j) +
                                  ", which is not a symbol but " + to_string(x[j]));
    }
    index.emplace(x[j].node(), static_cast<int>(j));
  }
  return index;
}

// One reverse sweep over f's graph; calls emit(j, df/dx_j) for every x_j that f depends on.
template <class Emit>
void reverse_sweep(const Expr& f, const SymbolIndex& x, Emit&& emit) {
  const std::vector<const Node*> order = topological_order({f});
  std::unordered_map<const Node*, int> pos;
  pos.reserve(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) pos.emplace(order[i], static_cast<int>(i));
  std::vector<Expr> adj(order.size());  // cheap: the shared constant 0
  std::vector<char> has(order.size(), 0);
  adj.back() = Expr(1.0);
  has.back() = 1;
  auto accumulate = [&](const Node* child, const Expr& contribution) {
    if (child->op == Op::constant || contribution.is_constant(0.0)) return;
    const int k = pos.at(child);
    if (has[k]) {
      adj[k] += contribution;
    } else {
      adj[k] = contribution;
      has[k] = 1;
    }
  };
  for (int i = static_cast<int>(order.size()) - 1; i >= 0; --i) {
    if (!has[i]) continue;
    const Node* n = order[i];
    const int arity = op_arity(n->op);
    if (arity == 0) {
      auto it = x.find(n);
      if (it != x.end()) emit(it->second, adj[i]);
      continue;
    }
    const Expr r = Expr::from_node(n);
    const Expr a = r.arg(0);
    const Expr b = arity == 2 ? r.arg(1) : Expr(0.0);
    Expr da, db;
    op_partials<Expr>(n->op, a, b, r, da, db, arity == 2 && !b.is_constant());
    accumulate(n->a, adj[i] * da);
    if (arity == 2) accumulate(n->b, adj[i] * db);
    adj[i] = Expr();  // this adjoint is final and used; drop it early to keep memory low
  }
}

}  // namespace

std::vector<Expr> gradient(const Expr& f, const std::vector<Expr>& x) {
  std::vector<Expr> g(x.size());
  reverse_sweep(f, index_symbols(x), [&](int j, const Expr& d) { g[j] = d; });
  return g;
}

std::vector<int> dependencies(const Expr& f, const std::vector<Expr>& x) {
  const SymbolIndex index = index_symbols(x);
  std::vector<int> deps;
  for (const Node* n : topological_order({f})) {
    auto it = index.find(n);
    if (it != index.end()) deps.push_back(it->second);
  }
  std::sort(deps.begin(), deps.end());
  return deps;
}

namespace {

// Appends row i of the derivative of f (columns <= max_col) to m, sorted by column.
void append_row(SparseExpr& m, int i, const Expr& f, const SymbolIndex& x, int max_col) {
  std::vector<std::pair<int, Expr>> row;
  reverse_sweep(f, x, [&](int j, const Expr& d) {
    if (j <= max_col && !d.is_constant(0.0)) row.emplace_back(j, d);
  });
  std::sort(row.begin(), row.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
  for (auto& [j, d] : row) {
    m.rows.push_back(i);
    m.cols.push_back(j);
    m.values.push_back(std::move(d));
  }
}

}  // namespace

SparseExpr jacobian(const std::vector<Expr>& g, const std::vector<Expr>& x) {
  const SymbolIndex index = index_symbols(x);
  SparseExpr m;
  m.n_rows = static_cast<int>(g.size());
  m.n_cols = static_cast<int>(x.size());
  for (int i = 0; i < m.n_rows; ++i) append_row(m, i, g[i], index, m.n_cols - 1);
  return m;
}

SparseExpr hessian_lagrangian(const Expr& f, const std::vector<Expr>& g, const std::vector<Expr>& x,
                              const Expr& sigma, const std::vector<Expr>& lambda) {
  if (lambda.size() != g.size()) {
    throw std::invalid_argument("hessian_lagrangian: " + std::to_string(g.size()) +
                                " constraints but " + std::to_string(lambda.size()) +
                                " multipliers");
  }
  std::vector<Expr> terms{sigma * f};
  for (std::size_t i = 0; i < g.size(); ++i) terms.push_back(lambda[i] * g[i]);
  const Expr lagrangian = sum(terms);
  const SymbolIndex index = index_symbols(x);
  const std::vector<Expr> grad = gradient(lagrangian, x);
  SparseExpr h;
  h.n_rows = h.n_cols = static_cast<int>(x.size());
  for (int i = 0; i < h.n_rows; ++i) {
    if (!grad[i].is_constant()) append_row(h, i, grad[i], index, i);
  }
  return h;
}

SparseExpr hessian(const Expr& f, const std::vector<Expr>& x) {
  return hessian_lagrangian(f, {}, x, Expr(1.0), {});
}

}  // namespace isac::expr
