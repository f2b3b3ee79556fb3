// The stage solve engine's speed options (issue 8, item 3): the project's LDL^T behind
// Ipopt's MA27 interface (solvers/ldl_kkt), its MUMPS retry, and the reused compiled direct
// NLP and SCA subproblem (design/stage_nlp_cache.hpp). Each option must give successful, exactly
// feasible designs that agree with the plain method; nothing here is timed.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/design/stage_nlp_cache.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_sca_problem.hpp"
#include "isac/solvers/ipopt_solver.hpp"
#include "isac/solvers/sca_solver.hpp"
#include "test_problems.hpp"

namespace isac {
namespace {
using test::first_stage;

using test::default_constants;

namespace tp = test_problems;

MultiUavStage stage(int n, double eta) {
  MultiUavStage setup = first_stage();
  setup.n_waypoints = n;
  setup.eta = eta;
  return setup;
}

// Another stage of the same shape as `first`: another start, budget and estimate, and two
// earlier waypoints, the second a hovering point.
MultiUavStage later_stage(const MultiUavStage& first) {
  MultiUavStage later = first;
  later.starts = {{700.0, 600.0}};
  later.energy_budgets_j[0] = 0.7 * first.energy_budgets_j[0];
  later.target_estimates[0] = {1000.0, 800.0};
  later.earlier_waypoints = 2;
  later.earlier_fims = {
      fim_of_points(later.scene, later.uavs[0], {{400.0, 380.0}}, later.target_estimates[0])};
  later.earlier_rate_sums_bps = {
      rate_sum_bps(later.scene, later.uavs[0], {{300.0, 300.0}, {400.0, 380.0}})};
  return later;
}

void expect_exactly_feasible(const ModelConstants& k, const MultiUavStage& setup,
                             const StageDesign& d, const std::string& what) {
  ASSERT_EQ(static_cast<int>(d.waypoints().size()), setup.n_waypoints) << what;
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(setup, d.paths);
  EXPECT_TRUE(d.success) << what << ": " << d.status;
  EXPECT_FALSE(d.fell_back) << what;
  EXPECT_EQ(d.status.find("Iteration_Limit"), std::string::npos) << what << ": " << d.status;
  EXPECT_TRUE(m.feasible) << what << ": violation " << m.max_relative_violation;
  EXPECT_LE(m.energy_j[0], setup.energy_budgets_j[0] + kEnergyMarginJ) << what;
  EXPECT_LE(m.max_speed_mps[0], k.vmax_mps * (1.0 + kFeasibilityTolerance)) << what;
}

// Both methods with the LDL^T and with MUMPS: successful, exactly feasible, the same optimum.
TEST(LdlKkt, StageDesignsMatchMumps) {
  const ModelConstants k = default_constants();
  for (const double eta : {0.0, 0.5, 1.0}) {
    const MultiUavStage setup = stage(25, eta);
    for (const std::string method : {"sca", "direct"}) {
      DesignOptions ldl, mumps;
      ldl.solver_options["linear_solver"] = std::string("ldl");
      mumps.solver_options["linear_solver"] = std::string("mumps");
      const StageDesign a = make_stage_designer(method, ldl)->design(setup);
      const StageDesign b = make_stage_designer(method, mumps)->design(setup);
      const std::string what = method + " eta " + std::to_string(eta);
      expect_exactly_feasible(k, setup, a, what + " (ldl)");
      expect_exactly_feasible(k, setup, b, what + " (mumps)");
      EXPECT_NEAR(a.metrics.objective, b.metrics.objective, 1e-5 * std::abs(b.metrics.objective))
          << what;
    }
  }
}

// The reused compiled NLP gives the designs a fresh one gives, and is built once per shape.
TEST(DirectNlpReuse, SameDesignsAndOneBuildPerShape) {
  const ModelConstants k = default_constants();
  DesignOptions fresh;
  fresh.reuse_compiled_nlp = false;
  const auto reuse = make_stage_designer("direct", {});
  const auto plain = make_stage_designer("direct", fresh);
  MultiUavStage first = stage(25, 0.5);
  const MultiUavStage later = later_stage(first);
  const int builds0 = direct_stage_nlp_builds();
  for (const MultiUavStage& setup : {first, later, first}) {
    const StageDesign a = reuse->design(setup);
    const StageDesign b = plain->design(setup);
    expect_exactly_feasible(k, setup, a, "reused");
    expect_exactly_feasible(k, setup, b, "fresh");
    EXPECT_NEAR(a.metrics.objective, b.metrics.objective, 1e-9 * std::abs(b.metrics.objective));
  }
  EXPECT_LE(direct_stage_nlp_builds() - builds0, 1);  // one shape (0 if built before)
  MultiUavStage shorter = first;
  shorter.n_waypoints = 20;
  const int builds1 = direct_stage_nlp_builds();
  expect_exactly_feasible(k, shorter, reuse->design(shorter), "N = 20");
  EXPECT_EQ(direct_stage_nlp_builds() - builds1, 1);
}

// Bit for bit: the reused subproblem is the same graph, compiled the same way, with every
// parameter and the start set as a new build sets them, so Ipopt sees the same numbers.
void expect_same_design(const StageDesign& a, const StageDesign& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.success, b.success) << what;
  EXPECT_EQ(a.iterations, b.iterations) << what;
  EXPECT_EQ(a.inner_iterations, b.inner_iterations) << what;
  EXPECT_EQ(a.objective_history, b.objective_history) << what;
  EXPECT_EQ(a.crb_history, b.crb_history) << what;
  EXPECT_EQ(a.rate_history, b.rate_history) << what;
  ASSERT_EQ(a.waypoints().size(), b.waypoints().size()) << what;
  for (std::size_t i = 0; i < a.waypoints().size(); ++i) {
    EXPECT_EQ(a.waypoints()[i][0], b.waypoints()[i][0]) << what << ", waypoint " << i;
    EXPECT_EQ(a.waypoints()[i][1], b.waypoints()[i][1]) << what << ", waypoint " << i;
  }
}

// The reused compiled SCA subproblem gives bitwise the designs a new one per design gives
// (DesignOptions::reuse_compiled_nlp false, the path before the cache), over stages that
// differ in start, budget, estimate, earlier path, objective form (a rate floor and a CRB cap
// the start path misses: phase-1 designs of another shape first) and length, and builds each
// shape once: a second pass over the same stages builds nothing.
TEST(ScaSubproblemReuse, BitwiseSameDesignsAndOneBuildPerShape) {
  const ModelConstants k = default_constants();
  DesignOptions fresh;
  fresh.reuse_compiled_nlp = false;
  const auto reuse = make_stage_designer("sca", {});
  const auto plain = make_stage_designer("sca", fresh);
  const MultiUavStage first = stage(25, 0.5);
  const MultiUavStage later = later_stage(first);
  // A floor and a cap the start path misses (so the constrained stages make their phase-1
  // designs, of another shape, first).
  const auto at_start = [&](const MultiUavStage& setup) {
    return evaluate_multi_uav_stage(setup, design_start_paths(setup));
  };
  MultiUavStage floor = later;
  floor.objective = DesignObjective::rate_floor;
  floor.rate_floor_bps = 1.05 * at_start(later).rate_mean_bps;
  MultiUavStage cap = first;
  cap.objective = DesignObjective::crb_cap;
  cap.crb_cap_m2 = 0.5 * at_start(cap).sensing_m2;
  ASSERT_FALSE(at_start(floor).constraint_met);
  ASSERT_FALSE(at_start(cap).constraint_met);
  MultiUavStage shorter = later;
  shorter.n_waypoints = 12;
  shorter.eta = 0.8;
  const std::vector<std::pair<std::string, MultiUavStage>> stages{{"first", first},
                                                                  {"later", later},
                                                                  {"rate floor", floor},
                                                                  {"CRB cap", cap},
                                                                  {"N = 12", shorter}};
  const int before_first = sca_stage_problem_builds();
  bool floor_constrained = false, cap_constrained = false;
  for (const auto& [what, setup] : stages) {
    const StageDesign b = plain->design(setup);
    const StageDesign a = reuse->design(setup);
    expect_exactly_feasible(k, setup, a, what);
    EXPECT_FALSE(a.infeasible) << what << ": " << a.status;
    expect_same_design(a, b, what);
    if (what == "rate floor")
      floor_constrained = a.status.find("started from") != std::string::npos;
    if (what == "CRB cap") cap_constrained = a.status.find("started from") != std::string::npos;
  }
  EXPECT_TRUE(floor_constrained);
  EXPECT_TRUE(cap_constrained);
  // Four shapes (N = 25: weighted, rate-floor, crb-cap; N = 12: weighted), fewer when an
  // earlier test on this thread built them; reuse off builds in the design, not the cache.
  EXPECT_LE(sca_stage_problem_builds() - before_first, 4);
  // Second pass, reuse only: every shape is cached now, and the designs are the same again.
  const int before_second = sca_stage_problem_builds();
  for (const auto& [what, setup] : stages) {
    const StageDesign a = reuse->design(setup);
    const StageDesign again = reuse->design(setup);
    expect_same_design(a, again, what + " (second pass)");
  }
  EXPECT_EQ(sca_stage_problem_builds() - before_second, 0);
}

// A problem of another shape is refused by name, not silently reused.
TEST(ScaSubproblemReuse, RebindToAnotherShapeAndAMismatchedSubproblemAreRefused) {
  const MultiUavStage twelve = stage(12, 0.5), thirteen = stage(13, 0.5);
  const std::vector<Vec2> path12 = test::straight_path(twelve);
  const std::vector<Vec2> path13 = test::straight_path(thirteen);
  MultiUavScaProblem problem(twelve, {path12});
  try {
    problem.rebind(thirteen, {path13});
    FAIL() << "rebind to 13 waypoints accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shape"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("differs"), std::string::npos) << e.what();
  }
  MultiUavStage floor = twelve;
  floor.objective = DesignObjective::rate_floor;
  EXPECT_THROW(problem.rebind(floor, {path12}), std::invalid_argument);
  const MultiUavScaProblem other(thirteen, {path13});
  CompiledNlp wrong(other.subproblem());
  const IpoptSolver inner;
  EXPECT_THROW(ScaSolver().solve(problem, wrong, inner), std::invalid_argument);
}

}  // namespace
}  // namespace isac
