// Symbolic derivatives: linear cost of gradients, exact sparsity of Jacobians and Hessians,
// and values checked against finite differences and hand-derived formulas.
#include "isac/expr/derivatives.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "isac/expr/checker.hpp"
#include "isac/expr/function.hpp"

namespace isac::expr {
namespace {

using Pattern = std::vector<std::pair<int, int>>;

Pattern pattern_of(const SparseExpr& m) {
  Pattern p;
  for (std::size_t k = 0; k < m.nnz(); ++k) p.emplace_back(m.rows[k], m.cols[k]);
  return p;
}

std::size_t gradient_size(int n) {
  const std::vector<Expr> x = variables("x", n + 1);
  std::vector<Expr> terms;
  for (int i = 0; i < n; ++i) terms.push_back(sin(x[i]) * exp(x[i + 1]) + square(x[i] - 1.0));
  return count_nodes(gradient(sum(terms), x));
}

TEST(Gradient, NodeCountGrowsLinearlyWithTheNumberOfTerms) {
  const std::size_t small = gradient_size(1000), large = gradient_size(2000);
  EXPECT_GT(small, 1000u);
  EXPECT_LT(static_cast<double>(large) / static_cast<double>(small), 2.2);
}

TEST(Gradient, ZeroWhereTheFunctionDoesNotDepend) {
  const std::vector<Expr> x = variables("x", 3);
  const std::vector<Expr> g = gradient(x[0] * x[2], x);
  EXPECT_TRUE(g[0].same_node(x[2]));
  EXPECT_TRUE(g[1].is_constant(0.0));
  EXPECT_TRUE(g[2].same_node(x[0]));
  EXPECT_EQ(dependencies(sin(x[2]) + x[0], x), (std::vector<int>{0, 2}));
}

TEST(Gradient, WithRespectToANonSymbolThrowsNamingIt) {
  const Expr a = Expr::variable("a");
  try {
    gradient(square(a), {a + 1.0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a + 1"), std::string::npos) << e.what();
  }
}

TEST(Hessian, SeparableFunctionHasADiagonalPattern) {
  const int n = 50;
  const std::vector<Expr> x = variables("x", n);
  std::vector<Expr> terms;
  for (int i = 0; i < n; ++i) terms.push_back(exp(x[i]) + pow(x[i], 4.0) + sin(x[i]) * x[i]);
  const SparseExpr h = hessian(sum(terms), x);
  Pattern diagonal;
  for (int i = 0; i < n; ++i) diagonal.emplace_back(i, i);
  EXPECT_EQ(pattern_of(h), diagonal);
}

TEST(Hessian, ChainHasATridiagonalLowerPattern) {
  // sum_i (x_{i+1} - x_i^2)^2: only (i, i) and (i + 1, i) in the lower triangle.
  const int n = 40;
  const std::vector<Expr> x = variables("x", n);
  std::vector<Expr> terms;
  for (int i = 0; i + 1 < n; ++i) terms.push_back(square(x[i + 1] - square(x[i])));
  const SparseExpr h = hessian(sum(terms), x);
  Pattern banded;  // sorted by row, then column
  for (int i = 0; i < n; ++i) {
    if (i > 0) banded.emplace_back(i, i - 1);
    banded.emplace_back(i, i);
  }
  EXPECT_EQ(pattern_of(h), banded);
  EXPECT_EQ(h.n_rows, n);
  EXPECT_EQ(h.n_cols, n);
}

TEST(Jacobian, PatternIsExactlyTheStructuralDependencies) {
  const int n = 8;
  const std::vector<Expr> x = variables("x", n);
  std::vector<Expr> g;
  Pattern expected;
  for (int i = 0; i + 2 < n; ++i) {
    g.push_back(x[i] * x[i + 2] + sin(x[i + 1]));  // depends on i, i+1, i+2
    for (int j = i; j <= i + 2; ++j) expected.emplace_back(static_cast<int>(g.size()) - 1, j);
  }
  g.push_back(x[3] - x[3] + x[5]);  // x3 cancels structurally (x - x = 0)
  expected.emplace_back(static_cast<int>(g.size()) - 1, 5);
  g.push_back(Expr(2.0));  // a constant row: no entries
  const SparseExpr jac = jacobian(g, x);
  EXPECT_EQ(pattern_of(jac), expected);
  EXPECT_EQ(jac.n_rows, static_cast<int>(g.size()));
  EXPECT_EQ(jac.n_cols, n);
  // And the values are right, including the structural zeros.
  const Function gf("g", {{"x", x}}, {FunctionOutput::dense("g", g)});
  const Function jf("jac", {{"x", x}}, {FunctionOutput::sparse_matrix("jac", jac)});
  const std::vector<std::vector<double>> point{{0.3, -1.0, 2.0, 0.5, 1.5, -0.7, 0.9, 1.1}};
  EXPECT_TRUE(check_jacobian(gf, jf, 0, point).passed);
  EXPECT_TRUE(check_jacobian(gf, jf, 0, point, {Reference::finite_differences}).passed);
}

TEST(Hessian, SymmetricAndEqualToFiniteDifferencesOfTheGradient) {
  const int n = 6;
  const std::vector<Expr> x = variables("x", n);
  std::vector<Expr> terms;
  for (int i = 0; i + 1 < n; ++i) {
    terms.push_back(exp(0.3 * x[i] * x[i + 1]) + log(square(x[i]) + 1.0) * cos(x[i + 1]));
  }
  terms.push_back(x[0] * x[n - 1] * x[2]);
  const Expr f = sum(terms);
  const Function grad("grad", {{"x", x}}, {FunctionOutput::dense("g", gradient(f, x))});
  const Function hess("hess", {{"x", x}}, {FunctionOutput::sparse_matrix("h", hessian(f, x))});
  const std::vector<std::vector<double>> point{{0.4, -0.8, 1.3, 0.2, -1.1, 0.7}};
  // Finite differences of the gradient give the full matrix; both (i, j) and (j, i) are
  // compared with the mirrored lower triangle.
  const CheckReport fd = check_hessian(grad, hess, 0, point, {Reference::finite_differences});
  EXPECT_TRUE(fd.passed) << fd.max_rel_error;
  EXPECT_EQ(fd.entries_checked, n * n);
  EXPECT_LT(fd.max_rel_error, 1e-7);
  const CheckReport ad = check_hessian(grad, hess, 0, point);
  EXPECT_TRUE(ad.passed) << ad.max_rel_error;
  EXPECT_LT(ad.max_rel_error, 1e-12);
}

TEST(HessianLagrangian, MultipliersWeighTheConstraintHessians) {
  // f = x0^2 x1, g0 = x0 x1, g1 = sin(x1):
  // H = sigma [2 x1, 2 x0; 2 x0, 0] + l0 [0, 1; 1, 0] + l1 [0, 0; 0, -sin x1].
  const std::vector<Expr> x = variables("x", 2);
  const Expr sigma = Expr::parameter("sigma");
  const std::vector<Expr> lambda = parameters("lambda", 2);
  const SparseExpr h =
      hessian_lagrangian(square(x[0]) * x[1], {x[0] * x[1], sin(x[1])}, x, sigma, lambda);
  EXPECT_EQ(pattern_of(h), (Pattern{{0, 0}, {1, 0}, {1, 1}}));
  const Function hf("hess_lag", {{"x", x}, {"sigma", {sigma}}, {"lambda", lambda}},
                    {FunctionOutput::sparse_matrix("h", h)});
  const double x0 = 0.7, x1 = -1.3, s = 0.5, l0 = 2.0, l1 = -3.0;
  const std::vector<double> v = hf({{x0, x1}, {s}, {l0, l1}})[0];
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NEAR(v[0], s * 2.0 * x1, 1e-15);
  EXPECT_NEAR(v[1], s * 2.0 * x0 + l0, 1e-15);
  EXPECT_NEAR(v[2], -l1 * std::sin(x1), 1e-15);
  // Zero multipliers change values, never the pattern.
  const std::vector<double> z = hf({{x0, x1}, {0.0}, {0.0, 0.0}})[0];
  EXPECT_EQ(z, (std::vector<double>{0.0, 0.0, 0.0}));
}

TEST(HessianLagrangian, MismatchedMultipliersThrow) {
  const std::vector<Expr> x = variables("x", 2);
  EXPECT_THROW(hessian_lagrangian(x[0], {x[1], x[0]}, x, Expr(1.0), {Expr::parameter("l")}),
               std::invalid_argument);
}

}  // namespace
}  // namespace isac::expr
