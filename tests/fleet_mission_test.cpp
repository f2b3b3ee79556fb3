// Fleet missions (issue 10): the stage rule per UAV, the fused estimate, U = 1 against the
// single-UAV mission, energy and separation of a two-UAV mission under the exact model, the
// benchmarks, option errors, and result.json / trajectory.csv of both kinds of mission.
//
// Missions are short (8 kJ per UAV, stages of 10 waypoints) so the file runs in seconds.
#include "fixtures.hpp"
#include "isac/estimation/mission.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "isac/estimation/mission.hpp"
#include "isac/estimation/studies/result_json.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {

using test::distance;

Scenario small_scenario() { return load_scenario("", {"uav.energy_j=8000", "design.n_stage=10"}); }

// Two UAVs from the south edge, each serving its own user in the north (the users 100 m apart),
// one target between them (its guess off by ~100 m); no separation yet.
Scenario two_uav_scenario(double energy_j = 8000.0) {
  Scenario s = small_scenario();
  FleetUavParams a;
  static_cast<UavParams&>(a) = s.uav;
  a.energy_j = energy_j;
  a.base = {300.0, 100.0};
  a.user = 0;
  FleetUavParams b = a;
  b.base = {1200.0, 100.0};
  b.user = 1;
  b.altitude_m = 150.0;  // another altitude: its own ranges and noise
  s.fleet.uavs = {a, b};
  s.fleet.users = {UserParams{{400.0, 1100.0}, {0.0, 0.0}},
                   UserParams{{1100.0, 1100.0}, {0.0, 0.0}}};
  s.fleet.targets = {TargetParams{{750.0, 500.0}, {820.0, 430.0}}};
  return s;
}

MissionOptions direct_options(Approach approach = Approach::tradeoff) {
  MissionOptions o;
  o.approach = approach;
  o.method = "direct";
  o.seed = 7;
  return o;
}

// Every invariant of a flown fleet mission: stages add up per UAV, each UAV's energy is the
// exact energy of its path and within its budget, hovering points are every mu-th waypoint of
// each stage, one measurement per hovering point and target, the metrics are recomputable.
void expect_consistent(const Scenario& sc, const MissionResult& r) {
  const Fleet fleet = fleet_of(sc);
  const SceneConstants scene = scene_constants(sc, fleet);
  ASSERT_EQ(r.uavs.size(), fleet.uavs.size());
  ASSERT_EQ(r.targets.size(), fleet.targets.size());
  ASSERT_FALSE(r.stages.empty());
  double total = 0.0;
  for (std::size_t u = 0; u < r.uavs.size(); ++u) {
    const MissionUav& a = r.uavs[u];
    const UavConstants k = uav_constants(fleet, static_cast<int>(u));
    std::size_t offset = 0;
    double energy = 0.0;
    std::vector<int> hovers;
    for (std::size_t m = 0; m < r.stages.size(); ++m) {
      const StageRecord& st = r.stages[m];
      ASSERT_EQ(st.energy_j.size(), r.uavs.size());
      const std::vector<Vec2> path(a.waypoints.begin() + offset,
                                   a.waypoints.begin() + offset + st.waypoints);
      const Vec2 start = offset == 0 ? fleet.uavs[u].base : a.waypoints[offset - 1];
      EXPECT_NEAR(path_energy_j(scene, k, start, path, st.hover_points), st.energy_j[u],
                  1e-9 * st.energy_j[u])
          << "UAV " << u << " stage " << m + 1;
      if (r.approach != Approach::straight) {
        EXPECT_LE(st.energy_j[u], st.energy_budgets_j[u] * (1 + 1e-6) + 1e-6)
            << "UAV " << u << " stage " << m + 1;
      }
      for (int i : hover_indices(st.waypoints, scene.mu)) hovers.push_back(offset + i + 1);
      energy += st.energy_j[u];
      offset += st.waypoints;
    }
    EXPECT_EQ(offset, a.waypoints.size());
    EXPECT_EQ(a.hover_indices, hovers) << "UAV " << u;
    EXPECT_NEAR(a.energy_j, energy, 1e-9 * energy);
    EXPECT_LE(a.energy_j, fleet.uavs[u].energy_j) << "UAV " << u << " over its battery";
    ASSERT_EQ(a.measurements.size(), fleet.targets.size());
    for (const auto& ranges : a.measurements) EXPECT_EQ(ranges.size(), hovers.size());
    EXPECT_NEAR(a.rate_avg_bps, rate_sum_bps(scene, k, a.waypoints) / a.waypoints.size(),
                1e-9 * a.rate_avg_bps);
    total += a.energy_j;
  }
  EXPECT_NEAR(r.metrics.energy_j, total, 1e-9 * total);
  for (std::size_t j = 0; j < r.targets.size(); ++j) {
    const MissionTarget& t = r.targets[j];
    Fim<double> fim;
    for (std::size_t u = 0; u < r.uavs.size(); ++u) {
      std::vector<Vec2> points;
      for (int i : r.uavs[u].hover_indices) points.push_back(r.uavs[u].waypoints[i - 1]);
      fim +=
          fim_of_points(scene, uav_constants(fleet, static_cast<int>(u)), points, t.true_position);
    }
    EXPECT_NEAR(t.crb_m2, reported_crb(fim), 1e-9 * t.crb_m2);
    EXPECT_NEAR(t.estimate_error_m, distance(t.estimate, t.true_position), 1e-12);
    EXPECT_EQ(t.estimate, r.stages.back().target_estimates_after[j]);
  }
  for (std::size_t m = 1; m < r.stages.size(); ++m) {
    EXPECT_EQ(r.stages[m].target_estimates_before, r.stages[m - 1].target_estimates_after);
  }
}

// ---- Two UAVs
// ------------------------------------------------------------------------------------

TEST(FleetMission, TwoUavsFlyToTheEndWithinEnergyAndApart) {
  // A separation 100 m beyond the least distance of the mission without one: it must bind.
  // The greedy stage horizon, whose stage rule is checked below (MissionHorizon.AFleetPlansInStep
  // covers the mission horizon's fleet).
  Scenario sc = two_uav_scenario();
  sc.design.horizon = DesignHorizon::stage;
  const MissionResult free = run_mission(sc, direct_options());
  expect_consistent(sc, free);
  sc.design.min_separation_m = free.metrics.min_distance_m + 100.0;
  const MissionResult r = run_mission(sc, direct_options());
  expect_consistent(sc, r);
  EXPECT_FALSE(r.solver_failure);
  EXPECT_GE(r.stages.size(), 2u);  // at least one update of the estimate
  // The stage rule: full stages while both afford one, then the last sized by the poorer UAV.
  const Fleet fleet = fleet_of(sc);
  for (std::size_t m = 0; m + 1 < r.stages.size(); ++m)
    EXPECT_EQ(r.stages[m].waypoints, sc.design.n_stage);
  for (int u = 0; u < 2; ++u) {
    const double left = fleet.uavs[u].energy_j - r.uavs[u].energy_j;
    EXPECT_LT(largest_affordable_stage(fleet.uavs[u], left - kEnergyMarginJ), sc.design.n_stage)
        << "UAV " << u << " could have flown another stage";
  }
  // Separation under the exact model at every slot.
  ASSERT_EQ(r.uavs[0].waypoints.size(), r.uavs[1].waypoints.size());
  double least = 1e300;
  for (std::size_t i = 0; i < r.uavs[0].waypoints.size(); ++i) {
    const double d = distance(r.uavs[0].waypoints[i], r.uavs[1].waypoints[i]);
    EXPECT_GE(d, sc.design.min_separation_m * (1 - 1e-6)) << "slot " << i + 1;
    least = std::min(least, d);
  }
  EXPECT_DOUBLE_EQ(r.metrics.min_distance_m, least);
  EXPECT_LT(least, sc.design.min_separation_m * 1.01);  // it binds: the check is not idle
  // Each user gets its own UAV's rate; the fused estimate beats the guess.
  EXPECT_EQ(r.users[0].uavs, std::vector<int>{0});
  EXPECT_EQ(r.users[1].uavs, std::vector<int>{1});
  EXPECT_EQ(r.users[1].received_rate_bps, r.uavs[1].rate_avg_bps);
  EXPECT_LT(r.targets[0].estimate_error_m,
            distance(r.targets[0].guess, r.targets[0].true_position));
  // Every stage's design reports one CRB per target (with the earlier stages and the prior).
  for (const StageRecord& st : r.stages) {
    ASSERT_EQ(st.design.metrics.crb_m2.size(), 1u);
    EXPECT_TRUE(std::isfinite(st.design.metrics.crb_m2[0]));
  }
  // Reproducible: the same seed, the same mission.
  const MissionResult again = run_mission(sc, direct_options());
  EXPECT_EQ(again.uavs[1].waypoints, r.uavs[1].waypoints);
  EXPECT_EQ(again.uavs[1].measurements, r.uavs[1].measurements);
}

TEST(FleetMission, StraightFleetFliesInStepAsFarAsThePoorestUav) {
  Scenario sc = two_uav_scenario();
  sc.fleet.uavs[1].energy_j = 4000.0;  // the poorer UAV
  const MissionResult r = run_mission(sc, direct_options(Approach::straight));
  expect_consistent(sc, r);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_EQ(r.uavs[0].waypoints.size(), r.uavs[1].waypoints.size());
  // The poorer UAV could not fly one waypoint more (the clarification-7 rule, per UAV).
  const Fleet fleet = fleet_of(sc);
  Scenario alone = small_scenario();
  static_cast<UavParams&>(alone.uav) = fleet.uavs[1];
  alone.scene.user = fleet.users[1].position;
  alone.scene.target_guess = fleet.targets[0].guess;
  alone.scene.target = fleet.targets[0].position;
  MissionOptions single;
  single.approach = Approach::straight;
  const MissionResult poor = run_mission(alone, single);
  EXPECT_EQ(r.uavs[1].waypoints, poor.uavs[0].waypoints);
  // Towards the midpoint of its user and the guess.
  const Vec2 goal{(fleet.users[0].position[0] + fleet.targets[0].guess[0]) / 2,
                  (fleet.users[0].position[1] + fleet.targets[0].guess[1]) / 2};
  EXPECT_LT(distance(r.uavs[0].waypoints.back(), goal), distance(fleet.uavs[0].base, goal) - 100.0);
}

TEST(FleetMission, BenchmarksOfAFleet) {
  const Scenario sc = two_uav_scenario();
  const MissionResult comm = run_mission(sc, direct_options(Approach::comm_only));
  const MissionResult sense = run_mission(sc, direct_options(Approach::sensing_only));
  const MissionResult one = run_mission(sc, direct_options(Approach::one_stage));
  for (const MissionResult* r : {&comm, &sense, &one}) {
    expect_consistent(sc, *r);
    EXPECT_FALSE(r->solver_failure) << r->approach;
  }
  EXPECT_EQ(comm.eta, 0.0);
  EXPECT_EQ(sense.eta, 1.0);
  // Each benchmark wins on its own measure.
  EXPECT_GT(comm.metrics.rate_sum_bps, sense.metrics.rate_sum_bps);
  EXPECT_LT(sense.metrics.crb_sum_m2, comm.metrics.crb_sum_m2);
  // One-stage: a single design of as many waypoints as the poorer UAV affords.
  ASSERT_EQ(one.stages.size(), 1u);
  const Fleet fleet = fleet_of(sc);
  EXPECT_EQ(
      one.stages[0].waypoints,
      std::min(largest_affordable_stage(fleet.uavs[0], fleet.uavs[0].energy_j - kEnergyMarginJ),
               largest_affordable_stage(fleet.uavs[1], fleet.uavs[1].energy_j - kEnergyMarginJ)));
}

TEST(FleetMission, ASharedMovingUserReceivesBothRates) {
  Scenario sc = two_uav_scenario();
  sc.fleet.uavs[1].user = 0;
  sc.fleet.users = {UserParams{{750.0, 1000.0}, {-4.0, 2.0}}};
  sc.design.min_separation_m = 100.0;
  const MissionResult r = run_mission(sc, direct_options());
  EXPECT_FALSE(r.solver_failure);
  ASSERT_EQ(r.users.size(), 1u);
  EXPECT_EQ(r.users[0].uavs, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(r.users[0].received_rate_bps, r.uavs[0].rate_avg_bps + r.uavs[1].rate_avg_bps);
  // Rates are to the user where it is at each waypoint's time (it moves 4.5 m/s).
  const Fleet fleet = fleet_of(sc);
  const SceneConstants scene = scene_constants(sc, fleet);
  for (int u = 0; u < 2; ++u) {
    UavConstants k = uav_constants(fleet, u);
    double sum = 0.0, fixed = 0.0;
    const auto& w = r.uavs[u].waypoints;
    for (std::size_t i = 0; i < w.size(); ++i) {
      fixed += rate_bps(scene, k, w[i][0], w[i][1]);
      UavConstants at = k;
      at.user =
          user_position_at(fleet.users[0], scene, waypoint_time_s(scene, static_cast<int>(i) + 1));
      sum += rate_bps(scene, at, w[i][0], w[i][1]);
    }
    EXPECT_NEAR(r.uavs[u].rate_avg_bps, sum / w.size(), 1e-9 * sum / w.size()) << "UAV " << u;
    EXPECT_GT(std::abs(sum - fixed), 1e-6 * sum) << "the track is used";
  }
  for (std::size_t i = 0; i < r.uavs[0].waypoints.size(); ++i)
    EXPECT_GE(distance(r.uavs[0].waypoints[i], r.uavs[1].waypoints[i]), 100.0 * (1 - 1e-6));
}

TEST(FleetMission, MirrorSymmetricFleetFliesAMirrorSymmetricFirstStage) {
  // scenarios/two-uav-mirror.toml: everything mirrored about x = 750 m, the target on the axis.
  const Scenario sc =
      load_scenario(std::string(ISAC_SOURCE_DIR) + "/scenarios/two-uav-mirror.toml",
                    {"uav[0].energy_j=8000", "uav[1].energy_j=8000", "design.n_stage=10"});
  const double lx = sc.area.lx_m;
  // Straight flies no design: mirrored to round-off over the whole mission.
  const MissionResult straight = run_mission(sc, direct_options(Approach::straight));
  ASSERT_EQ(straight.uavs[0].waypoints.size(), straight.uavs[1].waypoints.size());
  for (std::size_t i = 0; i < straight.uavs[0].waypoints.size(); ++i) {
    EXPECT_NEAR(straight.uavs[1].waypoints[i][0], lx - straight.uavs[0].waypoints[i][0], 1e-9);
    EXPECT_NEAR(straight.uavs[1].waypoints[i][1], straight.uavs[0].waypoints[i][1], 1e-9);
  }
  // The first stage is designed at the guess on the axis: mirrored to the solver's tolerance
  // (later stages are not: each UAV draws its own noise, so the estimate leaves the axis).
  const MissionResult r = run_mission(sc, direct_options());
  expect_consistent(sc, r);
  ASSERT_GE(r.stages.size(), 2u);
  for (int i = 0; i < r.stages[0].waypoints; ++i) {
    EXPECT_NEAR(r.uavs[1].waypoints[i][0], lx - r.uavs[0].waypoints[i][0], 1e-4) << i + 1;
    EXPECT_NEAR(r.uavs[1].waypoints[i][1], r.uavs[0].waypoints[i][1], 1e-4) << i + 1;
  }
  EXPECT_NEAR(r.stages[0].energy_j[0], r.stages[0].energy_j[1], 1e-6 * r.stages[0].energy_j[0]);
  EXPECT_NE(r.uavs[0].measurements[0], r.uavs[1].measurements[0]);  // independent noise
}

TEST(FleetMission, NoiseStreamsArePerUavAndTarget) {
  EXPECT_EQ(stream_seed(7, 0, 0), 7u);  // U = 1 draws run_mission's noise
  std::set<std::uint64_t> seeds;
  for (int u = 0; u < 3; ++u)
    for (int j = 0; j < 3; ++j) seeds.insert(stream_seed(7, u, j));
  EXPECT_EQ(seeds.size(), 9u);
  EXPECT_NE(stream_seed(8, 1, 0), stream_seed(7, 1, 0));
  EXPECT_EQ(stream_seed(7, 2, 1), stream_seed(7, 2, 1));
}

// A fleet's rate floor binds R, the mean over the UAVs of their running mean rates, at every
// stage (the single UAV's rule, one runner): a floor between the sensing-only and the comm-only
// missions' R is met at the mission's end, by a CRB no worse than comm-only's; and --n-total
// flies exactly N_tot waypoints per UAV.
TEST(FleetMission, ARateFloorBindsTheFleetsMeanRateAndNTotalIsKept) {
  Scenario sc = two_uav_scenario(12000.0);
  sc.design.horizon = DesignHorizon::stage;  // the running-mean rule (greedy stages)
  const MissionResult comm = run_mission(sc, direct_options(Approach::comm_only));
  const MissionResult sense = run_mission(sc, direct_options(Approach::sensing_only));
  ASSERT_GT(comm.metrics.rate_mean_bps, sense.metrics.rate_mean_bps);
  Scenario floored = sc;
  floored.design.objective = DesignObjective::rate_floor;
  floored.design.rate_floor_bps = 0.5 * (comm.metrics.rate_mean_bps + sense.metrics.rate_mean_bps);
  const MissionResult r = run_mission(floored, direct_options());
  expect_consistent(floored, r);
  EXPECT_EQ(r.infeasible_stages, 0);
  EXPECT_FALSE(r.solver_failure);
  EXPECT_GE(r.metrics.rate_mean_bps, floored.design.rate_floor_bps * (1 - kFeasibilityTolerance));
  EXPECT_LT(r.metrics.rate_mean_bps, comm.metrics.rate_mean_bps);
  EXPECT_LE(r.stages.back().design.metrics.sensing_m2,
            comm.stages.back().design.metrics.sensing_m2);
  // A stage meets the floor, or it was out of the stage's reach and clipped (flown comm-only).
  for (const StageRecord& st : r.stages)
    EXPECT_TRUE(st.design.metrics.constraint_met || st.clipped) << st.design.status;

  MissionOptions fixed = direct_options();
  fixed.total_waypoints = 15;
  const MissionResult n = run_mission(sc, fixed);
  expect_consistent(sc, n);
  ASSERT_EQ(n.stages.size(), 2u);
  EXPECT_EQ(n.stages[1].waypoints, 5);
  for (const MissionUav& u : n.uavs) EXPECT_EQ(u.waypoints.size(), 15u);
  fixed.total_waypoints = 400;  // more than 12 kJ can fly: named, per UAV
  try {
    check_mission(sc, fixed);
    ADD_FAILURE() << "400 waypoints accepted";
  } catch (const MissionOptionError& e) {
    EXPECT_EQ(e.option(), "total_waypoints");
    EXPECT_NE(std::string(e.what()).find("uav[0].energy_j = 12000 J"), std::string::npos)
        << e.what();
  }
}

TEST(FleetMission, BadOptionsAreNamed) {
  const Scenario sc = two_uav_scenario();
  const auto option_of = [&](MissionOptions o) -> std::string {
    try {
      check_mission(sc, o);
    } catch (const MissionOptionError& e) {
      return e.option() + ": " + e.what();
    }
    return "no error";
  };
  MissionOptions o = direct_options();
  o.eta = 1.5;
  EXPECT_EQ(option_of(o).rfind("eta: ", 0), 0u) << option_of(o);
  o = direct_options();
  o.method = "gradient";  // every method of the one designer is a fleet's (sca+direct too)
  EXPECT_EQ(option_of(o).rfind(
                "method: unknown design method 'gradient'; valid: sca,direct,sca+direct", 0),
            0u)
      << option_of(o);
  Scenario floor = sc;  // a fleet takes every objective (docs/MULTI_UAV.md "Objectives")
  floor.design.objective = DesignObjective::rate_floor;
  floor.design.rate_floor_bps = 1e6;
  EXPECT_NO_THROW(check_mission(floor, direct_options()));
}

// ---- result.json and trajectory.csv
// --------------------------------------------------------------

TEST(FleetMission, ResultJsonOfAFleetMission) {
  const Scenario sc = two_uav_scenario();
  const MissionResult r = run_mission(sc, direct_options(Approach::straight));
  const nlohmann::json j = mission_to_json(r, sc);
  EXPECT_EQ(j.at("schema_version"), kResultSchemaVersion);
  ASSERT_EQ(j.at("uavs").size(), 2u);
  double energy = 0.0;
  for (std::size_t u = 0; u < 2; ++u) {
    const nlohmann::json& a = j.at("uavs")[u];
    EXPECT_EQ(a.at("user"), static_cast<int>(u));
    EXPECT_EQ(a.at("waypoints").size(), r.uavs[u].waypoints.size());
    EXPECT_EQ(a.at("waypoints")[0][0], r.uavs[u].waypoints[0][0]);
    EXPECT_EQ(a.at("hover_indices").get<std::vector<int>>(), r.uavs[u].hover_indices);
    EXPECT_EQ(a.at("rate_avg_bps"), r.uavs[u].rate_avg_bps);
    EXPECT_EQ(a.at("base")[0], sc.fleet.uavs[u].base[0]);
    EXPECT_EQ(a.at("measurements")[0].size(), r.uavs[u].hover_indices.size());
    energy += a.at("energy_j").get<double>();
  }
  EXPECT_NEAR(j.at("metrics").at("energy_j").get<double>(), energy, 1e-9 * energy);
  ASSERT_EQ(j.at("targets").size(), 1u);
  const nlohmann::json& t = j.at("targets")[0];
  EXPECT_EQ(t.at("true")[0], 750.0);
  EXPECT_EQ(t.at("guess")[1], 430.0);
  EXPECT_EQ(t.at("estimate")[0], r.targets[0].estimate[0]);
  EXPECT_EQ(t.at("crb_m2"), r.targets[0].crb_m2);
  EXPECT_EQ(j.at("users").size(), 2u);
  EXPECT_EQ(j.at("metrics").at("min_distance_m"), r.metrics.min_distance_m);
  EXPECT_EQ(j.at("stages").size(), r.stages.size());
  EXPECT_FALSE(j.contains("waypoints"));  // the single-UAV fields are for U = 1

  // trajectory.csv: a header and one row per UAV and waypoint, UAV by UAV.
  std::istringstream csv(trajectory_csv(r));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "uav,index,x_m,y_m,stage,hover,range_target0_m");
  std::size_t rows = 0, hovers = 0;
  while (std::getline(csv, line)) {
    ++rows;
    if (line.back() != ',') ++hovers;  // a range at hovering points only
  }
  EXPECT_EQ(rows, r.uavs[0].waypoints.size() + r.uavs[1].waypoints.size());
  EXPECT_EQ(hovers, r.uavs[0].hover_indices.size() + r.uavs[1].hover_indices.size());
}

TEST(FleetMission, ResultJsonOfASingleUavMissionHasBothForms) {
  const Scenario sc = small_scenario();
  MissionOptions o;
  o.approach = Approach::straight;
  const MissionResult r = run_mission(sc, o);
  const nlohmann::json j = mission_to_json(r, sc);
  EXPECT_EQ(j.at("schema_version"), kResultSchemaVersion);
  ASSERT_EQ(j.at("uavs").size(), 1u);
  ASSERT_EQ(j.at("targets").size(), 1u);
  EXPECT_EQ(j.at("uavs")[0].at("waypoints"), j.at("waypoints"));
  EXPECT_EQ(j.at("uavs")[0].at("hover_indices"), j.at("hover_indices"));
  EXPECT_EQ(j.at("uavs")[0].at("measurements")[0], j.at("measurements"));
  EXPECT_EQ(j.at("uavs")[0].at("energy_j"), j.at("metrics").at("energy_j"));
  EXPECT_EQ(j.at("uavs")[0].at("rate_avg_bps"), j.at("metrics").at("rate_avg_bps"));
  EXPECT_EQ(j.at("uavs")[0].at("user"), 0);
  EXPECT_EQ(j.at("targets")[0].at("true"), j.at("target_true"));
  EXPECT_EQ(j.at("targets")[0].at("estimate"), j.at("target_estimate"));
  EXPECT_EQ(j.at("targets")[0].at("crb_m2"), j.at("metrics").at("crb_m2"));
  EXPECT_EQ(j.at("targets")[0].at("guess")[0], sc.scene.target_guess[0]);
}

}  // namespace
}  // namespace isac
