// Function: named inputs and outputs, sparse outputs, error messages, generic replay,
// printing, work-slot reuse, and the fused and output-writing instructions.
#include "isac/expr/function.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "isac/expr/checker.hpp"
#include "isac/expr/codegen.hpp"
#include "isac/expr/derivatives.hpp"

namespace isac::expr {
namespace {

TEST(Function, InputsAndOutputsByName) {
  const std::vector<Expr> x = variables("x", 2);
  const std::vector<Expr> p = parameters("p", 1);
  const Function f("model", {{"x", x}, {"p", p}},
                   {FunctionOutput::scalar("f", x[0] * p[0] + x[1]),
                    FunctionOutput::dense("g", {x[0] - x[1], sin(x[1]), p[0]})});
  EXPECT_EQ(f.name(), "model");
  EXPECT_EQ(f.n_inputs(), 2);
  EXPECT_EQ(f.n_outputs(), 2);
  EXPECT_EQ(f.input_index("p"), 1);
  EXPECT_EQ(f.output_index("g"), 1);
  EXPECT_EQ(f.input_name(0), "x");
  EXPECT_EQ(f.output_name(0), "f");
  EXPECT_EQ(f.input_size(f.input_index("x")), 2);
  EXPECT_EQ(f.output_size(f.output_index("g")), 3);
  EXPECT_FALSE(f.output_is_sparse(1));
  EXPECT_THROW(f.input_index("y"), std::out_of_range);
  EXPECT_THROW(f.output_index("h"), std::out_of_range);

  const auto out = f({{2.0, 0.5}, {3.0}});
  EXPECT_DOUBLE_EQ(out[0][0], 6.5);
  EXPECT_EQ(out[1], (std::vector<double>{1.5, std::sin(0.5), 3.0}));
  // Wrong sizes are named.
  EXPECT_THROW(f({{2.0}, {3.0}}), std::invalid_argument);
  EXPECT_THROW(f({{2.0, 0.5}}), std::invalid_argument);
}

TEST(Function, NullOutputPointersAreSkipped) {
  const Expr x = Expr::variable("x");
  const Function f("f", {{"x", {x}}},
                   {FunctionOutput::scalar("a", exp(x)), FunctionOutput::scalar("b", cos(x))});
  const double in = 0.3;
  const double* inputs[] = {&in};
  double b = 0.0;
  double* outputs[] = {nullptr, &b};
  f.eval(inputs, outputs);
  EXPECT_DOUBLE_EQ(b, std::cos(0.3));
}

TEST(Function, SparseOutputsHoldThePatternValuesInOrder) {
  const std::vector<Expr> x = variables("x", 3);
  const SparseExpr jac = jacobian({x[0] * x[1], square(x[2]), Expr(1.0)}, x);
  const Function f("jac", {{"x", x}}, {FunctionOutput::sparse_matrix("J", jac)});
  ASSERT_TRUE(f.output_is_sparse(0));
  EXPECT_EQ(f.output_n_rows(0), 3);
  EXPECT_EQ(f.output_n_cols(0), 3);
  EXPECT_EQ(f.output_rows(0), (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(f.output_cols(0), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(f.output_size(0), 3);
  EXPECT_EQ(f({{2.0, 5.0, -1.5}})[0], (std::vector<double>{5.0, 2.0, -3.0}));
}

TEST(Function, MissingSymbolErrorNamesTheSymbolAndTheFunction) {
  const Expr x = Expr::variable("x");
  const Expr rho = Expr::parameter("rho");
  try {
    const Function f("pathloss", {{"x", {x}}}, {FunctionOutput::scalar("f", x * rho)});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'rho'"), std::string::npos) << what;
    EXPECT_NE(what.find("'pathloss'"), std::string::npos) << what;
    EXPECT_NE(what.find("parameter"), std::string::npos) << what;
  }
  EXPECT_THROW(Function("f", {{"x", {x + 1.0}}}, {FunctionOutput::scalar("f", x)}),
               std::invalid_argument);
}

TEST(Function, EvalGenericEqualsEval) {
  const std::vector<Expr> x = variables("x", 3);
  const Expr e = pow(square(x[0]) + 1.0, x[1]) / (x[2] - 4.0) + log2(abs(x[1]) + 1.0) -
                 tanh(x[0] * x[2]) * sign(x[1]) + sqrt(exp(x[2]));
  const Function f("f", {{"x", x}}, {FunctionOutput::dense("y", {e, -e, cos(e)})});
  const std::vector<double> v = {0.4, -1.7, 2.2};
  const auto expected = f({v})[0];
  std::vector<double> y(3), work;
  const double* in[] = {v.data()};
  double* out[] = {y.data()};
  f.eval_generic<double>(in, out, work);
  EXPECT_EQ(y, expected);
  // Replayed with dual numbers: the same values.
  std::vector<AutoDiff> xa(v.begin(), v.end()), ya(3), wa;
  const AutoDiff* ina[] = {xa.data()};
  AutoDiff* outa[] = {ya.data()};
  f.eval_generic<AutoDiff>(ina, outa, wa);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(ya[i].value(), expected[i]);
}

TEST(Function, PrintShowsTheInstructions) {
  const std::vector<Expr> x = variables("x", 2);
  const Function f("printed", {{"x", x}}, {FunctionOutput::scalar("y", sin(x[0]) * x[1])});
  std::ostringstream os;
  f.print(os);
  const std::string s = os.str();
  EXPECT_NE(s.find("Function printed"), std::string::npos) << s;
  EXPECT_NE(s.find("x[0]"), std::string::npos) << s;
  EXPECT_NE(s.find("x[1]"), std::string::npos) << s;
  EXPECT_NE(s.find("sin(w"), std::string::npos) << s;
  EXPECT_NE(s.find(" * w"), std::string::npos) << s;
  EXPECT_NE(s.find("y[0] = w"), std::string::npos) << s;
  // x0, x1, sin, and mul, which writes the result to y[0] (no copy)
  EXPECT_EQ(static_cast<int>(f.instructions().size()), 4);
}

TEST(Function, SlotReuseKeepsTheWorkVectorSmallForALongChain) {
  const Expr x = Expr::variable("x");
  Expr e = x;
  for (int i = 0; i < 10000; ++i) e = sin(e) * 0.5 + x;
  const Function f("chain", {{"x", {x}}}, {FunctionOutput::scalar("e", e)});
  EXPECT_GT(f.instructions().size(), 20000u);  // sin and muladd per step
  EXPECT_LE(f.work_size(), 8u);
  double value = 0.9;
  for (int i = 0; i < 10000; ++i) value = std::sin(value) * 0.5 + 0.9;
  EXPECT_DOUBLE_EQ(f({{0.9}})[0][0], value);
}

// Products read once by a sum become one Op::muladd (one product) or Op::dot2 (two); results wanted
// by one output entry and read by nothing else are written there directly. The other cases keep
// their copies: a value wanted twice, a value also read later, an input or a constant as an output.
// Null output pointers are skipped in every case. Interpreter and generated C give the same bits.
TEST(Function, FusedProductsAndDirectOutputsKeepEveryValue) {
  const std::vector<Expr> x = variables("x", 4);
  const Expr m = x[0] * x[1];                         // read once, by s: fused
  const Expr s = m + x[2];                            // an output and read by t: kept in a slot
  const Expr t = s * x[0];                            // output only: written directly
  const Expr u = x[1] * x[2] + x[0] * x[3];           // both products fused: Op::dot2
  const Expr y = x[1] * x[3] + (x[0] + x[3]) / x[2];  // a product and a quotient: muladd
  const Expr shared = x[0] * x[2] - x[1];             // wanted twice: copies
  const Expr wanted = x[2] * x[3];                    // an output and read by v: not fused, copied
  const Expr v = wanted + 1.5;
  const Function f("fused", {{"x", x}},
                   {FunctionOutput::dense("a", {s, t, u, shared, x[1], Expr(2.5), y}),
                    FunctionOutput::dense("b", {shared, v, wanted})});
  int muladds = 0, dots = 0, direct = 0, copies = 0;
  for (const Instruction& ins : f.instructions()) {
    muladds += ins.op == Op::muladd;
    dots += ins.op == Op::dot2;
    direct += ins.to_output;
    copies += ins.op == kOutput;
  }
  EXPECT_EQ(muladds, 2) << [&] {
    std::ostringstream os;
    f.print(os);
    return os.str();
  }();                   // s and y
  EXPECT_EQ(dots, 1);    // u
  EXPECT_EQ(direct, 4);  // t, u, v, y
  EXPECT_EQ(copies, 6);  // s, shared twice, x[1], 2.5, wanted

  const double x0 = 0.7, x1 = -1.3, x2 = 2.1, x3 = 0.45;
  const auto rounded = [](double a, double b, double c) {
    const double p = a * b;  // two statements: one rounding each
    return p + c;
  };
  const double es = rounded(x0, x1, x2), esh = x0 * x2 - x1, ew = x2 * x3;
  const double eu = rounded(x1, x2, x0 * x3), ey = rounded(x1, x3, (x0 + x3) / x2);
  const std::vector<double> want_a = {es, es * x0, eu, esh, x1, 2.5, ey};
  const std::vector<double> want_b = {esh, ew + 1.5, ew};
  const double xs[] = {x0, x1, x2, x3};
  const double* in[] = {xs};
  const JitFunction jit(f);
  for (int wanted = 0; wanted < 4; ++wanted) {  // a and b, a only, b only, neither
    std::vector<double> a(7, -99.0), b(3, -99.0), ja(7, -99.0), jb(3, -99.0);
    double* out[] = {wanted == 0 || wanted == 1 ? a.data() : nullptr,
                     wanted == 0 || wanted == 2 ? b.data() : nullptr};
    double* jout[] = {out[0] ? ja.data() : nullptr, out[1] ? jb.data() : nullptr};
    f.eval(in, out);
    jit.eval(in, jout);
    EXPECT_EQ(a, out[0] ? want_a : std::vector<double>(7, -99.0)) << wanted;
    EXPECT_EQ(b, out[1] ? want_b : std::vector<double>(3, -99.0)) << wanted;
    EXPECT_EQ(ja, a) << wanted;
    EXPECT_EQ(jb, b) << wanted;
  }
  std::ostringstream os;
  f.print(os);
  EXPECT_NE(os.str().find(" * w"), std::string::npos);
  EXPECT_NE(os.str().find("b[1] = w"), std::string::npos) << os.str();
}

}  // namespace
}  // namespace isac::expr
