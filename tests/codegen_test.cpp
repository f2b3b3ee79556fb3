// Generated code (expr/codegen.hpp) must compute exactly what the interpreter computes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "fixtures.hpp"
#include "isac/expr/codegen.hpp"
#include "isac/expr/derivatives.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/problems/nlp/nlp.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac::expr {
namespace {

TEST(Codegen, SourceDeclaresTheEntryAndEveryOperation) {
  const std::vector<Expr> x = variables("x", 2);
  const Expr p = Expr::parameter("p");
  const Expr f = pow(x[0], p) + sqrt(square(x[1]) + 1.0) * exp(-x[0]) + log2(x[1] + 3.0) +
                 tanh(x[0]) - abs(x[1]) * sign(x[0]) + sin(x[0]) / cos(x[1]) + log(x[0] + 2.0);
  const Function fn("all_ops", {{"x", x}, {"p", {p}}}, {FunctionOutput::scalar("f", f)});
  const std::string c = generate_c(fn, "my_entry");
  EXPECT_NE(c.find("void my_entry(const double* const* in, double* const* out)"),
            std::string::npos);
  for (const char* call : {"pow(", "sqrt(", "exp(", "tanh(", "fabs(", "sin(", "cos(", "log("}) {
    EXPECT_NE(c.find(call), std::string::npos) << call;
  }
  const JitFunction jit(fn);
  for (double x0 : {0.3, 1.7}) {
    for (double x1 : {-0.4, 2.5}) {
      const double xs[] = {x0, x1}, ps[] = {1.5};
      const double* in[] = {xs, ps};
      double a = 0.0, b = 0.0;
      double* out_a[] = {&a};
      double* out_b[] = {&b};
      fn.eval(in, out_a);
      jit.eval(in, out_b);
      EXPECT_EQ(a, b) << x0 << ", " << x1;  // same operations in the same order: bit-equal
    }
  }
}

TEST(Codegen, StageNlpDerivativesEqualTheInterpreter) {
  const Scenario sc = default_scenario();
  const MultiUavStage setup = first_fleet_stage(sc);
  const MultiUavStageNlp problem(setup, {test::straight_path(setup)});
  const CompiledNlp plain(problem.nlp());
  const CompiledNlp jit(problem.nlp(), {.hessian = true, .jit = true});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  std::vector<double> x(static_cast<std::size_t>(plain.n()));
  for (double& v : x) v = u(rng);
  std::vector<double> lambda(static_cast<std::size_t>(plain.m()), 0.3);
  EXPECT_EQ(plain.objective(x.data()), jit.objective(x.data()));
  std::vector<double> g1(x.size()), g2(x.size());
  plain.objective_gradient(x.data(), g1.data());
  jit.objective_gradient(x.data(), g2.data());
  EXPECT_EQ(g1, g2);
  std::vector<double> h1(static_cast<std::size_t>(plain.hessian_nnz())), h2(h1.size());
  plain.hessian_values(x.data(), 1.0, lambda.data(), h1.data());
  jit.hessian_values(x.data(), 1.0, lambda.data(), h2.data());
  EXPECT_EQ(h1, h2);
  std::vector<double> j1(static_cast<std::size_t>(plain.jacobian_nnz())), j2(j1.size());
  plain.jacobian_values(x.data(), j1.data());
  jit.jacobian_values(x.data(), j2.data());
  EXPECT_EQ(j1, j2);
}

TEST(Codegen, AMissingCompilerIsAClearError) {
  const Expr x = Expr::variable("x");
  const Function fn("f", {{"x", {x}}}, {FunctionOutput::scalar("f", x * x)});
  const char* old = std::getenv("CC");
  const std::string saved = old ? old : "";
  ::setenv("CC", "/nonexistent/cc", 1);
  try {
    const JitFunction jit(fn);
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cc"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'f'"), std::string::npos) << e.what();
  }
  if (old) {
    ::setenv("CC", saved.c_str(), 1);
  } else {
    ::unsetenv("CC");
  }
}

}  // namespace
}  // namespace isac::expr
