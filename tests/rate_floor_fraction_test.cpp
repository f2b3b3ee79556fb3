// design.rate_floor_fraction (a floor every stage can meet): each stage's floor is a fraction
// of the running mean rate of its own comm-only design. On stage 1 the design meets it under the
// exact model, f = 1 gives the comm-only rate, a floor below the sensing-only rate gives the
// sensing-only design; in a 30 kJ mission, where the fixed floor at 95% of comm-only leaves two
// stages infeasible (constrained_design_test), no stage is.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {
using test::first_stage;
using test::weighted;

using test::default_constants;

MultiUavStageMetrics exact(const MultiUavStage& setup, const StageDesign& d) {
  return evaluate_multi_uav_stage(setup, d.paths);
}

// Stage 1 (35 kJ): comm-only 6.62 Mbit/s, sensing-only 6.536 Mbit/s (METHODS.md).
TEST(RateFloorFraction, StageOneMeetsTheFractionOfItsCommOnlyRate) {
  const auto designer = make_stage_designer("direct");
  MultiUavStage setup = first_stage();
  const StageDesign comm = designer->design(weighted(setup, 0.0));
  const StageDesign sensing = designer->design(weighted(setup, 1.0));
  const double comm_rate = exact(weighted(setup, 0.0), comm).rate_mean_bps;
  setup.objective = DesignObjective::rate_floor;
  setup.rate_floor_bps = 1e12;  // ignored when the fraction is set
  for (const double f : {0.995, 1.0}) {
    setup.rate_floor_fraction = f;
    const StageDesign d = designer->design(setup);
    SCOPED_TRACE(d.status);
    EXPECT_TRUE(d.success);
    EXPECT_FALSE(d.infeasible);
    EXPECT_NE(d.status.find("x the comm-only design's"), std::string::npos);
    const MultiUavStageMetrics m = exact(weighted(setup, 0.0), d);
    EXPECT_GE(m.rate_mean_bps, f * comm_rate * (1.0 - kFeasibilityTolerance));
    EXPECT_LE(m.sensing_m2, exact(weighted(setup, 0.0), comm).sensing_m2 * (1 + 1e-6));
    if (f < 1.0) {  // the floor binds: sensing wants less rate
      EXPECT_LE(m.rate_mean_bps, f * comm_rate * 1.001);
    }
  }
  // 0.95 x 6.62 Mbit/s lies below the sensing-only rate: the sensing-only design.
  setup.rate_floor_fraction = 0.95;
  const StageDesign low = designer->design(setup);
  EXPECT_NEAR(low.metrics.sensing_m2, sensing.metrics.sensing_m2,
              1e-3 * sensing.metrics.sensing_m2);
  // Out of range.
  setup.rate_floor_fraction = 1.5;
  EXPECT_THROW(designer->design(setup), std::invalid_argument);
}

// Every stage's running mean rate is at least f times that of the stage's comm-only design
// (re-made here from the stage's setup as flown), and no stage is infeasible.
TEST(RateFloorFraction, EveryStageOfAMissionCanMeetIt) {
  Scenario sc = default_scenario();
  // The greedy stage horizon: each stage's floor binds the running mean of what is flown (with
  // the mission horizon it binds the plan's forecast final mean instead).
  sc.design.horizon = DesignHorizon::stage;
  sc.uav.energy_j = 30000.0;
  sc.design.objective = DesignObjective::rate_floor;
  sc.design.rate_floor_fraction = 0.95;
  MissionOptions o;
  o.method = "direct";
  o.seed = 11;
  const MissionResult r = run_mission(sc, o);
  ASSERT_GE(r.stages.size(), 2u);
  EXPECT_EQ(r.infeasible_stages, 0);
  EXPECT_FALSE(r.solver_failure);
  const ModelConstants k = ModelConstants::from(sc);
  const auto designer = make_stage_designer("direct");
  const std::vector<MultiUavStage> setups = stage_problems_of(sc, r);
  std::size_t flown = 0;
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    SCOPED_TRACE("stage " + std::to_string(i + 1) + ": " + r.stages[i].design.status);
    flown += static_cast<std::size_t>(r.stages[i].waypoints);
    const std::vector<Vec2> so_far(
        r.uavs[0].waypoints.begin(),
        r.uavs[0].waypoints.begin() + static_cast<std::ptrdiff_t>(flown));
    MultiUavStage comm_setup = setups[i];
    comm_setup.objective = DesignObjective::weighted;
    comm_setup.rate_floor_fraction = 0.0;
    comm_setup.scaling = ObjectiveScaling::paper;
    comm_setup.eta = 0.0;
    const StageDesign comm = designer->design(comm_setup);
    const double comm_rate = evaluate_multi_uav_stage(comm_setup, comm.paths).rate_mean_bps;
    EXPECT_GE(rate_sum_bps(k, so_far) / static_cast<double>(flown),
              0.95 * comm_rate * (1.0 - kFeasibilityTolerance));
  }
}

}  // namespace
}  // namespace isac
