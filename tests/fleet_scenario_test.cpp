// Fleet scenarios (issue 10): the arrays of tables [[uav]], [[user]] and [[target]], --set on
// their elements, every named error of a fleet, the round trip of the dumps, the key listing,
// the single-UAV scenario unchanged, and bad input never crashing.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {

using test::contains;

#ifndef ISAC_SOURCE_DIR
#define ISAC_SOURCE_DIR "."
#endif

std::string scenario_path(const std::string& name) {
  return std::string(ISAC_SOURCE_DIR) + "/scenarios/" + name;
}

// The message of the ScenarioError `f` throws; fails the test when it throws nothing.
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScenarioError thrown";
  return {};
}

Scenario two_uav() { return load_scenario_file(scenario_path("two-uav.toml")); }

// The error of `assignments` applied in order to `base`, then validation.
std::string set_error(const Scenario& base, const std::vector<std::string>& assignments) {
  return error_of([&] {
    Scenario s = base;
    for (const std::string& a : assignments) apply_override(s, a);
    validate_scenario(s);
  });
}

std::string toml_error(const std::string& text) {
  return error_of([&] { validate_scenario(parse_scenario_toml(text, "f.toml")); });
}

constexpr const char* kTwoUsersOneTarget =
    "[[user]]\nposition = [1300, 1200]\n[[user]]\nposition = [200, 1200]\n"
    "[[target]]\nposition = [750, 1300]\nguess = [700, 800]\n";

// ---------------------------------------------------------------------------------------------
// The scenario files.

TEST(FleetScenarioFiles, TwoUav) {
  const Scenario s = two_uav();
  ASSERT_NO_THROW(validate_scenario(s));
  ASSERT_EQ(s.fleet.uavs.size(), 2u);
  ASSERT_EQ(s.fleet.users.size(), 2u);
  ASSERT_EQ(s.fleet.targets.size(), 1u);
  EXPECT_EQ(s.fleet.uavs[0].base, (Vec2{100, 100}));
  EXPECT_EQ(s.fleet.uavs[1].base, (Vec2{1400, 100}));
  EXPECT_EQ(s.fleet.uavs[1].energy_j, 20000);
  EXPECT_EQ(s.fleet.uavs[0].user, 0);
  EXPECT_EQ(s.fleet.uavs[1].user, 1);
  EXPECT_EQ(s.fleet.uavs[1].vmax_mps, 30);  // keys not given: the [uav] defaults
  EXPECT_EQ(s.fleet.uavs[1].power.p0, 80);
  EXPECT_EQ(s.fleet.users[1].position, (Vec2{200, 1200}));
  EXPECT_EQ(s.fleet.users[1].velocity_mps, (Vec2{0, 0}));  // optional
  EXPECT_EQ(s.fleet.targets[0].position, (Vec2{750, 1300}));
  EXPECT_EQ(s.fleet.targets[0].guess, (Vec2{700, 800}));
  EXPECT_EQ(s.design.min_separation_m, 50);
  EXPECT_EQ(s.design.target_objective, TargetObjective::sum);

  const Fleet f = fleet_of(s);
  EXPECT_EQ(f.n_uavs(), 2);
  EXPECT_EQ(f.n_targets(), 1);
  EXPECT_FALSE(f.single());
  EXPECT_EQ(uav_constants(f, 1).user, (Vec2{200, 1200}));  // uav[1] serves user[1]
  EXPECT_EQ(uav_constants(f, 1).base, (Vec2{1400, 100}));
  EXPECT_EQ(uav_constants(f, 1).energy_j, 20000);
  // load_scenario keeps a real fleet as it is.
  EXPECT_EQ(load_scenario(scenario_path("two-uav.toml"), {}).fleet.uavs.size(), 2u);
}

TEST(FleetScenarioFiles, ThreeUavTwoTargets) {
  const Scenario s = load_scenario(scenario_path("three-uav-two-target.toml"), {});
  ASSERT_EQ(s.fleet.uavs.size(), 3u);
  ASSERT_EQ(s.fleet.users.size(), 2u);
  ASSERT_EQ(s.fleet.targets.size(), 2u);
  EXPECT_EQ(s.fleet.uavs[0].user, 0);
  EXPECT_EQ(s.fleet.uavs[1].user, 0);  // a shared user
  EXPECT_EQ(s.fleet.uavs[2].user, 1);
  EXPECT_EQ(s.fleet.users[1].velocity_mps, (Vec2{1, 0}));  // a moving user
  EXPECT_EQ(s.fleet.targets[1].guess, (Vec2{1000, 1000}));
  EXPECT_EQ(s.design.target_objective, TargetObjective::worst);
  EXPECT_EQ(s.design.min_separation_m, 100);
  const Fleet f = fleet_of(s);
  const SceneConstants scene = scene_constants(s, f);
  // user[1] walks east at 1 m/s: at waypoint 10 (t = 10 Tf + 1 Th = 16 s) it is 16 m further.
  const double t = waypoint_time_s(scene, 10);
  EXPECT_DOUBLE_EQ(t, 16.0);
  EXPECT_EQ(user_position_at(f.users[1], scene, t), (Vec2{216, 1200}));
}

// Mirror images about x = Lx / 2: the bases, the users, every other uav key equal, the target on
// the axis.
TEST(FleetScenarioFiles, MirrorSymmetric) {
  const Scenario s = load_scenario(scenario_path("two-uav-mirror.toml"), {});
  ASSERT_EQ(s.fleet.uavs.size(), 2u);
  ASSERT_EQ(s.fleet.users.size(), 2u);
  ASSERT_EQ(s.fleet.targets.size(), 1u);
  const double lx = s.area.lx_m;
  const auto mirrored = [lx](const Vec2& p) { return Vec2{lx - p[0], p[1]}; };
  EXPECT_EQ(s.fleet.uavs[1].base, mirrored(s.fleet.uavs[0].base));
  EXPECT_EQ(s.fleet.users[1].position, mirrored(s.fleet.users[0].position));
  EXPECT_EQ(s.fleet.uavs[0].user, 0);
  EXPECT_EQ(s.fleet.uavs[1].user, 1);
  EXPECT_EQ(s.fleet.targets[0].position, mirrored(s.fleet.targets[0].position));
  EXPECT_EQ(s.fleet.targets[0].guess, mirrored(s.fleet.targets[0].guess));
  // Every other key of the two UAVs agrees (the JSON of each element without base and user).
  nlohmann::json a = scenario_to_json(s)["uav"][0];
  nlohmann::json b = scenario_to_json(s)["uav"][1];
  for (nlohmann::json* e : {&a, &b}) {
    e->erase("base");
    e->erase("user");
  }
  EXPECT_EQ(a, b);
}

// [[uav]] takes every uav key, power.* as a dotted key or as a [uav.power] table of the element.
TEST(FleetScenarioToml, UavElementsTakeEveryUavKey) {
  const Scenario s = parse_scenario_toml(
      "[[uav]]\naltitude_m = 150\nvmax_mps = 25\nvstr_mps = 15\nbase = [100, 200]\n"
      "energy_j = 18000\npower.p0 = 85\npower.parasite_exponent = 2\n"
      "[[uav]]\nbase = [1400, 200]\nuser = 0\n[uav.power]\npi = 90\n");
  ASSERT_EQ(s.fleet.uavs.size(), 2u);
  EXPECT_EQ(s.fleet.uavs[0].altitude_m, 150);
  EXPECT_EQ(s.fleet.uavs[0].vmax_mps, 25);
  EXPECT_EQ(s.fleet.uavs[0].vstr_mps, 15);
  EXPECT_EQ(s.fleet.uavs[0].energy_j, 18000);
  EXPECT_EQ(s.fleet.uavs[0].power.p0, 85);
  EXPECT_EQ(s.fleet.uavs[0].power.parasite_exponent, 2);
  EXPECT_EQ(s.fleet.uavs[1].power.pi, 90);  // the table after [[uav]] is the last element's
  EXPECT_EQ(s.fleet.uavs[1].power.p0, 80);
  EXPECT_EQ(s.fleet.uavs[1].base, (Vec2{1400, 200}));
  EXPECT_TRUE(s.fleet.users.empty());  // scene.user is the one user, scene.target the target
  EXPECT_NO_THROW(validate_scenario(s));
  const Fleet f = fleet_of(s);
  EXPECT_EQ(uav_constants(f, 0).user, s.scene.user);
  EXPECT_EQ(f.targets[0].guess, s.scene.target_guess);
  EXPECT_EQ(uav_constants(f, 0).altitude_sq, 150.0 * 150.0);
}

// ---------------------------------------------------------------------------------------------
// The first stage of a fleet scenario (problems/model/fleet_stage.hpp), and its design.

TEST(FleetScenarioStage, FirstStageOfTheFiles) {
  const Scenario two = two_uav();
  const MultiUavStage a = first_fleet_stage(two);
  ASSERT_EQ(a.uavs.size(), 2u);
  EXPECT_EQ(a.starts, (std::vector<Vec2>{{100, 100}, {1400, 100}}));
  EXPECT_EQ(a.energy_budgets_j, (std::vector<double>{20000, 20000}));
  EXPECT_EQ(a.uavs[1].user, (Vec2{200, 1200}));
  EXPECT_EQ(a.target_estimates, (std::vector<Vec2>{{700, 800}}));
  EXPECT_EQ(a.n_waypoints, 25);
  EXPECT_EQ(a.min_separation_m, 50);
  EXPECT_TRUE(a.user_tracks.empty());  // fixed users
  const Scenario three = load_scenario(scenario_path("three-uav-two-target.toml"), {});
  const MultiUavStage b = first_fleet_stage(three);
  ASSERT_EQ(b.user_tracks.size(), 3u);
  ASSERT_EQ(b.user_tracks[2].size(), 25u);
  EXPECT_EQ(b.user_tracks[0][0], (Vec2{1300, 1200}));  // user 0 stands still
  // uav[2] serves user 1, walking east at 1 m/s: at slot 1 (t = Tf = 1.5 s) x = 201.5 m.
  EXPECT_EQ(b.user_tracks[2][0], (Vec2{201.5, 1200}));
  EXPECT_EQ(b.target_objective, TargetObjective::worst);
  EXPECT_EQ(b.target_estimates.size(), 2u);
  // The single-UAV scenario: its first stage.
  const Scenario single = default_scenario();
  const MultiUavStage c = first_fleet_stage(single);
  const MultiUavStage setup = first_fleet_stage(single);
  ASSERT_EQ(c.uavs.size(), 1u);
  EXPECT_EQ(c.starts[0], setup.starts[0]);
  EXPECT_EQ(c.energy_budgets_j[0], setup.energy_budgets_j[0]);
  EXPECT_EQ(c.target_estimates[0], setup.target_estimates[0]);
  EXPECT_EQ(c.n_waypoints, setup.n_waypoints);
  EXPECT_EQ(c.eta, setup.eta);
  EXPECT_EQ(c.vstr_mps[0], setup.vstr_mps[0]);
}

// Every fleet scenario file designs (direct) to a feasible first stage that keeps its
// separation; the mirror-symmetric one to a mirror-symmetric design.
TEST(FleetScenarioStage, TheFilesDesign) {
  for (const char* name : {"two-uav.toml", "three-uav-two-target.toml", "two-uav-mirror.toml"}) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(scenario_path(name), {});
    const MultiUavStage stage = first_fleet_stage(s);
    const StageDesign d = make_stage_designer("direct")->design(stage);
    ASSERT_TRUE(d.success) << d.status;
    EXPECT_TRUE(d.metrics.feasible);
    EXPECT_GE(d.metrics.min_distance_m, s.design.min_separation_m * (1.0 - 1e-6));
    if (std::string(name) != "two-uav-mirror.toml") continue;
    const double lx = s.area.lx_m;
    for (int i = 0; i < stage.n_waypoints; ++i) {
      const Vec2& w0 = d.paths[0][static_cast<std::size_t>(i)];
      const Vec2& w1 = d.paths[1][static_cast<std::size_t>(i)];
      EXPECT_NEAR(w1[0], lx - w0[0], 1e-4) << "waypoint " << i + 1;
      EXPECT_NEAR(w1[1], w0[1], 1e-4) << "waypoint " << i + 1;
    }
    EXPECT_NEAR(d.metrics.rate_avg_bps[0], d.metrics.rate_avg_bps[1],
                1e-6 * d.metrics.rate_avg_bps[0]);
  }
}

// ---------------------------------------------------------------------------------------------
// The single-UAV scenario, unchanged.

TEST(FleetScenarioSingle, TheSingleUavKeysAreTheOneElementCase) {
  const Scenario s = load_scenario(scenario_path("default.toml"), {});
  EXPECT_TRUE(s.fleet.empty());
  const Fleet f = fleet_of(s);
  ASSERT_EQ(f.n_uavs(), 1);
  ASSERT_EQ(f.n_targets(), 1);
  ASSERT_EQ(f.users.size(), 1u);
  EXPECT_TRUE(f.single());
  const UavConstants single = UavConstants::from(s);
  const UavConstants first = uav_constants(f, 0);
  EXPECT_EQ(first.altitude_sq, single.altitude_sq);
  EXPECT_EQ(first.vmax_mps, single.vmax_mps);
  EXPECT_EQ(first.user, single.user);
  EXPECT_EQ(first.base, single.base);
  EXPECT_EQ(first.energy_j, single.energy_j);
  EXPECT_EQ(first.cubic_smoothing_mps, single.cubic_smoothing_mps);
  EXPECT_EQ(first.power.p0, single.power.p0);
  EXPECT_EQ(first.power.pi, single.power.pi);
  EXPECT_EQ(first.power.parasite_exponent, single.power.parasite_exponent);
  const SceneConstants a = scene_constants(s, f);
  const SceneConstants b = SceneConstants::from(s);
  EXPECT_EQ(a.flight_s, b.flight_s);
  EXPECT_EQ(a.hover_s, b.hover_s);
  EXPECT_EQ(a.mu, b.mu);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.prior_information, b.prior_information);
  EXPECT_EQ(f.targets[0].position, s.scene.target);
  EXPECT_EQ(f.targets[0].guess, s.scene.target_guess);
  // The dumps of a single-UAV scenario have no arrays; the JSON keeps its sections.
  EXPECT_FALSE(contains(scenario_to_toml(s), "[["));
  EXPECT_TRUE(scenario_to_json(s)["uav"].is_object());
  // The single keys keep working in --set, scene.user included.
  Scenario t = s;
  apply_override(t, "scene.user=[1000, 1000]");
  apply_override(t, "uav.energy_j=20000");
  EXPECT_EQ(t.scene.user, (Vec2{1000, 1000}));
  EXPECT_EQ(t.uav.energy_j, 20000);
  EXPECT_TRUE(t.fleet.empty());
}

// load_scenario writes a fleet that is the single-UAV model in the single keys, so that
// single-UAV code sees its UAV.
TEST(FleetScenarioSingle, AOneUavFleetIsLoadedAsTheSingleUavKeys) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "isac_fleet_one_uav.toml").string();
  std::ofstream(path) << "[[uav]]\nenergy_j = 20000\nbase = [300, 200]\n"
                         "[[user]]\nposition = [1000, 900]\n"
                         "[[target]]\nposition = [400, 1200]\nguess = [800, 800]\n";
  const Scenario s = load_scenario(path, {"uav[0].vmax_mps=25"});
  std::filesystem::remove(path);
  EXPECT_TRUE(s.fleet.empty());
  EXPECT_EQ(s.uav.energy_j, 20000);
  EXPECT_EQ(s.uav.base, (Vec2{300, 200}));
  EXPECT_EQ(s.uav.vmax_mps, 25);
  EXPECT_EQ(s.scene.user, (Vec2{1000, 900}));
  EXPECT_EQ(s.scene.target, (Vec2{400, 1200}));
  EXPECT_EQ(s.scene.target_guess, (Vec2{800, 800}));
}

// ---------------------------------------------------------------------------------------------
// --set on elements.

TEST(FleetScenarioSet, ReachesEveryElement) {
  Scenario s = two_uav();
  apply_override(s, "uav[1].energy_j=25000");
  apply_override(s, "uav[0].power.p0=85");
  apply_override(s, "uav[0].base=[150, 120]");
  apply_override(s, "uav[1].user=0");
  apply_override(s, "user[0].position=[1250, 1150]");
  apply_override(s, "user[1].velocity_mps=[0.5, -0.5]");
  apply_override(s, "target[0].guess=[650, 850]");
  apply_override(s, "target[0].position=[760, 1310]");
  EXPECT_EQ(s.fleet.uavs[1].energy_j, 25000);
  EXPECT_EQ(s.fleet.uavs[0].energy_j, 20000);
  EXPECT_EQ(s.fleet.uavs[0].power.p0, 85);
  EXPECT_EQ(s.fleet.uavs[1].power.p0, 80);
  EXPECT_EQ(s.fleet.uavs[0].base, (Vec2{150, 120}));
  EXPECT_EQ(s.fleet.uavs[1].user, 0);
  EXPECT_EQ(s.fleet.users[0].position, (Vec2{1250, 1150}));
  EXPECT_EQ(s.fleet.users[1].velocity_mps, (Vec2{0.5, -0.5}));
  EXPECT_EQ(s.fleet.targets[0].guess, (Vec2{650, 850}));
  EXPECT_EQ(s.fleet.targets[0].position, (Vec2{760, 1310}));
  EXPECT_NO_THROW(validate_scenario(s));
  EXPECT_EQ(scenario_value(s, "uav[1].energy_j"), "25000");
  EXPECT_EQ(scenario_value(s, "user[1].velocity_mps"), "[0.5, -0.5]");
}

// A uav key without an element sets every [[uav]] element (the time slots stay common); read
// back, it is their common value or an error naming the difference.
TEST(FleetScenarioSet, AUavKeyWithoutAnElementSetsEveryElement) {
  Scenario s = two_uav();
  apply_override(s, "uav.flight_s=2");
  apply_override(s, "uav.power.v0=4.5");
  for (const FleetUavParams& u : s.fleet.uavs) {
    EXPECT_EQ(u.flight_s, 2);
    EXPECT_EQ(u.power.v0, 4.5);
  }
  EXPECT_EQ(s.uav.flight_s, 1.5);  // the unused [uav] section is not touched
  EXPECT_NO_THROW(validate_scenario(s));
  EXPECT_EQ(scenario_value(s, "uav.flight_s"), "2");
  apply_override(s, "uav[1].energy_j=18000");
  EXPECT_EQ(error_of([&] { scenario_value(s, "uav.energy_j"); }),
            "uav.energy_j differs between the [[uav]] elements (uav[0].energy_j = 20000, "
            "uav[1].energy_j = 18000): name one, e.g. uav[1].energy_j");
  // A bad value is named as given and changes nothing.
  EXPECT_EQ(error_of([&] { apply_override(s, "uav.energy_j=abc"); }),
            "uav.energy_j = abc: expected a number");
  EXPECT_EQ(s.fleet.uavs[0].energy_j, 20000);
}

TEST(FleetScenarioSet, NamedErrors) {
  const Scenario fleet = two_uav();
  const Scenario single = default_scenario();
  EXPECT_EQ(set_error(fleet, {"uav[2].energy_j=1"}),
            "uav[2].energy_j: there is no uav[2]: this scenario has 2 [[uav]] elements, uav[0] "
            "to uav[1]");
  EXPECT_EQ(set_error(fleet, {"target[1].guess=[1, 1]"}),
            "target[1].guess: there is no target[1]: this scenario has 1 [[target]] element, "
            "target[0]");
  EXPECT_EQ(set_error(single, {"uav[0].energy_j=1"}),
            "uav[0].energy_j: there is no uav[0]: this scenario has no [[uav]] elements (its one "
            "uav is the [uav] section)");
  EXPECT_TRUE(
      contains(set_error(single, {"user[0].position=[1, 1]"}), "its one user is scene.user"));
  EXPECT_EQ(set_error(fleet, {"uav[1].energyj=1"}),
            "unknown key 'uav[1].energyj'; did you mean 'uav[1].energy_j'?");
  EXPECT_EQ(set_error(fleet, {"uav[1].power=1"}),
            "'uav[1].power' is a section of keys, not a key; name one of its keys, e.g. "
            "'uav[1].power.p0'");
  EXPECT_EQ(set_error(fleet, {"uav[1]=1"}),
            "'uav[1]' is an element, not a key; name one of its keys, e.g. 'uav[1].altitude_m'");
  EXPECT_TRUE(contains(set_error(fleet, {"uav[x].energy_j=1"}),
                       "the element index must be a whole number 0, 1, 2, ... (0-based)"));
  EXPECT_TRUE(contains(set_error(fleet, {"uav[-1].energy_j=1"}), "must be a whole number"));
  EXPECT_TRUE(contains(set_error(fleet, {"uav[1]energy_j=1"}), "is not of the form"));
  EXPECT_TRUE(contains(set_error(fleet, {"drone[0].energy_j=1"}),
                       "only the arrays uav, user and target have elements"));
  EXPECT_EQ(set_error(fleet, {"user.position=[1, 1]"}),
            "'user.position' is a key of the [[user]] elements: name the element, e.g. "
            "'user[0].position' (0-based); this scenario has 2 [[user]] elements, user[0] to "
            "user[1]");
  EXPECT_TRUE(contains(set_error(single, {"uav.user=0"}), "'uav.user' is a key of the [[uav]]"));
  EXPECT_EQ(set_error(fleet, {"scene.user=[1, 1]"}),
            "scene.user is the single-user key and this scenario has 2 [[user]] elements, user[0] "
            "to user[1], which replace it: give user[K].position instead (K = 0, 1, ...)");
  EXPECT_TRUE(
      contains(set_error(fleet, {"scene.target_guess=[1, 1]"}), "give target[K].guess instead"));
  EXPECT_EQ(set_error(fleet, {"uav[1].energy_j=\"x\""}),
            "uav[1].energy_j = \"x\": expected a number");
  EXPECT_EQ(set_error(fleet, {"user[0].position=3"}),
            "user[0].position = 3: expected a point [x, y] of two numbers");
}

// ---------------------------------------------------------------------------------------------
// Validation names the element.

TEST(FleetScenarioValidate, EveryRuleNamesTheElement) {
  const Scenario s = two_uav();
  EXPECT_EQ(set_error(s, {"uav[1].energy_j=-3"}), "uav[1].energy_j = -3 must be > 0");
  EXPECT_EQ(set_error(s, {"uav[0].power.p0=0"}), "uav[0].power.p0 = 0 must be > 0");
  EXPECT_EQ(set_error(s, {"uav[1].mu=0"}), "uav[1].mu = 0 must be >= 1");
  EXPECT_EQ(set_error(s, {"uav[1].altitude_m=1e6"}),
            "uav[1].altitude_m = 1000000 must be <= 100000");
  // An altitude whose square underflows: the fused MLE would refuse H^2 = 0 after a stage.
  EXPECT_EQ(set_error(s, {"uav[0].altitude_m=1e-200"}),
            "uav[0].altitude_m = 1e-200 must be >= 1e-150 (H^2 would underflow)");
  EXPECT_EQ(set_error(s, {"uav[1].power.parasite_exponent=4"}),
            "uav[1].power.parasite_exponent = 4 must be 2 or 3");
  EXPECT_EQ(set_error(s, {"uav[1].base=[1600, 100]"}),
            "uav[1].base = [1600, 100] lies outside the area [0, 1500] x [0, 1500] (area.lx_m x "
            "area.ly_m)");
  EXPECT_TRUE(contains(set_error(s, {"user[1].position=[-1, 5]"}),
                       "user[1].position = [-1, 5] lies outside the area"));
  EXPECT_TRUE(contains(set_error(s, {"target[0].guess=[1, 1600]"}),
                       "target[0].guess = [1, 1600] lies outside the area"));
  EXPECT_EQ(set_error(s, {"user[0].velocity_mps=[nan, 0]"}),
            "user[0].velocity_mps = [nan, 0] must be finite");
  EXPECT_EQ(set_error(s, {"uav[0].user=-1"}), "uav[0].user = -1 must be >= 0");
  EXPECT_EQ(set_error(s, {"uav[1].vstr_mps=40"}),
            "uav[1].vstr_mps = 40 must be <= uav[1].vmax_mps = 30: lower uav[1].vstr_mps or "
            "raise uav[1].vmax_mps");
  EXPECT_EQ(set_error(s, {"design.n_stage=4"}),
            "design.n_stage = 4 must be >= uav[0].mu = 5 (a stage needs a hovering point): raise "
            "design.n_stage or lower uav[0].mu");
  const std::string energy = set_error(s, {"uav[1].energy_j=500"});
  EXPECT_TRUE(contains(energy, "uav[1].energy_j = 500 cannot buy 3 hovering points")) << energy;
  EXPECT_TRUE(contains(energy, "raise uav[1].energy_j, or lower uav[1].mu")) << energy;
  const std::string budget = set_error(s, {"uav[1].energy_j=2e6"});
  EXPECT_TRUE(contains(budget, "uav[1].energy_j = 2000000 buys more than 5000 waypoints"))
      << budget;
  EXPECT_TRUE(contains(budget, "with these uav[1] keys")) << budget;
  EXPECT_EQ(set_error(s, {"design.target_objective=mean"}),
            "design.target_objective = \"mean\" is not allowed; use one of \"sum\", \"worst\"");
  EXPECT_EQ(set_error(s, {"design.min_separation_m=-1"}),
            "design.min_separation_m = -1 must be >= 0");
}

TEST(FleetScenarioValidate, TimeSlotsAreCommon) {
  const Scenario s = two_uav();
  EXPECT_EQ(set_error(s, {"uav[1].flight_s=2"}),
            "uav[1].flight_s = 2 must equal uav[0].flight_s = 1.5: the UAVs fly in common time "
            "slots (waypoint n of every UAV at the same time)");
  EXPECT_TRUE(contains(set_error(s, {"uav[1].hover_s=2"}),
                       "uav[1].hover_s = 2 must equal uav[0].hover_s = 1"));
  EXPECT_TRUE(contains(set_error(s, {"uav[1].mu=4"}), "uav[1].mu = 4 must equal uav[0].mu = 5"));
  // The rest of the keys may differ per UAV.
  Scenario t = s;
  apply_override(t, "uav[1].vmax_mps=25");
  apply_override(t, "uav[1].altitude_m=150");
  apply_override(t, "uav[1].power.p0=90");
  EXPECT_NO_THROW(validate_scenario(t));
}

TEST(FleetScenarioValidate, UsersOfTheUavs) {
  const Scenario s = two_uav();
  EXPECT_EQ(set_error(s, {"uav[1].user=2"}),
            "uav[1].user = 2 names no user: this scenario has 2 [[user]] elements, user[0] to "
            "user[1]; the users are 0-based");
  // Without [[user]] the one user is scene.user, user 0.
  const Scenario u =
      parse_scenario_toml("[[uav]]\nbase = [100, 100]\n[[uav]]\nbase = [1400, 100]\n");
  EXPECT_NO_THROW(validate_scenario(u));
  EXPECT_EQ(set_error(u, {"uav[1].user=1"}),
            "uav[1].user = 1 names no user: this scenario has one user, scene.user (user 0); the "
            "users are 0-based");
  // A user served by no UAV is allowed (it receives nothing).
  Scenario shared = s;
  apply_override(shared, "uav[1].user=0");
  EXPECT_NO_THROW(validate_scenario(shared));
}

// One stack: a fleet takes every scaling and every objective, as a single UAV does.
TEST(FleetScenarioValidate, FleetsTakeEveryScalingAndEveryObjective) {
  const Scenario s = two_uav();
  for (const char* scaling : {"paper", "reference", "log"}) {
    for (const char* objective : {"weighted", "rate-floor", "crb-cap"}) {
      Scenario scaled = s;
      apply_override(scaled, std::string("design.scaling=") + scaling);
      apply_override(scaled, std::string("design.objective=") + objective);
      EXPECT_NO_THROW(validate_scenario(scaled)) << scaling << " " << objective;
    }
  }
  Scenario two_targets = parse_scenario_toml(
      "[[target]]\nposition = [200, 1300]\nguess = [1200, 700]\n"
      "[[target]]\nposition = [900, 1300]\nguess = [800, 700]\n");
  apply_override(two_targets, "design.objective=crb-cap");
  EXPECT_NO_THROW(validate_scenario(two_targets));
}

TEST(FleetScenarioValidate, BasesKeepTheSeparation) {
  const Scenario s = two_uav();  // bases 1300 m apart
  EXPECT_NO_THROW(validate_scenario(s));
  EXPECT_EQ(set_error(s, {"design.min_separation_m=1400"}),
            "uav[1].base = [1400, 100] is 1300 m from uav[0].base = [100, 100], less than "
            "design.min_separation_m = 1400: the UAVs start at their bases, so the bases must be "
            "that far apart");
  EXPECT_TRUE(contains(set_error(s, {"uav[1].base=[100, 130]"}), "is 30 m from uav[0].base"));
  // Without a separation two UAVs may share a base.
  Scenario shared = s;
  apply_override(shared, "design.min_separation_m=0");
  apply_override(shared, "uav[1].base=[100, 100]");
  EXPECT_NO_THROW(validate_scenario(shared));
}

// ---------------------------------------------------------------------------------------------
// Errors in files name the place and the element.

TEST(FleetScenarioToml, NamedErrors) {
  std::string e = toml_error("[[uav]]\nenergy = 3\n");
  EXPECT_EQ(e,
            "f.toml:2:10: unknown key 'uav[0].energy'; did you mean 'uav[0].energy_j' or "
            "'uav[0].energy_charging'?");
  e = toml_error(std::string("[[uav]]\n[[uav]]\nenergy_j = -3\n") + kTwoUsersOneTarget);
  EXPECT_EQ(e, "uav[1].energy_j = -3 must be > 0");
  e = toml_error("[[uav]]\nenergy_j = \"lots\"\n");
  EXPECT_EQ(e, "f.toml:2:12: uav[0].energy_j = \"lots\": expected a number");
  e = toml_error("[[user]]\nvelocity_mps = [1, 0]\n");
  EXPECT_TRUE(contains(e, "f.toml:1:")) << e;
  EXPECT_TRUE(contains(e,
                       "user[0] lacks position ([[user]]: position [x, y] at mission time 0, "
                       "m): every [[user]] element gives it"))
      << e;
  e = toml_error("[[target]]\nposition = [1, 1]\n");
  EXPECT_TRUE(contains(e, "target[0] lacks guess")) << e;
  e = toml_error("[user]\nposition = [1, 1]\n");
  EXPECT_EQ(e,
            "f.toml:1:1: [user] is a table: the users are an array of tables, write [[user]] "
            "(one table per user)");
  e = toml_error("target = 3\n");
  EXPECT_TRUE(contains(e, "target = 3: expected an array of tables")) << e;
  e = toml_error("uav = [1, 2]\n");
  EXPECT_TRUE(contains(e, "uav[0] = 1: expected a table of uav keys, [[uav]]")) << e;
  e = toml_error("[uav]\nuser = 1\n");
  EXPECT_TRUE(contains(e, "f.toml:2:8: 'uav.user' is a key of the [[uav]] elements")) << e;
  e = toml_error(std::string("[scene]\nuser = [1, 1]\n") + kTwoUsersOneTarget);
  EXPECT_EQ(e,
            "f.toml:2:8: scene.user is the single-user key and this scenario has 2 [[user]] "
            "elements, user[0] to user[1], which replace it: give user[K].position instead (K = 0, "
            "1, ...)");
  e = toml_error("[scene]\ntarget = [1, 1]\n[[target]]\nposition = [2, 2]\nguess = [3, 3]\n");
  EXPECT_TRUE(contains(e, "f.toml:2:10: scene.target is the single-target key")) << e;
  std::string many;
  for (int i = 0; i <= kMaxFleetElements; ++i) many += "[[uav]]\n";
  e = toml_error(many);
  EXPECT_TRUE(contains(e, "uav: 17 [[uav]] elements, more than the 16 allowed")) << e;
  // TOML itself refuses [uav] beside [[uav]].
  e = toml_error("[uav]\nenergy_j = 1\n[[uav]]\nenergy_j = 2\n");
  EXPECT_TRUE(contains(e, "f.toml:3:")) << e;
}

// ---------------------------------------------------------------------------------------------
// Dumps and the key listing.

void expect_round_trip(const Scenario& s) {
  const std::string toml = scenario_to_toml(s);
  const Scenario back = parse_scenario_toml(toml, "dump.toml");
  EXPECT_EQ(scenario_to_json(back), scenario_to_json(s)) << toml;
  EXPECT_EQ(scenario_to_toml(back), toml);
  ASSERT_EQ(back.fleet.uavs.size(), s.fleet.uavs.size());
  ASSERT_EQ(back.fleet.users.size(), s.fleet.users.size());
  ASSERT_EQ(back.fleet.targets.size(), s.fleet.targets.size());
  // Every element field, each by its name, equal.
  for (const std::string& key : scenario_element_keys()) {
    const std::string array = key.substr(0, key.find('['));
    const std::size_t n = array == "uav"    ? s.fleet.uavs.size()
                          : array == "user" ? s.fleet.users.size()
                                            : s.fleet.targets.size();
    for (std::size_t i = 0; i < n; ++i) {
      const std::string name = fmt::format("{}[{}].{}", array, i, key.substr(key.find("].") + 2));
      EXPECT_EQ(scenario_value(back, name), scenario_value(s, name)) << name;
    }
  }
  EXPECT_NO_THROW(validate_scenario(back));
}

TEST(FleetScenarioDump, RoundTrip) {
  for (const char* name : {"two-uav.toml", "three-uav-two-target.toml", "two-uav-mirror.toml"}) {
    SCOPED_TRACE(name);
    expect_round_trip(load_scenario_file(scenario_path(name)));
  }
  // With values that need every digit, and per-UAV differences.
  Scenario s = two_uav();
  for (const std::string a :
       {"uav[0].energy_j=20000.123456789012", "uav[1].power.p0=81.1", "uav[1].vmax_mps=29.9",
        "user[1].velocity_mps=[0.1, -0.3]", "target[0].guess=[0.1, 1499.9]",
        "design.min_separation_m=12.5", "design.target_objective=worst"})
    apply_override(s, a);
  expect_round_trip(s);
  // Arrays given for some kinds only: the others stay single keys.
  expect_round_trip(
      parse_scenario_toml("[[uav]]\nbase = [100, 100]\n[[uav]]\nbase = [900, 100]\n"
                          "[scene]\nuser = [700, 1000]\n"));
}

TEST(FleetScenarioDump, JsonHoldsTheArrays) {
  const nlohmann::json j = scenario_to_json(two_uav());
  ASSERT_TRUE(j["uav"].is_array());
  ASSERT_EQ(j["uav"].size(), 2u);
  EXPECT_EQ(j["uav"][1]["energy_j"], 20000.0);
  EXPECT_EQ(j["uav"][1]["user"], 1);
  EXPECT_EQ(j["uav"][0]["power"]["p0"], 80.0);
  EXPECT_EQ(j["user"][1]["position"], nlohmann::json::array({200.0, 1200.0}));
  EXPECT_EQ(j["target"][0]["guess"], nlohmann::json::array({700.0, 800.0}));
  EXPECT_EQ(j["design"]["min_separation_m"], 50.0);
  // The keys the arrays replace are not written: scene has none left.
  EXPECT_FALSE(j.contains("scene"));
  // Every element key once per element.
  std::size_t uav_keys = 0;
  for (const std::string& key : scenario_element_keys()) uav_keys += key.rfind("uav[", 0) == 0;
  EXPECT_EQ(j["uav"][0].flatten().size(), uav_keys + 1);  // the base counts twice
  const std::string toml = scenario_to_toml(two_uav());
  EXPECT_FALSE(contains(toml, "\n[uav]\n"));
  EXPECT_FALSE(contains(toml, "\n[scene]\n"));
  EXPECT_TRUE(contains(toml, "\n[[uav]]  # uav[1]\n"));
  EXPECT_TRUE(contains(toml, "power.p0 = 80"));
}

TEST(FleetScenarioKeys, ElementKeysComeFromTheTable) {
  const std::vector<std::string> keys = scenario_element_keys();
  // Every uav key of the table, plus user; user position and velocity; target position, guess
  // and the moving target's five (velocity, the prior's mean velocity and its two stds, the
  // process noise).
  std::size_t uav_section_keys = 0;
  for (const std::string& key : scenario_keys()) uav_section_keys += key.rfind("uav.", 0) == 0;
  EXPECT_EQ(keys.size(), uav_section_keys + 1 + 2 + 7);
  for (const char* key :
       {"target[K].velocity_mps", "target[K].guess_velocity_mps", "target[K].prior_position_std_m",
        "target[K].prior_velocity_std_mps", "target[K].accel_noise_mps2"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  for (const std::string& key : scenario_keys()) {
    if (key.rfind("uav.", 0) != 0) continue;
    const std::string element = fmt::format("uav[K].{}", key.substr(4));
    EXPECT_NE(std::find(keys.begin(), keys.end(), element), keys.end()) << key;
  }
  const std::string help = scenario_key_help();
  for (const std::string& key : keys) EXPECT_TRUE(contains(help, "\n" + key + " ")) << key;
  EXPECT_TRUE(contains(help, "user[K].position"));
  EXPECT_TRUE(contains(help, "required"));
  EXPECT_TRUE(contains(help, "design.min_separation_m"));
  // scenario_keys stays the keys outside the arrays.
  for (const std::string& key : scenario_keys()) EXPECT_FALSE(contains(key, "[")) << key;
}

// docs/CLI.md's fleet example is a valid scenario, with the elements it describes.
TEST(FleetScenarioDocs, TheCliExampleLoads) {
  std::ifstream in(std::string(ISAC_SOURCE_DIR) + "/docs/CLI.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t section = doc.find("### Several UAVs, users and targets");
  ASSERT_NE(section, std::string::npos);
  const std::size_t begin = doc.find("```toml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```", begin + 8);
  const Scenario s = parse_scenario_toml(doc.substr(begin + 8, end - begin - 8), "CLI.md");
  EXPECT_NO_THROW(validate_scenario(s));
  ASSERT_EQ(s.fleet.uavs.size(), 2u);
  EXPECT_EQ(s.fleet.uavs[0].power.p0, 85);
  EXPECT_EQ(s.fleet.users[1].velocity_mps, (Vec2{1, 0}));
  EXPECT_EQ(s.fleet.targets.size(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Bad input: corrupted fleet files load or throw ScenarioError, never anything else.

TEST(FleetScenarioRobust, CorruptedFilesNeverCrash) {
  std::ifstream in(scenario_path("three-uav-two-target.toml"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  const std::string alphabet = "[]=.,\"\n 0123456789-euavsrtgp#{}";
  std::mt19937_64 rng(10);
  int loaded = 0;
  int refused = 0;
  for (int round = 0; round < 600; ++round) {
    std::string t = text;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % t.size();
      switch (rng() % 3) {
        case 0:
          t[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          t.erase(at, 1 + rng() % 8);
          break;
        default:
          t.insert(at, 1, alphabet[rng() % alphabet.size()]);
      }
      if (t.empty()) t.push_back('x');
    }
    try {
      const Scenario s = parse_scenario_toml(t, "fuzz.toml");
      (void)scenario_to_toml(s);
      (void)scenario_to_json(s).dump();
      validate_scenario(s);
      const Scenario back = parse_scenario_toml(scenario_to_toml(s));
      EXPECT_EQ(scenario_to_json(back), scenario_to_json(s)) << t;
      ++loaded;
    } catch (const ScenarioError&) {
      ++refused;
    }
  }
  EXPECT_EQ(loaded + refused, 600);
  EXPECT_GT(refused, 0);
  EXPECT_GT(loaded, 0);
}

}  // namespace
}  // namespace isac
