// `isac keys --json` (app/keys_command.cpp) against `isac keys` and the public key API of
// problems/scenario/scenario_io.hpp: the JSON parses, lists the same keys in the same order as the
// text listing, each key's row rebuilt from its JSON fields is the text row, the defaults are
// scenario_value's, and "values" is the scenario the --scenario and --set flags give, refused
// as by every command when a key or value is bad.
//
// The binary is ISAC_BINARY (tests/CMakeLists.txt).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "isac/problems/scenario/scenario.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/subprocess.hpp"

#ifndef ISAC_BINARY
#error "ISAC_BINARY (the path of the isac program) must be defined by the build"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct RunResult {
  int rc = -1;
  std::string out;  // stdout
  std::string all;  // stdout and stderr
};

// `isac <args>` with an argument vector (support/subprocess.hpp: no shell); stdout apart, for
// the JSON.
RunResult isac(std::vector<std::string> args) {
  args.insert(args.begin(), ISAC_BINARY);
  const isac::ProgramResult p = isac::run_program(args);
  RunResult r;
  r.rc = p.started && p.signal == 0 && !p.timed_out ? p.exit_code : -1;
  r.out = p.stdout_text;
  r.all = p.stdout_text + p.stderr_text;
  return r;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) lines.push_back(l);
  return lines;
}

json keys_json(std::vector<std::string> flags = {}) {
  flags.insert(flags.begin(), {"keys", "--json"});
  const RunResult r = isac(flags);
  EXPECT_EQ(r.rc, 0) << r.all;
  return json::parse(r.out);  // throws (fails the test) unless it is JSON
}

// The listing's kind column for a JSON kind.
std::string listing_kind(const std::string& kind) { return kind == "point" ? "[x, y]" : kind; }

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// A key's text row as `isac keys` prints it, from its JSON entry and the listing's columns.
std::string row_of(const json& k, std::size_t kind_at, std::size_t default_at,
                   std::size_t meaning_at) {
  const std::string def =
      k.at("required").get<bool>() ? "required" : k.at("default_text").get<std::string>();
  std::string row =
      fmt::format("{:<{}}{:<{}}{:<{}}", k.at("name").get<std::string>(), kind_at,
                  listing_kind(k.at("kind")), default_at - kind_at, def, meaning_at - default_at) +
      k.at("meaning").get<std::string>();
  if (!k.at("range").is_null()) row += ", range " + k.at("range").at("text").get<std::string>();
  if (!k.at("choices").is_null()) {
    std::string list;
    for (const json& c : k.at("choices")) list += (list.empty() ? "" : ", ") + quoted(c);
    row += (k.at("choice_list").get<bool>() ? " (comma-separated: " : " (") + list + ")";
  }
  return row;
}

TEST(KeysJson, HelpNamesTheFlags) {
  const RunResult r = isac({"keys", "--help"});
  EXPECT_EQ(r.rc, 0) << r.all;
  for (const char* flag : {"--json", "--scenario", "--set"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag << " missing from:\n" << r.out;
}

TEST(KeysJson, AgreesWithTheTextListingKeyByKey) {
  const RunResult text = isac({"keys"});
  ASSERT_EQ(text.rc, 0) << text.all;
  const std::vector<std::string> rows = lines_of(text.out);
  ASSERT_GE(rows.size(), 2u);
  const std::string& header = rows.front();
  const std::size_t kind_at = header.find("kind"), default_at = header.find("default"),
                    meaning_at = header.find("meaning");
  ASSERT_NE(meaning_at, std::string::npos) << header;

  const json j = keys_json();
  const json& keys = j.at("keys");
  ASSERT_TRUE(keys.is_array());
  ASSERT_EQ(keys.size(), rows.size() - 1) << "one JSON entry per listed key";
  for (std::size_t i = 0; i < keys.size(); ++i) {
    SCOPED_TRACE(rows[i + 1]);
    EXPECT_EQ(row_of(keys[i], kind_at, default_at, meaning_at), rows[i + 1]);
  }
}

TEST(KeysJson, ListsTheKeysOfThePublicApiWithTheirDefaults) {
  const json keys = keys_json().at("keys");
  std::vector<std::string> names;
  for (const json& k : keys) names.push_back(k.at("name"));
  std::vector<std::string> expected = isac::scenario_keys();
  const std::vector<std::string> elements = isac::scenario_element_keys();
  expected.insert(expected.end(), elements.begin(), elements.end());
  EXPECT_EQ(names, expected);

  const isac::Scenario defaults = isac::default_scenario();
  const json scenario = isac::scenario_to_json(defaults);
  const std::set<std::string> kinds{"number", "integer", "point", "string"};
  for (const json& k : keys) {
    const std::string name = k.at("name");
    SCOPED_TRACE(name);
    EXPECT_TRUE(kinds.contains(k.at("kind").get<std::string>()));
    EXPECT_FALSE(k.at("meaning").get<std::string>().empty());
    if (k.at("array").is_null()) {
      EXPECT_FALSE(k.at("required").get<bool>());
      EXPECT_EQ(k.at("default_text"), isac::scenario_value(defaults, name));
      std::string pointer = "/" + name;
      std::replace(pointer.begin(), pointer.end(), '.', '/');
      EXPECT_EQ(k.at("default"), scenario.at(json::json_pointer(pointer)));
      // --set takes the default text back unchanged.
      isac::Scenario s = defaults;
      isac::apply_override(s, name + "=" + k.at("default_text").get<std::string>());
      EXPECT_EQ(isac::scenario_value(s, name), k.at("default_text"));
    } else {
      EXPECT_EQ(name.rfind(k.at("array").get<std::string>() + "[K].", 0), 0u);
    }
    const json& d = k.at("default");
    if (k.at("required").get<bool>()) {
      EXPECT_TRUE(d.is_null());
      EXPECT_TRUE(k.at("default_text").is_null());
    } else if (k.at("kind") == "number") {
      EXPECT_TRUE(d.is_number_float());
    } else if (k.at("kind") == "integer") {
      EXPECT_TRUE(d.is_number_integer());
    } else if (k.at("kind") == "point") {
      EXPECT_TRUE(d.is_array() && d.size() == 2u);
    } else {
      EXPECT_TRUE(d.is_string());
    }
    // Ranges for numbers only; choices for strings only.
    if (!k.at("range").is_null()) {
      EXPECT_TRUE(k.at("kind") == "number" || k.at("kind") == "integer");
      const json& r = k.at("range");
      if (!r.at("min").is_null() && !r.at("max").is_null()) {
        EXPECT_LE(r.at("min"), r.at("max"));
      }
    }
    if (!k.at("choices").is_null()) {
      EXPECT_EQ(k.at("kind"), "string");
      EXPECT_FALSE(k.at("choices").empty());
    }
  }
}

const json& entry(const json& keys, const std::string& name) {
  for (const json& k : keys)
    if (k.at("name") == name) return k;
  throw std::runtime_error("no key " + name);
}

TEST(KeysJson, RangesAndChoicesAreStructured) {
  const json keys = keys_json().at("keys");
  const json& e = entry(keys, "uav.energy_j").at("range");
  EXPECT_EQ(e.at("text"), "(0, 1e+09]");
  EXPECT_EQ(e.at("min"), 0.0);
  EXPECT_FALSE(e.at("min_inclusive").get<bool>());
  EXPECT_EQ(e.at("max"), 1e9);
  EXPECT_TRUE(e.at("max_inclusive").get<bool>());
  const json& seed = entry(keys, "estimation.seed").at("range");
  EXPECT_EQ(seed.at("text"), "[0, inf)");
  EXPECT_TRUE(seed.at("max").is_null());
  EXPECT_TRUE(entry(keys, "channel.alpha0_db").at("range").at("min").is_null());
  EXPECT_TRUE(entry(keys, "uav.base").at("range").is_null());
  const json& method = entry(keys, "design.method");
  EXPECT_EQ(method.at("choices"), json({"sca", "direct", "sca+direct"}));
  EXPECT_FALSE(method.at("choice_list").get<bool>());
  EXPECT_EQ(method.at("default"), "sca");
  EXPECT_EQ(method.at("default_text"), "\"sca\"");
  EXPECT_TRUE(entry(keys, "design.starts").at("choice_list").get<bool>());
  const json& user = entry(keys, "user[K].position");
  EXPECT_TRUE(user.at("required").get<bool>());
  EXPECT_EQ(user.at("array"), "user");
  EXPECT_EQ(user.at("kind"), "point");
}

TEST(KeysJson, ValuesAreTheScenarioOfTheFlagsAsIsacReadsIt) {
  const json plain = keys_json().at("values");
  EXPECT_EQ(plain.size(), isac::scenario_keys().size()) << "every key in the default scenario";
  EXPECT_EQ(plain.at("uav.energy_j"), json({{"text", "35000"}, {"value", 35000.0}}));

  const json v = keys_json({"--set", "uav.energy_j=2e4", "--set", "design.scaling=reference",
                            "--set", "uav.base=[50,60]"})
                     .at("values");
  EXPECT_EQ(v.at("uav.energy_j"), json({{"text", "20000"}, {"value", 20000.0}}));
  EXPECT_EQ(v.at("design.scaling"), json({{"text", "\"reference\""}, {"value", "reference"}}));
  EXPECT_EQ(v.at("uav.base"), json({{"text", "[50, 60]"}, {"value", {50.0, 60.0}}}));
  EXPECT_EQ(v.at("design.n_stage"), json({{"text", "25"}, {"value", 25}}));
}

TEST(KeysJson, ValuesOfAFleetNameItsElements) {
  const fs::path file = fs::temp_directory_path() / fmt::format("keys_json_{}.toml", ::getpid());
  std::ofstream(file) << "[[uav]]\nbase = [100, 100]\n[[uav]]\nbase = [100, 400]\n"
                         "energy_j = 20000\n[[user]]\nposition = [1300, 1200]\n"
                         "[[target]]\nposition = [200, 1300]\nguess = [1200, 700]\n";
  const json v = keys_json({"--scenario", file.string()}).at("values");
  fs::remove(file);
  EXPECT_EQ(v.at("uav[1].energy_j").at("value"), 20000.0);
  EXPECT_EQ(v.at("uav[0].energy_j").at("value"), 35000.0);
  EXPECT_EQ(v.at("uav[1].base").at("text"), "[100, 400]");
  EXPECT_EQ(v.at("user[0].position").at("text"), "[1300, 1200]");
  EXPECT_EQ(v.at("target[0].guess").at("value"), json({1200.0, 700.0}));
  EXPECT_FALSE(v.contains("uav[2].energy_j"));
  EXPECT_FALSE(v.contains("scene.user")) << "replaced by [[user]]";
  EXPECT_FALSE(v.contains("uav.energy_j")) << "the elements differ";
  EXPECT_EQ(v.at("uav.altitude_m").at("text"), "200") << "the elements agree";
}

TEST(KeysJson, BadKeysAndValuesAreRefusedAsByEveryCommand) {
  const RunResult unknown = isac({"keys", "--json", "--set", "energy_j=1"});
  EXPECT_EQ(unknown.rc, 2);
  EXPECT_NE(unknown.all.find("did you mean 'uav.energy_j'"), std::string::npos) << unknown.all;
  EXPECT_TRUE(unknown.out.empty()) << "no partial JSON";
  const RunResult bad = isac({"keys", "--json", "--set", "uav.energy_j=-1"});
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.all.find("uav.energy_j = -1 must be > 0"), std::string::npos) << bad.all;
  const RunResult text = isac({"keys", "--set", "uav.energy_j=1"});
  EXPECT_EQ(text.rc, 2) << "the text listing takes no scenario";
  EXPECT_NE(text.all.find("need --json"), std::string::npos) << text.all;
}

}  // namespace
