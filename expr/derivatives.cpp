#include "isac/expr/derivatives.hpp"

#include <algorithm>
#include <queue>
#include <stdexcept>
#include <string>

#include "isac/expr/graph.hpp"

namespace isac::expr {
namespace {

using detail::Dag;
using detail::NodeMap;

NodeMap index_symbols(const std::vector<Expr>& x) {
  NodeMap index(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    if (!x[j].is_symbol()) {
      throw std::invalid_argument("derivative with respect to entry " + std::to_string(j) +
                                  ", which is not a symbol but " + to_string(x[j]));
    }
    index.insert(x[j].node(), static_cast<int>(j));
  }
  return index;
}

// The contributions of an adjoint `adj` at node k of the dag to its arguments: calls
// push(position, contribution) for each argument that is not a constant, with a contribution
// that is not the constant 0.
template <class Push>
void push_partials(const Dag& g, int k, const Expr& adj, Push&& push) {
  const Node* n = g.order[k];
  const int arity = op_arity(n->op);
  const Expr r = Expr::from_node(n);
  const Expr a = r.arg(0);
  const Expr b = arity == 2 ? r.arg(1) : Expr();
  Expr da, db;
  op_partials<Expr>(n->op, a, b, r, da, db, arity == 2 && !b.is_constant());
  if (n->a->op != Op::constant) {
    Expr c = adj * da;
    if (!c.is_constant(0.0)) push(g.a[k], std::move(c));
  }
  if (arity == 2 && n->b->op != Op::constant) {
    Expr c = adj * db;
    if (!c.is_constant(0.0)) push(g.b[k], std::move(c));
  }
}

// One reverse sweep over the whole dag from root position `root` (the last of the order).
// Calls emit(j, df/dx_j) for every x_j that f depends on.
template <class Emit>
void reverse_sweep(const Expr& f, const NodeMap& x, Emit&& emit) {
  const Dag g = detail::make_dag({f.node()});
  std::vector<Expr> adj(g.order.size());  // cheap: the shared constant 0
  std::vector<char> has(g.order.size(), 0);
  adj.back() = Expr(1.0);
  has.back() = 1;
  auto push = [&](int c, Expr&& contribution) {
    if (has[c]) {
      adj[c] += contribution;
    } else {
      adj[c] = std::move(contribution);
      has[c] = 1;
    }
  };
  for (int k = g.size() - 1; k >= 0; --k) {
    if (!has[k]) continue;
    const Node* n = g.order[k];
    if (op_arity(n->op) == 0) {
      const int j = x.find(n);
      if (j >= 0) emit(j, adj[k]);
      continue;
    }
    push_partials(g, k, adj[k], push);
    adj[k] = Expr();  // this adjoint is final and used; drop it early to keep memory low
  }
}

}  // namespace

std::vector<Expr> gradient(const Expr& f, const std::vector<Expr>& x) {
  std::vector<Expr> g(x.size());
  reverse_sweep(f, index_symbols(x), [&](int j, const Expr& d) { g[j] = d; });
  return g;
}

std::vector<int> dependencies(const Expr& f, const std::vector<Expr>& x) {
  const NodeMap index = index_symbols(x);
  std::vector<int> deps;
  for (const Node* n : topological_order({f})) {
    const int j = index.find(n);
    if (j >= 0) deps.push_back(j);
  }
  std::sort(deps.begin(), deps.end());
  return deps;
}

namespace {

// Appends row i of the derivative of f (columns <= max_col) to m, sorted by column.
void append_row(SparseExpr& m, int i, const Expr& f, const NodeMap& x, int max_col) {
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
  const NodeMap index = index_symbols(x);
  SparseExpr m;
  m.n_rows = static_cast<int>(g.size());
  m.n_cols = static_cast<int>(x.size());
  for (int i = 0; i < m.n_rows; ++i) append_row(m, i, g[i], index, m.n_cols - 1);
  return m;
}

namespace {

// The Hessian rows: reverse sweeps of the gradient entries over one shared dag (sorted once,
// nodes addressed by position: no per-row topological sort or hash map), with two savings
// over differentiating each entry on its own (which is exact too; `jacobian` of the gradient
// still does that, and tests/hessian_cuts_test.cpp compares the two):
//
//  1. Pruning. Only the lower triangle is wanted, so in row i an adjoint is never pushed to a
//     node whose variables all have indices above i, nor to a node that depends on no
//     variable. (This saves set-up work; hash-consing already kept such entries out of the
//     compiled function.)
//  2. Preaccumulation at narrow shared nodes ("cuts"). Take a node u that depends on few
//     variables (at most kCutWidth) and that several sweeps reach. Its gradient, the
//     du/dx_j, is built once; a sweep that reaches u with adjoint w adds w * du/dx_j to its
//     row for each of those x_j (j <= i) instead of going on through u's graph. This is the
//     chain rule at a vertex cut, so the result is exact; what it saves is re-deriving u's
//     graph once per row, with that row's adjoint. A cut is made only where u's graph has
//     more operations than the 2 |deps(u)| a row pays for the cut. Cuts are decided
//     top-down (from the roots): the arguments of a cut are reached by the cut's own sweep,
//     not by the rows above it, so the graph below a cut is shared in turn only where other
//     sweeps reach it too. The gradients of the cuts are built bottom-up, each by a sweep
//     that uses the cuts below it.
//
// The shapes this is for (the stage NLP, problems/model/multi_uav_stage_nlp.hpp): the CRB = phi(Ta,
// Tb, Tc), Ta = sum_k ta(x_k, y_k), has a dense block over the hovering coordinates. Every row of
// the block reaches every point's ta, tb, tc (narrow: 2 variables, a dozen operations): each
// becomes a cut, and entry (i, j) costs 3 products and 3 sums with the shared dta/dx_j, where a
// plain sweep went through point j's whole graph per row (the Hessian at N = 400: 296k -> 161k
// instructions). The energy's segment terms P(s_k) of s_k = |s(k) - s(k - 1)|^2 / Tf^2: the four
// rows of a segment share the cut P'(s_k), whose gradient P''(s_k) ds_k/dx is built once.
class HessianRows {
 public:
  static constexpr int kCutWidth = 8;

  HessianRows(const std::vector<Expr>& grad, const NodeMap& x) : x_(x) {
    std::vector<const Node*> roots;
    for (const Expr& e : grad) {
      if (!e.is_constant()) roots.push_back(e.node());
    }
    g_ = detail::make_dag(roots);
    const int n = g_.size();
    var_.assign(n, -1);
    min_var_.assign(n, kNone);
    width_.assign(n, 0);
    deps_.assign(static_cast<std::size_t>(n) * kCutWidth, 0);
    for (int k = 0; k < n; ++k) {
      const Node* node = g_.order[k];
      if (op_arity(node->op) == 0) {
        const int j = node->op == Op::constant ? -1 : x_.find(node);
        var_[k] = j;
        if (j >= 0) {
          min_var_[k] = j;
          width_[k] = 1;
          deps_[static_cast<std::size_t>(k) * kCutWidth] = j;
        }
        continue;
      }
      merge_deps(k, g_.a[k]);
      if (g_.b[k] >= 0) merge_deps(k, g_.b[k]);
    }
    // Which rows reach each node: kUnreached, one row (its index) or kShared (several).
    std::vector<int> reach(n, kUnreached);
    auto meet = [](int& to, int from) {
      if (from == kUnreached || to == kShared) return;
      to = to == kUnreached || to == from ? from : kShared;
    };
    for (std::size_t i = 0; i < grad.size(); ++i) {
      if (!grad[i].is_constant())
        meet(reach[g_.position.find(grad[i].node())], static_cast<int>(i));
    }
    // Cuts: narrow nodes that several sweeps reach, with a graph of more operations than
    // twice their width (what a cut costs a row: a product and a sum per variable). Decided
    // top-down: the arguments of a cut are reached by the cut's own sweep (one more sweep,
    // named n_rows + k), not by the rows that reach the cut.
    cut_.assign(n, 0);
    std::vector<int> stamp(n, -1), stack;
    const int n_rows = static_cast<int>(grad.size());
    for (int k = n - 1; k >= 0; --k) {
      int from = reach[k];
      if (reach[k] == kShared && op_arity(g_.order[k]->op) > 0 && width_[k] >= 1 &&
          width_[k] <= kCutWidth) {
        // Count the operations below k, up to the threshold.
        const int threshold = 2 * width_[k];
        int ops = 0;
        stack.assign(1, k);
        stamp[k] = k;
        while (!stack.empty() && ops <= threshold) {
          const int u = stack.back();
          stack.pop_back();
          if (op_arity(g_.order[u]->op) == 0) continue;
          ++ops;
          for (int c : {g_.a[u], g_.b[u]}) {
            if (c >= 0 && stamp[c] != k) stamp[c] = k, stack.push_back(c);
          }
        }
        if (ops > threshold) {
          cut_[k] = 1;
          from = n_rows + k;
        }
      }
      if (g_.a[k] >= 0) meet(reach[g_.a[k]], from);
      if (g_.b[k] >= 0) meet(reach[g_.b[k]], from);
    }
    adj_.resize(n);
    has_.assign(n, 0);
    row_.resize(x.size());
    row_has_.assign(x.size(), 0);
    // The cuts' gradients, bottom-up: each sweep uses the cuts below it.
    cut_grad_.resize(n);
    for (int k = 0; k < n; ++k) {
      if (cut_[k]) cut_grad_[k] = sweep(k, kNone);
    }
  }

  // Row i (the lower triangle: columns <= i) of the Jacobian of the gradient entry `gi`.
  void row(int i, const Expr& gi, SparseExpr& h) {
    for (auto& [j, d] : sweep(g_.position.find(gi.node()), i)) {
      h.rows.push_back(i);
      h.cols.push_back(j);
      h.values.push_back(std::move(d));
    }
  }

 private:
  static constexpr int kNone = 1 << 30;
  static constexpr int kUnreached = -1;
  static constexpr int kShared = -2;

  // The derivatives of node `root` with respect to the x_j, j <= max_col, sorted by j (zeros
  // left out), by a reverse sweep that stops at cuts other than the root.
  std::vector<std::pair<int, Expr>> sweep(int root, int max_col) {
    std::priority_queue<int> pending;
    auto push = [&](int c, Expr&& contribution) {
      // Nothing to find below c: only columns above max_col, or no variable at all.
      if (min_var_[c] > max_col || min_var_[c] == kNone) return;
      if (has_[c]) {
        adj_[c] += contribution;
      } else {
        adj_[c] = std::move(contribution);
        has_[c] = 1;
        pending.push(c);
      }
    };
    push(root, Expr(1.0));
    while (!pending.empty()) {
      const int k = pending.top();
      pending.pop();
      has_[k] = 0;
      const Expr w = std::move(adj_[k]);
      adj_[k] = Expr();
      if (var_[k] >= 0) {
        add_to_row(var_[k], w);
      } else if (cut_[k] && k != root) {
        for (const auto& [j, d] : cut_grad_[k]) {
          if (j <= max_col) add_to_row(j, w * d);
        }
      } else {
        push_partials(g_, k, w, push);
      }
    }
    std::sort(touched_.begin(), touched_.end());
    std::vector<std::pair<int, Expr>> out;
    out.reserve(touched_.size());
    for (int j : touched_) {
      if (!row_[j].is_constant(0.0)) out.emplace_back(j, std::move(row_[j]));
      row_[j] = Expr();
      row_has_[j] = 0;
    }
    touched_.clear();
    return out;
  }

  // Node k depends on the variables of argument c too (sets kept up to kCutWidth entries;
  // beyond that only "wide", width kCutWidth + 1, and the smallest index are kept).
  void merge_deps(int k, int c) {
    min_var_[k] = std::min(min_var_[k], min_var_[c]);
    if (width_[k] > kCutWidth) return;
    if (width_[c] > kCutWidth) {
      width_[k] = kCutWidth + 1;
      return;
    }
    int* dk = &deps_[static_cast<std::size_t>(k) * kCutWidth];
    const int* dc = &deps_[static_cast<std::size_t>(c) * kCutWidth];
    for (int e = 0; e < width_[c]; ++e) {
      if (std::find(dk, dk + width_[k], dc[e]) != dk + width_[k]) continue;
      if (width_[k] == kCutWidth) {
        width_[k] = kCutWidth + 1;
        return;
      }
      dk[width_[k]++] = dc[e];
    }
  }

  void add_to_row(int j, const Expr& d) {
    if (d.is_constant(0.0)) return;
    if (row_has_[j]) {
      row_[j] += d;
    } else {
      row_[j] = d;
      row_has_[j] = 1;
      touched_.push_back(j);
    }
  }

  const NodeMap& x_;
  Dag g_;
  std::vector<int> var_;      // the variable index of a symbol of x, else -1
  std::vector<int> min_var_;  // the smallest variable index a node depends on (kNone: none)
  std::vector<int> width_;    // how many variables a node depends on (capped)
  std::vector<int> deps_;     // which, while width <= kCutWidth
  std::vector<char> cut_;
  std::vector<std::vector<std::pair<int, Expr>>> cut_grad_;
  std::vector<Expr> adj_;
  std::vector<char> has_;
  std::vector<Expr> row_;
  std::vector<char> row_has_;
  std::vector<int> touched_;
};

}  // namespace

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
  const NodeMap index = index_symbols(x);
  const std::vector<Expr> grad = gradient(lagrangian, x);
  SparseExpr h;
  h.n_rows = h.n_cols = static_cast<int>(x.size());
  HessianRows rows(grad, index);
  for (int i = 0; i < h.n_rows; ++i) {
    if (!grad[i].is_constant()) rows.row(i, grad[i], h);
  }
  return h;
}

SparseExpr hessian(const Expr& f, const std::vector<Expr>& x) {
  return hessian_lagrangian(f, {}, x, Expr(1.0), {});
}

}  // namespace isac::expr
