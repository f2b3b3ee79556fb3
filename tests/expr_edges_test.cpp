// expr/ at its edges: non-finite and extreme constants in generated code, the derivative of
// a^b at a = 0, and graphs 1e5 deep (printing, differentiation, compilation, destruction).
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <tuple>

#include <unistd.h>

#include "isac/expr/checker.hpp"
#include "isac/expr/codegen.hpp"
#include "isac/expr/derivatives.hpp"
#include "isac/expr/function.hpp"

namespace isac::expr {
namespace {

std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Each constant as the output itself and inside an operation (x + c): the generated code
// compiles, and its results have the interpreter's bits.
TEST(ExprEdges, GeneratedCodeHoldsEveryConstantBitExactly) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double constants[] = {inf,      -inf,    nan,       -nan,      DBL_MAX,
                              -DBL_MAX, DBL_MIN, 4.9e-324,  -4.9e-324, DBL_TRUE_MIN * 3,
                              -0.0,     0.1,     -1.0 / 3.0};
  const Expr x = Expr::variable("x");
  std::vector<FunctionOutput> outputs;
  for (std::size_t k = 0; k < std::size(constants); ++k) {
    std::string c = "c", s = "s";  // (appending avoids a GCC 12 -Wrestrict false positive)
    c += std::to_string(k);
    s += std::to_string(k);
    outputs.push_back(FunctionOutput::scalar(c, Expr(constants[k])));
    outputs.push_back(FunctionOutput::scalar(s, x + Expr(constants[k])));
  }
  const Function fn("constants", {{"x", {x}}}, outputs);
  const JitFunction jit(fn);  // threw "inf undeclared" before
  const double xv = 0.25;
  const double* in[] = {&xv};
  const int n = fn.n_outputs();
  std::vector<double> a(n), b(n);
  std::vector<double*> pa(n), pb(n);
  for (int i = 0; i < n; ++i) pa[i] = &a[i], pb[i] = &b[i];
  fn.eval(in, pa.data());
  jit.eval(in, pb.data());
  for (int i = 0; i < n; ++i) {
    if (std::isnan(a[i])) {  // x + NaN: which NaN is the compiler's choice (it may fold it)
      EXPECT_TRUE(std::isnan(b[i])) << fn.output_name(i) << ": " << b[i];
    } else {
      EXPECT_EQ(bits(a[i]), bits(b[i])) << fn.output_name(i) << ": " << a[i] << " vs " << b[i];
    }
  }
  // The constants themselves round-trip (the interpreter is not merely wrong in the same way).
  for (std::size_t k = 0; k < std::size(constants); ++k) {
    EXPECT_EQ(bits(b[2 * k]), bits(constants[k])) << k;
  }
}

// The compiler runs from an argument vector: shell syntax in the flags is passed as words to
// the compiler (which rejects them), never run; the compiler's own message is in the error.
TEST(ExprEdges, CompilerFlagsNeverReachAShell) {
  const Expr x = Expr::variable("x");
  const Function fn("f", {{"x", {x}}}, {FunctionOutput::scalar("f", x * x)});
  const std::filesystem::path marker =
      std::filesystem::temp_directory_path() / ("isac-injected-" + std::to_string(::getpid()));
  std::filesystem::remove(marker);
  try {
    const JitFunction jit(fn, "-O2 ;touch " + marker.string() + "; -fno-such-flag-isac");
    ADD_FAILURE() << "expected a compiler error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-flag-isac"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(marker)) << "the flags ran in a shell";
  std::filesystem::remove(marker);
}

// d(x^y)/dy = ln(x) x^y, whose limit at x = 0 (y > 0) is 0; ln(0) * 0 was NaN. Checked in
// every path: the table with doubles, the symbolic gradient through the interpreter and the
// generated code, and the AutoDiff reference of the derivative checker.
TEST(ExprEdges, PowDerivativeInTheExponentIsZeroAtBaseZero) {
  double da = 0.0, db = 0.0;
  op_partials<double>(Op::pow, 0.0, 2.5, 0.0, da, db, true);
  EXPECT_EQ(db, 0.0);
  op_partials<double>(Op::pow, 2.0, 3.0, 8.0, da, db, true);
  EXPECT_DOUBLE_EQ(db, 8.0 * std::log(2.0));

  const Expr x = Expr::variable("x"), y = Expr::variable("y");
  const Expr f = pow(x, y);
  const std::vector<Expr> g = gradient(f, {x, y});
  const Function fn("f", {{"x", {x}}, {"y", {y}}}, {FunctionOutput::scalar("f", f)});
  const Function grad("grad", {{"x", {x}}, {"y", {y}}}, {FunctionOutput::dense("g", g)});
  const Function grad_y("grad_y", {{"x", {x}}, {"y", {y}}}, {FunctionOutput::scalar("g", g[1])});
  const JitFunction jit(grad);
  for (const auto& [xv, yv, want_dy] :
       {std::tuple{0.0, 2.5, 0.0}, std::tuple{0.0, 1.0, 0.0}, std::tuple{-0.0, 3.0, 0.0},
        std::tuple{2.0, 3.0, 8.0 * std::log(2.0)},
        std::tuple{0.5, 0.7, std::log(0.5) * std::pow(0.5, 0.7)}}) {
    const double* in[] = {&xv, &yv};
    double gi[2] = {-1.0, -1.0}, gj[2] = {-1.0, -1.0};
    double* oi[] = {gi};
    double* oj[] = {gj};
    grad.eval(in, oi);
    jit.eval(in, oj);
    EXPECT_DOUBLE_EQ(gi[1], want_dy) << "x = " << xv << ", y = " << yv;
    EXPECT_EQ(bits(gi[0]), bits(gj[0])) << xv << ", " << yv;
    EXPECT_EQ(bits(gi[1]), bits(gj[1])) << xv << ", " << yv;
    // d/dx = y x^(y-1): 0 at x = 0 for y > 1, 1 for y = 1.
    EXPECT_DOUBLE_EQ(gi[0], yv * std::pow(xv, yv - 1.0)) << xv << ", " << yv;
    if (xv >= 0.0) {  // the checker's AutoDiff reference agrees (it was NaN as well)
      const CheckReport r = check_gradient(fn, grad_y, 1, {{xv}, {yv}}, Reference::autodiff);
      EXPECT_TRUE(r.passed) << xv << ", " << yv << ": " << r.max_rel_error;
    }
  }
}

// Chains of depth 1e5 prints in time and memory linear in
// its text (building each node's text from copies of its children's was quadratic: 1.2 GB
// at depth 2e4).
TEST(ExprEdges, DeepChainsPrintLinearly) {
  constexpr int kDepth = 100000;
  const Expr x = Expr::variable("x");
  Expr e = x;
  for (int k = 0; k < kDepth; ++k) e = sin(e);
  const std::string s = to_string(e);
  ASSERT_EQ(s.size(), 5u * kDepth + 1);  // "sin(" * n + "x" + ")" * n
  EXPECT_EQ(s.substr(0, 8), "sin(sin(");
  EXPECT_EQ(s.substr(4 * kDepth - 4, 6), "sin(x)");

  // Right-nested differences need every parenthesis: x - (x - (... - (x - 1))).
  Expr d = x - 1.0;
  for (int k = 0; k < kDepth; ++k) d = x - d;
  const std::string t = to_string(d);
  ASSERT_EQ(t.size(), 6u * kDepth + 5);  // "x - (" * n + "x - 1" + ")" * n
  EXPECT_EQ(t.substr(0, 10), "x - (x - (");
  EXPECT_EQ(t.substr(5 * kDepth - 5, 10), "x - (x - 1");
  EXPECT_EQ(t.substr(5 * kDepth + 5), std::string(kDepth, ')'));
  EXPECT_EQ(t.back(), ')');

  // Left-nested sums need none.
  Expr l = x;
  for (int k = 0; k < kDepth; ++k) l = l + x;
  EXPECT_EQ(to_string(l).find('('), std::string::npos);
}

TEST(ExprEdges, SharedSubexpressionsPrintWhereTheyOccur) {
  const Expr x = Expr::variable("x"), y = Expr::variable("y");
  const Expr s = x + y;
  EXPECT_EQ(to_string(sin(s) * s - -x), "x + (x + y) * sin(x + y)");
  EXPECT_EQ(to_string(pow(x, Expr(-1.5)) / (x * y)), "x^(-1.5) / (x * y)");
  EXPECT_EQ(to_string(-pow(s, y)), "-(x + y)^y");
}

// The other walks over a graph 1e5 deep: gradient and Hessian, compilation, evaluation,
// destruction. None may recurse per level (a crash by stack overflow at this depth).
TEST(ExprEdges, DeepChainsDifferentiateCompileAndDestroy) {
  constexpr int kDepth = 100000;
  const Expr x = Expr::variable("x");
  {
    Expr e = x;
    for (int k = 0; k < kDepth; ++k) e = tanh(e) * 0.5 + x;
    const std::vector<Expr> g = gradient(e, {x});
    const SparseExpr h = hessian(e, {x});
    ASSERT_EQ(h.nnz(), 1u);
    const Function f("deep", {{"x", {x}}},
                     {FunctionOutput::scalar("f", e), FunctionOutput::dense("g", g),
                      FunctionOutput::sparse_matrix("h", h)});
    // The fixed point of e = tanh(e)/2 + x at x = 0 is 0, with slope 1 / (1 - 1/2) = 2.
    const double xv = 0.0;
    const double* in[] = {&xv};
    double fv = 1.0, gv = 0.0, hv = 1.0;
    double* out[] = {&fv, &gv, &hv};
    f.eval(in, out);
    EXPECT_EQ(fv, 0.0);
    EXPECT_NEAR(gv, 2.0, 1e-12);
    EXPECT_NEAR(hv, 0.0, 1e-12);
  }  // the chain, its derivatives and the Function are destroyed here
}

}  // namespace
}  // namespace isac::expr
