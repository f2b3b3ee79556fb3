// Scenario defaults, derived quantities, propulsion power (Table I reference values), TOML/JSON
// input and output, overrides, and every validation error.
#include "isac/problems/scenario/scenario.hpp"
#include "fixtures.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <regex>
#include <sstream>
#include <string>

#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/printable.hpp"

namespace isac {
namespace {

using test::contains;

#ifndef ISAC_SOURCE_DIR
#define ISAC_SOURCE_DIR "."
#endif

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

std::string override_error(const std::string& assignment) {
  return error_of([&] {
    Scenario s = default_scenario();
    apply_override(s, assignment);
    validate_scenario(s);
  });
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

nlohmann::json::json_pointer json_pointer_of(std::string key) {
  for (char& c : key)
    if (c == '.') c = '/';
  return nlohmann::json::json_pointer("/" + key);
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// ---------------------------------------------------------------------------------------------
// Defaults and derived quantities.

TEST(ScenarioDefaults, MatchTheModelTable) {
  const Scenario s = default_scenario();
  EXPECT_EQ(s.channel.alpha0_db, -50);
  EXPECT_EQ(s.channel.beta0_db, -47);
  EXPECT_EQ(s.channel.n0_dbm_per_hz, -170);
  EXPECT_EQ(s.channel.bandwidth_hz, 1e6);
  EXPECT_EQ(s.channel.power_dbm, 20);
  EXPECT_EQ(s.channel.processing_gain, 0.1);
  EXPECT_EQ(s.channel.a, 10);
  EXPECT_EQ(s.uav.altitude_m, 200);
  EXPECT_EQ(s.uav.vmax_mps, 30);
  EXPECT_EQ(s.uav.flight_s, 1.5);
  EXPECT_EQ(s.uav.hover_s, 1);
  EXPECT_EQ(s.uav.vstr_mps, 20);
  EXPECT_EQ(s.uav.mu, 5);
  EXPECT_EQ(s.uav.base, (Vec2{100, 100}));
  EXPECT_EQ(s.uav.energy_j, 35000);
  EXPECT_EQ(s.uav.power.p0, 80);
  EXPECT_EQ(s.uav.power.pi, 88.6);
  EXPECT_EQ(s.uav.power.utip, 120);
  EXPECT_EQ(s.uav.power.v0, 4.03);
  EXPECT_EQ(s.uav.power.d0, 0.6);
  EXPECT_EQ(s.uav.power.rho, 1.225);
  EXPECT_EQ(s.uav.power.s, 0.05);
  EXPECT_EQ(s.uav.power.a, 0.503);
  EXPECT_EQ(s.area.lx_m, 1500);
  EXPECT_EQ(s.area.ly_m, 1500);
  EXPECT_EQ(s.scene.user, (Vec2{1300, 1200}));
  EXPECT_EQ(s.scene.target, (Vec2{200, 1300}));
  EXPECT_EQ(s.scene.target_guess, (Vec2{1200, 700}));
  EXPECT_EQ(s.design.eta, 0.8);
  EXPECT_EQ(s.design.n_stage, 25);
  EXPECT_EQ(s.design.method, "sca");
  EXPECT_EQ(s.design.scaling, ObjectiveScaling::paper);
  // Not the paper's greedy Algorithm 1: the mission horizon measures better on the default
  // objective (docs/METHODS.md "Mission-level design", issue 21 item 1).
  EXPECT_EQ(s.design.horizon, DesignHorizon::mission);
  EXPECT_EQ(s.estimation.runs, 100);
  EXPECT_EQ(s.estimation.seed, 1u);
  EXPECT_NO_THROW(validate_scenario(s));
}

TEST(ScenarioDerived, LinearUnits) {
  const Scenario s = default_scenario();
  EXPECT_NEAR(s.noise_power_w(), 1e-14, 1e-14 * 1e-12);  // -170 dBm/Hz over 1 MHz
  EXPECT_NEAR(s.tx_power_w(), 0.1, 1e-15);               // 20 dBm
  EXPECT_NEAR(s.alpha0(), 1e-5, 1e-5 * 1e-12);
  EXPECT_NEAR(s.beta0(), std::pow(10.0, -4.7), 1e-17);
  EXPECT_NEAR(s.processing_gain(), 1e5, 1e-9);
  EXPECT_NEAR(s.comm_snr_at_1m(), 1e8, 1e8 * 1e-12);
  const double gamma = 0.1 * 1e5 * std::pow(10.0, -4.7) / (10 * 1e-14);
  EXPECT_NEAR(s.sensing_gamma(), gamma, gamma * 1e-12);
  EXPECT_NEAR(s.range_noise_coeff() * s.sensing_gamma(), 1.0, 1e-12);
}

// MODEL.md check value: five hovering points on a circle of radius 300 m around the target
// (H = 200, a = 10) give CRB = 4 / (K w r^2) = 0.0097876 m^2; this pins sensing_gamma.
TEST(ScenarioDerived, ClosedFormCrbCheckValue) {
  const Scenario s = default_scenario();
  const double r = 300;
  const double d2 = s.uav.altitude_m * s.uav.altitude_m + r * r;
  const double w = s.sensing_gamma() / (d2 * d2 * d2) + 8 / (d2 * d2);
  EXPECT_NEAR(4 / (5 * w * r * r), 0.0097876, 5e-7);
}

// ---------------------------------------------------------------------------------------------
// Propulsion power, eq. 29 and Table I.

TEST(Propulsion, TableOneReferenceValues) {
  const PropulsionParams p = default_scenario().uav.power;
  EXPECT_DOUBLE_EQ(propulsion_power_w(p, 0), 168.6);
  EXPECT_NEAR(propulsion_power_w(p, 10), 126.165, 1e-3);
  EXPECT_NEAR(propulsion_power_w(p, 20), 178.446, 1e-3);
  EXPECT_NEAR(propulsion_power_w(p, 30), 356.451, 1e-3);
}

TEST(Propulsion, MinimumPower) {
  const PropulsionParams p = default_scenario().uav.power;
  double v = -1;
  const double p_min = min_propulsion_power_w(p, 30, &v);
  EXPECT_NEAR(p_min, 126.14, 5e-3);
  EXPECT_NEAR(v, 10.2, 0.05);
  // A true minimum: no speed on a fine grid does better.
  for (double u = 0; u <= 30; u += 0.01) EXPECT_GE(propulsion_power_w(p, u), p_min - 1e-9);
  EXPECT_DOUBLE_EQ(min_propulsion_power_w(p, 30), p_min);
}

TEST(Propulsion, MinimumOnTheBoundWhenVmaxIsSmall) {
  const PropulsionParams p = default_scenario().uav.power;
  double v = -1;
  const double p_min = min_propulsion_power_w(p, 5, &v);
  EXPECT_DOUBLE_EQ(v, 5);
  EXPECT_DOUBLE_EQ(p_min, propulsion_power_w(p, 5));
}

TEST(Propulsion, StableInducedTermMatchesTheTextbookForm) {
  const PropulsionParams p = default_scenario().uav.power;
  for (double v : {0.0, 0.5, 3.0, 10.0, 25.0}) {
    const double x = v * v / (2 * p.v0 * p.v0);
    const double textbook = p.p0 * (1 + 3 * v * v / (p.utip * p.utip)) +
                            p.pi * std::sqrt(std::sqrt(1 + x * x) - x) +
                            0.5 * p.d0 * p.rho * p.s * p.a * v * v * v;
    EXPECT_NEAR(propulsion_power_w(p, v), textbook, 1e-9) << "V = " << v;
  }
  // At high speed the textbook form cancels to round-off; the stable one keeps the induced
  // power at PI v0 / V (its limit). Profile and parasite terms are switched off to see it.
  PropulsionParams induced_only = p;
  induced_only.p0 = 0;
  induced_only.d0 = 0;
  const double v = 1e5;
  EXPECT_NEAR(propulsion_power_w(induced_only, v) / (p.pi * p.v0 / v), 1.0, 1e-12);
}

// uav.power.parasite_exponent = 2 (issue 9 item 5): the parasite term is c V^2, the rest of
// eq. (29) unchanged; a cheaper fast flight moves the power-minimising speed up.
TEST(Propulsion, ParasiteExponentTwo) {
  PropulsionParams p = default_scenario().uav.power;
  ASSERT_EQ(p.parasite_exponent, 3);
  double v_cube = 0, v_square = 0;
  const double p_cube = min_propulsion_power_w(p, 30, &v_cube);
  p.parasite_exponent = 2;
  for (double v : {0.0, 0.5, 3.0, 10.0, 25.0}) {
    const double x = v * v / (2 * p.v0 * p.v0);
    const double expected = p.p0 * (1 + 3 * v * v / (p.utip * p.utip)) +
                            p.pi * std::sqrt(std::sqrt(1 + x * x) - x) +
                            0.5 * p.d0 * p.rho * p.s * p.a * v * v;
    EXPECT_NEAR(propulsion_power_w(p, v), expected, 1e-9) << "V = " << v;
    // The smoothed form of the expression graphs needs no smoothing for V^2: it is exact.
    EXPECT_NEAR(propulsion_power_from_speed_sq(p, v * v, 1e-3), expected, 1e-9) << "V = " << v;
  }
  const double p_square = min_propulsion_power_w(p, 30, &v_square);
  EXPECT_GT(v_square, v_cube);
  EXPECT_LT(p_square, p_cube);
}

TEST(ScenarioValidate, ParasiteExponentIsTwoOrThree) {
  EXPECT_EQ(override_error("uav.power.parasite_exponent=4"),
            "uav.power.parasite_exponent = 4 must be 2 or 3");
  EXPECT_EQ(override_error("uav.power.parasite_exponent=1"),
            "uav.power.parasite_exponent = 1 must be 2 or 3");
  EXPECT_TRUE(contains(override_error("uav.power.parasite_exponent=2.5"), "expected an integer"));
  Scenario s = default_scenario();
  apply_override(s, "uav.power.parasite_exponent=2");
  EXPECT_NO_THROW(validate_scenario(s));
  EXPECT_EQ(s.uav.power.parasite_exponent, 2);
}

TEST(Propulsion, LeastStageEnergy) {
  const UavParams uav = default_scenario().uav;
  const double expected = 1.5 * 25 * min_propulsion_power_w(uav.power, 30) + 1.0 * 5 * 168.6;
  EXPECT_NEAR(least_stage_energy_j(uav, 25), expected, 1e-9);
  EXPECT_NEAR(least_stage_energy_j(uav, 4), 1.5 * 4 * min_propulsion_power_w(uav.power, 30), 1e-9);
}

// ---------------------------------------------------------------------------------------------
// TOML files.

TEST(ScenarioToml, DumpRoundTrips) {
  Scenario s = default_scenario();
  s.channel.power_dbm = 0.1 + 0.2;  // needs all 17 digits
  s.channel.bandwidth_hz = 2.5e7;
  s.uav.power.rho = 1e-7;
  s.uav.energy_j = 123456.789;
  s.uav.mu = 4;
  s.scene.user = {1234.5678901234567, 0};
  s.design.method = "direct";
  s.design.scaling = ObjectiveScaling::reference;
  s.estimation.seed = 0;
  const std::string path = temp_path("isac_scenario_round_trip.toml");
  write_file(path, scenario_to_toml(s));
  const Scenario back = load_scenario_file(path);
  EXPECT_EQ(scenario_to_json(back), scenario_to_json(s));
  EXPECT_EQ(back.channel.power_dbm, s.channel.power_dbm);
  EXPECT_EQ(back.scene.user, s.scene.user);
  EXPECT_EQ(back.design.method, "direct");
  std::filesystem::remove(path);
}

TEST(ScenarioToml, DumpOfDefaultsListsEveryKeyAndReadsBackToDefaults) {
  const std::string text = scenario_to_toml(default_scenario());
  EXPECT_TRUE(contains(text, "[uav.power]"));
  EXPECT_TRUE(contains(text, "method = \"sca\""));
  EXPECT_EQ(scenario_to_json(parse_scenario_toml(text)), scenario_to_json(default_scenario()));
}

TEST(ScenarioToml, SampleFileIsTheDefault) {
  const Scenario s = load_scenario_file(ISAC_SOURCE_DIR "/scenarios/default.toml");
  EXPECT_EQ(scenario_to_json(s), scenario_to_json(default_scenario()));
}

// Every scenario the project ships loads (reading validates every key and the physics), so a
// file the docs point to cannot rot when a key changes.
TEST(ScenarioToml, EveryShippedScenarioLoads) {
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(ISAC_SOURCE_DIR "/scenarios")) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(validate_scenario(load_scenario_file(e.path().string())));
    ++files;
  }
  EXPECT_GE(files, 7);
}

TEST(ScenarioToml, FileKeysOverrideDefaults) {
  const Scenario s = parse_scenario_toml(R"(
uav.energy_j = 20000     # a dotted key at top level
[uav.power]
p0 = 79.5
[scene]
user = [1000, 900.5]
[design]
n_stage = 30.0           # an integral float is a fine integer
method = "direct"
)");
  EXPECT_EQ(s.uav.energy_j, 20000);
  EXPECT_EQ(s.uav.power.p0, 79.5);
  EXPECT_EQ(s.scene.user, (Vec2{1000, 900.5}));
  EXPECT_EQ(s.design.n_stage, 30);
  EXPECT_EQ(s.design.method, "direct");
  EXPECT_EQ(s.uav.vmax_mps, 30);  // untouched keys keep their defaults
}

TEST(ScenarioToml, UnknownKeySuggestsTheNearest) {
  const std::string e = error_of([] { parse_scenario_toml("[uav]\nvmaxx_mps = 3\n", "a.toml"); });
  EXPECT_TRUE(contains(e, "unknown key 'uav.vmaxx_mps'; did you mean 'uav.vmax_mps'?")) << e;
  EXPECT_TRUE(contains(e, "a.toml:2:")) << e;
  const std::string f = error_of([] { parse_scenario_toml("[uavv]\nmu = 3\n"); });
  EXPECT_TRUE(contains(f, "unknown key 'uavv.mu'; did you mean 'uav.mu'?")) << f;
}

TEST(ScenarioToml, SectionGivenAsValue) {
  const std::string e = error_of([] { parse_scenario_toml("uav = 3\n"); });
  EXPECT_TRUE(contains(e, "'uav' is a section")) << e;
}

TEST(ScenarioToml, SyntaxErrorHasLineAndColumn) {
  const std::string e = error_of([] { parse_scenario_toml("[uav]\nvmax_mps = = 3\n", "b.toml"); });
  EXPECT_EQ(e.rfind("b.toml:2:12: ", 0), 0u) << e;
}

TEST(ScenarioToml, MissingFileSaysSo) {
  const std::string e = error_of([] { load_scenario_file("/nonexistent/isac.toml"); });
  EXPECT_TRUE(contains(e, "/nonexistent/isac.toml")) << e;
  EXPECT_TRUE(contains(e, "does not exist")) << e;
}

TEST(ScenarioToml, WrongTypesNameKeyValueAndKind) {
  const auto load = [](const std::string& text) {
    return error_of([&] { parse_scenario_toml(text, "c.toml"); });
  };
  std::string e = load("[uav]\nvmax_mps = \"fast\"\n");
  EXPECT_TRUE(contains(e, "c.toml:2:")) << e;
  EXPECT_TRUE(contains(e, "uav.vmax_mps = \"fast\": expected a number")) << e;
  e = load("[uav]\nbase = [1, 2, 3]\n");
  EXPECT_TRUE(contains(e, "uav.base = [1, 2, 3]: expected a point [x, y]")) << e;
  e = load("[scene]\nuser = [1, \"x\"]\n");
  EXPECT_TRUE(contains(e, "scene.user = [1, \"x\"]: expected a point")) << e;
  e = load("[uav]\nmu = 2.5\n");
  EXPECT_TRUE(contains(e, "uav.mu = 2.5: expected an integer")) << e;
  e = load("[estimation]\nruns = 1e10\n");
  EXPECT_TRUE(contains(e, "estimation.runs = 10000000000: expected an integer")) << e;
  e = load("[design]\nmethod = 3\n");
  EXPECT_TRUE(contains(e, "design.method = 3: expected a string, one of \"sca\", \"direct\"")) << e;
  e = load("[design]\neta = true\n");
  EXPECT_TRUE(contains(e, "design.eta = true: expected a number")) << e;
}

// ---------------------------------------------------------------------------------------------
// Overrides.

TEST(ScenarioOverride, NumbersArraysStrings) {
  Scenario s = default_scenario();
  apply_override(s, "uav.energy_j=20000");
  apply_override(s, "channel.bandwidth_hz=2e6");
  apply_override(s, "  design.eta = 0.25 ");
  apply_override(s, "uav.mu=4.0");
  apply_override(s, "scene.user=[1300,1200.5]");
  apply_override(s, "scene.target= [ 10 , 20 ]");
  apply_override(s, "design.method=direct");
  apply_override(s, "design.scaling=\"reference\"");
  EXPECT_EQ(s.uav.energy_j, 20000);
  EXPECT_EQ(s.channel.bandwidth_hz, 2e6);
  EXPECT_EQ(s.design.eta, 0.25);
  EXPECT_EQ(s.uav.mu, 4);
  EXPECT_EQ(s.scene.user, (Vec2{1300, 1200.5}));
  EXPECT_EQ(s.scene.target, (Vec2{10, 20}));
  EXPECT_EQ(s.design.method, "direct");
  EXPECT_EQ(s.design.scaling, ObjectiveScaling::reference);
  apply_override(s, "design.method='sca'");
  EXPECT_EQ(s.design.method, "sca");
}

TEST(ScenarioOverride, Errors) {
  Scenario s = default_scenario();
  std::string e = error_of([&] { apply_override(s, "uav.vmaxx_mps=3"); });
  EXPECT_EQ(e, "unknown key 'uav.vmaxx_mps'; did you mean 'uav.vmax_mps'?");
  e = error_of([&] { apply_override(s, "uav.energy_j"); });
  EXPECT_TRUE(contains(e, "'uav.energy_j' is not of the form section.key=value")) << e;
  e = error_of([&] { apply_override(s, "uav.energy_j=lots"); });
  EXPECT_EQ(e, "uav.energy_j = lots: expected a number");
  e = error_of([&] { apply_override(s, "scene.user=[1,2,3]"); });
  EXPECT_TRUE(contains(e, "scene.user = [1, 2, 3]: expected a point")) << e;
  e = error_of([&] { apply_override(s, "uav.mu=3\nuav.hover_s = 2"); });  // one key per --set
  EXPECT_TRUE(contains(e, "uav.mu = 3\\nuav.hover_s = 2: expected an integer")) << e;  // escaped
  EXPECT_EQ(s.uav.mu, 5);  // failed overrides leave the scenario alone
}

// ---------------------------------------------------------------------------------------------
// Validation.

struct BadValue {
  std::string assignment;
  std::string expected;  // a part of the message: the key, the value and what is wrong
};

TEST(ScenarioValidate, EveryRuleNamesKeyAndValue) {
  const std::vector<BadValue> cases = {
      {"channel.bandwidth_hz=-1", "channel.bandwidth_hz = -1 must be > 0"},
      {"channel.processing_gain=0", "channel.processing_gain = 0 must be > 0"},
      {"channel.a=-3", "channel.a = -3 must be > 0"},
      {"channel.alpha0_db=nan", "channel.alpha0_db = nan must be a finite number"},
      {"channel.n0_dbm_per_hz=-4000", "channel.n0_dbm_per_hz = -4000 gives 0 in linear units"},
      {"channel.bandwidth_hz=1e-300",
       "channel.bandwidth_hz = 1e-300 makes the comm SNR at 1 m P alpha0 / (N0 B) = inf"},
      {"uav.altitude_m=0", "uav.altitude_m = 0 must be > 0"},
      {"uav.hover_s=0", "uav.hover_s = 0 must be > 0"},
      {"uav.power.v0=nan", "uav.power.v0 = nan must be a finite number"},
      {"uav.power.s=-0.05", "uav.power.s = -0.05 must be > 0"},
      {"uav.energy_j=inf", "uav.energy_j = inf must be a finite number"},
      {"area.lx_m=inf", "area.lx_m = inf must be a finite number"},
      {"scene.user=[1600,0]", "scene.user = [1600, 0] lies outside the area [0, 1500] x [0, 1500]"},
      {"scene.target=[-1, 5]", "scene.target = [-1, 5] lies outside the area"},
      {"scene.target_guess=[5, 1500.5]", "scene.target_guess = [5, 1500.5] lies outside"},
      {"uav.base=[nan, 5]", "uav.base = [nan, 5] must be finite"},
      {"design.eta=1.5", "design.eta = 1.5 must lie in [0, 1]"},
      {"design.eta=-0.1", "design.eta = -0.1 must lie in [0, 1]"},
      {"uav.mu=0", "uav.mu = 0 must be >= 1"},
      {"design.n_stage=4", "design.n_stage = 4 must be >= uav.mu = 5"},
      {"design.method=ipopt", "design.method = \"ipopt\" is not allowed; use one of \"sca\""},
      {"design.scaling=none", "design.scaling = \"none\" is not allowed"},
      {"estimation.runs=0", "estimation.runs = 0 must be >= 1"},
      {"estimation.seed=-1",
       "estimation.seed = -1: expected an integer from 0 to 9223372036854775807 (TOML's largest; "
       "the --seed flag takes 0 to 2^64 - 1)"},
      {"uav.vstr_mps=31", "uav.vstr_mps = 31 must be <= uav.vmax_mps = 30"},
  };
  for (const BadValue& c : cases) {
    const std::string e = override_error(c.assignment);
    EXPECT_TRUE(contains(e, c.expected)) << c.assignment << " gave: " << e;
  }
}

TEST(ScenarioValidate, EveryPhysicalConstantMustBePositive) {
  for (const std::string key :
       {"channel.bandwidth_hz", "channel.processing_gain", "channel.a", "uav.altitude_m",
        "uav.vmax_mps", "uav.flight_s", "uav.hover_s", "uav.vstr_mps", "uav.power.p0",
        "uav.power.pi", "uav.power.utip", "uav.power.v0", "uav.power.d0", "uav.power.rho",
        "uav.power.s", "uav.power.a", "area.lx_m", "area.ly_m"}) {
    const std::string e = override_error(key + "=0");
    EXPECT_TRUE(contains(e, key + " = 0 must be > 0")) << key << " gave: " << e;
  }
}

TEST(ScenarioValidate, EveryNumberMustBeFinite) {
  const nlohmann::json json = scenario_to_json(default_scenario());
  int checked = 0;
  for (const std::string& key : scenario_keys()) {
    const nlohmann::json& value = json[json_pointer_of(key)];
    if (!value.is_number_float() && !value.is_array()) continue;  // ints and strings hold no nan
    const std::string e = override_error(key + "=" + (value.is_array() ? "[nan, 1]" : "nan"));
    EXPECT_TRUE(contains(e, key + " = ")) << key << " gave: " << e;
    EXPECT_TRUE(contains(e, "nan")) << key << " gave: " << e;
    ++checked;
  }
  // The element keys, on a scenario with one element per array ("uav[K].energy_j" as
  // uav[0].energy_j): the same rule, the message naming the element.
  Scenario fleet = parse_scenario_toml(
      "[[uav]]\nuser = 0\n[[user]]\nposition = [1300, 1200]\n"
      "[[target]]\nposition = [200, 1300]\nguess = [1200, 700]\n");
  const nlohmann::json fleet_json = scenario_to_json(fleet);
  for (const std::string& key : scenario_element_keys()) {
    const std::string array = key.substr(0, key.find('['));
    const std::string tail = key.substr(key.find("].") + 2);
    const nlohmann::json& value = fleet_json[array][0][json_pointer_of(tail)];
    if (!value.is_number_float() && !value.is_array()) continue;
    const std::string name = array + "[0]." + tail;
    const std::string e = error_of([&] {
      Scenario s = fleet;
      apply_override(s, name + "=" + (value.is_array() ? "[nan, 1]" : "nan"));
      validate_scenario(s);
    });
    EXPECT_TRUE(contains(e, name + " = ")) << name << " gave: " << e;
    EXPECT_TRUE(contains(e, "nan")) << name << " gave: " << e;
    ++checked;
  }
  // The keys whose C++ field is a double or a point, as `isac keys` lists their kinds (an account
  // independent of the JSON types the loops above filter on): every one of them was checked.
  int real_keys = 0;
  const std::regex row(R"(^\S+\s+(number|\[x, y\])\s)");
  std::istringstream rows(scenario_key_help());
  for (std::string line; std::getline(rows, line);) real_keys += std::regex_search(line, row);
  EXPECT_GT(real_keys, 25);
  EXPECT_EQ(checked, real_keys);
}

TEST(ScenarioValidate, ThreeHoverEnergy) {
  const Scenario s = default_scenario();
  // 3 mu = 15 waypoints at the least power plus 3 hovers at P(0): about 3343.9 J.
  const double needed = 1.5 * 15 * min_propulsion_power_w(s.uav.power, 30) + 1.0 * 3 * 168.6;
  char needed_text[32];
  std::snprintf(needed_text, sizeof needed_text, "%.1f J", needed);
  const std::string e = override_error("uav.energy_j=500");
  EXPECT_TRUE(contains(e, "uav.energy_j = 500 cannot buy 3 hovering points")) << e;
  EXPECT_TRUE(contains(e, needed_text)) << e;
  EXPECT_TRUE(contains(e, "3343.9 J")) << e;

  Scenario enough = s;
  enough.uav.energy_j = needed + 1e-6;
  EXPECT_NO_THROW(validate_scenario(enough));
  enough.uav.energy_j = needed - 1e-6;
  EXPECT_THROW(validate_scenario(enough), ScenarioError);
}

// Every number and integer key has a documented finite upper limit (issue 12: 1e308 J made the
// mission loop forever), shown by `isac keys` as "range (lo, hi]" and enforced with a message
// naming the key, the value and the limit. The limits are read from the listing itself.
TEST(ScenarioValidate, EveryNumberHasAnUpperLimit) {
  const std::string help = scenario_key_help();
  const nlohmann::json json = scenario_to_json(default_scenario());
  const std::regex range(", range [\\[(]([-0-9.e+inf]+), ([-0-9.e+inf]+)[\\])]");
  int checked = 0;
  for (const std::string& key : scenario_keys()) {
    const nlohmann::json& value = json[json_pointer_of(key)];
    if (!value.is_number()) continue;  // points are bounded by the area, strings by choices
    SCOPED_TRACE(key);
    const std::size_t at = help.find("\n" + key + " ");
    ASSERT_NE(at, std::string::npos);
    const std::string line = help.substr(at + 1, help.find('\n', at + 1) - at - 1);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(line, m, range)) << line;
    if (key == "estimation.seed") {  // a uint64: its type (and TOML's integers) bound it
      EXPECT_EQ(m[2].str(), "inf");
      continue;
    }
    const double max = std::stod(m[2].str());
    ASSERT_TRUE(std::isfinite(max)) << line;
    const std::string too_big = fmt::format("{}", max == 1 ? 2.0 : max * 2);
    const std::string e = override_error(key + "=" + too_big);
    EXPECT_TRUE(contains(e, key + " = " + too_big + " must")) << e;
    EXPECT_TRUE(contains(e, fmt::format("{:g}", max))) << e;
    ++checked;
  }
  // Every number and integer key but the seed (4 points and 9 strings are the others:
  // uav.energy_charging, design.method, design.scaling, design.objective, design.horizon,
  // design.solver, design.starts, design.target_objective, design.robust_criterion).
  EXPECT_EQ(checked, static_cast<int>(scenario_keys().size()) - 4 - 9 - 1);
  EXPECT_TRUE(
      contains(override_error("uav.energy_j=1e308"), "uav.energy_j = 1e+308 must be <= 1e+09"));
}

// The mission budget: an energy that buys more than kMaxMissionWaypoints waypoints at the least
// power is refused, with the energy that would fit; one that buys exactly that many passes.
TEST(ScenarioValidate, EnergyWithinTheWaypointBudget) {
  Scenario s = default_scenario();
  const double too_many = least_stage_energy_j(s.uav, kMaxMissionWaypoints + 1);
  s.uav.energy_j = least_stage_energy_j(s.uav, kMaxMissionWaypoints);
  EXPECT_NO_THROW(validate_scenario(s));
  s.uav.energy_j = too_many;
  const std::string e = error_of([&] { validate_scenario(s); });
  EXPECT_TRUE(contains(e, "uav.energy_j = ")) << e;
  EXPECT_TRUE(contains(e, fmt::format("buys more than {} waypoints", kMaxMissionWaypoints))) << e;
  EXPECT_TRUE(contains(e, fmt::format("{:.1f} J", too_many))) << e;
  // A cheaper waypoint (shorter Tf) lowers the energy that fits: the budget is in waypoints.
  s.uav.energy_j = 500000;
  EXPECT_NO_THROW(validate_scenario(s));
  s.uav.flight_s = 0.1;
  s.uav.hover_s = 0.1;
  EXPECT_TRUE(contains(error_of([&] { validate_scenario(s); }), "buys more than")) << e;
}

TEST(ScenarioValidate, LoadScenarioAppliesFileThenOverridesThenValidates) {
  const std::string path = temp_path("isac_scenario_layers.toml");
  write_file(path, "[uav]\nenergy_j = 20000\nmu = 4\n");
  const Scenario s = load_scenario(path, {"uav.mu=3", "design.eta=0"});
  EXPECT_EQ(s.uav.energy_j, 20000);
  EXPECT_EQ(s.uav.mu, 3);
  EXPECT_EQ(s.design.eta, 0);
  EXPECT_THROW(load_scenario(path, {"uav.energy_j=100"}), ScenarioError);
  EXPECT_EQ(load_scenario("", {}).uav.energy_j, 35000);
  std::filesystem::remove(path);
}

// ---------------------------------------------------------------------------------------------
// Messages: suggestions, echoed input, ranges (issue 12).

TEST(ScenarioMessages, PrintableEscapesControlsAndCutsLongText) {
  EXPECT_EQ(printable("uav.mu"), "uav.mu");
  EXPECT_EQ(printable("a\x1b[2Jb"), "a\\x1b[2Jb");
  EXPECT_EQ(printable("1\n2\t3\r"), "1\\n2\\t3\\r");
  EXPECT_EQ(printable("\x7f"), "\\x7f");
  EXPECT_EQ(printable("\xff\xfe"), "\\xff\\xfe");           // not UTF-8
  EXPECT_EQ(printable("\xc3"), "\\xc3");                    // a cut sequence
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");           // an overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(printable("\xc2\x9b"), "\\u009b");              // C1 CSI
  EXPECT_EQ(printable("\xe2\x80\xae"
                      "evil"),
            "\\u202eevil");                                  // right-to-left override
  EXPECT_EQ(printable("\xc3\xa9nergie"), "\xc3\xa9nergie");  // é kept
  const std::string long_text(75'000'000, 'x');
  EXPECT_EQ(printable(long_text), std::string(60, 'x') + "... (75000000 bytes)");
  EXPECT_EQ(printable(std::string(60, 'y')), std::string(60, 'y'));  // exactly the limit
  EXPECT_EQ(printable("abcdef", 3), "abc... (6 bytes)");
}

TEST(ScenarioMessages, SuggestionsKnowSectionsAndPrefixes) {
  Scenario s = default_scenario();
  const auto unknown = [&](const std::string& assignment) {
    try {
      apply_override(s, assignment);
    } catch (const UnknownKeyError& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << assignment << ": no UnknownKeyError";
    return std::string();
  };
  EXPECT_EQ(unknown("energy_j=1"), "unknown key 'energy_j'; did you mean 'uav.energy_j'?");
  // Both keys that the unknown name starts (issue 21 added uav.energy_charging).
  EXPECT_EQ(unknown("uav.energy=1"),
            "unknown key 'uav.energy'; did you mean 'uav.energy_j' or 'uav.energy_charging'?");
  EXPECT_EQ(unknown("vmax=1"), "unknown key 'vmax'; did you mean 'uav.vmax_mps'?");
  EXPECT_EQ(unknown("power.p0=1"), "unknown key 'power.p0'; did you mean 'uav.power.p0'?");
  EXPECT_EQ(unknown("seed=1"), "unknown key 'seed'; did you mean 'estimation.seed'?");
  EXPECT_EQ(unknown("a=1"), "unknown key 'a'; did you mean 'channel.a' or 'uav.power.a'?");
  EXPECT_EQ(unknown("uavv.mu=1"), "unknown key 'uavv.mu'; did you mean 'uav.mu'?");
  EXPECT_EQ(unknown("no.such=1"), "unknown key 'no.such' (no key has a similar name)");
  EXPECT_TRUE(contains(unknown("uav=1"), "'uav' is a section of keys, not a key"))
      << unknown("uav=1");
  EXPECT_TRUE(contains(unknown("uav.power=1"), "e.g. 'uav.power.p0'"));
  // A key name from a file is as long as the file allows; no 75 MB search, no 75 MB message.
  const std::string e = unknown(std::string(10'000'000, 'k') + "=1");
  EXPECT_TRUE(contains(e, "(10000000 bytes)")) << e.substr(0, 200);
  EXPECT_LT(e.size(), 200u);
  const std::string f =
      error_of([] { parse_scenario_toml("[uav]\n\"mu\\u001b[31m\" = 3\n", "k.toml"); });
  EXPECT_TRUE(contains(f, "k.toml:2:")) << f;
  EXPECT_TRUE(contains(f, "unknown key 'uav.mu\\x1b[31m'; did you mean 'uav.mu'?")) << f;
}

TEST(ScenarioMessages, EchoedValuesAreEscapedAndCut) {
  std::string e = override_error("design.method=" + std::string(100'000, 'x'));
  EXPECT_TRUE(contains(e, "design.method = \"" + std::string(60, 'x') + "... (100000 bytes)\""))
      << e.substr(0, 200);
  EXPECT_LT(e.size(), 200u);
  e = override_error("uav.energy_j=" + std::string(100'000, 'x'));
  EXPECT_TRUE(contains(e, "(100000 bytes): expected a number")) << e.substr(0, 200);
  e = override_error("design.method=\x1b[2J");
  EXPECT_EQ(e.find('\x1b'), std::string::npos) << e;
  EXPECT_TRUE(contains(e, "design.method = \"\\x1b[2J\" is not allowed")) << e;
  e = override_error("design.starts=user,\x1b[2J");
  EXPECT_EQ(e.find('\x1b'), std::string::npos) << e;
  e = override_error("\x1b[2J");  // no '='
  EXPECT_TRUE(contains(e, "override '\\x1b[2J' is not of the form")) << e;
  e = error_of([] {
    validate_scenario(
        parse_scenario_toml("[design]\nmethod = \"" + std::string(5000, 'm') + "\"\n"));
  });
  EXPECT_TRUE(contains(e, "m... (5000 bytes)\" is not allowed")) << e.substr(0, 200);
}

TEST(ScenarioMessages, NumbersBeyondTheirTypeNameTheRange) {
  std::string e = override_error("uav.energy_j=1e999");
  EXPECT_EQ(e,
            "uav.energy_j = 1e999: expected a number (it is beyond the largest double, 1.8e+308)");
  // The key's own range, not the int type's (issue 23).
  // The seed is a uint64 (issue 23): beyond int, up to TOML's largest integer.
  Scenario big = default_scenario();
  apply_override(big, "estimation.seed=9223372036854775807");
  EXPECT_EQ(big.estimation.seed, 9223372036854775807ULL);
  apply_override(big, "estimation.seed=2147483648");
  EXPECT_EQ(big.estimation.seed, 2147483648ULL);
  e = override_error("estimation.seed=9223372036854775808");
  EXPECT_EQ(e,
            "estimation.seed = 9223372036854775808: expected an integer from 0 to "
            "9223372036854775807 (TOML's largest; the --seed flag takes 0 to 2^64 - 1)");
  e = override_error("uav.mu=-9223372036854775808");
  EXPECT_TRUE(contains(e, "uav.mu = -9223372036854775808: expected an integer from 1 to 1000"))
      << e;
  e = override_error("uav.power.parasite_exponent=1e300");
  EXPECT_EQ(e, "uav.power.parasite_exponent = 1e+300: expected 2 or 3");
  e = override_error("uav.mu=2.5");
  EXPECT_EQ(e, "uav.mu = 2.5: expected an integer");
  // A huge power constant is refused by its range; at the top of the range the energy message
  // names the keys it depends on and stays readable.
  e = override_error("uav.power.p0=1e300");
  EXPECT_EQ(e, "uav.power.p0 = 1e+300 must be <= 1e+06");
  e = override_error("uav.power.p0=1e6");
  EXPECT_TRUE(contains(e, "uav.energy_j = 35000 cannot buy 3 hovering points")) << e;
  EXPECT_TRUE(contains(e, "uav.power.*")) << e;
  EXPECT_LT(e.size(), 400u) << e;
}

TEST(ScenarioMessages, CrossKeyErrorsSayWhichKeysToChange) {
  std::string e = override_error("uav.mu=30");
  EXPECT_TRUE(contains(e, "design.n_stage = 25 must be >= uav.mu = 30")) << e;
  EXPECT_TRUE(contains(e, "raise design.n_stage or lower uav.mu")) << e;
  e = override_error("uav.vmax_mps=5");
  EXPECT_TRUE(contains(e, "lower uav.vstr_mps or raise uav.vmax_mps")) << e;
  e = override_error("area.lx_m=100");
  EXPECT_TRUE(contains(e, "outside the area [0, 100] x [0, 1500] (area.lx_m x area.ly_m)")) << e;
}

TEST(ScenarioMessages, OversizedScenarioFileIsRefusedBeforeReading) {
  const std::string path = temp_path("isac_scenario_big.toml");
  write_file(path, "[design]\nmethod = \"" + std::string(2 << 20, 'x') + "\"\n");
  const std::string e = error_of([&] { load_scenario_file(path); });
  EXPECT_TRUE(contains(e, "isac_scenario_big.toml' is larger than 1048576 bytes")) << e;
  std::filesystem::remove(path);
  const std::string f = error_of([] { load_scenario_file("/nonexistent/\x1b[2J.toml"); });
  EXPECT_TRUE(contains(f, "'/nonexistent/\\x1b[2J.toml' does not exist")) << f;
}

// ---------------------------------------------------------------------------------------------
// JSON and the key listing.

TEST(ScenarioJson, NestedObjectWithEveryKey) {
  const nlohmann::json j = scenario_to_json(default_scenario());
  for (const std::string& key : scenario_keys())
    EXPECT_TRUE(j.contains(json_pointer_of(key))) << key;
  EXPECT_EQ(j.flatten().size(), scenario_keys().size() + 4);  // 4 points count twice
  EXPECT_EQ(j["uav"]["power"]["p0"], 80.0);
  EXPECT_EQ(j["scene"]["user"], nlohmann::json::array({1300.0, 1200.0}));
  EXPECT_EQ(j["design"]["method"], "sca");
  EXPECT_TRUE(j["uav"]["mu"].is_number_integer());
}

TEST(ScenarioKeys, TableListsModelKeys) {
  const std::vector<std::string> keys = scenario_keys();
  // MODEL.md's 34 keys, and design.starts, objective, rate_floor_bps, rate_floor_fraction,
  // crb_cap_m2, solver, uav.power.parasite_exponent, (issue 10) design.min_separation_m and
  // design.target_objective, (issue 21) design.horizon, uav.energy_charging and
  // design.crb_cap_factor, (issue 22) design.robust, and design.robust_criterion
  EXPECT_EQ(keys.size(), 34u + 14u);
  EXPECT_EQ(keys.front(), "channel.alpha0_db");
  EXPECT_EQ(keys.back(), "estimation.seed");
  const std::string help = scenario_key_help();
  for (const std::string& key : keys) EXPECT_TRUE(contains(help, key)) << key;
  EXPECT_TRUE(contains(help, "[1300, 1200]"));
  EXPECT_EQ(scenario_value(default_scenario(), "design.method"), "\"sca\"");
  EXPECT_EQ(scenario_value(default_scenario(), "uav.base"), "[100, 100]");
  EXPECT_THROW(scenario_value(default_scenario(), "uav.nope"), ScenarioError);
}

}  // namespace
}  // namespace isac
