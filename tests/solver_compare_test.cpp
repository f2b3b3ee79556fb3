// The problem set (problems/testset/problem_set.hpp, problems/testset/hock_schittkowski.hpp) and
// the comparison driver of `isac compare` (estimation/studies/solver_compare.hpp) on a tiny subset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "isac/estimation/studies/solver_compare.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario.hpp"
#include "isac/problems/testset/hock_schittkowski.hpp"
#include "isac/problems/testset/problem_set.hpp"
#include "isac/solvers/solver_registry.hpp"

namespace isac {
namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ProblemSet, HasHs071AndTenMoreHockSchittkowskiProblemsAndTheStageSizes) {
  int hs = 0;
  std::set<std::string> names;
  for (const ProblemEntry& e : problem_set()) {
    EXPECT_TRUE(names.insert(e.name).second) << "duplicate " << e.name;
    EXPECT_EQ(e.name.find(','), std::string::npos);
    if (e.family == "hock-schittkowski") ++hs;
    EXPECT_EQ(e.build().name(), e.name) << "the Nlp is named as the entry";
  }
  EXPECT_TRUE(names.count("hs071"));
  EXPECT_GE(hs, 11);
  for (const int n : {25, 80, 400}) {
    EXPECT_TRUE(names.count("stage-n" + std::to_string(n) + "-eta0.8")) << n;
  }
  EXPECT_THROW(problem_set_entry("hs999"), std::invalid_argument);
}

// The transcription of every problem checked against its published solution: x* is feasible
// and f(x*) is f* (to the digits published).
TEST(ProblemSet, PublishedMinimisersAreFeasibleAndGiveThePublishedOptimum) {
  for (const HsProblem& p : hock_schittkowski_problems()) {
    SCOPED_TRACE(std::string(p.name));
    const Nlp nlp = p.build();
    ASSERT_EQ(nlp.name(), p.name);
    ASSERT_EQ(static_cast<int>(p.x_star.size()), nlp.n_variables());
    const CompiledNlp c(nlp, {.hessian = false});
    // x* has 7 significant digits (HS113: constraints of size 100 then miss by 1.2e-5).
    EXPECT_LE(c.max_violation(p.x_star.data()), 2e-5);
    EXPECT_NEAR(c.objective(p.x_star.data()), p.f_star, 1e-6 * std::max(1.0, std::abs(p.f_star)));
  }
}

TEST(ProblemSet, StageProblemsHaveEnergyForTheirSize) {
  for (const ProblemEntry& e : problem_set()) {
    if (e.family != "stage") continue;
    ASSERT_TRUE(e.stage) << e.name;
    const int n = e.stage->n_waypoints;
    EXPECT_GE(e.stage->energy_budgets_j.at(0),
              1.25 * least_stage_energy_j(default_scenario().uav, n) - 1e-6)
        << e.name;
    EXPECT_GT(e.objective_scale, 0.0);
    const Nlp nlp = e.build();
    EXPECT_EQ(nlp.n_variables(), 2 * n);
    // The straight start is feasible (the designers' start).
    const CompiledNlp c(nlp, {.hessian = false});
    EXPECT_LE(c.max_violation(nlp.x_start().data()), 1e-6) << e.name;
  }
}

TEST(ProblemSet, DocsTableNamesEveryProblem) {
  const std::string doc = read_text(std::filesystem::path(ISAC_SOURCE_DIR) / "docs" / "SOLVERS.md");
  for (const std::string& name : problem_set_names()) {
    EXPECT_NE(doc.find("| `" + name + "` |"), std::string::npos)
        << "docs/SOLVERS.md has no problem-table row for " << name;
  }
}

TEST(Compare, StartsAreDeterministicPerturbationsWithinTheBounds) {
  const std::vector<double> x0 = {1.0, 5.0, 5.0, 1.0};
  const std::vector<double> lo(4, 1.0), hi(4, 5.0);
  EXPECT_EQ(compare_start("hs071", x0, lo, hi, 0), x0);
  const std::vector<double> a = compare_start("hs071", x0, lo, hi, 1);
  EXPECT_EQ(a, compare_start("hs071", x0, lo, hi, 1));
  EXPECT_NE(a, compare_start("hs071", x0, lo, hi, 2));
  EXPECT_NE(a, compare_start("hs035", x0, lo, hi, 1));
  EXPECT_NE(a, x0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_GE(a[i], lo[i]);
    EXPECT_LE(a[i], hi[i]);
    EXPECT_LE(std::abs(a[i] - x0[i]), 0.1 * std::max(1.0, std::abs(x0[i])) + 1e-12);
  }
}

TEST(Compare, UnknownNamesAreRefusedWithTheValidOnes) {
  CompareOptions o;
  o.problems = {"hs999"};
  try {
    run_comparison(o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown problem 'hs999'; valid: hs001"),
              std::string::npos)
        << e.what();
  }
  o.problems = {"hs035"};
  o.solvers = {"snopt"};
  try {
    run_comparison(o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown solver 'snopt'; valid: ipopt"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("sca"), std::string::npos) << e.what();
  }
}

TEST(Compare, ScaAloneOnHockSchittkowskiProblemsIsRefused) {
  CompareOptions o;
  o.problems = {"hs071"};
  o.solvers = {"sca"};
  EXPECT_THROW(run_comparison(o), std::invalid_argument);
}

// Two problems through two solvers from two starts: every solve certified and counted.
TEST(Compare, TinyComparisonCertifiesEverySolveAndProfilesIt) {
  CompareOptions o;
  o.problems = {"hs035", "hs071"};
  const std::string second = solver_available("nlopt-slsqp") ? "nlopt-slsqp" : "ipopt-lbfgs";
  o.solvers = {"ipopt", second};
  o.starts = 2;
  const std::vector<CompareRow> rows = run_comparison(o);
  ASSERT_EQ(rows.size(), 8u);
  for (const CompareRow& r : rows) {
    SCOPED_TRACE(r.problem + " " + r.solver + " start " + std::to_string(r.start) + ": " +
                 r.status);
    EXPECT_TRUE(r.success);
    EXPECT_TRUE(r.solved) << r.verdict << " relative error " << r.relative_error;
    EXPECT_EQ(r.verdict, "strict-local-minimum");
    EXPECT_LE(r.relative_error, o.objective_tolerance);
    EXPECT_GT(r.evaluations, 0);
    EXPECT_GT(r.wall_s, 0.0);
  }
  const std::string csv = compare_csv(rows);
  EXPECT_EQ(csv.rfind("problem,solver,start,status,objective,verdict,iterations,evaluations,"
                      "wall_s,",
                      0),
            0u)
      << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);

  const std::vector<PerformanceProfile> profiles = performance_profiles(rows);
  ASSERT_EQ(profiles.size(), 4u);  // one family, two metrics, two solvers
  for (const PerformanceProfile& p : profiles) {
    EXPECT_EQ(p.instances, 4);
    EXPECT_EQ(p.tau.front(), 1.0);
    EXPECT_DOUBLE_EQ(p.fraction.back(), 1.0);  // every instance solved
    for (std::size_t i = 1; i < p.tau.size(); ++i) {
      EXPECT_GT(p.tau[i], p.tau[i - 1]);
      EXPECT_GE(p.fraction[i], p.fraction[i - 1]);
    }
  }
  // On each instance one of the two was the fastest: their fractions at tau = 1 add up to at
  // least 1.
  double at_one = 0.0;
  for (const PerformanceProfile& p : profiles) {
    if (p.metric == "evaluations") at_one += p.fraction.front();
  }
  EXPECT_GE(at_one, 1.0);
}

TEST(Compare, ProfilesCountUnsolvedInstancesAsFailures) {
  CompareRow a;
  a.problem = "p";
  a.family = "f";
  a.solver = "s1";
  a.solved = true;
  a.evaluations = 10;
  a.wall_s = 1.0;
  CompareRow b = a;
  b.solver = "s2";
  b.evaluations = 40;
  CompareRow c = a;
  c.start = 1;
  c.solved = false;
  CompareRow d = b;
  d.start = 1;
  const std::vector<PerformanceProfile> ps = performance_profiles({a, b, c, d});
  for (const PerformanceProfile& p : ps) {
    if (p.metric != "evaluations") continue;
    if (p.solver == "s1") {
      EXPECT_EQ(p.tau, std::vector<double>({1.0}));
      EXPECT_EQ(p.fraction, std::vector<double>({0.5}));  // start 1 not solved
    } else {
      EXPECT_EQ(p.tau, std::vector<double>({1.0, 4.0}));
      EXPECT_EQ(p.fraction, std::vector<double>({0.5, 1.0}));
    }
  }
}

TEST(Compare, CsvQuotesStatusTextWithCommas) {
  CompareRow r;
  r.problem = "hs071";
  r.family = "hock-schittkowski";
  r.solver = "ipopt";
  r.status = "A, then \"B\"\n";
  r.verdict = "not-kkt";
  const std::string csv = compare_csv({r});
  EXPECT_NE(csv.find("\"A, then \"\"B\"\" \""), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2);
}

}  // namespace
}  // namespace isac
