// Relative bounds and the lexicographic ends of a mission front (issue 21 item 3):
// design.crb_cap_factor (a cap of k times the stage's own sensing-only CRB~, the mirror of
// design.rate_floor_fraction), a bound held from the previous stage (MultiUavStage::held_bound:
// the mission horizon spends a lexicographic slack once, not once per stage), the plan whose
// extreme design sets the tighter bound, and isac pareto's ends completed lexicographically.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/estimation/studies/pareto.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {
using test::contains;
using test::first_stage;
using test::weighted;

// A cap just above the least CRB~ gives the most rate there: at least the sensing-only
// design's rate (it starts from that design, which meets the cap), within the cap.
TEST(CrbCapFactor, StageOneIsTheMostRateNearTheLeastCrb) {
  const auto designer = make_stage_designer("direct");
  MultiUavStage setup = first_stage();
  const MultiUavStage sensing_setup = weighted(setup, 1.0);
  const StageDesign sensing = designer->design(sensing_setup);
  const MultiUavStageMetrics s = evaluate_multi_uav_stage(sensing_setup, sensing.paths);
  setup.objective = DesignObjective::crb_cap;
  setup.crb_cap_m2 = 1e-9;  // ignored when the factor is set
  for (const double k : {1.001, 1.5}) {
    setup.crb_cap_factor = k;
    const StageDesign d = designer->design(setup);
    SCOPED_TRACE(d.status);
    EXPECT_TRUE(d.success);
    EXPECT_FALSE(d.infeasible);
    EXPECT_TRUE(contains(d.status, "x the sensing-only design's"));
    EXPECT_NEAR(d.relative_bound, k * s.sensing_m2, 1e-12 * s.sensing_m2);
    const MultiUavStageMetrics m = evaluate_multi_uav_stage(sensing_setup, d.paths);
    EXPECT_LE(m.sensing_m2, k * s.sensing_m2 * (1.0 + kFeasibilityTolerance));
    EXPECT_GE(m.rate_mean_bps, s.rate_mean_bps * (1.0 - 1e-9));
    if (k > 1.01) {
      EXPECT_GT(m.rate_mean_bps, s.rate_mean_bps * 1.001);  // half a CRB~ more buys rate
    }
  }
  setup.crb_cap_factor = 0.5;  // below the least CRB~: no stage could meet it
  EXPECT_THROW(designer->design(setup), std::invalid_argument);
}

TEST(CrbCapFactor, TheScenarioKeyNamesItsRange) {
  EXPECT_EQ(load_scenario("", {"design.objective=crb-cap", "design.crb_cap_factor=1.01"})
                .design.crb_cap_factor,
            1.01);
  try {
    load_scenario("", {"design.objective=crb-cap", "design.crb_cap_factor=0.5"});
    ADD_FAILURE() << "no error for 0.5";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(contains(what, "design.crb_cap_factor = 0.5")) << what;
    EXPECT_TRUE(contains(what, ">= 1")) << what;
  }
  EXPECT_THROW(load_scenario("", {"design.objective=crb-cap", "design.crb_cap_factor=-1"}),
               ScenarioError);
}

// A relative bound with another objective would be ignored: the scenario is refused, naming the
// key, its value and the objective it needs (a 0 asks nothing and passes with any objective).
TEST(RelativeBounds, WithAnotherObjectiveAreRefusedByName) {
  const struct {
    std::vector<std::string> set;
    const char* names;
  } cases[] = {
      {{"design.crb_cap_factor=1.5"}, "design.crb_cap_factor = 1.5"},
      {{"design.objective=rate-floor", "design.crb_cap_factor=2"}, "design.crb_cap_factor = 2"},
      {{"design.rate_floor_fraction=0.9"}, "design.rate_floor_fraction = 0.9"},
      {{"design.objective=crb-cap", "design.rate_floor_fraction=0.5"},
       "design.rate_floor_fraction = 0.5"},
  };
  for (const auto& c : cases) {
    try {
      load_scenario("", c.set);
      ADD_FAILURE() << "no error for " << c.names;
    } catch (const ScenarioError& e) {
      const std::string what = e.what();
      EXPECT_TRUE(contains(what, c.names)) << what;
      EXPECT_TRUE(contains(what, "applies only with design.objective = ")) << what;
    }
  }
  EXPECT_NO_THROW(load_scenario("", {"design.crb_cap_factor=0", "design.rate_floor_fraction=0"}));
  EXPECT_NO_THROW(
      load_scenario("", {"design.objective=rate-floor", "design.rate_floor_fraction=0.9"}));
}

// The held bound: the tighter of the stage's own relative bound and the held one, never beyond
// what the stage's extreme design reaches (so the stage is never infeasible for it).
TEST(HeldBound, IsTheTighterOfOwnAndHeldWithinReach) {
  const auto designer = make_stage_designer("direct");
  const MultiUavStage base = first_stage();
  const MultiUavStage comm_setup = weighted(base, 0.0);
  const double r =
      evaluate_multi_uav_stage(comm_setup, designer->design(comm_setup).paths).rate_mean_bps;
  const MultiUavStage sensing_setup = weighted(base, 1.0);
  const double c =
      evaluate_multi_uav_stage(sensing_setup, designer->design(sensing_setup).paths).sensing_m2;
  MultiUavStage floor = base;
  floor.objective = DesignObjective::rate_floor;
  floor.rate_floor_fraction = 0.98;
  MultiUavStage cap = base;
  cap.objective = DesignObjective::crb_cap;
  cap.crb_cap_factor = 1.5;
  struct Case {
    const MultiUavStage* stage;
    double held;
    double expected;
  };
  const Case cases[] = {
      {&floor, 2.0 * r, r},          // beyond the comm-only rate: that rate
      {&floor, 0.99 * r, 0.99 * r},  // tighter than its own 0.98 r: held
      {&floor, 0.5 * r, 0.98 * r},   // looser: its own
      {&cap, 0.5 * c, c},            // below the sensing-only CRB~: that CRB~
      {&cap, 1.2 * c, 1.2 * c},      // tighter than its own 1.5 c: held
      {&cap, 3.0 * c, 1.5 * c},      // looser: its own
  };
  for (const Case& k : cases) {
    MultiUavStage s = *k.stage;
    s.held_bound = k.held;
    const StageDesign d = designer->design(s);
    SCOPED_TRACE(d.status);
    EXPECT_NEAR(d.relative_bound, k.expected, 1e-9 * k.expected);
    EXPECT_FALSE(d.infeasible);
    EXPECT_EQ(contains(d.status, "held from the previous stage"), k.expected == k.held) << k.held;
  }
  MultiUavStage bad = floor;
  bad.held_bound = -1.0;
  EXPECT_THROW(designer->design(bad), std::invalid_argument);
}

// With the mission horizon, a floor of 0.999 x the comm-only design's rate ends within 0.2% of
// the comm-only mission's rate: the bound is held across the re-plans, and of the plan lengths
// the one with the best comm-only design is kept (the longest plan alone, as before, ended 11%
// below on the uncertain-guess scenario at 20 kJ; the slack spent anew per stage, 0.25% below).
TEST(HeldBound, ANearCommOnlyFloorKeepsTheCommOnlyMissionsRate) {
  Scenario sc = default_scenario();
  ASSERT_EQ(sc.design.horizon, DesignHorizon::mission);
  sc.uav.energy_j = 20000.0;
  MissionOptions o;
  o.method = "direct";
  o.seed = 1;
  o.approach = Approach::comm_only;
  const MissionResult comm = run_mission(sc, o);
  sc.design.objective = DesignObjective::rate_floor;
  sc.design.rate_floor_fraction = 0.999;
  o.approach = Approach::tradeoff;
  const MissionResult floor = run_mission(sc, o);
  ASSERT_GE(floor.stages.size(), 2u);
  EXPECT_EQ(floor.infeasible_stages, 0);
  EXPECT_FALSE(floor.solver_failure);
  EXPECT_GE(floor.metrics.rate_mean_bps, 0.998 * comm.metrics.rate_mean_bps);
  for (std::size_t i = 1; i < floor.stages.size(); ++i) {
    SCOPED_TRACE(floor.stages[i].design.status);
    EXPECT_TRUE(std::isfinite(floor.stages[i].design.relative_bound));
  }
}

// isac pareto --scope mission: the lexicographic ends (end slack 0.001) against the weighted
// ends (0, the default) at 8 kJ, one mission a point with the same seed: the sensing end gains
// rate, the comm end loses at most twice the slack of rate.
// A small mission front: direct, seed 3, one rate-floor front of 2 points and eta 0.5.
struct SmallFront {
  MissionOptions m;
  ParetoOptions o;
};
SmallFront small_front() {
  SmallFront f;
  f.m.method = "direct";
  f.m.seed = 3;
  f.o.points = 2;
  f.o.etas = {0.5};
  f.o.bounds = {DesignObjective::rate_floor};
  return f;
}

TEST(Pareto, LexicographicEndsBeatTheWeightedEnds) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = 8000.0;
  auto [m, o] = small_front();
  ASSERT_EQ(o.end_slack, 0.0);  // the default: the weighted ends
  const ParetoResult weighted_ends = trace_mission_front(sc, m, o);
  o.end_slack = 1e-3;
  const ParetoResult lexicographic = trace_mission_front(sc, m, o);
  const ParetoPoint& ls = lexicographic.fronts[0].points.front();
  const ParetoPoint& lc = lexicographic.fronts[0].points.back();
  const ParetoPoint& ws = weighted_ends.fronts[0].points.front();
  const ParetoPoint& wc = weighted_ends.fronts[0].points.back();
  EXPECT_EQ(ls.eta, 1.0);
  EXPECT_EQ(lc.eta, 0.0);
  EXPECT_EQ(ls.infeasible_runs, 0) << ls.status;
  EXPECT_EQ(lc.infeasible_runs, 0) << lc.status;
  EXPECT_EQ(ls.solver_failures + lc.solver_failures, 0);
  EXPECT_GT(ls.rate_avg_bps, ws.rate_avg_bps);
  EXPECT_GE(lc.rate_avg_bps, (1.0 - 2e-3) * wc.rate_avg_bps);
  o.end_slack = 0.5;
  EXPECT_THROW(trace_mission_front(sc, m, o), std::invalid_argument);
  o.end_slack = -0.1;
  EXPECT_THROW(trace_mission_front(sc, m, o), std::invalid_argument);
  o.end_slack = 1e-3;  // a stage front's ends are the weighted designs
  EXPECT_THROW(trace_stage_front(first_stage(), {sc.scene.target}, o), std::invalid_argument);
}

// A scenario with a relative bound of its own objective traces a mission front: every point
// (the ends, the bounds, the weighted designs) sets its own objective and drops the scenario's
// relative bounds, so none is refused as a bound with another objective.
TEST(Pareto, AScenariosRelativeBoundStaysWithItsObjective) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = 8000.0;
  sc.design.objective = DesignObjective::rate_floor;
  sc.design.rate_floor_fraction = 0.95;
  validate_scenario(sc);
  const auto [m, o] = small_front();
  const ParetoResult r = trace_mission_front(sc, m, o);
  ASSERT_EQ(r.fronts.size(), 1u);
  EXPECT_EQ(r.fronts[0].points.size(), 2u);
  EXPECT_EQ(r.weighted.size(), 3u);  // eta 0.5 in every scaling
}

}  // namespace
}  // namespace isac
