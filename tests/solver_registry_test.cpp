// The solver registry and the conformance of every registered solver: the same problems
// through each (known optima reached, statuses on infeasible problems and refused problems,
// options checked by name).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <thread>

#include "fixtures.hpp"
#include "isac/design/design_keys.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/problems/testset/hock_schittkowski.hpp"
#include "isac/solvers/nlopt_solver.hpp"
#include "isac/solvers/solver_catalog.hpp"
#include "isac/solvers/solver_registry.hpp"
#include "test_problems.hpp"

namespace isac {
namespace {

using test::contains;

namespace tp = test_problems;

std::string invalid_argument_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

// The nlopt-* cases skip in a build configured with -DISAC_WITH_NLOPT=OFF.
#define SKIP_WITHOUT_NLOPT() \
  if (!nlopt_available()) GTEST_SKIP() << "built without NLopt (ISAC_WITH_NLOPT=OFF)"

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

TEST(SolverRegistry, NloptIsBuiltExactlyWhenConfigured) {
  // ISAC_WITH_NLOPT is ON by default; a build without it keeps the names and refuses them.
  EXPECT_EQ(nlopt_available(), ISAC_TEST_WITH_NLOPT == 1);
  EXPECT_EQ(solver_available("nlopt-slsqp"), nlopt_available());
  if (!nlopt_available()) {
    const std::string e = invalid_argument_of([] { make_solver("nlopt-slsqp"); });
    EXPECT_TRUE(contains(e, "solver 'nlopt-slsqp' needs NLopt")) << e;
  }
}

TEST(SolverRegistry, UnknownSolverNamesTheValidOnes) {
  const std::string e = invalid_argument_of([] { make_solver("snopt"); });
  EXPECT_TRUE(contains(e, "unknown solver 'snopt'")) << e;
  EXPECT_TRUE(contains(e, "ipopt, ipopt-lbfgs, nlopt-slsqp")) << e;
}

TEST(SolverRegistry, UnknownNloptOptionNamesTheOptionTheSolverAndTheAllowedNames) {
  SKIP_WITHOUT_NLOPT();
  for (const char* name : {"nlopt-slsqp", "nlopt-mma", "nlopt-ccsaq", "nlopt-auglag"}) {
    const std::string e = invalid_argument_of([&] { make_solver(name, {{"tol", 1e-6}}); });
    EXPECT_TRUE(contains(e, std::string("solver '") + name + "' has no option 'tol'")) << e;
    EXPECT_TRUE(contains(e, "allowed: tolerance, constraint_tolerance, max_iterations, xtol_rel"))
        << e;
    // An Ipopt option is no NLopt option.
    EXPECT_TRUE(contains(invalid_argument_of([&] {
                           make_solver(name, {{"max_cpu_time", 1.0}});
                         }),
                         "has no option 'max_cpu_time'"));
  }
}

TEST(SolverRegistry, UnknownOptionNamesTheOptionTheSolverAndTheAllowedNames) {
  std::string e = invalid_argument_of([] { make_solver("ipopt", {{"no_such_option", 1}}); });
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
  EXPECT_TRUE(make_solver("ipopt")->tests_first_order());
  SKIP_WITHOUT_NLOPT();
  for (const char* name : {"nlopt-slsqp", "nlopt-mma", "nlopt-ccsaq", "nlopt-auglag"}) {
    EXPECT_FALSE(make_solver(name)->uses_hessian()) << name;
    EXPECT_FALSE(make_solver(name)->tests_first_order()) << name;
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
  EXPECT_NO_THROW(check_design_solver(s));
  try {
    check_design_solver(load_scenario("", {"design.solver=snopt"}));
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_TRUE(contains(e.what(), "design.solver")) << e.what();
    EXPECT_TRUE(contains(e.what(), "\"nlopt-auglag\"")) << e.what();
  }
}

// Every Hock-Schittkowski problem of the library through every solver that takes it, from the
// standard start, at the solver's default tolerances: the published optimum is reached
// (objective within 1e-5 relative; x* within 1e-3, 3e-3 for AUGLAG, whose x10 on HS113 ends
// 2e-3 off at f within 3e-7; feasible within 1e-7 for Ipopt (its constr_viol_tol is 1e-4, its
// interior point ends 1e-8 to 6e-8 outside), 1e-8 for SLSQP and AUGLAG (their
// constraint_tolerance), 1e-5 for MMA and CCSAQ, which end just outside the constraints), with
// success reported. MMA and CCSAQ take no
// equalities (refused: tested below). The measured exceptions are listed, with what happens.
TEST(SolverConformance, PublishedOptimaAreReachedByEverySolverThatTakesTheProblem) {
  const std::set<std::pair<std::string, std::string>> exceptions = {
      // A local minimum, f = -13 at (0, 3, 4, 0) (the collection notes several).
      {"ipopt", "hs044"},
      // FTOL_REACHED at f = 690.6, not stationary (the certificate: stationarity 1).
      {"nlopt-slsqp", "hs100"},
      // Rosenbrock's valley: MMA and CCSAQ crawl, MAXEVAL_REACHED at f = 4e-6 and 3e-5.
      {"nlopt-mma", "hs001"},
      {"nlopt-ccsaq", "hs001"},
      // CCSAQ: XTOL_REACHED at f = -0.6925, not stationary; and 1.4e-5 outside a constraint.
      {"nlopt-ccsaq", "hs010"},
      {"nlopt-ccsaq", "hs044"},
  };
  int checked = 0;
  for (const std::string& solver : solver_names()) {
    if (!solver_available(solver)) continue;
    const bool outside = solver == "nlopt-mma" || solver == "nlopt-ccsaq";
    for (const HsProblem& p : hock_schittkowski_problems()) {
      const Nlp nlp = p.build();
      const bool has_equality = [&] {
        for (int i = 0; i < nlp.n_constraints(); ++i) {
          if (nlp.g_lower()[i] == nlp.g_upper()[i]) return true;
        }
        return false;
      }();
      if (outside && has_equality) continue;
      if (exceptions.count({solver, std::string(p.name)})) continue;
      const SolveResult r = run(solver, nlp);
      SCOPED_TRACE(solver + " on " + std::string(p.name) + ": " + describe(r));
      EXPECT_TRUE(r.success);
      EXPECT_NEAR(r.objective, p.f_star, 1e-5 * std::max(1.0, std::abs(p.f_star)));
      for (std::size_t i = 0; i < p.x_star.size(); ++i) {
        EXPECT_NEAR(r.x[i], p.x_star[i], solver == "nlopt-auglag" ? 3e-3 : 1e-3) << i;
      }
      EXPECT_LE(r.max_violation, outside ? 1e-5 : solver.rfind("ipopt", 0) == 0 ? 1e-7 : 1e-8);
      EXPECT_GT(r.evaluations.objective, 0);
      EXPECT_EQ(r.evaluations.hessian > 0, solver == "ipopt");
      ++checked;
    }
  }
  EXPECT_EQ(checked, nlopt_available() ? 92 : 37);  // the pairs above, less the exceptions
}

TEST(SolverConformance, TwoSidedConstraintsAreSplitIntoBothSides) {
  // The band 0.5 <= x + y <= 1: targets above it end on the upper side, below it on the
  // lower side, inside it at the target.
  for (const std::string& name : solver_names()) {
    if (!solver_available(name)) continue;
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
  SKIP_WITHOUT_NLOPT();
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
    if (!solver_available(name)) continue;
    const SolveResult r = run(name, tp::infeasible(), {{"max_iterations", 200}});
    EXPECT_FALSE(r.success) << name << ": " << describe(r);
    EXPECT_GT(r.max_violation, 0.5) << name;
  }
}

// What each solver says, measured: Ipopt sees the iterates diverge (MUMPS) or f run away past
// -1e15 within its limit (LDL^T, below); the others run into their
// limit or fail, with f from -1e2 (ipopt-lbfgs, 200 iterations) to -1e40; none calls it a
// success.
TEST(SolverConformance, UnboundedProblemsAreNotSuccesses) {
  const std::map<std::string, std::string> expected = {
      {"ipopt", "Diverging_Iterates"},          {"ipopt-lbfgs", "Maximum_Iterations_Exceeded"},
      {"nlopt-slsqp", "NLOPT_FAILURE"},         {"nlopt-mma", "NLOPT_MAXEVAL_REACHED"},
      {"nlopt-ccsaq", "NLOPT_MAXEVAL_REACHED"}, {"nlopt-auglag", "NLOPT_FAILURE"}};
  for (const std::string& name : solver_names()) {
    if (!solver_available(name)) continue;
    const SolveResult r = run(name, tp::unbounded(), {{"max_iterations", 200}});
    SCOPED_TRACE(name + ": " + describe(r));
    EXPECT_FALSE(r.success);
    // Ipopt on its default linear solver (the project's LDL^T) runs away more slowly than
    // with MUMPS: at the 200-iteration limit f is about -1.5e18 but |x| is not yet at Ipopt's
    // diverging_iterates_tol (1e20). Either status says unbounded only with f running away.
    if (name == "ipopt" && contains(r.status, "Maximum_Iterations_Exceeded")) {
      EXPECT_LT(r.objective, -1e15);
      continue;
    }
    EXPECT_TRUE(contains(r.status, expected.at(name))) << "expected " << expected.at(name);
  }
}

TEST(SolverConformance, EvaluationLimitIsNotASuccess) {
  SKIP_WITHOUT_NLOPT();
  for (const char* name : {"nlopt-slsqp", "nlopt-auglag"}) {
    const SolveResult r = run(name, tp::rosenbrock(), {{"max_iterations", 5}});
    EXPECT_FALSE(r.success) << describe(r);
    EXPECT_TRUE(contains(r.status, "NLOPT_MAXEVAL_REACHED")) << r.status;
  }
}

TEST(SolverConformance, NloptReturnsNoMultipliersAndIgnoresThemInAWarmStart) {
  SKIP_WITHOUT_NLOPT();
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
    if (!solver_available(name)) continue;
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
  SKIP_WITHOUT_NLOPT();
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
