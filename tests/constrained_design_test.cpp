// Constrained stage designs (design.objective "rate-floor" and "crb-cap") by direct and SCA:
// the floor or cap holds under the exact model, the constrained design beats or matches the
// weighted one at the same rate (the knee the weighted sums miss), a floor below the
// sensing-only rate gives the sensing-only design, an unreachable floor is reported as
// infeasible; in a mission the floor binds the running mean rate of every stage. Also the
// "log" scaling: eta means the same at two energies.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/estimation/studies/pareto.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {
using test::first_stage;

using test::default_constants;

MultiUavStage stage(DesignObjective objective, double eta = 0.5) {
  MultiUavStage s = first_stage();  // N = 25 from the base, 35 kJ
  s.objective = objective;
  s.eta = eta;
  return s;
}

// The design's numbers recomputed with the exact model from its waypoints alone.
MultiUavStageMetrics exact(const MultiUavStage& setup, const StageDesign& d) {
  return evaluate_multi_uav_stage(setup, d.paths);
}

class Constrained : public ::testing::TestWithParam<std::string> {};

// The sensing-only optimum of stage 1 flies at 6.536 Mbit/s, the comm-only one at 6.62 Mbit/s
// (examples/crb_with_rate_floor): 6.58 Mbit/s lies between, so the floor binds.
TEST_P(Constrained, RateFloorHoldsUnderTheExactModel) {
  MultiUavStage setup = stage(DesignObjective::rate_floor);
  setup.rate_floor_bps = 6.58e6;
  const StageDesign d = make_stage_designer(GetParam())->design(setup);
  const MultiUavStageMetrics m = exact(setup, d);
  EXPECT_TRUE(d.success) << d.status;
  EXPECT_FALSE(d.infeasible);
  EXPECT_TRUE(m.feasible) << m.max_relative_violation;
  EXPECT_GE(m.rate_mean_bps, setup.rate_floor_bps * (1.0 - kFeasibilityTolerance));
  EXPECT_LE(m.rate_mean_bps, setup.rate_floor_bps * 1.001);  // active: sensing wants less
}

TEST_P(Constrained, CrbCapHoldsUnderTheExactModel) {
  MultiUavStage setup = stage(DesignObjective::crb_cap);
  setup.crb_cap_m2 = 0.06;  // between the sensing-only 0.0531 and the comm-only CRB~
  const StageDesign d = make_stage_designer(GetParam())->design(setup);
  const MultiUavStageMetrics m = exact(setup, d);
  EXPECT_TRUE(d.success) << d.status;
  EXPECT_TRUE(m.feasible) << m.max_relative_violation;
  EXPECT_LE(m.sensing_m2, setup.crb_cap_m2 * (1.0 + kFeasibilityTolerance));
  EXPECT_GT(m.rate_mean_bps, 6.54e6);  // more than the sensing-only design's rate
}

TEST_P(Constrained, FloorBelowTheSensingOnlyRateGivesTheSensingOnlyDesign) {
  MultiUavStage setup = stage(DesignObjective::rate_floor);
  setup.rate_floor_bps = 6.0e6;
  const auto designer = make_stage_designer(GetParam());
  const StageDesign floor = designer->design(setup);
  const StageDesign sensing = designer->design(stage(DesignObjective::weighted, 1.0));
  EXPECT_TRUE(floor.success) << floor.status;
  EXPECT_NEAR(floor.metrics.sensing_m2, sensing.metrics.sensing_m2,
              1e-3 * sensing.metrics.sensing_m2);
  EXPECT_NEAR(floor.metrics.rate_mean_bps, sensing.metrics.rate_mean_bps, 1e3);
}

// The knee: the weighted design at eta = 0.5 (paper scaling) has some rate R_w and CRB~ C_w;
// the rate-floor design at R_w reaches a CRB~ no larger, the CRB-cap design at C_w a rate no
// smaller (the weighted design is one feasible point of each).
TEST_P(Constrained, BeatsOrMatchesTheWeightedDesignAtTheSameRate) {
  const auto designer = make_stage_designer(GetParam());
  const StageDesign w = designer->design(stage(DesignObjective::weighted, 0.5));
  MultiUavStage floor = stage(DesignObjective::rate_floor);
  floor.rate_floor_bps = w.metrics.rate_mean_bps;
  const StageDesign f = designer->design(floor);
  EXPECT_TRUE(f.success) << f.status;
  EXPECT_LE(f.metrics.sensing_m2, w.metrics.sensing_m2 * (1.0 + 1e-4));
  MultiUavStage cap = stage(DesignObjective::crb_cap);
  cap.crb_cap_m2 = w.metrics.sensing_m2;
  const StageDesign c = designer->design(cap);
  EXPECT_TRUE(c.success) << c.status;
  EXPECT_GE(c.metrics.rate_mean_bps, w.metrics.rate_mean_bps * (1.0 - 1e-6));
}

// Above the comm-only optimum's 6.62 Mbit/s no first stage can meet the floor.
TEST_P(Constrained, UnreachableFloorIsReportedInfeasible) {
  MultiUavStage setup = stage(DesignObjective::rate_floor);
  setup.rate_floor_bps = 8e6;
  DesignOptions o;
  o.sca.max_iterations = 5;     // the verdict, not the effort, is under test
  o.direct_sca_rescue = false;  // (the ladder would only repeat it)
  o.starts = {"straight"};
  const StageDesign d = make_stage_designer(GetParam(), o)->design(setup);
  EXPECT_TRUE(d.infeasible);
  EXPECT_FALSE(d.success);
  EXPECT_EQ(d.status.rfind("Infeasible_Constraint: rate floor 8e+06 bit/s not met", 0), 0u)
      << d.status;
  EXPECT_LT(exact(setup, d).rate_mean_bps, setup.rate_floor_bps);
}

INSTANTIATE_TEST_SUITE_P(Methods, Constrained, ::testing::Values("direct", "sca"));

// The SCA designer on its own (without make_stage_designer's comm-only check): its line
// search ranks violation first, and a floor it never meets ends "Infeasible".
TEST(ConstrainedSca, UnreachableFloorEndsInfeasibleWithoutTheWrapper) {
  MultiUavStage setup = stage(DesignObjective::rate_floor);
  setup.rate_floor_bps = 8e6;
  DesignOptions o;
  o.sca.max_iterations = 5;
  const StageDesign d = ScaDesigner(o).design(setup);
  EXPECT_TRUE(d.infeasible);
  EXPECT_FALSE(d.success);
  EXPECT_NE(d.status.find("Infeasible_Constraint: rate floor 8e+06"), std::string::npos)
      << d.status;
}

// A floor above what stage 1 can reach from the base (6.62 Mbit/s) but below what the whole
// mission can: stages 1 and 2 cannot reach it (even their comm-only designs miss it), so their
// floor is clipped: they fly their comm-only designs, counted as clipped, not infeasible, and
// stage 3 brings the mission to the floor.
TEST(ConstrainedMission, StagesOutOfReachAreClippedAndTheMissionMeetsItsFloor) {
  Scenario sc = default_scenario();
  sc.design.horizon = DesignHorizon::stage;  // the greedy horizon binds the running mean
  sc.uav.energy_j = 30000.0;
  sc.design.objective = DesignObjective::rate_floor;
  sc.design.rate_floor_bps = 9.05e6;
  MissionOptions o;
  o.method = "direct";
  o.seed = 11;
  const MissionResult r = run_mission(sc, o);
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.clipped_stages, 2);
  EXPECT_EQ(r.infeasible_stages, 0);
  EXPECT_FALSE(r.solver_failure);
  EXPECT_TRUE(r.stages[0].clipped);
  EXPECT_TRUE(r.stages[0].design.bound_unreachable);
  EXPECT_TRUE(r.stages[0].design.infeasible);  // the stage's own verdict is kept
  EXPECT_FALSE(r.stages[2].clipped);
  EXPECT_FALSE(r.stages[2].design.infeasible) << r.stages[2].design.status;
  std::vector<std::string> clipped;
  for (const std::string& w : r.warnings) {
    if (w.find("(bound clipped)") != std::string::npos) clipped.push_back(w);
  }
  ASSERT_EQ(clipped.size(), 2u);
  EXPECT_EQ(clipped[0].rfind("stage 1: rate floor 9.05e+06 bit/s not met (mean rate 6.62", 0), 0u)
      << clipped[0];
  EXPECT_NE(clipped[0].find("out of this stage's reach, flown as its comm-only design"),
            std::string::npos)
      << clipped[0];
  // The floor holds at mission level under the exact model.
  EXPECT_GE(
      rate_sum_bps(ModelConstants::from(sc), r.uavs[0].waypoints) / r.uavs[0].waypoints.size(),
      sc.design.rate_floor_bps * (1.0 - kFeasibilityTolerance));
}

// Above the comm-only mission's 9.53 Mbit/s no stage reaches the floor: the earlier ones are
// clipped, and the last one, whose running mean is the mission's, makes the mission infeasible.
TEST(ConstrainedMission, AFloorNoStageReachesMakesTheLastStageInfeasible) {
  Scenario sc = default_scenario();
  sc.design.horizon = DesignHorizon::stage;  // the greedy horizon binds the running mean
  sc.uav.energy_j = 30000.0;
  sc.design.objective = DesignObjective::rate_floor;
  sc.design.rate_floor_bps = 9.6e6;
  MissionOptions o;
  o.method = "direct";
  o.seed = 11;
  const MissionResult r = run_mission(sc, o);
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.clipped_stages, 2);
  EXPECT_EQ(r.infeasible_stages, 1);
  EXPECT_FALSE(r.stages.back().clipped);
  EXPECT_TRUE(r.stages.back().design.infeasible);
  EXPECT_LT(r.metrics.rate_mean_bps, sc.design.rate_floor_bps);
}

// In a mission the floor binds the running whole-mission mean rate (eq. 33) at every stage.
TEST(ConstrainedMission, RateFloorHoldsForTheRunningMeanOfEveryStage) {
  Scenario sc = default_scenario();
  sc.design.horizon = DesignHorizon::stage;  // the greedy horizon binds the running mean
  sc.uav.energy_j = 20000.0;
  sc.design.objective = DesignObjective::rate_floor;
  sc.design.rate_floor_bps = 6.5e6;
  MissionOptions o;
  o.approach = Approach::tradeoff;
  o.method = "direct";
  const MissionResult r = run_mission(sc, o);
  ASSERT_GE(r.stages.size(), 2u);
  EXPECT_EQ(r.infeasible_stages, 0);
  EXPECT_FALSE(r.solver_failure);
  const ModelConstants k = ModelConstants::from(sc);
  std::size_t flown = 0;
  for (const StageRecord& s : r.stages) {
    flown += static_cast<std::size_t>(s.waypoints);
    const std::vector<Vec2> so_far(
        r.uavs[0].waypoints.begin(),
        r.uavs[0].waypoints.begin() + static_cast<std::ptrdiff_t>(flown));
    EXPECT_GE(rate_sum_bps(k, so_far) / static_cast<double>(flown),
              sc.design.rate_floor_bps * (1.0 - kFeasibilityTolerance));
  }
  EXPECT_GE(r.metrics.rate_mean_bps, sc.design.rate_floor_bps * (1.0 - kFeasibilityTolerance));
  for (const MultiUavStage& s : stage_problems_of(sc, r))
    EXPECT_EQ(s.objective, DesignObjective::rate_floor);
  // comm-only and sensing-only stay the weighted benchmarks.
  o.approach = Approach::sensing_only;
  for (const MultiUavStage& s : stage_problems_of(sc, run_mission(sc, o))) {
    EXPECT_EQ(s.objective, DesignObjective::weighted);
  }
}

TEST(ConstrainedKeys, AreValidatedLikeEveryKey) {
  Scenario s = default_scenario();
  apply_override(s, "design.objective=rate-floor");
  apply_override(s, "design.rate_floor_bps=6.5e6");
  EXPECT_NO_THROW(validate_scenario(s));
  EXPECT_EQ(first_fleet_stage(s).objective, DesignObjective::rate_floor);
  EXPECT_EQ(first_fleet_stage(s).rate_floor_bps, 6.5e6);
  const auto message = [](const std::string& assignment) {
    Scenario t = default_scenario();
    try {
      apply_override(t, assignment);
      validate_scenario(t);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("design.objective=floor").find("design.objective = \"floor\" is not allowed"),
            std::string::npos);
  EXPECT_NE(message("design.objective=floor").find("\"rate-floor\""), std::string::npos);
  EXPECT_NE(message("design.rate_floor_bps=-1").find("design.rate_floor_bps = -1 must be >= 0"),
            std::string::npos);
  EXPECT_NE(message("design.crb_cap_m2=0").find("design.crb_cap_m2 = 0 must be > 0"),
            std::string::npos);
  EXPECT_NE(message("design.scaling=logs").find("\"log\""), std::string::npos);
  MultiUavStage bad = stage(DesignObjective::rate_floor);
  bad.rate_floor_bps = NAN;
  EXPECT_THROW(make_stage_designer("direct")->design(bad), std::invalid_argument);
}

// Where a weighted design sits on the stage's front, by rate: 0 at the sensing-only design,
// 1 at the comm-only design.
double front_position(double energy_j, ObjectiveScaling scaling, double eta) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = energy_j;
  const auto designer = make_stage_designer("direct");
  const auto rate = [&](double e, ObjectiveScaling scale) {
    MultiUavStage s = first_fleet_stage(sc);
    s.eta = e;
    s.scaling = scale;
    return designer->design(s).metrics.rate_mean_bps;
  };
  const double sensing = rate(1.0, ObjectiveScaling::paper),
               comm = rate(0.0, ObjectiveScaling::paper);
  return (rate(eta, scaling) - sensing) / (comm - sensing);
}

// Measured (docs/METHODS.md): at eta = 0.5 the paper scaling sits at 0.43 of the front at
// 10 kJ and at 0.88 at 40 kJ; the log scaling at 0.045 and 0.032.
TEST(LogScaling, EtaMeansTheSameAtTwoEnergies) {
  const double log_low = front_position(10000.0, ObjectiveScaling::log, 0.5);
  const double log_high = front_position(40000.0, ObjectiveScaling::log, 0.5);
  EXPECT_NEAR(log_low, log_high, 0.05);
  EXPECT_GT(log_low, 0.0);
  const double paper_low = front_position(10000.0, ObjectiveScaling::paper, 0.5);
  const double paper_high = front_position(40000.0, ObjectiveScaling::paper, 0.5);
  EXPECT_GT(std::abs(paper_low - paper_high), 0.3);  // what the log scaling removes
}

// Both fronts of stage 1: monotone (more rate, no less CRB~), every bound met under the exact
// model, the knee inside; the two fronts agree (a cap point's CRB~ is within 1% of the
// rate-floor front's, interpolated in ln CRB~ at its rate); no weighted design beats them.
TEST(Pareto, FrontsAreMonotoneAgreeAndTheCsvHasItsColumns) {
  const MultiUavStage setup = first_fleet_stage(default_scenario());
  const std::vector<Vec2> truth{default_scenario().scene.target};
  ParetoOptions o;
  o.points = 5;
  o.etas = {0.5};
  const ParetoResult r = trace_stage_front(setup, truth, o);
  ASSERT_EQ(r.fronts.size(), 2u);
  for (const ParetoFront& f : r.fronts) {
    SCOPED_TRACE(f.bound);
    ASSERT_EQ(f.points.size(), 5u);
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      const ParetoPoint& p = f.points[i];
      EXPECT_EQ(p.bound, f.bound);
      EXPECT_TRUE(p.success && !p.infeasible) << i << ": " << p.status;
      const MultiUavStageMetrics m = evaluate_multi_uav_stage(setup, p.paths);
      EXPECT_TRUE(m.feasible) << i;
      EXPECT_GE(m.rate_mean_bps, p.rate_floor_bps * (1.0 - kFeasibilityTolerance)) << i;
      if (p.crb_cap_m2 > 0) {
        EXPECT_LE(m.sensing_m2, p.crb_cap_m2 * (1.0 + kFeasibilityTolerance)) << i;
      }
      if (i == 0) continue;
      EXPECT_GT(p.rate_avg_bps, f.points[i - 1].rate_avg_bps) << i;
      EXPECT_GE(p.crb_m2, f.points[i - 1].crb_m2 * (1.0 - 1e-6)) << i;
    }
    EXPECT_GT(f.knee, 0);
    EXPECT_LT(f.knee, 4);
  }
  // The two fronts agree: the least CRB~ at a floor equal to a cap point's rate is that point's
  // CRB~ (both are the front at that rate), designed anew (not from the cap point).
  const std::vector<ParetoPoint>& floor = r.fronts[0].points;
  const auto designer = make_stage_designer("direct");
  for (std::size_t i = 1; i + 1 < r.fronts[1].points.size(); ++i) {
    const ParetoPoint& cap = r.fronts[1].points[i];
    MultiUavStage at = setup;
    at.objective = DesignObjective::rate_floor;
    at.rate_floor_bps = cap.rate_avg_bps * (1.0 - kFeasibilityTolerance);
    const StageDesign d = designer->design(at);
    EXPECT_TRUE(d.success) << d.status;
    EXPECT_NEAR(d.metrics.sensing_m2 / cap.crb_m2, 1.0, 1e-3) << "cap " << cap.crb_cap_m2;
  }
  // One weighted point per scaling, none better than the rate-floor front: the front point with
  // the largest rate not above the weighted point's has a CRB~ no larger (it is monotone).
  ASSERT_EQ(r.weighted.size(), values_of<ObjectiveScaling>().size());
  for (const ParetoPoint& w : r.weighted) {
    const ParetoPoint* below = &floor.front();
    for (const ParetoPoint& f : floor) {
      if (f.rate_avg_bps <= w.rate_avg_bps) below = &f;
    }
    EXPECT_LE(below->crb_m2, w.crb_m2 * (1.0 + 1e-4)) << w.kind;
  }
  const std::string csv = pareto_csv(r);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "kind,eta,rate_floor_bps,rate_avg_bps,crb_m2,crb_true_m2,energy_j,success,infeasible,"
            "knee,scope,bound,crb_cap_m2,runs,mse_m2,mse_ci_low_m2,mse_ci_high_m2,solver_failures,"
            "infeasible_runs,rate_ci_low_bps,rate_ci_high_bps,crb_ci_low_m2,crb_ci_high_m2,"
            "clipped_runs,gross_error_runs");
  EXPECT_NE(csv.find("\nweighted:log,0.5,"), std::string::npos);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 5 + 5 + 3);
  o.points = 1;
  EXPECT_THROW(trace_stage_front(setup, truth, o), std::invalid_argument);
  o.points = 5;
  o.bounds = {DesignObjective::rate_floor, DesignObjective::rate_floor};
  EXPECT_THROW(trace_stage_front(setup, truth, o), std::invalid_argument);
  o.bounds = {};
  EXPECT_THROW(trace_stage_front(setup, truth, o), std::invalid_argument);
}

// The rate-floor front of whole missions (30 kJ, one noisy mission a point): the mean rate rises
// along it and the CRB at the true target does not fall; every floor is met at mission level
// under the exact model (the mission's mean rate over all its waypoints) exactly when no run is
// counted infeasible, so a missed floor is never hidden.
TEST(Pareto, MissionFrontIsMonotoneAndItsFloorsHoldOrAreCounted) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = 30000.0;
  // The greedy horizon: its running-mean floors can be missed, which this test counts (and it
  // is 10x faster than the mission horizon's energy-tight plans at 30 kJ).
  sc.design.horizon = DesignHorizon::stage;
  MissionOptions m;
  m.method = "direct";
  m.seed = 11;
  ParetoOptions o;
  o.points = 5;
  o.etas = {0.5};
  o.bounds = {DesignObjective::rate_floor};
  o.runs = 1;
  const ParetoResult r = trace_mission_front(sc, m, o);
  EXPECT_EQ(r.scope, "mission");
  ASSERT_EQ(r.fronts.size(), 1u);
  const std::vector<ParetoPoint>& f = r.fronts[0].points;
  ASSERT_EQ(f.size(), 5u);
  int met = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(f[i].runs, 1);
    EXPECT_EQ(f[i].solver_failures, 0) << f[i].status;
    EXPECT_TRUE(std::isfinite(f[i].mse_m2));
    const bool holds = f[i].rate_avg_bps >= f[i].rate_floor_bps * (1.0 - kFeasibilityTolerance);
    EXPECT_EQ(holds, f[i].infeasible_runs == 0)
        << f[i].rate_avg_bps << " vs " << f[i].rate_floor_bps;
    met += holds ? 1 : 0;
    if (i == 0) continue;
    EXPECT_GT(f[i].rate_avg_bps, f[i - 1].rate_avg_bps);
    EXPECT_GE(f[i].crb_m2, f[i - 1].crb_m2);
  }
  EXPECT_GE(met, 4);  // the ends (no floor) and at least two of the three floors
  ASSERT_EQ(r.weighted.size(), values_of<ObjectiveScaling>().size());
  const std::string csv = pareto_csv(r);
  EXPECT_NE(csv.find(",mission,rate-floor,"), std::string::npos) << csv;
  // pareto_runs.csv: a row per mission, each naming its point's data row in pareto.csv, and
  // the point's run rows as runs.csv has them.
  const std::string runs = pareto_runs_csv(r);
  std::vector<std::string> lines;
  for (std::size_t at = 0; at < runs.size();) {
    const std::size_t end = runs.find('\n', at);
    lines.push_back(runs.substr(at, end - at));
    at = end + 1;
  }
  ASSERT_EQ(lines.size(), 1 + f.size() + r.weighted.size());  // one run a point
  EXPECT_EQ(lines[0].rfind("point,kind,bound,eta,run,seed,error_sq_m2,", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("1,front,rate-floor,1,0,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("2,front,rate-floor,,0,", 0), 0u) << lines[2];
  const std::string row_runs = runs_csv(f[1].run_rows);
  EXPECT_EQ(lines[2].substr(lines[2].size() - (row_runs.size() - row_runs.find('\n') - 2)),
            row_runs.substr(row_runs.find('\n') + 1, row_runs.size() - row_runs.find('\n') - 2));
  EXPECT_EQ(lines.back().rfind(fmt::format("{},weighted:", lines.size() - 1), 0), 0u);
  // The points fly as one pool of runs (run_monte_carlos): with two workers, the same numbers.
  o.threads = 2;
  const ParetoResult two = trace_mission_front(sc, m, o);
  EXPECT_EQ(pareto_csv(two), csv);
  o.runs = 0;
  EXPECT_THROW(trace_mission_front(sc, m, o), std::invalid_argument);
}

}  // namespace
}  // namespace isac
