// Fuzzes the `--set section.key=value` parser (apply_override, problems/scenario_io.hpp): each
// line of the input is one assignment, applied in order to the default scenario, which is then
// validated. Bad input must throw ScenarioError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "isac/problems/scenario_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  isac::Scenario s = isac::default_scenario();
  try {
    while (!text.empty()) {
      const std::size_t end = text.find('\n');
      isac::apply_override(s, text.substr(0, end));
      text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    }
    isac::validate_scenario(s);
  } catch (const isac::ScenarioError&) {
  }
  return 0;
}
