// Reading, checking and writing scenarios: TOML files, `--set section.key=value` overrides,
// validation, and the JSON/TOML dumps.
//
// Contract
//  - One key table (key_table.cpp) names every parameter of MODEL.md's key table as
//    "section.key" (e.g. "uav.vmax_mps", "uav.power.p0"). It drives loading, overrides,
//    validation, the key listing and both dumps, so they cannot disagree.
//  - Every bad input throws ScenarioError. The message names the key, the offending value and
//    what is allowed: "scene.user = [1600, 0] lies outside the area [0, 1500] x [0, 1500]".
//    Errors found in a file start with "file:line:column: ". User text in a message (keys,
//    values, file names) goes through printable(): control bytes escaped, at most 60
//    characters.
//  - Value kinds: number (double; TOML integers are accepted), integer (a float with an
//    integral value is accepted), point ([x, y], two numbers, m) and string.
//  - Loading and overriding do not validate (an override may repair a file); call
//    validate_scenario, or use load_scenario, before handing a Scenario to the model.
//  - Several UAVs (issue 10, docs/CLI.md "Several UAVs, users and targets"): the arrays of
//    tables [[uav]] (every uav key, plus user = <index>), [[user]] (position, velocity_mps) and
//    [[target]] (position, guess) fill Scenario::fleet. The same key table defines their keys
//    (the uav keys are one definition for [uav] and [[uav]]). An element's field is named
//    "uav[1].energy_j" (0-based) in --set, in messages and by scenario_value; `isac keys` lists
//    the element keys as "uav[K].energy_j". With [[uav]] elements the [uav] section is unused
//    and `--set uav.energy_j=...` sets every element; with [[user]] (or [[target]]) elements
//    scene.user (or scene.target and scene.target_guess) is refused, in a file and in --set.
//
// Files (this header and scenario.hpp are public; the folder's other headers are internal)
//  - key_table.hpp/.cpp: the key table, its rules and the field each key names; key_names.hpp/.cpp:
//    keys by name, element names ("uav[1].energy_j"); spelling.hpp/.cpp: the nearest-key hints
//    of UnknownKeyError; value_text.hpp/.cpp: values as text, split_list; toml_value.hpp/.cpp:
//    a TOML value stored in a key's field.
//  - toml_reader.cpp: load_scenario_file, parse_scenario_toml; overrides.cpp: apply_override;
//    validation.cpp: validate_scenario; dump.cpp: scenario_to_json, scenario_to_toml,
//    scenario_value and the key listing; scenario_io.cpp: load_scenario.
#pragma once

#include <nlohmann/json_fwd.hpp>  // not json.hpp: seconds of compile in every includer
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "isac/problems/scenario/scenario.hpp"

namespace isac {

// Budgets that keep every run finite in time and memory (docs/CLI.md "Ranges and budgets"):
//  - kMaxMissionWaypoints: a mission flies at most this many waypoints; validate_scenario
//    refuses an uav.energy_j that buys more at the least power (about 1.1 MJ with the default
//    propulsion). A mission of 5000 waypoints is about 200 stages of 25.
//  - kMaxDesignWaypoints: one design (a stage, design.n_stage, or the one-stage approach's
//    whole path) has at most this many waypoints; a one-stage design of 897 waypoints took
//    185 MB peak (and 10x the time of 215 waypoints; docs/CLI.md).
//  - kMaxRuns: Monte Carlo runs per point (estimation.runs, --runs).
constexpr int kMaxMissionWaypoints = 5000;
constexpr int kMaxDesignWaypoints = 1000;
constexpr int kMaxRuns = 100000;
// Elements per array ([[uav]], [[user]], [[target]]): a fleet design couples every pair of UAVs
// at every slot (the separation) and every UAV with every target (the FIM).
constexpr int kMaxFleetElements = 16;

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A key name that is not in the table; the message suggests the keys with the nearest names
// (prefixes and the part after a section count: "energy_j" -> "uav.energy_j"), or says that a
// section was named instead of a key. A front end may add where the keys are listed.
class UnknownKeyError : public ScenarioError {
 public:
  using ScenarioError::ScenarioError;
};

// default_scenario() with the keys of the TOML file at `path` applied. A missing file, a TOML
// syntax error ("path:line:column: message"), an unknown key (with the nearest valid key as a
// suggestion) or a value of the wrong kind throws ScenarioError.
Scenario load_scenario_file(const std::string& path);

// Same as load_scenario_file for TOML text in memory; `source_name` stands for the file name
// in error messages.
Scenario parse_scenario_toml(std::string_view toml_text, std::string_view source_name = "<string>");

// "a, b,c" -> {"a", "b", "c"} (items trimmed of spaces, empty items dropped).
std::vector<std::string> split_list(std::string_view text);

// Applies one "section.key=value" assignment as given on a command line. The value is TOML
// ("20000", "1e6", "[1300, 1200]", "\"direct\""); a string key also takes its value unquoted
// ("design.method=direct").
void apply_override(Scenario& scenario, std::string_view assignment);

// Throws ScenarioError naming the first parameter that is out of range: non-finite numbers,
// non-positive physical constants, positions outside the area, eta outside [0, 1], mu < 1,
// n_stage < mu, unknown method or scaling, runs < 1, seed < 0, vstr > vmax, a value above its
// key's upper limit (the ranges of `isac keys`), an energy budget that cannot buy three
// hovering points (MODEL.md clarification 6), and one that buys more than kMaxMissionWaypoints.
// A fleet: every rule per element, named "uav[1].energy_j = -3 must be > 0"; at most
// kMaxFleetElements per array; every UAV's flight_s, hover_s and mu equal to uav[0]'s (common
// time slots); uav[k].user one of the users; the bases at least design.min_separation_m apart
// (the UAVs start there); and, unless fleet_of(scenario).single(), design.scaling "paper" and
// design.objective "weighted" (the fleet designs support only these). Unused single-UAV keys
// ([uav] with [[uav]] elements, scene.user with [[user]] ones, ...) are not checked.
void validate_scenario(const Scenario& scenario);

// The usual front door: defaults, then the file (if `path` is not empty), then the overrides
// in order, then validation. A fleet that is the single-UAV model (Fleet::single: one [[uav]]
// serving user 0, one fixed user, one target) is returned in the single-UAV keys, arrays empty,
// so that single-UAV code reading Scenario::uav and scene sees its UAV.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides);

// {"channel": {"alpha0_db": -50, ...}, "uav": {..., "power": {"p0": 80, ...}}, ...} with every
// key of the table in use; points are [x, y] arrays. An array with elements is a JSON array of
// objects under its name ("uav": [{"energy_j": 20000, "user": 0, "power": {...}}, ...],
// "user": [...], "target": [...]) in place of the keys it replaces. For result.json's
// "scenario" field. (The caller includes <nlohmann/json.hpp> to use the value.)
nlohmann::json scenario_to_json(const Scenario& scenario);

// A TOML file with every key in use, one commented line each, the arrays' [[uav]], [[user]]
// and [[target]] tables last; load_scenario_file reads it back to an identical Scenario
// (doubles are written with round-trip precision; the unused single-UAV keys keep their
// defaults).
std::string scenario_to_toml(const Scenario& scenario);

// Every key name outside the arrays, in table order ("channel.alpha0_db", ...).
std::vector<std::string> scenario_keys();

// Every key of the arrays' elements, K for the index: "uav[K].altitude_m", ..., "uav[K].user",
// "user[K].position", "user[K].velocity_mps", "target[K].position", "target[K].guess".
std::vector<std::string> scenario_element_keys();

// The value of one key as written in TOML ("30", "[100, 100]", "\"sca\""), or of one element's
// ("uav[1].energy_j"); throws ScenarioError for an unknown key, an element past the end, an
// unused single-UAV key, or a uav key whose [[uav]] elements differ.
std::string scenario_value(const Scenario& scenario, std::string_view key);

// A listing of every key with its kind, default value and description, one per line, for a
// `--help`-style listing: the section keys, then the element keys ("uav[K].energy_j"; default
// "required" for a key every element must give).
std::string scenario_key_help();

}  // namespace isac
