// Function: named inputs and outputs, sparse outputs, error messages, generic replay,
// printing and work-slot reuse.
#include "expr/function.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "expr/checker.hpp"
#include "expr/derivatives.hpp"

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
  // x0, x1, sin, mul, and the copy of the result to y[0]
  EXPECT_EQ(static_cast<int>(f.instructions().size()), 5);
}

TEST(Function, SlotReuseKeepsTheWorkVectorSmallForALongChain) {
  const Expr x = Expr::variable("x");
  Expr e = x;
  for (int i = 0; i < 10000; ++i) e = sin(e) * 0.5 + x;
  const Function f("chain", {{"x", {x}}}, {FunctionOutput::scalar("e", e)});
  EXPECT_GT(f.instructions().size(), 30000u);
  EXPECT_LE(f.work_size(), 8u);
  double value = 0.9;
  for (int i = 0; i < 10000; ++i) value = std::sin(value) * 0.5 + 0.9;
  EXPECT_DOUBLE_EQ(f({{0.9}})[0][0], value);
}

}  // namespace
}  // namespace isac::expr
