// The solver registry and the conformance of every registered solver: the same problems
// through each (known optima reached, statuses on infeasible problems and refused problems,
// options checked by name).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <thread>

#include "isac/problems/scenario_io.hpp"
#include "isac/problems/solver_catalog.hpp"
#include "isac/solvers/nlopt_solver.hpp"
#include "isac/solvers/solver_registry.hpp"
#include "test_problems.hpp"

namespace isac {
namespace {

namespace tp = test_problems;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string invalid_argument_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

SolveResult run(const std::string& solver, const Nlp& nlp, const SolverOptions& options = {}) {
  const std::unique_ptr<NlpSolver> s = make_solver(solver, options);
  const CompiledNlp compiled(nlp, {.hessian = s->uses_hessian()});
  return s->solve(compiled, {});
}

TEST(SolverRegistry, EveryCatalogNameMakesASolverOfThatName) {
  ASSERT_FALSE(solver_catalog().empty());
  for (const std::string& name : solver_names()) {
    if (!solver_available(name)) continue;
    const std::unique_ptr<NlpSolver> s = make_solver(name);
    EXPECT_EQ(s->name(), name);
    EXPECT_TRUE(s->thread_safe()) << name;
  }
  EXPECT_EQ(solver_names().front(), "ipopt");
}

TEST(SolverRegistry, NloptIsBuiltByDefault) {
  // ISAC_WITH_NLOPT is ON by default; the test suite runs on the default build.
  EXPECT_TRUE(nlopt_available());
  EXPECT_TRUE(solver_available("nlopt-slsqp"));
}

TEST(SolverRegistry, UnknownSolverNamesTheValidOnes) {
  const std::string e = invalid_argument_of([] { make_solver("snopt"); });
  EXPECT_TRUE(contains(e, "unknown solver 'snopt'")) << e;
  EXPECT_TRUE(contains(e, "ipopt, ipopt-lbfgs, nlopt-slsqp")) << e;
}

TEST(SolverRegistry, UnknownOptionNamesTheOptionTheSolverAndTheAllowedNames) {
  std::string e = invalid_argument_of([] { make_solver("nlopt-slsqp", {{"tol", 1e-6}}); });
  EXPECT_TRUE(contains(e, "solver 'nlopt-slsqp' has no option 'tol'")) << e;
  EXPECT_TRUE(contains(e, "allowed: tolerance, constraint_tolerance, max_iterations, xtol_rel"))
      << e;
  e = invalid_argument_of([] { make_solver("ipopt", {{"no_such_option", 1}}); });
  EXPECT_TRUE(contains(e, "solver 'ipopt' has no option 'no_such_option'")) << e;
  EXPECT_TRUE(contains(e, "any Ipopt option")) << e;
  // Ipopt's own names and the generic ones both pass.
  EXPECT_NO_THROW(
      make_solver("ipopt", {{"mu_strategy", std::string("adaptive")}, {"tolerance", 1e-6}}));
  e = invalid_argument_of([] {
    make_solver("ipopt-lbfgs", {{"hessian_approximation", std::string("exact")}});
  });
  EXPECT_TRUE(contains(e, "ipopt-lbfgs' fixes hessian_approximation")) << e;
}

TEST(SolverRegistry, HessianUseIsDeclared) {
  EXPECT_TRUE(make_solver("ipopt")->uses_hessian());
  EXPECT_FALSE(make_solver("ipopt-lbfgs")->uses_hessian());
  for (const char* name : {"nlopt-slsqp", "nlopt-mma", "nlopt-ccsaq", "nlopt-auglag"}) {
    EXPECT_FALSE(make_solver(name)->uses_hessian()) << name;
  }
}

TEST(SolverRegistry, GenericAndIpoptSpellingsOfOneOptionConflict) {
  const SolveResult r = run("ipopt", tp::hs071(), {{"tolerance", 1e-6}, {"tol", 1e-6}});
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(contains(r.status, "Invalid_Option: 'tolerance' and 'tol' are the same option"))
      << r.status;
}

TEST(SolverRegistry, DesignSolverKeyTakesTheCatalogNames) {
  const Scenario s = load_scenario("", {"design.solver=nlopt-slsqp"});
  EXPECT_EQ(s.design.solver, "nlopt-slsqp");
  try {
    load_scenario("", {"design.solver=snopt"});
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_TRUE(contains(e.what(), "design.solver")) << e.what();
    EXPECT_TRUE(contains(e.what(), "\"nlopt-auglag\"")) << e.what();
  }
}

// A problem, a solver, and what it must reach.
struct Case {
  const char* solver;
  Nlp (*problem)();
  double objective;
  std::vector<double> x;  // empty: not checked
};

TEST(SolverConformance, KnownOptimaAreReached) {
  const std::vector<double> hs071x(tp::kHs071X.begin(), tp::kHs071X.end());
  const std::vector<double> hs043x(tp::kHs043X.begin(), tp::kHs043X.end());
  const std::vector<double> hs076x(tp::kHs076X.begin(), tp::kHs076X.end());
  const std::vector<double> hs035x = {4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0};
  const std::vector<Case> cases = {
      {"ipopt", tp::hs071, tp::kHs071Objective, hs071x},
      {"ipopt-lbfgs", tp::hs071, tp::kHs071Objective, hs071x},
      {"nlopt-slsqp", tp::hs071, tp::kHs071Objective, hs071x},
      {"nlopt-auglag", tp::hs071, tp::kHs071Objective, hs071x},
      {"nlopt-slsqp", tp::hs006, 0.0, {1.0, 1.0}},
      {"nlopt-auglag", tp::hs006, 0.0, {1.0, 1.0}},
      {"nlopt-slsqp", tp::hs028, 0.0, {0.5, -0.5, 0.5}},
      {"nlopt-auglag", tp::hs028, 0.0, {0.5, -0.5, 0.5}},
      {"ipopt", tp::hs035, 1.0 / 9.0, hs035x},
      {"nlopt-slsqp", tp::hs035, 1.0 / 9.0, hs035x},
      {"nlopt-mma", tp::hs035, 1.0 / 9.0, hs035x},
      {"nlopt-ccsaq", tp::hs035, 1.0 / 9.0, hs035x},
      {"nlopt-auglag", tp::hs035, 1.0 / 9.0, hs035x},
      {"ipopt", tp::hs043, -44.0, hs043x},
      {"nlopt-slsqp", tp::hs043, -44.0, hs043x},
      {"nlopt-mma", tp::hs043, -44.0, hs043x},
      {"nlopt-ccsaq", tp::hs043, -44.0, hs043x},
      {"nlopt-auglag", tp::hs043, -44.0, hs043x},
      {"ipopt", tp::hs076, -4.681818181, hs076x},
      {"nlopt-slsqp", tp::hs076, -4.681818181, hs076x},
      {"nlopt-mma", tp::hs076, -4.681818181, hs076x},
      {"nlopt-ccsaq", tp::hs076, -4.681818181, hs076x},
      {"nlopt-auglag", tp::hs076, -4.681818181, hs076x},
  };
  for (const Case& c : cases) {
    const Nlp nlp = c.problem();
    const SolveResult r = run(c.solver, nlp);
    SCOPED_TRACE(std::string(c.solver) + " on " + nlp.name() + ": " + describe(r));
    EXPECT_TRUE(r.success);
    EXPECT_NEAR(r.objective, c.objective, 1e-5 * std::max(1.0, std::abs(c.objective)));
    for (std::size_t i = 0; i < c.x.size(); ++i) EXPECT_NEAR(r.x[i], c.x[i], 1e-3);
    EXPECT_LE(r.max_violation, 1e-5);
    EXPECT_GT(r.evaluations.objective, 0);
    EXPECT_EQ(r.evaluations.hessian > 0, c.solver == std::string("ipopt"));
  }
}

TEST(SolverConformance, TwoSidedConstraintsAreSplitIntoBothSides) {
  // The band 0.5 <= x + y <= 1: targets above it end on the upper side, below it on the
  // lower side, inside it at the target.
  for (const std::string& name : solver_names()) {
    const std::unique_ptr<NlpSolver> s = make_solver(name);
    CompiledNlp nlp(tp::two_sided_band(), {.hessian = s->uses_hessian()});
    for (const double p : {2.0, -1.0, 0.4}) {
      nlp.set_parameter(0, p);
      const SolveResult r = s->solve(nlp, {});
      const double expected = std::clamp(p, 0.25, 0.5);
      SCOPED_TRACE(name + " at p = " + std::to_string(p) + ": " + describe(r));
      EXPECT_TRUE(r.success);
      EXPECT_NEAR(r.x[0], expected, 1e-5);
      EXPECT_NEAR(r.x[1], expected, 1e-5);
    }
  }
}

TEST(SolverConformance, MmaAndCcsaqRefuseEqualitiesBeforeEvaluating) {
  for (const char* name : {"nlopt-mma", "nlopt-ccsaq"}) {
    const SolveResult r = run(name, tp::hs071());
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(contains(
        r.status, std::string("Invalid_Problem: ") + name + " takes no equality constraints"))
        << r.status;
    EXPECT_TRUE(contains(r.status, "'sum_of_squares'")) << r.status;
    EXPECT_EQ(r.evaluations.objective, 0);
    EXPECT_EQ(r.x, tp::hs071().x_start());
  }
}

TEST(SolverConformance, InfeasibleProblemsAreNotSuccesses) {
  for (const std::string& name : solver_names()) {
    const SolveResult r = run(name, tp::infeasible(), {{"max_iterations", 200}});
    EXPECT_FALSE(r.success) << name << ": " << describe(r);
    EXPECT_GT(r.max_violation, 0.5) << name;
  }
}

TEST(SolverConformance, EvaluationLimitIsNotASuccess) {
  for (const char* name : {"nlopt-slsqp", "nlopt-auglag"}) {
    const SolveResult r = run(name, tp::rosenbrock(), {{"max_iterations", 5}});
    EXPECT_FALSE(r.success) << describe(r);
    EXPECT_TRUE(contains(r.status, "NLOPT_MAXEVAL_REACHED")) << r.status;
  }
}

TEST(SolverConformance, NloptReturnsNoMultipliersAndIgnoresThemInAWarmStart) {
  const std::unique_ptr<NlpSolver> s = make_solver("nlopt-slsqp");
  const CompiledNlp nlp(tp::hs071(), {.hessian = false});
  const SolveResult cold = s->solve(nlp, {});
  ASSERT_TRUE(cold.success) << describe(cold);
  EXPECT_FALSE(cold.has_multipliers());
  const WarmStart warm{cold.x, {-0.5, 0.2}, {1.0, 0, 0, 0}, {0, 0, 0, 0}};
  const SolveResult again = s->solve_warm(nlp, warm);
  EXPECT_TRUE(again.success) << describe(again);
  EXPECT_LT(again.evaluations.objective, cold.evaluations.objective);
  EXPECT_THROW(s->solve_warm(nlp, {cold.x, {1.0}, {}, {}}), std::invalid_argument);
  EXPECT_THROW(s->solve(nlp, {1.0}), std::invalid_argument);
}

TEST(SolverConformance, ObjectiveScaleHintLeavesTheSolutionAlone) {
  for (const std::string& name : solver_names()) {
    const std::unique_ptr<NlpSolver> s = make_solver(name);
    const CompiledNlp nlp(tp::hs035(), {.hessian = s->uses_hessian()});
    SolveRequest request;
    request.hints.objective_scale = 100.0;
    const SolveResult r = s->solve_request(nlp, request);
    EXPECT_TRUE(r.success) << name << ": " << describe(r);
    EXPECT_NEAR(r.objective, 1.0 / 9.0, 1e-5) << name;  // reported unscaled
  }
}

TEST(SolverConformance, ConcurrentNloptSolvesMatchSequential) {
  const std::unique_ptr<NlpSolver> s = make_solver("nlopt-slsqp");
  const CompiledNlp ref_nlp(tp::hs071(), {.hessian = false});
  const SolveResult ref = s->solve(ref_nlp, {});
  std::vector<CompiledNlp> nlps(4, ref_nlp);
  std::vector<SolveResult> results(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] { results[t] = s->solve(nlps[t], {}); });
  }
  for (auto& t : threads) t.join();
  for (const SolveResult& r : results) {
    EXPECT_EQ(r.x, ref.x);
    EXPECT_EQ(r.iterations, ref.iterations);
  }
}

}  // namespace
}  // namespace isac
