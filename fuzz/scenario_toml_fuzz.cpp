// Fuzzes the scenario TOML loader (problems/scenario/scenario_io.hpp): any bytes either load (and
// then validate or not) or throw ScenarioError; any other exception, a crash, a hang or a leak is a
// finding.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "isac/problems/scenario/scenario_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const isac::Scenario s = isac::parse_scenario_toml(text, "fuzz.toml");
    isac::validate_scenario(s);
    (void)isac::scenario_to_toml(s);  // the writers take whatever the reader accepted
    (void)isac::scenario_to_json(s).dump();
  } catch (const isac::ScenarioError&) {
  }
  return 0;
}
