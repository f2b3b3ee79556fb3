// The named enums (support/named_enum.hpp): every value of every enum walked through its name
// table (named, parsed back, printed the same by fmt and by streams), unknown names refused with
// the allowed ones, and the scenario keys and result files that hold them reading and writing
// exactly the names (so text becomes an enum at the edge, and only there).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "isac/estimation/approach.hpp"
#include "isac/problems/model/objective_names.hpp"
#include "isac/problems/scenario/scenario.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {

template <class E>
void expect_names_round_trip(const std::vector<std::string_view>& expected) {
  EXPECT_EQ(names_of<E>(), expected);
  const std::vector<E> values = values_of<E>();
  ASSERT_EQ(values.size(), expected.size());
  std::set<std::string_view> seen;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const E v = values[i];
    SCOPED_TRACE(expected[i]);
    EXPECT_EQ(name_of(v), expected[i]);
    EXPECT_TRUE(seen.insert(name_of(v)).second) << "a name twice";
    ASSERT_TRUE(enum_named<E>(name_of(v)).has_value());
    EXPECT_EQ(*enum_named<E>(name_of(v)), v);
    EXPECT_EQ(parse_enum<E>("field", name_of(v)), v);
    EXPECT_EQ(fmt::format("{}", v), expected[i]);
    std::ostringstream os;
    os << v;
    EXPECT_EQ(os.str(), expected[i]);
  }
  // Exact spelling: no case folding, no trimming.
  EXPECT_FALSE(enum_named<E>("").has_value());
  EXPECT_FALSE(enum_named<E>(fmt::format(" {}", expected[0])).has_value());
  try {
    parse_enum<E>("--flag", "no-such-name");
    FAIL() << "accepted no-such-name";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--flag = 'no-such-name' is not allowed; use one of "), std::string::npos)
        << what;
    for (std::string_view name : expected)
      EXPECT_NE(what.find(std::string(name)), std::string::npos) << what;
  }
}

TEST(NamedEnum, EveryValueHasOneNameThatParsesBack) {
  expect_names_round_trip<DesignObjective>({"weighted", "rate-floor", "crb-cap"});
  expect_names_round_trip<ObjectiveScaling>({"paper", "reference", "log"});
  expect_names_round_trip<TargetObjective>({"sum", "worst"});
  expect_names_round_trip<Approach>(
      {"tradeoff", "comm-only", "sensing-only", "straight", "one-stage"});
}

TEST(NamedEnum, AnUnknownNameIsShownEscaped) {
  try {
    parse_enum<Approach>("--approach", "a\nb");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

// The scenario keys hold the enums: every name is read into its value and written back as the
// name (a dump); an unknown name is refused when it is read, with the allowed names.
TEST(NamedEnum, ScenarioKeysReadAndWriteTheNames) {
  for (const DesignObjective v : values_of<DesignObjective>()) {
    Scenario s = default_scenario();
    apply_override(s, fmt::format("design.objective={}", v));
    EXPECT_EQ(s.design.objective, v);
    EXPECT_NE(scenario_to_toml(s).find(fmt::format("objective = \"{}\"", v)), std::string::npos);
  }
  for (const ObjectiveScaling v : values_of<ObjectiveScaling>()) {
    Scenario s = default_scenario();
    apply_override(s, fmt::format("design.scaling=\"{}\"", v));  // quoted as TOML, too
    EXPECT_EQ(s.design.scaling, v);
    EXPECT_EQ(scenario_to_json(s).at("design").at("scaling"), std::string(name_of(v)));
  }
  for (const TargetObjective v : values_of<TargetObjective>()) {
    Scenario s = default_scenario();
    apply_override(s, fmt::format("design.target_objective={}", v));
    EXPECT_EQ(s.design.target_objective, v);
  }
  Scenario s = default_scenario();
  try {
    apply_override(s, "design.target_objective=mean");
    FAIL() << "accepted design.target_objective = mean";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              "design.target_objective = \"mean\" is not allowed; use one of \"sum\", \"worst\"");
  }
  // A TOML value of another kind is named by what the key expects.
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / fmt::format("named_enum_test_{}.toml", ::getpid());
  std::ofstream(file) << "[design]\nscaling = 7\n";
  try {
    load_scenario(file.string(), {});
    FAIL() << "accepted design.scaling = 7";
  } catch (const ScenarioError& e) {
    EXPECT_NE(
        std::string(e.what()).find(
            "design.scaling = 7: expected a string, one of \"paper\", \"reference\", \"log\""),
        std::string::npos)
        << e.what();
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace isac
