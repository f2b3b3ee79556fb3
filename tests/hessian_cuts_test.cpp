// hessian_lagrangian (one shared graph, lower-triangle pruning, preaccumulation at narrow
// shared nodes) against the plain method it replaced: each gradient entry differentiated on
// its own by a reverse sweep (`jacobian` of the gradient, lower triangle). Same pattern, values
// equal to 1e-12 relative, on structured problems of many variables where the cuts matter:
// a function of a few sums of local terms (the CRB's shape), a chain of segment terms (the
// energy's shape), both at once with multipliers, and random mixtures of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "isac/expr/derivatives.hpp"
#include "isac/expr/function.hpp"

namespace isac::expr {
namespace {

// The reference: row i of the Jacobian of grad_i, columns <= i.
SparseExpr plain_hessian(const Expr& lagrangian, const std::vector<Expr>& x) {
  const std::vector<Expr> grad = gradient(lagrangian, x);
  const SparseExpr jac = jacobian(grad, x);
  SparseExpr h;
  h.n_rows = h.n_cols = jac.n_rows;
  for (std::size_t e = 0; e < jac.nnz(); ++e) {
    if (jac.cols[e] <= jac.rows[e]) {
      h.rows.push_back(jac.rows[e]);
      h.cols.push_back(jac.cols[e]);
      h.values.push_back(jac.values[e]);
    }
  }
  return h;
}

// A random smooth local function of (u, v) and a parameter p, kept inside its domain.
Expr local(std::mt19937& rng, const Expr& u, const Expr& v, const Expr& p) {
  std::uniform_int_distribution<int> pick(0, 5);
  const Expr d2 = square(u - p) + square(v) + 1.0;
  switch (pick(rng)) {
    case 0:
      return u * v / d2;
    case 1:
      return exp(-d2) + log(d2) * u;
    case 2:
      return sqrt(d2) * sin(u) + cos(v * p);
    case 3:
      return pow(d2, -1.5) * square(u);
    case 4:
      return tanh(u - v) / d2 + log2(d2 + 0.5);
    default:
      return square(u) * v + u * p;
  }
}

struct Problem {
  std::vector<Expr> x;
  Expr p = Expr::parameter("p");
  std::vector<Expr> lambda;
  Expr lagrangian;
  std::vector<double> point, p_values;
};

// n points (u_k, v_k); `sums` sums of local terms through a nonlinear phi; a chain of
// segment terms P(s_k), s_k = (u_k - u_{k-1})^2 + (v_k - v_{k-1})^2, weighted by multipliers.
Problem make_problem(unsigned seed, int n, int sums, bool chain) {
  std::mt19937 rng(seed);
  Problem pb;
  const std::vector<Expr> u = variables("u", n), v = variables("v", n);
  for (int k = 0; k < n; ++k) pb.x.push_back(u[k]), pb.x.push_back(v[k]);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  for (std::size_t j = 0; j < pb.x.size(); ++j) pb.point.push_back(coordinate(rng));
  pb.p_values.push_back(0.3);
  std::vector<Expr> terms;
  if (sums > 0) {
    std::vector<Expr> t(sums, Expr(1.0));
    for (int k = 0; k < n; ++k) {
      for (int r = 0; r < sums; ++r) t[r] += square(local(rng, u[k], v[k], pb.p));
    }
    Expr phi = t[0];
    for (int r = 1; r < sums; ++r) phi = phi / t[r] + t[r] * t[0];
    terms.push_back(log(phi));
  }
  if (chain) {
    pb.lambda = parameters("lambda", n - 1);
    for (int k = 1; k < n; ++k) {
      const Expr s = square(u[k] - u[k - 1]) + square(v[k] - v[k - 1]);
      terms.push_back(pb.lambda[k - 1] * (sqrt(sqrt(1.0 + square(s)) + s) + pow(s + 0.1, 1.5)));
      pb.p_values.push_back(0.5 + 0.1 * (k % 3));
    }
  }
  pb.lagrangian = sum(terms);
  return pb;
}

void expect_same_hessian(const Problem& pb) {
  const SparseExpr h = hessian(pb.lagrangian, pb.x);
  const SparseExpr ref = plain_hessian(pb.lagrangian, pb.x);
  ASSERT_EQ(h.rows, ref.rows);
  ASSERT_EQ(h.cols, ref.cols);
  std::vector<Expr> params{pb.p};
  params.insert(params.end(), pb.lambda.begin(), pb.lambda.end());
  const std::vector<FunctionInput> inputs{{"x", pb.x}, {"p", params}};
  const Function fh("h", inputs, {FunctionOutput::sparse_matrix("h", h)});
  const Function fr("r", inputs, {FunctionOutput::sparse_matrix("r", ref)});
  const std::vector<double> a = fh({pb.point, pb.p_values})[0];
  const std::vector<double> b = fr({pb.point, pb.p_values})[0];
  double scale = 0.0;
  for (double e : b) scale = std::max(scale, std::abs(e));
  for (std::size_t e = 0; e < a.size(); ++e) {
    EXPECT_NEAR(a[e], b[e], 1e-12 * scale) << "entry (" << h.rows[e] << ", " << h.cols[e] << ")";
  }
  // The point of the method: never more instructions than the plain one on these shapes.
  EXPECT_LE(fh.instructions().size(), fr.instructions().size());
}

TEST(HessianCuts, FunctionOfFewSumsMatchesPlainReverse) {
  for (unsigned seed = 1; seed <= 10; ++seed) expect_same_hessian(make_problem(seed, 12, 3, false));
}

TEST(HessianCuts, ChainOfSegmentTermsMatchesPlainReverse) {
  for (unsigned seed = 1; seed <= 5; ++seed) expect_same_hessian(make_problem(seed, 20, 0, true));
}

TEST(HessianCuts, SumsAndChainTogetherMatchPlainReverse) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    expect_same_hessian(make_problem(seed, 6 + static_cast<int>(seed), 1 + seed % 4, true));
  }
}

TEST(HessianCuts, DenseBlockOfASumCostsFewerInstructions) {
  // phi(T_a, T_b, T_c) of 3 sums over 30 points: the 60 x 60 block is dense; with cuts at the
  // local terms each entry costs a few products, not a sweep through a point's graph.
  const Problem pb = make_problem(7, 30, 3, false);
  const SparseExpr h = hessian(pb.lagrangian, pb.x);
  const SparseExpr ref = plain_hessian(pb.lagrangian, pb.x);
  const std::vector<FunctionInput> inputs{{"x", pb.x}, {"p", {pb.p}}};
  const Function fh("h", inputs, {FunctionOutput::sparse_matrix("h", h)});
  const Function fr("r", inputs, {FunctionOutput::sparse_matrix("r", ref)});
  EXPECT_EQ(h.nnz(), 60u * 61u / 2u);
  EXPECT_LT(4 * fh.instructions().size(), 3 * fr.instructions().size());
}

}  // namespace
}  // namespace isac::expr
