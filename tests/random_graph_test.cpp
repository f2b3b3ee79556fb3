// Seeded random expression graphs: symbolic gradients against AutoDiff (tight) and finite
// differences (looser), and symbolic Hessians against AutoDiff and finite differences of the
// gradient, with the symmetry of the gradient's Jacobian checked on the way.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "isac/expr/checker.hpp"
#include "isac/expr/codegen.hpp"
#include "isac/expr/derivatives.hpp"
#include "isac/expr/function.hpp"

namespace isac::expr {
namespace {

// Random graphs over 3-6 variables and one parameter. Every operation of the table appears,
// its argument kept inside the domain: sqrt(a^2 + 1), log(a^2 + 0.5), a / (b^2 + 1),
// (a^2 + 0.5)^tanh(b) for a symbolic exponent.
class RandomGraph {
 public:
  explicit RandomGraph(unsigned seed) : rng_(seed) {
    const int n = std::uniform_int_distribution<int>(3, 6)(rng_);
    x_ = variables("x", n);
    p_ = Expr::parameter("p");
    std::uniform_real_distribution<double> coordinate(-1.5, 1.5);
    for (int i = 0; i < n; ++i) point_.push_back(coordinate(rng_));
    p_value_ = coordinate(rng_);
    f_ = make(std::uniform_int_distribution<int>(3, 8)(rng_));
  }

  const Expr& f() const { return f_; }
  const std::vector<Expr>& x() const { return x_; }
  const Expr& p() const { return p_; }
  const std::vector<double>& x_value() const { return point_; }
  double p_value() const { return p_value_; }
  std::vector<std::vector<double>> point() const { return {point_, {p_value_}}; }

 private:
  Expr leaf() {
    const double u = uniform_(rng_);
    if (u < 0.75) return x_[std::uniform_int_distribution<int>(0, x_.size() - 1)(rng_)];
    if (u < 0.85) return p_;
    return Expr(std::round(std::uniform_real_distribution<double>(-2.0, 2.0)(rng_) * 4.0) / 4.0);
  }

  Expr make(int depth) {
    if (depth == 0 || uniform_(rng_) < 0.1) return leaf();
    const auto sub = [&] { return make(depth - 1); };
    switch (std::uniform_int_distribution<int>(0, 17)(rng_)) {
      case 0:
        return sub() + sub();
      case 1:
        return sub() - sub();
      case 2:
        return sub() * sub();
      case 3:
        return sub() / (square(sub()) + 1.0);
      case 4:
        return -sub();
      case 5:
        return square(sub());
      case 6:
        return sqrt(square(sub()) + 1.0);
      case 7:
        return exp(sub());
      case 8:
        return log(square(sub()) + 0.5);
      case 9:
        return log2(square(sub()) + 0.25);
      case 10:
        return sin(sub());
      case 11:
        return cos(sub());
      case 12:
        return tanh(sub());
      case 13:
        return abs(sub());
      case 14:
        return sign(sub()) * sub();
      case 15:
        return pow(square(sub()) + 0.5, tanh(sub()));
      case 16:
        return pow(sub(), 3.0);
      default:
        return pow(square(sub()) + 1.0, 0.7);
    }
  }

  std::mt19937 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::vector<Expr> x_;
  Expr p_;
  std::vector<double> point_;
  double p_value_ = 0.0;
  Expr f_;
};

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double a : v) m = std::max(m, std::abs(a));
  return m;
}

bool all_finite(const std::vector<double>& v) {
  for (double a : v) {
    if (!std::isfinite(a)) return false;
  }
  return true;
}

// Every value in the graph is below 1e3 in magnitude. Then rounding differences between
// two evaluation orders (symbolic reverse mode, AutoDiff forward mode) stay near 1e-13; sin
// of 1e8, say, would turn a relative 1e-16 into 1e-8 and make the comparison meaningless.
bool well_conditioned(const Expr& f, const std::vector<FunctionInput>& inputs,
                      const std::vector<std::vector<double>>& at) {
  std::vector<Expr> nodes;
  for (const Node* n : topological_order({f})) nodes.push_back(Expr::from_node(n));
  const Function all("all", inputs, {FunctionOutput::dense("v", nodes)});
  const std::vector<double> values = all(at)[0];
  return all_finite(values) && max_abs(values) <= 1e3;
}

// The dense Jacobian of grad's output with respect to input 0, by AutoDiff.
std::vector<std::vector<double>> autodiff_jacobian(const Function& grad,
                                                   const std::vector<std::vector<double>>& at) {
  const int n = grad.input_size(0);
  std::vector<AutoDiff> x(n), p(at[1].begin(), at[1].end()), y(n), work;
  for (int j = 0; j < n; ++j) x[j] = AutoDiff(at[0][j], n, j);
  const AutoDiff* in[] = {x.data(), p.data()};
  AutoDiff* out[] = {y.data()};
  grad.eval_generic<AutoDiff>(in, out, work);
  std::vector<std::vector<double>> jac(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n && y[i].derivatives().size() > 0; ++j) jac[i][j] = y[i].derivatives()[j];
  }
  return jac;
}

// Finite differences with h ~ 1e-5 resolve a function only where it varies on longer scales;
// sin of a large argument, with a gradient of 1e4, does not. Such points are checked against
// AutoDiff only. A bound of 1e3 on the derivatives keeps FD comparisons meaningful.
constexpr double kResolved = 1e3;

TEST(RandomGraphs, GradientsAndHessiansMatchAutoDiffAndFiniteDifferences) {
  int ad_checks = 0, fd_checks = 0, hessian_checks = 0, hessian_fd_checks = 0, skipped = 0;
  for (unsigned seed = 1; ad_checks < 2000; ++seed) {
    const RandomGraph graph(seed);
    if (graph.f().is_constant()) continue;
    const std::vector<FunctionInput> inputs = {{"x", graph.x()}, {"p", {graph.p()}}};
    const Function f("f", inputs, {FunctionOutput::scalar("f", graph.f())});
    const Function grad("grad", inputs,
                        {FunctionOutput::dense("g", gradient(graph.f(), graph.x()))});
    const auto at = graph.point();
    const double value = f(at)[0][0];
    const std::vector<double> g = grad(at)[0];
    if (!std::isfinite(value) || !all_finite(g) || !well_conditioned(graph.f(), inputs, at)) {
      ++skipped;
      continue;
    }
    const std::string where = "seed " + std::to_string(seed) + ": f = " + to_string(graph.f());
    const CheckReport ad = check_gradient(f, grad, 0, at, {Reference::autodiff, 1e-10});
    EXPECT_TRUE(ad.passed) << where << "\nAutoDiff rel error " << ad.max_rel_error;
    ++ad_checks;
    const bool resolved = max_abs(g) <= kResolved;
    if (resolved) {
      const CheckReport fd = check_gradient(f, grad, 0, at, {Reference::finite_differences, 1e-5});
      EXPECT_TRUE(fd.passed) << where << "\nFD rel error " << fd.max_rel_error << " at ("
                             << fd.worst.row << ", " << fd.worst.col << ")";
      ++fd_checks;
    }

    if (seed % 3 != 0) continue;
    const Function hess("hess", inputs,
                        {FunctionOutput::sparse_matrix("h", hessian(graph.f(), graph.x()))});
    const CheckReport had = check_hessian(grad, hess, 0, at, {Reference::autodiff, 1e-10});
    EXPECT_TRUE(had.passed) << where << "\nHessian AutoDiff rel error " << had.max_rel_error;
    ++hessian_checks;
    if (resolved && max_abs(hess(at)[0]) <= kResolved) {
      const CheckReport hfd =
          check_hessian(grad, hess, 0, at, {Reference::finite_differences, 1e-5});
      EXPECT_TRUE(hfd.passed) << where << "\nHessian FD rel error " << hfd.max_rel_error;
      ++hessian_fd_checks;
    }
    // The Jacobian of the symbolic gradient is symmetric.
    const auto jac = autodiff_jacobian(grad, at);
    for (std::size_t i = 0; i < jac.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        EXPECT_NEAR(jac[i][j], jac[j][i], 1e-10 * std::max(1.0, std::abs(jac[i][j])))
            << where << "\n(" << i << ", " << j << ")";
      }
    }
  }
  EXPECT_GE(fd_checks, 1900);
  EXPECT_GE(hessian_checks, 600);
  EXPECT_GE(hessian_fd_checks, 550);
  EXPECT_LT(skipped, ad_checks / 10);  // the generator keeps most graphs usable
}

// The graph evaluated node by node, one rounding per operation of the table (no fusion, no
// work slots): what a compiled program must reproduce bit for bit.
std::vector<double> graph_values(const std::vector<Expr>& roots, const RandomGraph& graph) {
  std::unordered_map<const Node*, double> value;
  for (std::size_t j = 0; j < graph.x().size(); ++j)
    value[graph.x()[j].node()] = graph.x_value()[j];
  value[graph.p().node()] = graph.p_value();
  for (const Node* n : topological_order(roots)) {
    if (n->op == Op::constant) {
      value[n] = n->value;
    } else if (n->op != Op::variable && n->op != Op::parameter) {
      const double a = value.at(n->a), b = n->b ? value.at(n->b) : 0.0;
      value[n] = op_value<double>(n->op, a, b);
    }
  }
  std::vector<double> out;
  for (const Expr& r : roots) out.push_back(value.at(r.node()));
  return out;
}

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// Compiled programs fuse products read once by a sum into Op::muladd / Op::dot2 and write output
// values from the instruction that computes them. The interpreter, the generated C code and
// AutoDiff (its values) must all give the unfused graph's numbers, bit for bit, for f, the gradient
// and the Hessian of random graphs.
TEST(RandomGraphs, FusedProgramsEqualTheGraphBitForBit) {
  int graphs = 0, jitted = 0;
  long muladds = 0, dots = 0, direct = 0;
  for (unsigned seed = 1; graphs < 400; ++seed) {
    const RandomGraph graph(seed);
    if (graph.f().is_constant()) continue;
    const std::vector<FunctionInput> inputs = {{"x", graph.x()}, {"p", {graph.p()}}};
    const std::vector<Expr> g = gradient(graph.f(), graph.x());
    const SparseExpr h = hessian(graph.f(), graph.x());
    const Function fn("all", inputs,
                      {FunctionOutput::scalar("f", graph.f()), FunctionOutput::dense("g", g),
                       FunctionOutput::sparse_matrix("h", h)});
    std::vector<Expr> roots = {graph.f()};
    roots.insert(roots.end(), g.begin(), g.end());
    roots.insert(roots.end(), h.values.begin(), h.values.end());
    const std::vector<double> expected = graph_values(roots, graph);
    if (!all_finite(expected)) continue;
    ++graphs;
    for (const Instruction& ins : fn.instructions()) {
      muladds += ins.op == Op::muladd;
      dots += ins.op == Op::dot2;
      direct += ins.to_output;
    }
    const std::string where = "seed " + std::to_string(seed) + ": f = " + to_string(graph.f());
    const auto flat = [](const std::vector<std::vector<double>>& outs) {
      std::vector<double> v;
      for (const auto& o : outs) v.insert(v.end(), o.begin(), o.end());
      return v;
    };
    const auto expect_bits = [&](const std::vector<double>& got, const char* what) {
      ASSERT_EQ(got.size(), expected.size()) << where;
      for (std::size_t e = 0; e < got.size(); ++e) {
        EXPECT_EQ(bits(got[e]), bits(expected[e]))
            << where << "\n"
            << what << ", value " << e << ": " << got[e] << " vs " << expected[e];
      }
    };
    const auto at = graph.point();
    expect_bits(flat(fn(at)), "interpreter");

    // AutoDiff replays the program with op_value: its values are the same roundings.
    std::vector<AutoDiff> xa(at[0].begin(), at[0].end()), pa(at[1].begin(), at[1].end()), work;
    std::vector<AutoDiff> fa(1), ga(g.size()), ha(h.values.size());
    const AutoDiff* ain[] = {xa.data(), pa.data()};
    AutoDiff* aout[] = {fa.data(), ga.data(), ha.data()};
    fn.eval_generic<AutoDiff>(ain, aout, work);
    std::vector<double> ad;
    for (const auto* v : {&fa, &ga, &ha}) {
      for (const AutoDiff& a : *v) ad.push_back(a.value());
    }
    expect_bits(ad, "AutoDiff");

    if (graphs % 16 == 0) {  // generated C (one compiler run each)
      const JitFunction jit(fn);
      std::vector<double> fj(1), gj(g.size()), hj(h.values.size());
      const double* in[] = {at[0].data(), at[1].data()};
      double* out[] = {fj.data(), gj.data(), hj.data()};
      jit.eval(in, out);
      expect_bits(flat({fj, gj, hj}), "generated C");
      ++jitted;
    }
  }
  EXPECT_GE(jitted, 25);
  EXPECT_GT(muladds, 1000);  // the fused instructions are exercised
  EXPECT_GT(dots, 300);
  EXPECT_GT(direct, 1000);  // and so are results written straight to outputs
}

}  // namespace
}  // namespace isac::expr
