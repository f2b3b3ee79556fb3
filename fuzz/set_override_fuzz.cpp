// Fuzzes the `--set section.key=value` parser (apply_override, problems/scenario/scenario_io.hpp):
// each line of the input is one assignment, applied in order to the default scenario and to a fleet
// scenario (two [[uav]], two [[user]], one [[target]]: element names such as uav[1].energy_j
// reach real elements), each then validated. Bad input must throw ScenarioError; anything else
// is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "isac/problems/scenario/scenario_io.hpp"

namespace {

void apply_all(std::string_view text, isac::Scenario s) {
  try {
    while (!text.empty()) {
      const std::size_t end = text.find('\n');
      isac::apply_override(s, text.substr(0, end));
      text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    }
    isac::validate_scenario(s);
  } catch (const isac::ScenarioError&) {
  }
}

const isac::Scenario& fleet() {
  static const isac::Scenario s = isac::parse_scenario_toml(
      "[design]\nmin_separation_m = 50\n"
      "[[uav]]\nbase = [100, 100]\nenergy_j = 20000\nuser = 0\n"
      "[[uav]]\nbase = [1400, 100]\nenergy_j = 20000\nuser = 1\n"
      "[[user]]\nposition = [1300, 1200]\n[[user]]\nposition = [200, 1200]\n"
      "[[target]]\nposition = [750, 1300]\nguess = [700, 800]\n",
      "fleet.toml");
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  apply_all(text, isac::default_scenario());
  apply_all(text, fleet());
  return 0;
}
