// The derivative checker: every operation of the table at several points (domain edges
// included) against finite differences and AutoDiff; proof that the checker fails on a wrong
// derivative and on a wrong sparsity pattern; check_nlp over a whole problem.
#include "isac/expr/checker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "isac/expr/derivatives.hpp"
#include "isac/expr/function.hpp"
#include "isac/problems/nlp/nlp.hpp"
#include "isac/problems/nlp/nlp_checker.hpp"

namespace isac::expr {
namespace {

constexpr Op kOperations[] = {Op::add,    Op::sub,  Op::mul, Op::div, Op::neg,  Op::pow,
                              Op::square, Op::sqrt, Op::exp, Op::log, Op::log2, Op::sin,
                              Op::cos,    Op::tanh, Op::abs, Op::sign};

// A point inside the domain of every operation of the table (b > 0 for div and pow).
struct TablePoint {
  double a, b;
};

// The table itself: op_partials<double> against AutoDiff of op_value<AutoDiff>, which
// instantiates every entry of op_value for the dual numbers.
TEST(OperationTable, PartialsMatchAutoDiffOfTheValue) {
  for (const TablePoint& p : {TablePoint{0.7, 1.3}, TablePoint{2.5, 0.2}, TablePoint{1e-6, 3.0},
                              TablePoint{40.0, 1e-3}, TablePoint{-1.5, 2.0}}) {
    for (Op op : kOperations) {
      const bool unary = op_arity(op) == 1;
      const bool positive_only = op == Op::sqrt || op == Op::log || op == Op::log2;
      if (p.a < 0 && (positive_only || op == Op::pow)) continue;
      const AutoDiff a(p.a, 2, 0), b(p.b, 2, 1);
      const AutoDiff r = op_value<AutoDiff>(op, a, b);
      double da = 0.0, db = 0.0;
      const double value = op_value<double>(op, p.a, p.b);
      op_partials<double>(op, p.a, p.b, value, da, db, !unary);
      const auto near = [](double x, double ref) {
        return std::abs(x - ref) <= 1e-13 * std::max(1.0, std::abs(ref));
      };
      EXPECT_EQ(r.value(), value) << op_name(op);
      EXPECT_TRUE(near(da, r.derivatives()[0]))
          << op_name(op) << " at " << p.a << ": " << da << " vs " << r.derivatives()[0];
      if (!unary) {
        EXPECT_TRUE(near(db, r.derivatives()[1]))
            << op_name(op) << " at " << p.b << ": " << db << " vs " << r.derivatives()[1];
      }
    }
  }
}

// One operation as a Function of (x, y), with its symbolic gradient.
struct Case {
  std::string name;
  std::function<Expr(const Expr&, const Expr&)> build;
  std::vector<std::vector<double>> points;  // (x, y)
  double fd_tolerance = 1e-6;
};

std::vector<Case> cases() {
  using E = const Expr&;
  return {
      {"x + y", [](E x, E y) { return x + y; }, {{0.3, -1.2}, {1e3, 2e-3}}},
      {"x - y", [](E x, E y) { return x - y; }, {{0.3, -1.2}, {-5.0, 7.0}}},
      {"x * y", [](E x, E y) { return x * y; }, {{0.3, -1.2}, {1e3, 2e-3}, {-5.0, 7.0}}},
      {"x / y", [](E x, E y) { return x / y; }, {{1.0, 3.0}, {-2.0, 0.05}, {4.0, -0.02}}},
      // Division by a small number: 1/y varies on the scale y while h ~ 6e-6; Richardson
      // extrapolation leaves (h / y)^4 / 4 ~ 3e-6 at y = 1e-4. AutoDiff stays exact.
      {"x / y, y small", [](E x, E y) { return x / y; }, {{1.0, 1e-3}, {-0.5, -1e-4}}, 1e-5},
      {"-x", [](E x, E) { return -x; }, {{0.3, 0.0}, {-4.0, 0.0}}},
      {"square(x)", [](E x, E) { return square(x); }, {{0.3, 0.0}, {-4.0, 0.0}, {1e4, 0.0}}},
      {"sqrt(x)",
       [](E x, E) { return sqrt(x); },
       {{1e-6, 0.0}, {1e-3, 0.0}, {2.0, 0.0}, {1e6, 0.0}}},
      {"exp(x)",
       [](E x, E) { return exp(x); },
       {{-30.0, 0.0}, {0.0, 0.0}, {0.5, 0.0}, {20.0, 0.0}}},
      {"log(x)", [](E x, E) { return log(x); }, {{1e-6, 0.0}, {0.1, 0.0}, {1.0, 0.0}, {1e5, 0.0}}},
      {"log2(x)", [](E x, E) { return log2(x); }, {{1e-6, 0.0}, {0.1, 0.0}, {8.0, 0.0}}},
      {"sin(x)", [](E x, E) { return sin(x); }, {{-3.0, 0.0}, {0.1, 0.0}, {100.0, 0.0}}},
      {"cos(x)", [](E x, E) { return cos(x); }, {{-3.0, 0.0}, {0.1, 0.0}, {100.0, 0.0}}},
      {"tanh(x)",
       [](E x, E) { return tanh(x); },
       {{-20.0, 0.0}, {-0.5, 0.0}, {0.3, 0.0}, {20.0, 0.0}, {400.0, 0.0}}},
      {"abs(x)", [](E x, E) { return abs(x); }, {{-3.0, 0.0}, {-0.5, 0.0}, {0.5, 0.0}, {3.0, 0.0}}},
      {"sign(x) * y", [](E x, E y) { return sign(x) * y; }, {{-3.0, 2.0}, {0.5, -1.0}}},
      {"x^y",
       [](E x, E y) { return pow(x, y); },
       {{1e-3, 2.5}, {0.5, -1.5}, {2.0, 0.3}, {10.0, 3.0}}},
      {"x^3", [](E x, E) { return pow(x, 3.0); }, {{-2.0, 0.0}, {0.1, 0.0}, {5.0, 0.0}}},
      {"x^-1.5", [](E x, E) { return pow(x, -1.5); }, {{1e-2, 0.0}, {3.0, 0.0}}},
      {"x^0.3", [](E x, E) { return pow(x, 0.3); }, {{1e-6, 0.0}, {2.0, 0.0}}},
      {"2^x", [](E x, E) { return pow(Expr(2.0), x); }, {{-3.0, 0.0}, {10.0, 0.0}}},
  };
}

TEST(CheckGradient, EveryOperationAgainstFiniteDifferencesAndAutoDiff) {
  for (const Case& c : cases()) {
    const Expr x = Expr::variable("x"), y = Expr::variable("y");
    const Expr e = c.build(x, y);
    const Function f(c.name, {{"xy", {x, y}}}, {FunctionOutput::scalar("f", e)});
    const Function grad("grad " + c.name, {{"xy", {x, y}}},
                        {FunctionOutput::dense("g", gradient(e, {x, y}))});
    for (const std::vector<double>& p : c.points) {
      const CheckReport fd =
          check_gradient(f, grad, 0, {p}, {Reference::finite_differences, c.fd_tolerance});
      EXPECT_TRUE(fd.passed) << c.name << " at (" << p[0] << ", " << p[1] << "): FD error "
                             << fd.max_rel_error;
      const CheckReport ad = check_gradient(f, grad, 0, {p}, {Reference::autodiff, 1e-12});
      EXPECT_TRUE(ad.passed) << c.name << " at (" << p[0] << ", " << p[1] << "): AutoDiff error "
                             << ad.max_rel_error;
      EXPECT_EQ(ad.entries_checked, 2);
    }
  }
}

// sin(x0) x1 + x1^2, whose gradient is (cos(x0) x1, sin(x0) + 2 x1).
struct Quadratic {
  std::vector<Expr> x = variables("x", 2);
  Expr f = sin(x[0]) * x[1] + square(x[1]);
  Function fn{"q", {{"x", x}}, {FunctionOutput::scalar("f", f)}};
  std::vector<std::vector<double>> point{{0.4, 1.5}};
};

TEST(CheckGradient, FailsOnAWrongDerivative) {
  Quadratic q;
  // Claims d/dx1 = sin(x0) + x1: the factor 2 forgotten.
  const Function wrong("wrong_grad", {{"x", q.x}},
                       {FunctionOutput::dense("g", {cos(q.x[0]) * q.x[1], sin(q.x[0]) + q.x[1]})});
  for (Reference ref : {Reference::finite_differences, Reference::autodiff}) {
    const CheckReport r = check_gradient(q.fn, wrong, 0, q.point, ref);
    EXPECT_FALSE(r.passed) << reference_name(ref);
    EXPECT_EQ(r.worst.row, 0);
    EXPECT_EQ(r.worst.col, 1);
    EXPECT_TRUE(r.worst.in_pattern);
    EXPECT_NEAR(r.worst.value, std::sin(0.4) + 1.5, 1e-15);
    EXPECT_NEAR(r.worst.reference, std::sin(0.4) + 3.0, 1e-6);
    EXPECT_NEAR(r.max_abs_error, 1.5, 1e-6);
    EXPECT_EQ(r.pattern_errors, 0);
  }
  // The right one passes.
  const Function right("grad", {{"x", q.x}}, {FunctionOutput::dense("g", gradient(q.f, q.x))});
  EXPECT_TRUE(check_gradient(q.fn, right, 0, q.point).passed);
  EXPECT_TRUE(check_gradient(q.fn, right, 0, q.point, Reference::finite_differences).passed);
}

TEST(CheckHessian, FailsOnAWrongHessian) {
  Quadratic q;
  const Function grad("grad", {{"x", q.x}}, {FunctionOutput::dense("g", gradient(q.f, q.x))});
  SparseExpr h = hessian(q.f, q.x);  // (0,0): -sin(x0) x1, (1,0): cos(x0), (1,1): 2
  ASSERT_EQ(h.nnz(), 3u);
  h.values[1] = sin(q.x[0]);  // wrong: should be cos(x0)
  const Function wrong("wrong_hess", {{"x", q.x}}, {FunctionOutput::sparse_matrix("h", h)});
  const CheckReport r = check_hessian(grad, wrong, 0, q.point);
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.worst.row + r.worst.col, 1);  // (1, 0) or its mirror (0, 1)
  EXPECT_EQ(r.entries_checked, 4);
}

// g = (x0 x1, x1 + sin(x2)); its Jacobian has the entries (0,0), (0,1), (1,1), (1,2).
TEST(CheckJacobian, DetectsAWrongSparsityPattern) {
  const std::vector<Expr> x = variables("x", 3);
  const std::vector<Expr> g = {x[0] * x[1], x[1] + sin(x[2])};
  const Function gf("g", {{"x", x}}, {FunctionOutput::dense("g", g)});
  SparseExpr jac = jacobian(g, x);
  ASSERT_EQ(jac.nnz(), 4u);
  const std::vector<std::vector<double>> point{{0.5, -1.0, 0.3}};
  EXPECT_TRUE(check_jacobian(gf,
                             Function("jac", {{"x", x}}, {FunctionOutput::sparse_matrix("J", jac)}),
                             0, point)
                  .passed);
  // Drop (1, 2): the values kept are right, but the pattern is too sparse.
  jac.rows.pop_back();
  jac.cols.pop_back();
  jac.values.pop_back();
  const Function sparse("too_sparse", {{"x", x}}, {FunctionOutput::sparse_matrix("J", jac)});
  for (Reference ref : {Reference::finite_differences, Reference::autodiff}) {
    const CheckReport r = check_jacobian(gf, sparse, 0, point, ref);
    EXPECT_FALSE(r.passed) << reference_name(ref);
    EXPECT_EQ(r.pattern_errors, 1);
    EXPECT_EQ(r.entries_checked, 6);
    EXPECT_FALSE(r.worst.in_pattern);
    EXPECT_EQ(r.worst.row, 1);
    EXPECT_EQ(r.worst.col, 2);
    EXPECT_EQ(r.worst.value, 0.0);
    EXPECT_NEAR(r.worst.reference, std::cos(0.3), 1e-6);
  }
  // An explicit zero in the pattern (too dense) is not an error.
  SparseExpr dense = jacobian(g, x);
  dense.rows.push_back(1);
  dense.cols.push_back(0);
  dense.values.push_back(Expr(0.0));
  const Function padded("padded", {{"x", x}}, {FunctionOutput::sparse_matrix("J", dense)});
  EXPECT_TRUE(check_jacobian(gf, padded, 0, point).passed);
}

TEST(CheckHessian, DetectsAWrongSparsityPattern) {
  const std::vector<Expr> x = variables("x", 3);
  const Expr f = x[0] * x[1] * x[1] + exp(x[2]);
  const Function grad("grad", {{"x", x}}, {FunctionOutput::dense("g", gradient(f, x))});
  SparseExpr h = hessian(f, x);  // (0,0) is absent: f is linear in x0
  ASSERT_EQ(h.rows, (std::vector<int>{1, 1, 2}));
  ASSERT_EQ(h.cols, (std::vector<int>{0, 1, 2}));
  h.rows.erase(h.rows.begin());  // drop (1, 0): the mirrored (0, 1) goes too
  h.cols.erase(h.cols.begin());
  h.values.erase(h.values.begin());
  const Function hess("too_sparse", {{"x", x}}, {FunctionOutput::sparse_matrix("H", h)});
  const std::vector<std::vector<double>> point{{0.5, -1.0, 0.3}};
  for (Reference ref : {Reference::finite_differences, Reference::autodiff}) {
    const CheckReport r = check_hessian(grad, hess, 0, point, ref);
    EXPECT_FALSE(r.passed);
    EXPECT_EQ(r.pattern_errors, 2);
    EXPECT_FALSE(r.worst.in_pattern);
    EXPECT_EQ(r.worst.row + r.worst.col, 1);
  }
}

TEST(Checker, RejectsLayoutsThatDoNotFit) {
  const std::vector<Expr> x = variables("x", 2);
  const Function f("f", {{"x", x}}, {FunctionOutput::dense("f", {x[0], x[1]})});
  const Function g("g", {{"x", x}}, {FunctionOutput::dense("g", {Expr(1.0), Expr(0.0)})});
  EXPECT_THROW(check_gradient(f, g, 0, {{1.0, 2.0}}), std::invalid_argument);  // f not scalar
  EXPECT_THROW(check_jacobian(f, g, 0, {{1.0, 2.0}}), std::invalid_argument);  // 2 values, 2x2
  EXPECT_THROW(check_jacobian(f, g, 1, {{1.0, 2.0}}), std::invalid_argument);  // no input 1
  EXPECT_THROW(check_jacobian(f, g, 0, {{1.0}}), std::invalid_argument);       // wrong point
  // A Hessian is its lower triangle: an entry above the diagonal is refused, by name.
  SparseExpr upper;
  upper.n_rows = upper.n_cols = 2;
  upper.rows = {0};
  upper.cols = {1};
  upper.values = {Expr(1.0)};
  const Function h("upper", {{"x", x}}, {FunctionOutput::sparse_matrix("H", upper)});
  try {
    check_hessian(f, h, 0, {{1.0, 2.0}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'upper'"), std::string::npos) << e.what();
  }
}

TEST(Checker, NaNNeverPasses) {
  const Expr x = Expr::variable("x");
  const Function f("f", {{"x", {x}}}, {FunctionOutput::scalar("f", sqrt(x))});
  const Function g("g", {{"x", {x}}}, {FunctionOutput::dense("g", gradient(sqrt(x), {x}))});
  EXPECT_FALSE(check_gradient(f, g, 0, {{-1.0}}).passed);
  EXPECT_FALSE(check_gradient(f, g, 0, {{-1.0}}, Reference::finite_differences).passed);
}

TEST(Checker, PrintsATable) {
  Quadratic q;
  const Function right("grad", {{"x", q.x}}, {FunctionOutput::dense("g", gradient(q.f, q.x))});
  const Function wrong("wrong_grad", {{"x", q.x}},
                       {FunctionOutput::dense("g", {cos(q.x[0]), sin(q.x[0])})});
  const std::vector<CheckReport> reports = {check_gradient(q.fn, right, 0, q.point),
                                            check_gradient(q.fn, wrong, 0, q.point)};
  std::ostringstream os;
  print_reports(os, reports);
  const std::string s = os.str();
  EXPECT_NE(s.find("max abs err"), std::string::npos) << s;
  EXPECT_NE(s.find("max rel err"), std::string::npos) << s;
  EXPECT_NE(s.find("grad vs AutoDiff of q"), std::string::npos) << s;
  EXPECT_NE(s.find("wrong_grad vs AutoDiff of q"), std::string::npos) << s;
  EXPECT_NE(s.find("passed"), std::string::npos) << s;
  EXPECT_NE(s.find("FAILED"), std::string::npos) << s;
  EXPECT_NE(s.find("1 of 2 checks FAILED"), std::string::npos) << s;
  std::ostringstream row;
  reports[1].print(row);
  EXPECT_NE(row.str().find("wrong_grad"), std::string::npos);
  EXPECT_EQ(row.str().back(), '\n');
}

// HS071 (Hock & Schittkowski 71), with a parameter scaling the objective:
//   min p x0 x3 (x0 + x1 + x2) + x2  s.t.  x0 x1 x2 x3 >= 25,  sum x_i^2 = 40,  1 <= x <= 5.
Nlp hs071() {
  Nlp nlp("hs071");
  std::vector<Expr> x;
  for (const char* name : {"x0", "x1", "x2", "x3"}) x.push_back(nlp.add_variable(name, 1, 5, 1));
  const Expr p = nlp.add_parameter("p", 1.0);
  nlp.minimize(p * x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]);
  nlp.add_constraint(x[0] * x[1] * x[2] * x[3], 25.0, kInfinity, "product");
  nlp.add_constraint(square(x[0]) + square(x[1]) + square(x[2]) + square(x[3]), 40.0, 40.0,
                     "sphere");
  return nlp;
}

TEST(CheckNlp, AllDerivativesOfHs071Pass) {
  CompiledNlp compiled(hs071());
  compiled.set_parameter(0, 1.3);
  const std::vector<CheckReport> reports =
      check_nlp(compiled, {1.0, 4.743, 3.821, 1.379}, {-0.55, 0.16}, 0.7, 1e-6);
  ASSERT_EQ(reports.size(), 6u);
  for (const CheckReport& r : reports) EXPECT_TRUE(r.passed) << r.what << " " << r.max_rel_error;
  EXPECT_EQ(reports[0].entries_checked, 4);   // gradient
  EXPECT_EQ(reports[2].entries_checked, 8);   // 2 x 4 Jacobian
  EXPECT_EQ(reports[4].entries_checked, 16);  // full 4 x 4 Hessian
  std::ostringstream os;
  isac::print_reports(os, reports);
  EXPECT_NE(os.str().find("all 6 checks passed"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("hs071.hess_lag"), std::string::npos) << os.str();
}

// Parameters times a square of (variable - parameter), and a linear constraint: the AutoDiff
// reference once gave the parameters and the constant Jacobian entries empty derivative
// vectors, and Eigen then dropped Hessian entries such as 2 w (they agreed with finite
// differences only).
TEST(CheckNlp, ParametersInsideTheHessianReachTheAutoDiffReference) {
  Nlp nlp("weighted_square");
  const Expr x = nlp.add_variable("x", -10, 10, 0.5);
  const Expr y = nlp.add_variable("y", -10, 10, 0.5);
  const Expr w = nlp.add_parameter("w", 3.0);
  const Expr p = nlp.add_parameter("p", 2.0);
  nlp.minimize(w * square(x - p) + x * y + 2.5 * square(y - 1.5) * x);
  nlp.add_constraint(w * square(y - p) + p * x, -kInfinity, 100.0, "weighted");
  nlp.add_constraint(x + 2.0 * y, -kInfinity, 50.0, "linear");
  const CompiledNlp compiled(nlp);
  const std::vector<CheckReport> reports = check_nlp(compiled, {0.7, -1.2}, {0.4, -0.3}, 1.0, 1e-7);
  ASSERT_EQ(reports.size(), 6u);
  for (const CheckReport& r : reports) EXPECT_TRUE(r.passed) << r.what << " " << r.max_rel_error;
}

TEST(CheckNlp, WithoutHessianAndWithBadSizes) {
  const CompiledNlp compiled(hs071(), {.hessian = false});
  EXPECT_EQ(check_nlp(compiled, {1, 2, 3, 4}, {0, 0}, 1.0, 1e-6).size(), 4u);
  EXPECT_THROW(check_nlp(compiled, {1, 2, 3}, {0, 0}, 1.0, 1e-6), std::invalid_argument);
  EXPECT_THROW(check_nlp(compiled, {1, 2, 3, 4}, {0}, 1.0, 1e-6), std::invalid_argument);
}

// A large value with a small variation (as a stage CRB near the prior's 1/p ~ 2e6 m^2): the
// rounding of its differences (~4e-5 here) is the reference's own uncertainty, not an error
// of the derivative, while a wrong derivative of the same function still fails: 1% against
// finite differences (whose resolution here is ~3e-4), 0.1% against AutoDiff (no such floor).
TEST(Checker, FiniteDifferencesOfALargeValueAllowForTheirRounding) {
  const std::vector<Expr> x = variables("x", 2);
  const Expr f = 2.25e6 + 0.3 * sin(x[0]) * x[1] + 1e-3 * square(x[1]);
  const Function fn("big", {{"x", x}}, {FunctionOutput::scalar("f", f)});
  const std::vector<Expr> g = gradient(f, x);
  const Function grad("grad", {{"x", x}}, {FunctionOutput::dense("g", g)});
  const Function off_1("off_1", {{"x", x}}, {FunctionOutput::dense("g", {g[0] * 1.01, g[1]})});
  const Function off_01("off_01", {{"x", x}}, {FunctionOutput::dense("g", {g[0] * 1.001, g[1]})});
  for (const std::vector<double>& point : {std::vector<double>{0.4, 1.3}, {-2.0, 0.7}}) {
    const CheckReport ok = check_gradient(fn, grad, 0, {point}, Reference::finite_differences);
    EXPECT_TRUE(ok.passed) << ok.max_rel_error;
    const CheckReport bad = check_gradient(fn, off_1, 0, {point}, Reference::finite_differences);
    EXPECT_FALSE(bad.passed) << bad.max_rel_error;
    EXPECT_GT(bad.max_rel_error, 1e-5);  // the default tolerance
    EXPECT_TRUE(check_gradient(fn, grad, 0, {point}, Reference::autodiff).passed);
    EXPECT_FALSE(check_gradient(fn, off_01, 0, {point}, Reference::autodiff).passed);
  }
}

}  // namespace
}  // namespace isac::expr
