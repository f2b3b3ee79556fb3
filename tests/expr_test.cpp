// Expr: hash-consing, simplification where nodes are made, printing, Eigen matrices of Exprs,
// deep graphs (a million nodes) and concurrent building.
#include "isac/expr/expr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <thread>
#include <vector>

#include "isac/expr/derivatives.hpp"
#include "isac/expr/eigen.hpp"
#include "isac/expr/function.hpp"

namespace isac::expr {
namespace {

TEST(HashConsing, SameSubexpressionTwiceIsOneNode) {
  const Expr a = Expr::variable("a"), b = Expr::variable("b");
  const Expr first = sin(a * b) + exp(b);
  const Expr second = sin(a * b) + exp(b);
  EXPECT_TRUE(first.same_node(second));
  const Expr term = sin(a * b);
  EXPECT_TRUE(first.arg(0).same_node(term) || first.arg(1).same_node(term));
  EXPECT_TRUE(Expr(2.5).same_node(Expr(2.5)));
}

TEST(HashConsing, CommutativeOperationsIgnoreArgumentOrder) {
  const Expr a = Expr::variable("a"), b = Expr::variable("b");
  EXPECT_TRUE((a + b).same_node(b + a));
  EXPECT_TRUE((a * b).same_node(b * a));
  EXPECT_FALSE((a - b).same_node(b - a));
  EXPECT_FALSE((a / b).same_node(b / a));
}

TEST(HashConsing, SymbolsAreNeverMerged) {
  const Expr a1 = Expr::variable("a"), a2 = Expr::variable("a");
  EXPECT_FALSE(a1.same_node(a2));
  EXPECT_FALSE((a1 + 1.0).same_node(a2 + 1.0));
}

TEST(HashConsing, CountNodesCountsSharedNodesOnce) {
  const Expr a = Expr::variable("a"), b = Expr::variable("b");
  // a, b, a + b, sin(a + b), cos(a + b), and the product.
  const Expr f = sin(a + b) * cos(b + a);
  EXPECT_EQ(count_nodes(f), 6u);
  // (a + b) * (a + b) is square(a + b): a, b, a + b, square.
  EXPECT_EQ(count_nodes((a + b) * (a + b)), 4u);
  // Shared between roots: a, b, a + b, sin, 2 * sin (2 is a constant node), mul.
  EXPECT_EQ(count_nodes({sin(a + b), sin(a + b) * 2.0}), 6u);
}

TEST(Simplify, FoldsConstants) {
  EXPECT_TRUE((Expr(2.0) + Expr(3.0)).is_constant(5.0));
  EXPECT_TRUE((Expr(2.0) * Expr(3.0) - Expr(1.0)).is_constant(5.0));
  EXPECT_TRUE(sqrt(Expr(16.0)).is_constant(4.0));
  EXPECT_TRUE(pow(Expr(2.0), Expr(10.0)).is_constant(1024.0));
  EXPECT_TRUE(sign(Expr(-3.0)).is_constant(-1.0));
  EXPECT_DOUBLE_EQ(exp(log(Expr(7.0))).constant_value(), 7.0);
  const Expr a = Expr::variable("a");
  EXPECT_FALSE((a + 1.0).is_constant());
}

TEST(Simplify, AppliesEachIdentity) {
  const Expr x = Expr::variable("x");
  EXPECT_TRUE((x + 0.0).same_node(x));
  EXPECT_TRUE((Expr(0.0) + x).same_node(x));
  EXPECT_TRUE((x - 0.0).same_node(x));
  EXPECT_TRUE((x * 1.0).same_node(x));
  EXPECT_TRUE((Expr(1.0) * x).same_node(x));
  EXPECT_TRUE((x * 0.0).is_constant(0.0));
  EXPECT_TRUE((Expr(0.0) * sin(x)).is_constant(0.0));
  EXPECT_TRUE((x / 1.0).same_node(x));
  EXPECT_TRUE((x - x).is_constant(0.0));
  EXPECT_TRUE((sin(x) - sin(x)).is_constant(0.0));
  EXPECT_TRUE((x / x).is_constant(1.0));
  EXPECT_TRUE((-(-x)).same_node(x));
  EXPECT_TRUE(pow(x, 1.0).same_node(x));
  EXPECT_TRUE(pow(x, 0.0).is_constant(1.0));
  EXPECT_EQ(pow(x, 2.0).op(), Op::square);
  EXPECT_TRUE(pow(x, 2.0).same_node(square(x)));
  EXPECT_TRUE((x * x).same_node(square(x)));
  EXPECT_EQ(pow(x, 3.0).op(), Op::pow);
}

TEST(Print, ReadableInfix) {
  const Expr a = Expr::variable("a"), b = Expr::variable("b");
  const Expr s = a + b;
  const Expr c = Expr::variable("c");  // made after a + b: (a + b) * c keeps its order
  EXPECT_EQ(to_string(a - (b - c)), "a - (b - c)");
  EXPECT_EQ(to_string((a - b) - c), "a - b - c");
  EXPECT_EQ(to_string(s * c), "(a + b) * c");
  EXPECT_EQ(to_string(c + a * b), "c + a * b");  // a * b, made after c, comes second
  EXPECT_EQ(to_string(a / (b * c)), "a / (b * c)");
  EXPECT_EQ(to_string(-(a + b)), "-(a + b)");
  EXPECT_EQ(to_string(sin(a + b)), "sin(a + b)");
  EXPECT_EQ(to_string(pow(s, c)), "(a + b)^c");
  EXPECT_EQ(to_string(pow(pow(a, b), c)), "(a^b)^c");
  EXPECT_EQ(to_string(pow(a, pow(b, c))), "a^b^c");
  EXPECT_EQ(to_string(Expr(0.1)), "0.1");
  std::ostringstream os;
  os << sqrt(a);
  EXPECT_EQ(os.str(), "sqrt(a)");
}

// Compiles a scalar expression of the variables xs and evaluates it at `values`.
double evaluate(const Expr& e, const std::vector<Expr>& xs, const std::vector<double>& values) {
  const Function f("f", {{"x", xs}}, {FunctionOutput::scalar("y", e)});
  return f({values})[0][0];
}

TEST(EigenMatrices, ProductsAndReductionsOfExprs) {
  const std::vector<Expr> xs = variables("x", 3);
  Eigen::Matrix<Expr, 3, 1> x(xs[0], xs[1], xs[2]);
  Eigen::Matrix<Expr, 3, 3> a;
  Eigen::Matrix3d a_num;
  a_num << 1, 2, 3, -1, 0.5, 4, 2, -2, 1;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) a(i, j) = Expr(a_num(i, j));
  }
  const Eigen::Matrix<Expr, 3, 1> y = a * x;
  const std::vector<double> v = {0.3, -1.2, 2.0};
  const Eigen::Vector3d xv(v[0], v[1], v[2]);
  const Eigen::Vector3d yv = a_num * xv;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(evaluate(y(i), xs, v), yv(i), 1e-14);
  EXPECT_NEAR(evaluate(y.sum(), xs, v), yv.sum(), 1e-14);
  EXPECT_NEAR(evaluate(y.squaredNorm(), xs, v), yv.squaredNorm(), 1e-13);
  EXPECT_NEAR(evaluate(x.dot(y), xs, v), xv.dot(yv), 1e-13);
  // Dynamic sizes, as models use them.
  Eigen::Matrix<Expr, Eigen::Dynamic, 1> d(3);
  for (int i = 0; i < 3; ++i) d(i) = xs[i] * xs[i];
  EXPECT_NEAR(evaluate(d.sum(), xs, v), xv.squaredNorm(), 1e-14);
}

TEST(DeepGraphs, MillionNodeChainBuildsDifferentiatesCompilesAndDies) {
  const std::size_t baseline = live_node_count();
  const int steps = 500000;  // two nodes per step
  const double x0 = 0.7;
  {
    const Expr x = Expr::variable("x");
    Expr e = x;
    for (int i = 0; i < steps; ++i) e = sin(e) + x;
    EXPECT_GE(count_nodes(e), 1000000u);
    const std::vector<Expr> grad = gradient(e, {x});
    const Function f("chain", {{"x", {x}}},
                     {FunctionOutput::scalar("e", e), FunctionOutput::dense("grad", grad)});
    // The same recurrence with numbers, and its forward derivative.
    double value = x0, derivative = 1.0;
    for (int i = 0; i < steps; ++i) {
      derivative = std::cos(value) * derivative + 1.0;
      value = std::sin(value) + x0;
    }
    const auto out = f({{x0}});
    EXPECT_NEAR(out[0][0], value, 1e-12);
    EXPECT_NEAR(out[1][0], derivative, 1e-9 * std::max(1.0, std::abs(derivative)));
    EXPECT_GT(live_node_count(), baseline + 1000000u);
  }
  EXPECT_EQ(live_node_count(), baseline);
}

TEST(Threads, ConcurrentBuildingAndDestroyingReturnsToBaseline) {
  const std::size_t baseline = live_node_count();
  {
    const Expr a = Expr::variable("a"), b = Expr::variable("b");
    const Expr shared = sin(a + b) * cos(a - b);
    const auto work = [&](int seed) {
      bool all_same = true;
      for (int i = 0; i < 20000; ++i) {
        const double k = (i + seed) % 7;  // both threads make (and free) the same constants
        const Expr e = sin(a + b) * cos(a - b);
        all_same = all_same && e.same_node(shared);
        Expr t = exp(a * k) + square(b - k) / (a + b + k);
        t = t * t + sin(a + b);
      }
      EXPECT_TRUE(all_same);
    };
    std::thread t1(work, 0), t2(work, 3);
    t1.join();
    t2.join();
  }
  EXPECT_EQ(live_node_count(), baseline);
}

}  // namespace
}  // namespace isac::expr
