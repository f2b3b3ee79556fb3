// The multi-stage mission (Algorithm 1), its benchmark approaches and the Monte Carlo over
// missions: energy accounting, stage chaining, hovering points counted inside each stage,
// measurements, estimates, the benchmarks' rules (MODEL.md clarifications 6, 7, 9) and
// reproducibility.
//
// Missions are kept short (a few kJ, stages of 10-12 waypoints) so the file runs in seconds.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/estimation/mle.hpp"
#include "isac/estimation/monte_carlo.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {

using test::contains;
using test::distance;

Scenario scenario_with(const std::vector<std::string>& overrides) {
  return load_scenario("", overrides);
}

// First waypoint index (0-based into result.waypoints) of each stage.
std::vector<int> stage_offsets(const MissionResult& r) {
  std::vector<int> offsets;
  int offset = 0;
  for (const StageRecord& s : r.stages) {
    offsets.push_back(offset);
    offset += s.waypoints;
  }
  return offsets;
}

// The invariants every mission must satisfy, whatever the approach.
void expect_consistent_mission(const Scenario& sc, const MissionResult& r) {
  const ModelConstants k = ModelConstants::from(sc);
  ASSERT_FALSE(r.stages.empty());

  // Energy: the stages add up to the total, which stays within E_tot.
  double sum = 0.0;
  for (const StageRecord& s : r.stages) sum += s.energy_j[0];
  EXPECT_NEAR(r.metrics.energy_j, sum, 1e-9 * sum);
  EXPECT_LE(r.metrics.energy_j, sc.uav.energy_j);

  // The stages' waypoints, concatenated, are the mission's; each stage starts where the
  // previous one ended: its energy is that of the path from there, and its first segment
  // respects Vmax from there.
  const std::vector<int> offsets = stage_offsets(r);
  int total = 0;
  for (const StageRecord& s : r.stages) total += s.waypoints;
  ASSERT_EQ(total, static_cast<int>(r.uavs[0].waypoints.size()));
  for (std::size_t m = 0; m < r.stages.size(); ++m) {
    const StageRecord& s = r.stages[m];
    const auto first = r.uavs[0].waypoints.begin() + offsets[m];
    const std::vector<Vec2> path(first, first + s.waypoints);
    const Vec2 start = m == 0 ? sc.uav.base : r.uavs[0].waypoints[offsets[m] - 1];
    if (r.approach != Approach::straight) {
      // The design holds the plan (with design.horizon "mission", the stage and its forecast
      // tail); the stage flies its first waypoints.
      const std::vector<Vec2> planned = s.design.waypoints();
      ASSERT_EQ(static_cast<int>(planned.size()), s.planned_waypoints) << "stage " << m + 1;
      ASSERT_GE(s.planned_waypoints, s.waypoints) << "stage " << m + 1;
      EXPECT_EQ(std::vector<Vec2>(planned.begin(), planned.begin() + s.waypoints), path)
          << "stage " << m + 1;
    }
    EXPECT_NEAR(path_energy_j(k, start, path, s.hover_points), s.energy_j[0], 1e-9 * s.energy_j[0])
        << "stage " << m + 1;
    if (!path.empty()) {
      EXPECT_LE(distance(start, path.front()), sc.uav.vmax_mps * sc.uav.flight_s * (1 + 1e-6))
          << "stage " << m + 1 << " does not start where stage " << m << " ended";
    }
  }

  // Hovering points: every mu-th waypoint counted inside each stage (eq. 32).
  std::vector<int> expected_hovers;
  int hover_total = 0;
  for (std::size_t m = 0; m < r.stages.size(); ++m) {
    EXPECT_EQ(r.stages[m].hover_points, r.stages[m].waypoints / sc.uav.mu) << "stage " << m + 1;
    hover_total += r.stages[m].hover_points;
    for (int i = sc.uav.mu; i <= r.stages[m].waypoints; i += sc.uav.mu) {
      expected_hovers.push_back(offsets[m] + i);
    }
  }
  EXPECT_EQ(r.uavs[0].hover_indices, expected_hovers);
  EXPECT_EQ(static_cast<int>(r.uavs[0].hover_indices.size()), hover_total);

  // One measurement per hovering point, in flight order: each is the true slant range from
  // its hovering point plus noise of standard deviation sigma_k (eq. 19); 8 sigma is far out.
  ASSERT_EQ(r.uavs[0].measurements[0].size(), r.uavs[0].hover_indices.size());
  std::vector<Vec2> hover_points;
  for (std::size_t i = 0; i < r.uavs[0].hover_indices.size(); ++i) {
    const Vec2& h = r.uavs[0].waypoints[r.uavs[0].hover_indices[i] - 1];
    hover_points.push_back(h);
    const double d = slant_range(k, h[0], h[1], sc.scene.target[0], sc.scene.target[1]);
    EXPECT_NEAR(r.uavs[0].measurements[0][i], d, 8 * range_noise_sigma_m(k, d))
        << "measurement " << i;
  }

  // Estimates: the initial guess before stage 1, each stage's "after" is the next one's
  // "before", the last is the mission's estimate, and each is the MLE of the measurements
  // taken so far.
  EXPECT_EQ(r.stages.front().target_estimates_before[0], sc.scene.target_guess);
  for (std::size_t m = 1; m < r.stages.size(); ++m) {
    EXPECT_EQ(r.stages[m].target_estimates_before[0], r.stages[m - 1].target_estimates_after[0]);
  }
  EXPECT_EQ(r.stages.back().target_estimates_after[0], r.targets[0].estimate);
  std::vector<RangeMeasurement> so_far;
  std::size_t next = 0;
  for (std::size_t m = 0; m < r.stages.size(); ++m) {
    for (int j = 0; j < r.stages[m].hover_points; ++j, ++next) {
      so_far.push_back({hover_points[next], r.uavs[0].measurements[0][next], 0.0});
    }
    const MleResult mle = estimate_target(k, so_far);
    EXPECT_NEAR(mle.estimate[0], r.stages[m].target_estimates_after[0][0], 1e-9)
        << "stage " << m + 1;
    EXPECT_NEAR(mle.estimate[1], r.stages[m].target_estimates_after[0][1], 1e-9)
        << "stage " << m + 1;
  }

  // Metrics are those of the flown path at the true target.
  EXPECT_EQ(r.targets[0].true_position, sc.scene.target);
  EXPECT_NEAR(r.targets[0].estimate_error_m, distance(r.targets[0].estimate, sc.scene.target),
              1e-12);
  const double crb = reported_crb(fim_of_points(k, hover_points, sc.scene.target));
  if (std::isfinite(crb)) {
    EXPECT_NEAR(r.metrics.crb_sum_m2, crb, 1e-9 * crb);
  } else {
    EXPECT_FALSE(std::isfinite(r.metrics.crb_sum_m2));
  }
  EXPECT_NEAR(r.metrics.rate_mean_bps,
              rate_sum_bps(k, r.uavs[0].waypoints) / r.uavs[0].waypoints.size(),
              1e-9 * r.metrics.rate_mean_bps);
}

// ---- Algorithm 1 -------------------------------------------------------------------------

// E_tot = 8.5 kJ, N_stg = 12, mu = 5: one full stage (about 6.8 kJ), then a last stage whose
// N_lst (8) is not a multiple of mu. Hovering points: 5, 10 in stage 1 and 12 + 5 = 17 in
// stage 2 (not a multiple of mu as a mission index).
TEST(Mission, EnergyLimitedStagesAddUpAndChain) {
  // Algorithm 1's stages: the greedy stage horizon (the mission horizon's plans are longer).
  const Scenario sc =
      scenario_with({"uav.energy_j=8500", "design.n_stage=12", "design.horizon=stage"});
  MissionOptions o;
  o.eta = sc.design.eta;
  const MissionResult r = run_mission(sc, o);
  expect_consistent_mission(sc, r);
  EXPECT_FALSE(r.solver_failure);

  ASSERT_GE(r.stages.size(), 2u);
  const StageRecord& last = r.stages.back();
  ASSERT_NE(last.waypoints % sc.uav.mu, 0)
      << "the scenario no longer produces a last stage that is not a multiple of mu; pick another "
         "uav.energy_j";
  EXPECT_EQ(r.uavs[0].hover_indices, (std::vector<int>{5, 10, 17}));

  // Algorithm 1 with clarification 6: full stages while the energy left exceeds E_min, then
  // the largest stage that fits in what is left.
  const double e_min = least_stage_energy_j(sc.uav, sc.design.n_stage);
  double left = sc.uav.energy_j;
  for (std::size_t m = 0; m + 1 < r.stages.size(); ++m) {
    EXPECT_EQ(r.stages[m].waypoints, sc.design.n_stage);
    EXPECT_GT(left, e_min);
    left -= r.stages[m].energy_j[0];
  }
  EXPECT_LE(left, e_min);
  EXPECT_EQ(last.waypoints, largest_affordable_stage(sc.uav, left - kEnergyMarginJ));
  EXPECT_LT(last.waypoints, sc.design.n_stage);
}

TEST(Mission, RefusesEnergyBelowThreeHoveringPoints) {
  const Scenario ok = scenario_with({"uav.energy_j=20000"});
  const double needed = least_stage_energy_j(ok.uav, 3 * ok.uav.mu);  // about 3344 J
  Scenario sc = default_scenario();
  sc.uav.energy_j = 3000;
  ASSERT_LT(sc.uav.energy_j, needed);
  try {
    run_mission(sc, MissionOptions{});
    FAIL() << "a mission with E_tot = 3000 J < " << needed << " J was accepted";
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("uav.energy_j"), std::string::npos) << msg;
    EXPECT_NE(msg.find("3 hovering points"), std::string::npos) << msg;
    EXPECT_NE(msg.find(fmt::format("{:.1f} J", needed)), std::string::npos)
        << "the message should say how much is needed (" << needed << " J): " << msg;
  }

  // Just above the bound the mission flies: one short stage with exactly three hovers.
  sc.uav.energy_j = needed + 0.5;
  const MissionResult r = run_mission(sc, MissionOptions{});
  expect_consistent_mission(sc, r);
  EXPECT_EQ(r.uavs[0].hover_indices.size(), 3u);
}

// Bad options are refused before any worker starts, with the option named (issue 12: with
// worker processes an unaffordable N_tot came back as "task 0: ..." and exit 3).
TEST(Mission, CheckMissionNamesTheOptionBeforeWorkersStart) {
  const Scenario sc = scenario_with({"uav.energy_j=12000"});
  MissionOptions o;
  o.total_waypoints = 1000;
  const auto option_of = [&](const std::function<void()>& f) {
    try {
      f();
    } catch (const MissionOptionError& e) {
      return e.option();
    }
    return std::string("(no MissionOptionError)");
  };
  EXPECT_EQ(option_of([&] { check_mission(sc, o); }), "total_waypoints");
  EXPECT_EQ(option_of([&] { run_monte_carlo(sc, o, 2, 2, nullptr); }), "total_waypoints");
  o.approach = Approach::straight;  // ignores N_tot
  EXPECT_NO_THROW(check_mission(sc, o));
  o = MissionOptions{};
  o.eta = std::nan("");
  EXPECT_EQ(option_of([&] { check_mission(sc, o); }), "eta");
  o = MissionOptions{};
  o.method = "newton";
  EXPECT_EQ(option_of([&] { check_mission(sc, o); }), "method");
  // An approach is an enum: a name that is none of them is refused where text is parsed
  // (tests/named_enum_test.cpp), and cannot reach check_mission.
}

// N_tot beyond what E_tot can fly is refused up front (it used to be designed with negative
// stage budgets and flown far beyond E_tot); the largest N_tot that fits flies within E_tot.
TEST(Mission, RefusesMoreWaypointsThanTheEnergyBuys) {
  const Scenario sc = scenario_with({"uav.energy_j=12000"});
  const int n_stage = sc.design.n_stage;
  // The least energy of N waypoints split as the mission splits them (first stage, rest).
  const auto least = [&](int n, int first) {
    const int a = std::min(n, first);
    return least_stage_energy_j(sc.uav, a) + (n > a ? least_stage_energy_j(sc.uav, n - a) : 0.0);
  };
  int most = 0;
  while (least(most + 1, n_stage) <= sc.uav.energy_j - kEnergyMarginJ) ++most;
  for (const Approach approach : {Approach::tradeoff, Approach::one_stage}) {
    SCOPED_TRACE(approach);
    MissionOptions o;
    o.approach = approach;
    o.total_waypoints = 1000;
    try {
      run_mission(sc, o);
      FAIL() << "1000 waypoints on 12 kJ were accepted";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("total waypoints = 1000"), std::string::npos) << msg;
      EXPECT_NE(msg.find("uav.energy_j"), std::string::npos) << msg;
    }
  }
  MissionOptions o;
  o.approach = Approach::one_stage;
  o.total_waypoints = most + 1;
  if (least(most + 1, most + 1) > sc.uav.energy_j - kEnergyMarginJ) {
    EXPECT_THROW(run_mission(sc, o), std::invalid_argument);
  }
  o.total_waypoints = most;
  const MissionResult r = run_mission(sc, o);
  expect_consistent_mission(sc, r);
  EXPECT_EQ(static_cast<int>(r.uavs[0].waypoints.size()), most);
}

// One-stage without N_tot takes the largest N whose least energy fits the stage budget
// (E_tot - kEnergyMarginJ): with E_tot just 5 mJ above the least energy of 20 waypoints,
// 20 would not fit the budget, so it flies 19.
TEST(Mission, OneStageSizeLeavesTheEnergyMargin) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = least_stage_energy_j(sc.uav, 20) + 0.5 * kEnergyMarginJ;
  MissionOptions o;
  o.approach = Approach::one_stage;
  const MissionResult r = run_mission(sc, o);
  expect_consistent_mission(sc, r);
  EXPECT_EQ(r.uavs[0].waypoints.size(), 19u);
  EXPECT_FALSE(r.solver_failure);
}

// The budgets (problems/scenario/scenario_io.hpp): a one-stage design of more than
// kMaxDesignWaypoints and a total beyond kMaxMissionWaypoints are refused before any design starts.
TEST(Mission, OneStageAndTotalWaypointsStayWithinTheBudgets) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = least_stage_energy_j(sc.uav, kMaxDesignWaypoints + 1) + 1.0;
  MissionOptions o;
  o.approach = Approach::one_stage;
  try {
    run_mission(sc, o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(kMaxDesignWaypoints + 1) + " waypoints"),
              std::string::npos)
        << e.what();
  }
  o.approach = Approach::tradeoff;
  o.total_waypoints = kMaxMissionWaypoints + 1;
  EXPECT_THROW(run_mission(sc, o), std::invalid_argument);
}

// ---- Approaches --------------------------------------------------------------------------

TEST(Mission, ApproachesFixTheirWeight) {
  const Scenario sc = scenario_with({"uav.energy_j=9000", "design.n_stage=10"});
  MissionOptions o;
  o.eta = 0.3;  // ignored by comm-only and sensing-only
  o.approach = Approach::comm_only;
  const MissionResult comm = run_mission(sc, o);
  o.approach = Approach::sensing_only;
  const MissionResult sensing = run_mission(sc, o);
  o.approach = Approach::tradeoff;
  const MissionResult tradeoff = run_mission(sc, o);
  EXPECT_EQ(comm.approach, Approach::comm_only);
  EXPECT_EQ(comm.eta, 0.0);
  EXPECT_EQ(sensing.approach, Approach::sensing_only);
  EXPECT_EQ(sensing.eta, 1.0);
  EXPECT_EQ(tradeoff.eta, 0.3);
  for (const MissionResult* r : {&comm, &sensing, &tradeoff}) {
    SCOPED_TRACE(r->approach);
    expect_consistent_mission(sc, *r);
  }
  // Serving the user alone gives the best rate.
  EXPECT_GT(comm.metrics.rate_mean_bps, sensing.metrics.rate_mean_bps);
  EXPECT_GE(comm.metrics.rate_mean_bps, tradeoff.metrics.rate_mean_bps);

  o.approach = Approach::tradeoff;
  o.eta = 1.5;
  EXPECT_THROW(run_mission(sc, o), std::invalid_argument);
}

// Clarification 7 on the default scenario (35 kJ): fly at Vstr towards the midpoint of the
// initial estimate and the user, stay there, every mu-th waypoint a hover, until the next
// waypoint no longer fits in the energy.
TEST(Mission, StraightFliesToTheMidpointAndStaysUntilTheEnergyRunsOut) {
  const Scenario sc = default_scenario();
  const ModelConstants k = ModelConstants::from(sc);
  MissionOptions o;
  o.approach = Approach::straight;
  const MissionResult r = run_mission(sc, o);
  expect_consistent_mission(sc, r);
  ASSERT_EQ(r.stages.size(), 1u);

  const Vec2 goal{(sc.scene.target_guess[0] + sc.scene.user[0]) / 2,
                  (sc.scene.target_guess[1] + sc.scene.user[1]) / 2};
  const double length = distance(sc.uav.base, goal);
  const double step = sc.uav.vstr_mps * sc.uav.flight_s;
  const int arrival = static_cast<int>(std::ceil(length / step));  // first waypoint on the goal
  ASSERT_GT(static_cast<int>(r.uavs[0].waypoints.size()), arrival) << "35 kJ reaches the midpoint";
  for (int i = 1; i <= static_cast<int>(r.uavs[0].waypoints.size()); ++i) {
    const Vec2& s = r.uavs[0].waypoints[i - 1];
    const double along = std::min(i * step, length);
    EXPECT_NEAR(distance(s, sc.uav.base), along, 1e-9) << "waypoint " << i;
    EXPECT_NEAR(distance(s, goal), length - along, 1e-9) << "waypoint " << i;
  }
  EXPECT_EQ(r.uavs[0].waypoints.back(), r.uavs[0].waypoints[arrival - 1]);  // stays on the midpoint

  // The energy runs out: the next (stationary) waypoint would cost Tf P(0), plus a hover if it
  // is a hovering point, and that no longer fits.
  const int n = static_cast<int>(r.uavs[0].waypoints.size());
  const double next_cost = k.flight_s * k.hover_power_w() +
                           ((n + 1) % sc.uav.mu == 0 ? k.hover_s * k.hover_power_w() : 0);
  EXPECT_LE(r.metrics.energy_j, sc.uav.energy_j);
  EXPECT_GT(r.metrics.energy_j + next_cost, sc.uav.energy_j);
}

TEST(Mission, OneStageDesignsTheGivenWaypointsAtOnce) {
  const Scenario sc = scenario_with({"uav.energy_j=12000"});
  MissionOptions o;
  o.approach = Approach::one_stage;
  o.total_waypoints = 30;
  const MissionResult r = run_mission(sc, o);
  expect_consistent_mission(sc, r);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_EQ(r.stages[0].waypoints, 30);
  EXPECT_EQ(r.uavs[0].waypoints.size(), 30u);
  EXPECT_EQ(r.uavs[0].hover_indices, (std::vector<int>{5, 10, 15, 20, 25, 30}));
  EXPECT_FALSE(r.solver_failure);
}

// Fig. 9 mode: N_tot = 80 in stages of N_stg = 25 gives 25, 25, 25 and a last stage of 5.
TEST(Mission, TotalWaypointsSplitIntoStages) {
  const Scenario sc = default_scenario();
  MissionOptions o;
  o.total_waypoints = 80;
  const MissionResult r = run_mission(sc, o);
  expect_consistent_mission(sc, r);
  std::vector<int> sizes;
  for (const StageRecord& s : r.stages) sizes.push_back(s.waypoints);
  EXPECT_EQ(sizes, (std::vector<int>{25, 25, 25, 5}));
  EXPECT_EQ(r.uavs[0].waypoints.size(), 80u);
  EXPECT_EQ(r.uavs[0].hover_indices.size(), 16u);
}

// N_tot = 31 in stages of 12: 12, 12, 7, hovering points counted inside each stage.
TEST(Mission, HoveringPointsAreCountedInsideEachStage) {
  const Scenario sc = scenario_with({"uav.energy_j=12000", "design.n_stage=12"});
  MissionOptions o;
  o.total_waypoints = 31;
  const MissionResult r = run_mission(sc, o);
  expect_consistent_mission(sc, r);
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[2].waypoints, 7);
  EXPECT_EQ(r.uavs[0].hover_indices, (std::vector<int>{5, 10, 17, 22, 29}));
  EXPECT_EQ(r.uavs[0].measurements[0].size(), 5u);
}

// ---- Reproducibility ---------------------------------------------------------------------

TEST(Mission, SameSeedSameMissionBitForBit) {
  const Scenario sc = scenario_with({"uav.energy_j=9000", "design.n_stage=10"});
  MissionOptions o;
  o.seed = 42;
  const MissionResult a = run_mission(sc, o);
  const MissionResult b = run_mission(sc, o);
  ASSERT_GE(a.stages.size(), 2u);  // the second stage depends on the first stage's noise
  EXPECT_EQ(a.uavs[0].waypoints, b.uavs[0].waypoints);
  EXPECT_EQ(a.uavs[0].measurements[0], b.uavs[0].measurements[0]);
  EXPECT_EQ(a.targets[0].estimate, b.targets[0].estimate);
  EXPECT_EQ(a.metrics.energy_j, b.metrics.energy_j);
  EXPECT_EQ(a.metrics.crb_sum_m2, b.metrics.crb_sum_m2);
  EXPECT_EQ(a.metrics.rate_mean_bps, b.metrics.rate_mean_bps);
  for (std::size_t m = 0; m < a.stages.size(); ++m) {
    EXPECT_EQ(a.stages[m].design.objective_history, b.stages[m].design.objective_history);
  }

  o.seed = 43;
  const MissionResult c = run_mission(sc, o);
  EXPECT_NE(a.uavs[0].measurements[0], c.uavs[0].measurements[0]);
  EXPECT_NE(a.targets[0].estimate, c.targets[0].estimate);
}

bool same_outcome(const RunRow& a, const RunRow& b) {
  return a.run == b.run && a.seed == b.seed && a.error_sq_m2 == b.error_sq_m2 &&
         a.grid_error_sq_m2 == b.grid_error_sq_m2 && a.crb_m2 == b.crb_m2 &&
         a.rate_avg_bps == b.rate_avg_bps && a.energy_j == b.energy_j &&
         a.waypoints == b.waypoints && a.hover_points == b.hover_points && a.stages == b.stages &&
         a.iterations == b.iterations && a.solver_failure == b.solver_failure;
}

// Clarification 9: each run flies the whole mission with its own seed, and the rows do not
// depend on the number of workers (solve_s, a wall time, is the only field that may differ).
TEST(MonteCarlo, RowsDoNotDependOnTheWorkerCount) {
  const Scenario sc = scenario_with({"uav.energy_j=9000", "design.n_stage=10"});
  MissionOptions o;
  o.seed = 7;
  const MonteCarloResult one = run_monte_carlo(sc, o, 3, 1, nullptr);
  const MonteCarloResult two = run_monte_carlo(sc, o, 3, 2, nullptr);
  ASSERT_EQ(one.rows.size(), 3u);
  ASSERT_EQ(two.rows.size(), 3u);
  for (int r = 0; r < 3; ++r) {
    SCOPED_TRACE("run " + std::to_string(r));
    EXPECT_TRUE(same_outcome(one.rows[r], two.rows[r])) << serialise(one.rows[r]) << "\n"
                                                        << serialise(two.rows[r]);
    EXPECT_EQ(one.rows[r].run, r);
    EXPECT_EQ(one.rows[r].seed, task_seed(o.seed, r));
    // A row is the mission flown alone with that seed.
    MissionOptions alone = o;
    alone.seed = task_seed(o.seed, r);
    EXPECT_TRUE(same_outcome(one.rows[r], run_row(r, run_mission(sc, alone))));
  }
  // Fresh noise in every run.
  EXPECT_NE(one.rows[0].error_sq_m2, one.rows[1].error_sq_m2);
  EXPECT_NE(one.rows[1].error_sq_m2, one.rows[2].error_sq_m2);

  const MonteCarloSummary& s = one.summary;
  EXPECT_EQ(s.runs, 3);
  double mse = 0;
  for (const RunRow& row : one.rows) mse += row.error_sq_m2 / 3;
  EXPECT_NEAR(s.mse_m2, mse, 1e-12 * mse);
  EXPECT_EQ(s.mse_m2, two.summary.mse_m2);
  EXPECT_EQ(s.crb_m2_mean, two.summary.crb_m2_mean);
}

// A batch (run_monte_carlos: the runs of several Monte Carlos in one pool, as a mission front
// flies its points) gives each Monte Carlo the rows it gets alone, whatever the worker count.
TEST(MonteCarlo, ABatchGivesEveryMonteCarloItsOwnRows) {
  const Scenario sc = scenario_with({"uav.energy_j=9000", "design.n_stage=10"});
  MissionOptions a;
  a.seed = 7;
  MissionOptions b = a;
  b.seed = 8;
  b.eta = 0.3;
  const MonteCarloResult alone_a = run_monte_carlo(sc, a, 2, 1, nullptr);
  const MonteCarloResult alone_b = run_monte_carlo(sc, b, 1, 1, nullptr);
  for (const int workers : {1, 2}) {
    SCOPED_TRACE("workers " + std::to_string(workers));
    const std::vector<MonteCarloResult> batch =
        run_monte_carlos({{sc, a, 2}, {sc, b, 1}}, workers, nullptr);
    ASSERT_EQ(batch.size(), 2u);
    ASSERT_EQ(batch[0].rows.size(), 2u);
    ASSERT_EQ(batch[1].rows.size(), 1u);
    for (int r = 0; r < 2; ++r) EXPECT_TRUE(same_outcome(batch[0].rows[r], alone_a.rows[r]));
    EXPECT_TRUE(same_outcome(batch[1].rows[0], alone_b.rows[0]));
    EXPECT_EQ(batch[1].rows[0].seed, task_seed(b.seed, 0));
    EXPECT_EQ(batch[0].summary.crb_m2_mean, alone_a.summary.crb_m2_mean);
    EXPECT_EQ(batch[1].eta, alone_b.eta);
  }
  // Every job is checked before any mission flies.
  EXPECT_THROW(run_monte_carlos({{sc, a, 1}, {sc, b, 0}}, 1, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace isac

namespace isac {
namespace {

// ---- Mission horizon (design.horizon = "mission") ----------------------------------------

// A direct mission of the default scenario with `keys` and the mission horizon.
struct HorizonMission {
  Scenario scenario;
  MissionResult result;
};
HorizonMission direct_with_horizon(std::vector<std::string> keys, int total_waypoints = 0) {
  keys.push_back("design.horizon=mission");
  HorizonMission h{scenario_with(keys), {}};
  MissionOptions o;
  o.method = "direct";
  o.eta = h.scenario.design.eta;
  o.total_waypoints = total_waypoints;
  h.result = run_mission(h.scenario, o);
  return h;
}

// E_tot = 9 kJ buys 40 waypoints at the least power; N_stg = 10: every stage plans the rest of
// the mission (one of the candidate lengths, at most what the energy left buys, at least N_stg
// until the last stage) and flies its first min(10, plan); the plans shrink, each keeps the tail
// the previous one promised, and the mission ends when nothing more is affordable.
TEST(MissionHorizon, EveryStagePlansTheRestAndFliesItsFirstWaypoints) {
  const auto [sc, r] = direct_with_horizon({"uav.energy_j=9000", "design.n_stage=10"});
  ASSERT_EQ(sc.design.horizon, DesignHorizon::mission);
  expect_consistent_mission(sc, r);
  EXPECT_FALSE(r.solver_failure);
  ASSERT_GE(r.stages.size(), 3u);
  const int first_plan = largest_affordable_stage(sc.uav, sc.uav.energy_j - kEnergyMarginJ);
  ASSERT_EQ(first_plan, 40);
  EXPECT_LE(r.stages[0].planned_waypoints, first_plan);
  EXPECT_GT(r.stages[0].planned_waypoints, sc.design.n_stage);
  double left = sc.uav.energy_j;
  for (std::size_t m = 0; m < r.stages.size(); ++m) {
    const StageRecord& s = r.stages[m];
    EXPECT_EQ(s.waypoints, std::min(sc.design.n_stage, s.planned_waypoints)) << "stage " << m + 1;
    EXPECT_LE(s.planned_waypoints, largest_affordable_stage(sc.uav, left)) << "stage " << m + 1;
    EXPECT_NEAR(s.energy_budgets_j[0], left - kEnergyMarginJ, kEnergyMarginJ / 2)
        << "stage " << m + 1;
    if (m > 0) {
      // The tail the previous plan promised is among the lengths tried (a re-plan at the new
      // estimate may keep a shorter one).
      const int promised = r.stages[m - 1].planned_waypoints - r.stages[m - 1].waypoints;
      EXPECT_TRUE(contains(s.plans_tried, promised))
          << "stage " << m + 1 << " never tried the " << promised << " waypoints stage " << m
          << "'s plan promised";
      EXPECT_TRUE(contains(s.plans_tried, s.planned_waypoints)) << "stage " << m + 1;
    }
    // The plan is feasible for the energy left: stage and tail together.
    EXPECT_TRUE(s.design.metrics.feasible) << "stage " << m + 1;
    EXPECT_LE(s.design.metrics.energy_j[0], s.energy_budgets_j[0] * (1 + kFeasibilityTolerance));
    left -= s.energy_j[0];
  }
  // The first plan flown whole is the last stage (energy it leaves is not flown as a further
  // stage); every stage before it flew part of its plan.
  for (std::size_t m = 0; m + 1 < r.stages.size(); ++m)
    EXPECT_GT(r.stages[m].planned_waypoints, r.stages[m].waypoints) << "stage " << m + 1;
  EXPECT_EQ(r.stages.back().planned_waypoints, r.stages.back().waypoints);
}

// A plan's length is a design choice: at the most the energy buys every waypoint flies at the
// least power, slowly; the candidate lengths (the most at half-way and at full speed too) let
// a mission reach its user sooner. The kept plan is the best of them by the one ranking rule,
// and no worse than the longest plan alone.
TEST(MissionHorizon, ThePlanLengthIsChosenAmongCandidates) {
  const auto [sc, r] = direct_with_horizon({"uav.energy_j=20000", "design.eta=0.5"});
  ASSERT_FALSE(r.stages.empty());
  const StageRecord& first = r.stages.front();
  EXPECT_NE(first.design.status.find("tried"), std::string::npos) << first.design.status;
  // Stage 1 tries the most the energy buys at V*, at half-way to Vmax and at Vmax: three
  // distinct lengths, the longest first, each at least N_stg; the kept one is among them.
  const int longest = largest_affordable_stage(sc.uav, first.energy_budgets_j[0]);
  ASSERT_EQ(first.plans_tried.size(), 3u);
  EXPECT_EQ(first.plans_tried[0], longest);
  EXPECT_GT(first.plans_tried[0], first.plans_tried[1]);
  EXPECT_GT(first.plans_tried[1], first.plans_tried[2]);
  EXPECT_GE(first.plans_tried[2], sc.design.n_stage);
  EXPECT_TRUE(contains(first.plans_tried, first.planned_waypoints));
  // Here a shorter, faster plan than the longest wins (the longest forces V* everywhere).
  EXPECT_LT(first.planned_waypoints, longest);
}

// With N_tot the plan is the waypoints still to come, in stages of N_stg.
TEST(MissionHorizon, TotalWaypointsArePlannedAsTheRestOfTheMission) {
  const auto [sc, r] = direct_with_horizon({"uav.energy_j=9000", "design.n_stage=10"}, 24);
  expect_consistent_mission(sc, r);
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[0].planned_waypoints, 24);
  EXPECT_EQ(r.stages[1].planned_waypoints, 14);
  EXPECT_EQ(r.stages[2].planned_waypoints, 4);
  EXPECT_EQ(r.stages[2].waypoints, 4);
  EXPECT_EQ(r.metrics.waypoints, 24);
}

// Replaying a mission's stage problems (stage_problems_of) gives its plans: the same sizes,
// budgets and estimates, so designing them again gives the same paths.
TEST(MissionHorizon, StageProblemsOfReplayThePlans) {
  const auto [sc, r] = direct_with_horizon({"uav.energy_j=7000", "design.n_stage=10"});
  const std::vector<MultiUavStage> stages = stage_problems_of(sc, r);
  ASSERT_EQ(stages.size(), r.stages.size());
  const auto designer = make_stage_designer("direct");
  for (std::size_t m = 0; m < stages.size(); ++m) {
    EXPECT_EQ(stages[m].n_waypoints, r.stages[m].planned_waypoints) << "stage " << m + 1;
    EXPECT_EQ(designer->design(stages[m]).paths, r.stages[m].design.paths) << "stage " << m + 1;
  }
}

// The rate floor binds the forecast final mission value, not the running mean: with the V^2
// parasite term at 20 kJ a floor of 8.88 Mbit/s is missed by every greedy mission (issue 21:
// the floor is met by early stages far from the user, and the short last stage cannot keep the
// mean), and met with the horizon. The seed is the run of a 10-run Monte Carlo whose plan was
// energy-tight at its fourth stage: the next stage then once dropped the plan's last waypoint
// to round-off and missed the floor by 0.3% (fly_mission_horizon's promised tail).
TEST(MissionHorizon, RateFloorBindsTheForecastFinalMeanRate) {
  const std::vector<std::string> keys{"uav.power.parasite_exponent=2", "uav.energy_j=20000",
                                      "design.objective=rate-floor",
                                      "design.rate_floor_bps=8.88e6"};
  MissionOptions o;
  o.method = "direct";
  o.seed = 17911839290282890590ULL;
  std::vector<std::string> greedy_keys = keys;
  greedy_keys.push_back("design.horizon=stage");
  const Scenario greedy = scenario_with(greedy_keys);
  o.eta = greedy.design.eta;
  const MissionResult g = run_mission(greedy, o);
  EXPECT_GT(g.infeasible_stages, 0);
  EXPECT_LT(g.metrics.rate_mean_bps, 8.88e6);

  std::vector<std::string> with_horizon = keys;
  with_horizon.push_back("design.horizon=mission");
  const Scenario sc = scenario_with(with_horizon);
  const MissionResult r = run_mission(sc, o);
  EXPECT_EQ(r.infeasible_stages, 0);
  EXPECT_EQ(r.clipped_stages, 0);
  EXPECT_FALSE(r.solver_failure);
  EXPECT_GE(r.metrics.rate_mean_bps, 8.88e6 * (1 - kFeasibilityTolerance));
  // Each plan met the floor as a forecast of the final mean rate.
  for (const StageRecord& s : r.stages) EXPECT_TRUE(s.design.metrics.constraint_met);
}

// Every approach that designs keeps the mission's invariants with the horizon (energy within
// E_tot, stages chained, hovers, measurements, estimates). Found by the study: a last stage
// whose kept plan (the promised tail, 8 waypoints) was shorter than the 9 then affordable flew
// 9, the ninth at (0, 0): 5.3 MJ at 10 kJ, sensing-only.
TEST(MissionHorizon, EveryDesigningApproachKeepsTheMissionsInvariants) {
  const Scenario sc = scenario_with({"uav.energy_j=10000", "design.horizon=mission"});
  for (const Approach approach :
       {Approach::tradeoff, Approach::comm_only, Approach::sensing_only}) {
    for (const char* method : {"sca", "direct"}) {
      SCOPED_TRACE(fmt::format("{} {}", name_of(approach), method));
      MissionOptions o;
      o.approach = approach;
      o.method = method;
      o.eta = sc.design.eta;
      const MissionResult r = run_mission(sc, o);
      expect_consistent_mission(sc, r);
      EXPECT_FALSE(r.solver_failure);
      for (const StageRecord& s : r.stages)
        EXPECT_TRUE(contains(s.plans_tried, s.planned_waypoints));
    }
  }
}

// A fleet takes the horizon on the one runner: every UAV plans at most what the UAV with the
// least energy left can still buy, and all fly in step.
TEST(MissionHorizon, AFleetPlansInStep) {
  const Scenario sc = load_scenario(std::string(ISAC_SOURCE_DIR) + "/scenarios/two-uav.toml",
                                    {"uav[0].energy_j=7000", "uav[1].energy_j=6000",
                                     "design.n_stage=10", "design.horizon=mission"});
  MissionOptions o;
  o.method = "direct";
  o.eta = sc.design.eta;
  const MissionResult r = run_mission(sc, o);
  ASSERT_EQ(r.uavs.size(), 2u);
  EXPECT_FALSE(r.solver_failure);
  const Fleet fleet = fleet_of(sc);
  EXPECT_LE(r.stages.front().planned_waypoints,
            largest_affordable_stage(fleet.uavs[1], 6000.0 - kEnergyMarginJ));
  EXPECT_GT(r.stages.front().planned_waypoints, sc.design.n_stage);
  for (std::size_t u = 0; u < 2; ++u) {
    EXPECT_LE(r.uavs[u].energy_j, fleet.uavs[u].energy_j);
    // Each UAV's budget is its own energy left (minus the margin) at every stage.
    double left = fleet.uavs[u].energy_j;
    for (std::size_t m = 0; m < r.stages.size(); ++m) {
      EXPECT_NEAR(r.stages[m].energy_budgets_j[u], left - kEnergyMarginJ, kEnergyMarginJ / 2)
          << "UAV " << u << ", stage " << m + 1;
      left -= r.stages[m].charged_energy_j[u];
    }
  }
  EXPECT_GE(r.metrics.waypoints, r.stages.front().planned_waypoints);
}

// A plan beyond the design budget is refused with the key that asked for it.
TEST(MissionHorizon, APlanBeyondTheDesignBudgetIsRefused) {
  Scenario sc = scenario_with({"design.horizon=mission"});
  sc.uav.energy_j = least_stage_energy_j(sc.uav, kMaxDesignWaypoints + 1) + 1.0;
  MissionOptions o;
  try {
    run_mission(sc, o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("design.horizon"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(kMaxDesignWaypoints + 1) + " waypoints"),
              std::string::npos)
        << e.what();
  }
}

TEST(MissionHorizon, AnUnknownHorizonNamesTheAllowedOnes) {
  try {
    scenario_with({"design.horizon=sideways"});
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("design.horizon"), std::string::npos) << what;
    EXPECT_NE(what.find("sideways"), std::string::npos) << what;
    EXPECT_NE(what.find("stage"), std::string::npos) << what;
    EXPECT_NE(what.find("mission"), std::string::npos) << what;
  }
}

// ---- Energy charging (uav.energy_charging = v2) ----------------------------------------

// The authors' accounting: every design keeps the exact P(V) (V^3 parasite term), a flown stage is
// charged with the V^2 term. Stage 1 is the same design under both; the mission then flies on
// after its true budget, the charged energy stays within E_tot, and each stage's charge is its
// path's energy with the V^2 term.
TEST(EnergyCharging, VTwoChargesFlownStagesWithTheVSquaredTermOnly) {
  const Scenario exact = scenario_with({"uav.energy_j=20000"});
  const Scenario v2 = scenario_with({"uav.energy_j=20000", "uav.energy_charging=v2"});
  ASSERT_EQ(v2.uav.energy_charging, EnergyCharging::v2);
  MissionOptions o;
  o.method = "direct";
  o.eta = exact.design.eta;
  const MissionResult a = run_mission(exact, o);
  const MissionResult b = run_mission(v2, o);
  ASSERT_FALSE(a.stages.empty());
  ASSERT_FALSE(b.stages.empty());
  EXPECT_EQ(a.stages[0].design.paths, b.stages[0].design.paths);
  EXPECT_EQ(a.metrics.charged_energy_j, a.metrics.energy_j);
  EXPECT_LE(b.metrics.charged_energy_j, 20000.0);
  EXPECT_GT(b.metrics.energy_j, 20000.0) << "the V^2 accounting flies on after the true budget";
  EXPECT_GT(b.metrics.waypoints, a.metrics.waypoints);
  ModelConstants charged = ModelConstants::from(v2);
  charged.power.parasite_exponent = 2;
  const ModelConstants k = ModelConstants::from(v2);
  Vec2 start = v2.uav.base;
  for (const StageRecord& s : b.stages) {
    const std::vector<Vec2> path(s.design.paths[0].begin(),
                                 s.design.paths[0].begin() + s.waypoints);
    EXPECT_NEAR(s.charged_energy_j[0], path_energy_j(charged, start, path, s.hover_points),
                1e-9 * s.charged_energy_j[0]);
    EXPECT_NEAR(s.energy_j[0], path_energy_j(k, start, path, s.hover_points), 1e-9 * s.energy_j[0]);
    EXPECT_LT(s.charged_energy_j[0], s.energy_j[0]);
    start = path.back();
  }
  EXPECT_TRUE(std::any_of(b.warnings.begin(), b.warnings.end(), [](const std::string& w) {
    return contains(w, "uav.energy_charging = v2");
  }));
  // Straight flies until the charged energy runs out.
  o.approach = Approach::straight;
  EXPECT_GT(run_mission(v2, o).metrics.waypoints, run_mission(exact, o).metrics.waypoints);
}

// The mission budget bounds the waypoints the energy buys as charged: under v2 a waypoint is
// charged less, so an E_tot the exact accounting accepts can buy more than the budget.
TEST(EnergyCharging, TheWaypointBudgetCountsWhatV2Charges) {
  Scenario sc = default_scenario();
  sc.uav.energy_j = least_stage_energy_j(sc.uav, kMaxMissionWaypoints + 1) - 1.0;
  EXPECT_NO_THROW(validate_scenario(sc));
  sc.uav.energy_charging = EnergyCharging::v2;
  try {
    validate_scenario(sc);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_TRUE(contains(e.what(), "uav.energy_j")) << e.what();
    EXPECT_TRUE(contains(e.what(), "uav.energy_charging = v2")) << e.what();
  }
}

TEST(Mission, RunMissionFliesAFleetsArraysNotItsSingleUavKeys) {
  // Found by a newcomer's try: a fleet scenario once went through the single-UAV runner and
  // flew the single-UAV keys, ignoring the [[uav]] arrays. There is one runner now: it flies
  // every UAV from its own base with its own battery.
  const Scenario fleet =
      load_scenario(std::string(ISAC_SOURCE_DIR) + "/scenarios/two-uav.toml",
                    {"uav[0].energy_j=8000", "uav[1].energy_j=8000", "design.n_stage=10"});
  MissionOptions o;
  o.approach = Approach::straight;
  const MissionResult r = run_mission(fleet, o);
  ASSERT_EQ(r.uavs.size(), 2u);
  for (std::size_t u = 0; u < 2; ++u) {
    ASSERT_FALSE(r.uavs[u].waypoints.empty());
    const Vec2 base = fleet.fleet.uavs[u].base;
    EXPECT_LE(distance(r.uavs[u].waypoints.front(), base),
              fleet.fleet.uavs[u].vstr_mps * ModelConstants::from(fleet).flight_s * (1 + 1e-12))
        << "UAV " << u << " starts at its base";
    EXPECT_LE(r.uavs[u].energy_j, 8000.0);
  }
}

}  // namespace
}  // namespace isac
