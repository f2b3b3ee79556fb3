// design_fleet_stage (design/fleet_stage_design.hpp) and the fleet start paths
// (problems/model/fleet_paths.hpp): U = 1 is the single-UAV direct design; a mirror-symmetric
// two-UAV scene gives a mirror-symmetric design whose separation binds and holds under the
// exact model; a shared user; the worst-CRB objective against the sum; the fall-back on a
// solver failure; named errors.
#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_sca_problem.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace isac {
namespace {
using test::first_stage;

using test::default_constants;
using test::distance;
using test::mirrored;
using test::relative;

// The one stage designer, by method name (the fleet tests' former design_fleet_stage).
struct Method {
  std::string method = "direct";
  DesignOptions design;
};
StageDesign design_with(const MultiUavStage& stage, const Method& m) {
  return make_stage_designer(m.method, m.design)->design(stage);
}

// Stage 2 of a mission whose stage 1 flew its straight path (N = 25), N = 20 here.
MultiUavStage second_stage(const ModelConstants& k) {
  MultiUavStage first = first_stage();
  const std::vector<Vec2> flown = test::straight_path(first);
  MultiUavStage s = first;
  s.target_estimates[0] = {1100.0, 800.0};
  s = test::after_flight(s, flown);
  s.n_waypoints = 20;
  s.energy_budgets_j[0] =
      first.energy_budgets_j[0] -
      path_energy_j(k, first.starts[0], flown,
                    static_cast<int>(hover_indices(first.n_waypoints, k.mu).size()));
  return s;
}

// The mirror scene of tests/multi_uav_stage_test.cpp: bases 150 m apart, users 100 m apart,
// the target on the axis x = 750 m; both UAVs head for the axis and a 200 m separation binds.
MultiUavStage mirror_scene(const ModelConstants& k) {
  const double lx = k.lx;
  UavConstants left = k.uav(), right = k.uav();
  left.user = {700.0, 1200.0};
  right.user = mirrored(left.user, lx);
  MultiUavStage stage;
  stage.scene = k.scene();
  stage.uavs = {left, right};
  stage.starts = {{675.0, 100.0}, mirrored({675.0, 100.0}, lx)};
  stage.energy_budgets_j = {12000.0, 12000.0};
  stage.target_estimates = {{lx / 2.0, 450.0}};
  stage.n_waypoints = 10;
  stage.eta = 0.8;
  stage.min_separation_m = 200.0;
  return stage;
}

void expect_exactly_feasible(const MultiUavStage& stage, const StageDesign& d) {
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(stage, d.paths);
  EXPECT_TRUE(m.feasible) << "violation " << m.max_relative_violation;
  EXPECT_TRUE(d.metrics.feasible);
  for (std::size_t u = 0; u < stage.uavs.size(); ++u) {
    EXPECT_LE(m.max_speed_mps[u], stage.uavs[u].vmax_mps * (1.0 + kFeasibilityTolerance)) << u;
    EXPECT_LE(m.energy_j[u], stage.energy_budgets_j[u] * (1.0 + kFeasibilityTolerance)) << u;
    EXPECT_EQ(m.energy_j[u], d.metrics.energy_j[u]) << u;
    EXPECT_EQ(m.rate_avg_bps[u], d.metrics.rate_avg_bps[u]) << u;
  }
  if (stage.uavs.size() > 1 && stage.min_separation_m > 0.0) {
    EXPECT_GE(m.min_distance_m, stage.min_separation_m * (1.0 - kFeasibilityTolerance));
  }
  EXPECT_EQ(m.objective, d.metrics.objective);
  EXPECT_EQ(m.crb_m2, d.metrics.crb_m2);
}

TEST(FleetPaths, OneUavGetsTheSingleUavStartPaths) {
  const ModelConstants k = default_constants();
  const MultiUavStage s = second_stage(k);
  const MultiUavStage stage = s;
  // Every family of the single UAV (the one list, start_families()).
  EXPECT_EQ(fleet_start_families(), start_families());
  for (const std::string& family : fleet_start_families()) {
    const FleetStartPaths p = fleet_start_paths(stage, family);
    ASSERT_EQ(p.paths.size(), 1u);
    const UavStageStart one{s.starts[0], s.n_waypoints, s.energy_budgets_j[0],
                            s.target_estimates[0], s.vstr_mps.empty() ? 20.0 : s.vstr_mps[0]};
    EXPECT_EQ(p.paths[0], start_path(k, one, family)) << family;
    EXPECT_TRUE(p.separated);
    EXPECT_FALSE(p.pushed);
  }
  EXPECT_THROW(fleet_start_paths(stage, "spiral"), std::invalid_argument);
}

TEST(FleetPaths, PathsThatMeetArePushedApartWithinTheirLimits) {
  // Two UAVs 120 m apart serving one user at x = 750 m: their user paths converge on it.
  const ModelConstants k = default_constants();
  MultiUavStage stage = mirror_scene(k);
  stage.uavs[0].user = stage.uavs[1].user = {750.0, 1200.0};
  stage.starts = {{690.0, 600.0}, {810.0, 600.0}};
  stage.n_waypoints = 25;
  stage.min_separation_m = 100.0;
  const FleetStartPaths p = fleet_start_paths(stage, "user");
  EXPECT_TRUE(p.pushed) << p.note;
  EXPECT_TRUE(p.separated) << p.note;
  EXPECT_GE(p.min_distance_m, 100.0);
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(stage, p.paths);
  EXPECT_TRUE(m.feasible) << m.max_relative_violation;
  for (std::size_t i = 0; i < p.paths[0].size(); ++i) {  // pushed symmetrically
    EXPECT_NEAR(p.paths[1][i][0], k.lx - p.paths[0][i][0], 1e-9);
    EXPECT_NEAR(p.paths[1][i][1], p.paths[0][i][1], 1e-9);
  }
  // From one point, 100 m apart after the first 1.5 s step needs 50 m sideways on top of a
  // 30 m step: more than Vmax Tf = 45 m. The paths stay as the family made them, and say so.
  stage.starts = {{750.0, 600.0}, {750.0, 600.0}};
  const FleetStartPaths q = fleet_start_paths(stage, "user");
  EXPECT_FALSE(q.separated);
  EXPECT_FALSE(q.pushed);
  EXPECT_NE(q.note.find("breaks the speed or energy limit of uav[0], uav[1]"), std::string::npos)
      << q.note;
}

TEST(FleetStageDesign, MirrorSymmetricSceneGivesAMirrorSymmetricDesignWithABindingSeparation) {
  const ModelConstants k = default_constants();
  const MultiUavStage stage = mirror_scene(k);
  const StageDesign d = design_with(stage, {});
  ASSERT_TRUE(d.success) << d.status;
  expect_exactly_feasible(stage, d);
  ASSERT_EQ(d.paths.size(), 2u);
  for (int i = 0; i < stage.n_waypoints; ++i) {
    const Vec2 m = mirrored(d.paths[0][i], k.lx);
    EXPECT_NEAR(d.paths[1][i][0], m[0], 1e-4) << "waypoint " << i + 1;
    EXPECT_NEAR(d.paths[1][i][1], m[1], 1e-4) << "waypoint " << i + 1;
  }
  EXPECT_NEAR(d.metrics.rate_avg_bps[0], d.metrics.rate_avg_bps[1],
              1e-6 * d.metrics.rate_avg_bps[0]);
  EXPECT_NEAR(d.metrics.energy_j[0], d.metrics.energy_j[1], 1e-6 * d.metrics.energy_j[0]);
  // The separation binds (to Ipopt's tolerance) and holds under the exact model.
  EXPECT_GE(d.metrics.min_distance_m, 200.0 * (1.0 - kFeasibilityTolerance));
  EXPECT_LT(d.metrics.min_distance_m, 200.0 * (1.0 + 1e-4));
  // Without it the UAVs come closer: the constraint is what keeps them apart.
  MultiUavStage free = stage;
  free.min_separation_m = 0.0;
  const StageDesign f = design_with(free, {});
  ASSERT_TRUE(f.success) << f.status;
  EXPECT_LT(f.metrics.min_distance_m, 190.0);
  EXPECT_LT(f.metrics.objective, d.metrics.objective);
}

TEST(FleetStageDesign, ASharedUserGetsBothUavsAndTheSeparationHolds) {
  // Communication only (eta = 0), both UAVs serve the same user: each flies to it on its own
  // channel, and the separation keeps them apart around it.
  const ModelConstants k = default_constants();
  MultiUavStage stage = mirror_scene(k);
  const Vec2 user{750.0, 700.0};
  stage.uavs[0].user = stage.uavs[1].user = user;
  stage.eta = 0.0;
  stage.n_waypoints = 15;
  stage.min_separation_m = 100.0;
  const StageDesign d = design_with(stage, {});
  ASSERT_TRUE(d.success) << d.status;
  expect_exactly_feasible(stage, d);
  EXPECT_GE(d.metrics.min_distance_m, 100.0 * (1.0 - kFeasibilityTolerance));
  EXPECT_LT(d.metrics.min_distance_m,
            100.0 * (1.0 + 1e-4));  // they would meet on the user otherwise
  for (const std::vector<Vec2>& w : d.paths) {
    EXPECT_LT(distance(w.back(), user), 50.0 + 1.0);  // at the user, half the separation off
  }
  // The user receives the sum; J is minus the mean over the two UAVs, 1/B-scaled.
  EXPECT_LT(relative(d.metrics.objective, -(d.metrics.rate_avg_bps[0] + d.metrics.rate_avg_bps[1]) /
                                              (2.0 * k.bandwidth_hz)),
            1e-12);
}

TEST(FleetStageDesign, AMovingUserIsFollowed) {
  // Communication only, one UAV, its user walking +x at 8 m/s: the design follows it (the rate
  // at slot i is to where the user is then), and serves it better than the design for a user
  // standing at its first position.
  const ModelConstants k = default_constants();
  MultiUavStage stage;
  stage.scene = k.scene();
  stage.uavs = {k.uav()};
  stage.uavs[0].user = {600.0, 800.0};
  stage.starts = {{560.0, 760.0}};
  stage.energy_budgets_j = {12000.0};
  stage.target_estimates = {{1200.0, 700.0}};
  stage.n_waypoints = 15;
  stage.eta = 0.0;
  UserParams walker{stage.uavs[0].user, {8.0, 0.0}};
  stage.user_tracks.emplace_back();
  for (int n = 1; n <= stage.n_waypoints; ++n) {
    stage.user_tracks[0].push_back(
        user_position_at(walker, stage.scene, waypoint_time_s(stage.scene, n)));
  }
  const StageDesign d = design_with(stage, {});
  ASSERT_TRUE(d.success) << d.status;
  expect_exactly_feasible(stage, d);
  for (int i = 4; i < stage.n_waypoints; ++i) {  // caught up after a few slots
    EXPECT_LT(distance(d.paths[0][i], stage.user_tracks[0][i]), 1.0) << "slot " << i + 1;
  }
  MultiUavStage standing = stage;
  standing.user_tracks.clear();
  const StageDesign s = design_with(standing, {});
  ASSERT_TRUE(s.success) << s.status;
  EXPECT_GT(d.metrics.rate_avg_bps[0],
            1.01 * evaluate_multi_uav_stage(stage, s.paths).rate_avg_bps[0]);
}

TEST(FleetStageDesign, WorstCrbDesignLowersTheLargestCrb) {
  // Two UAVs, two targets, one far from both starts: the sum design serves the near target
  // well and leaves the far one with the larger CRB~; the worst-CRB design lowers the largest.
  const ModelConstants k = default_constants();
  UavConstants a = k.uav(), b = k.uav();
  a.user = {300.0, 1200.0};
  b.user = {1200.0, 1200.0};
  MultiUavStage sum;
  sum.scene = k.scene();
  sum.uavs = {a, b};
  sum.starts = {{200.0, 200.0}, {500.0, 200.0}};
  sum.energy_budgets_j = {12000.0, 12000.0};
  sum.target_estimates = {{400.0, 500.0}, {1200.0, 700.0}};
  sum.n_waypoints = 15;
  sum.eta =
      1.0;  // CRB~ of 0.01-0.1 m^2 against rate terms of ~8: sensing only, or the rate decides
  sum.min_separation_m = 50.0;
  MultiUavStage worst = sum;
  worst.target_objective = TargetObjective::worst;
  const StageDesign ds = design_with(sum, {}), dw = design_with(worst, {});
  ASSERT_TRUE(ds.success) << ds.status;
  ASSERT_TRUE(dw.success) << dw.status;
  expect_exactly_feasible(sum, ds);
  expect_exactly_feasible(worst, dw);
  const auto largest = [](const std::vector<double>& v) {
    return *std::max_element(v.begin(), v.end());
  };
  EXPECT_LT(largest(dw.metrics.crb_m2), largest(ds.metrics.crb_m2));
  // And each design is the better one under its own objective.
  EXPECT_LE(dw.metrics.objective, evaluate_multi_uav_stage(worst, ds.paths).objective);
  EXPECT_LE(ds.metrics.objective, evaluate_multi_uav_stage(sum, dw.paths).objective);
}

TEST(FleetStageDesign, ASolverFailureFallsBackToTheBestFeasiblePointMet) {
  // Ipopt stopped after a few iterations: its end points are feasible but worse than the start
  // path (the start is kept, a fall-back) or better than it (kept); which, depends on the
  // iteration count, so a few are tried and the fall-back must happen at least once.
  const ModelConstants k = default_constants();
  const MultiUavStage stage = mirror_scene(k);
  int fell_back = 0;
  for (int iterations : {1, 2, 3, 4, 5, 6, 7, 8}) {
    Method o;
    o.design.solver_options["max_iterations"] = iterations;
    const StageDesign d = design_with(stage, o);
    EXPECT_FALSE(d.success) << d.status;
    EXPECT_NE(d.status.find("Maximum_Iterations_Exceeded"), std::string::npos) << d.status;
    expect_exactly_feasible(stage, d);
    if (d.fell_back) {  // the kept point is the start path of its family
      ++fell_back;
      EXPECT_EQ(d.paths, fleet_start_paths(stage, d.start).paths);
      EXPECT_NE(d.status.find("(kept the start path)"), std::string::npos) << d.status;
    }
  }
  EXPECT_GE(fell_back, 1) << "the fall-back was not exercised";
}

TEST(FleetStageDesign, UnknownMethodsStartsAndBadStagesAreNamedErrors) {
  const ModelConstants k = default_constants();
  const MultiUavStage stage = mirror_scene(k);
  const auto message = [&](const Method& o, const MultiUavStage& s) {
    try {
      design_with(s, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A fleet takes every method of the one designer.
  EXPECT_EQ(stage_designer_names().front(), "sca");
  Method o;
  o.method = "gradient";
  EXPECT_NE(
      message(o, stage).find("unknown design method 'gradient'; valid: sca,direct,sca+direct"),
      std::string::npos)
      << message(o, stage);
  o.method = "direct";
  o.design.starts = {"straight", "spiral"};
  EXPECT_NE(message(o, stage).find("'spiral' is not one of: straight,user,estimate,loop"),
            std::string::npos)
      << message(o, stage);
  MultiUavStage bad = stage;
  bad.energy_budgets_j.pop_back();
  EXPECT_NE(message({}, bad).find("starts and energy_budgets_j must have one entry per UAV (2)"),
            std::string::npos)
      << message({}, bad);
  bad = stage;
  bad.n_waypoints = 0;
  EXPECT_NE(message({}, bad).find("n_waypoints = 0: expected >= 1"), std::string::npos)
      << message({}, bad);
}

}  // namespace
}  // namespace isac
