// IpoptSolver on golden problems (HS071, Rosenbrock, a parametric projection), its status
// texts, option handling, statistics and concurrent use.
#include "isac/solvers/ipopt_solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "test_problems.hpp"

namespace isac {
namespace {

namespace tp = test_problems;

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

TEST(IpoptSolver, Hs071MatchesIpoptsExample) {
  const CompiledNlp nlp(tp::hs071());
  const SolveResult r = IpoptSolver().solve(nlp, {});
  ASSERT_EQ(r.status, "Solve_Succeeded") << describe(r);
  EXPECT_TRUE(r.success);
  EXPECT_FALSE(r.acceptable);
  EXPECT_NEAR(r.objective, tp::kHs071Objective, 1e-6);
  ASSERT_EQ(r.x.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.x[i], tp::kHs071X[i], 1e-6) << "x" << i + 1;
  ASSERT_EQ(r.lambda.size(), 2u);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(r.lambda[i], tp::kHs071Lambda[i], 1e-6) << "lambda" << i;
  ASSERT_EQ(r.z_lower.size(), 4u);
  ASSERT_EQ(r.z_upper.size(), 4u);
  EXPECT_NEAR(r.z_lower[0], tp::kHs071ZLower1, 1e-6);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(r.z_lower[i], 0.0, 1e-6);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.z_upper[i], 0.0, 1e-6);
  // Ipopt relaxes bounds by bound_relax_factor = 1e-8 (relative): g1 = 25 - 5e-8 here.
  EXPECT_LT(r.max_violation, 1e-6);
}

TEST(IpoptSolver, ReportsIterationsEvaluationsAndTime) {
  const CompiledNlp nlp(tp::hs071());
  const SolveResult r = IpoptSolver().solve(nlp, {1.0, 5.0, 5.0, 1.0});
  ASSERT_TRUE(r.success) << describe(r);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.evaluations.objective, 0);
  EXPECT_GT(r.evaluations.gradient, 0);
  EXPECT_GT(r.evaluations.constraints, 0);
  EXPECT_GT(r.evaluations.jacobian, 0);
  EXPECT_GT(r.evaluations.hessian, 0);
  EXPECT_GT(r.wall_s, 0.0);
  const std::string line = describe(r);
  EXPECT_TRUE(starts_with(line, "Solve_Succeeded: f = 17.014017")) << line;
  EXPECT_NE(line.find(std::to_string(r.iterations) + " iterations"), std::string::npos) << line;
}

TEST(IpoptSolver, SilentByDefault) {
  const CompiledNlp nlp(tp::hs071());
  testing::internal::CaptureStdout();
  const SolveResult r = IpoptSolver().solve(nlp, {});
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_TRUE(r.success);
  EXPECT_EQ(out, "");
}

TEST(IpoptSolver, PrintLevelControlsOutput) {
  const CompiledNlp nlp(tp::hs071());
  testing::internal::CaptureStdout();
  EXPECT_TRUE(IpoptSolver({{"print_level", 0}}).solve(nlp, {}).success);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  testing::internal::CaptureStdout();
  EXPECT_TRUE(IpoptSolver({{"print_level", 5}}).solve(nlp, {}).success);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("EXIT: Optimal Solution Found."), std::string::npos);
}

TEST(IpoptSolver, RosenbrockExactHessian) {
  const CompiledNlp nlp(tp::rosenbrock());
  const SolveResult r = IpoptSolver().solve(nlp, {});
  ASSERT_TRUE(r.success) << describe(r);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 1.0, 1e-6);
  EXPECT_NEAR(r.objective, 0.0, 1e-12);
  EXPECT_TRUE(r.lambda.empty());
  EXPECT_GT(r.evaluations.hessian, 0);
}

TEST(IpoptSolver, RosenbrockLimitedMemoryWithoutHessian) {
  const CompiledNlp nlp(tp::rosenbrock(), CompileOptions{.hessian = false});
  ASSERT_FALSE(nlp.has_hessian());
  const SolveResult r = IpoptSolver().solve(nlp, {});
  ASSERT_TRUE(r.success) << describe(r);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 1.0, 1e-6);
  EXPECT_EQ(r.evaluations.hessian, 0);
}

TEST(IpoptSolver, LimitedMemoryOnRequestWithHessianCompiled) {
  const CompiledNlp nlp(tp::rosenbrock());
  const SolveResult r =
      IpoptSolver({{"hessian_approximation", std::string("limited-memory")}}).solve(nlp, {});
  ASSERT_TRUE(r.success) << describe(r);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 1.0, 1e-6);
  EXPECT_EQ(r.evaluations.hessian, 0);
}

TEST(IpoptSolver, ExactHessianWithoutHessianIsAnOptionError) {
  const CompiledNlp nlp(tp::rosenbrock(), CompileOptions{.hessian = false});
  const SolveResult r =
      IpoptSolver({{"hessian_approximation", std::string("exact")}}).solve(nlp, {});
  EXPECT_TRUE(starts_with(r.status, "Invalid_Option: hessian_approximation")) << r.status;
  EXPECT_FALSE(r.success);
}

TEST(IpoptSolver, ParametersChangeWithoutRecompiling) {
  CompiledNlp nlp(tp::parametric_projection());
  const std::size_t hessian_instructions = nlp.hessian_function().instructions().size();
  const expr::Instruction* program = nlp.objective_function().instructions().data();
  const IpoptSolver solver;
  for (double p : {0.0, 1.0}) {
    nlp.set_parameter(0, p);
    const SolveResult r = solver.solve(nlp, {});
    ASSERT_TRUE(r.success) << "p = " << p << ": " << describe(r);
    const auto x = tp::parametric_projection_x(p);
    EXPECT_NEAR(r.x[0], x[0], 1e-6) << "p = " << p;
    EXPECT_NEAR(r.x[1], x[1], 1e-6) << "p = " << p;
    EXPECT_NEAR(r.lambda[0], std::max(0.0, 3.0 * p - 1.0), 1e-6) << "p = " << p;
  }
  EXPECT_EQ(nlp.hessian_function().instructions().size(), hessian_instructions);
  EXPECT_EQ(nlp.objective_function().instructions().data(), program);
}

TEST(IpoptSolver, InfeasibleProblem) {
  const CompiledNlp nlp(tp::infeasible());
  const SolveResult r = IpoptSolver().solve(nlp, {});
  EXPECT_EQ(r.status, "Infeasible_Problem_Detected") << describe(r);
  EXPECT_FALSE(r.success);
  EXPECT_GT(r.max_violation, 0.1);
}

TEST(IpoptSolver, IterationLimit) {
  const CompiledNlp nlp(tp::hs071());
  const SolveResult r = IpoptSolver({{"max_iter", 2}}).solve(nlp, {});
  EXPECT_EQ(r.status, "Maximum_Iterations_Exceeded");
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_EQ(r.x.size(), 4u);
}

TEST(IpoptSolver, AcceptableLevelIsReportedAsSuch) {
  const CompiledNlp nlp(tp::hs071());
  const SolveResult r = IpoptSolver({{"tol", 1e-20},
                                     {"acceptable_iter", 1},
                                     {"acceptable_tol", 1e-1},
                                     {"acceptable_constr_viol_tol", 1e-1}})
                            .solve(nlp, {});
  EXPECT_EQ(r.status, "Solved_To_Acceptable_Level");
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.acceptable);
}

TEST(IpoptSolver, OptionsPassThrough) {
  const CompiledNlp nlp(tp::hs071());
  // An int for a real option, an integral double for an integer option, a string option.
  const SolveResult r =
      IpoptSolver({{"tol", 1}, {"max_iter", 100.0}, {"mu_strategy", std::string("adaptive")}})
          .solve(nlp, {});
  EXPECT_TRUE(r.success) << describe(r);
  EXPECT_NEAR(r.objective, tp::kHs071Objective, 1e-2);
}

TEST(IpoptSolver, RejectedOptionsNameTheOption) {
  const CompiledNlp nlp(tp::hs071());
  const std::vector<std::pair<SolverOptions, std::string>> cases = {
      {{{"no_such_option", 1}}, "Invalid_Option: 'no_such_option' is not an Ipopt option"},
      {{{"max_iter", std::string("ten")}}, "Invalid_Option: max_iter = \"ten\": option"},
      {{{"max_iter", 2.5}}, "Invalid_Option: max_iter = 2.5: option 'max_iter' takes an integer"},
      {{{"tol", -1.0}}, "Invalid_Option: tol = -1: value out of the option's range"},
      {{{"mu_strategy", std::string("fast")}},
       "Invalid_Option: mu_strategy = \"fast\": not one of the valid values (monotone, adaptive)"},
  };
  for (const auto& [options, expected] : cases) {
    testing::internal::CaptureStdout();
    const SolveResult r = IpoptSolver(options).solve(nlp, {});
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_TRUE(starts_with(r.status, expected)) << r.status;
    EXPECT_FALSE(r.success);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.x, nlp.nlp().x_start());  // the start, untouched
    EXPECT_EQ(r.lambda.size(), 2u);
    EXPECT_EQ(out, "");
  }
}

TEST(IpoptSolver, WrongStartSizeThrows) {
  const CompiledNlp nlp(tp::hs071());
  EXPECT_THROW(IpoptSolver().solve(nlp, {1.0, 2.0}), std::invalid_argument);
}

TEST(IpoptSolver, ConcurrentSolvesMatchSequential) {
  const IpoptSolver solver;
  const CompiledNlp hs_seq(tp::hs071()), rb_seq(tp::rosenbrock());
  const SolveResult hs_ref = solver.solve(hs_seq, {});
  const SolveResult rb_ref = solver.solve(rb_seq, {});

  // Two threads per problem, each with its own CompiledNlp, several solves each.
  constexpr int kThreads = 4, kSolves = 5;
  std::vector<CompiledNlp> nlps;
  for (int t = 0; t < kThreads; ++t) nlps.emplace_back(t % 2 ? tp::rosenbrock() : tp::hs071());
  std::vector<std::vector<SolveResult>> results(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < kSolves; ++k) results[t].push_back(solver.solve(nlps[t], {}));
    });
  }
  for (auto& thread : threads) thread.join();

  for (int t = 0; t < kThreads; ++t) {
    const SolveResult& ref = t % 2 ? rb_ref : hs_ref;
    for (const SolveResult& r : results[t]) {
      EXPECT_EQ(r.status, ref.status);
      EXPECT_EQ(r.iterations, ref.iterations);
      EXPECT_EQ(r.objective, ref.objective);
      EXPECT_EQ(r.x, ref.x);
      EXPECT_EQ(r.lambda, ref.lambda);
    }
  }
}

}  // namespace
}  // namespace isac
