// Fuzzes the list-valued flags (app/list_flags.hpp): the input's first byte picks the reader,
// the rest is the flag's value: sweep --values (then check_numeric), pareto --etas, compare
// --problems/--solvers names (split at commas as CLI11 does). Bad values must throw UsageError
// (exit 2); what is accepted must hold its promises (values within the limit and each once,
// etas in [0, 1] and each once); a crash, a hang or any other exception is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "../app/flag_values.hpp"
#include "../app/list_flags.hpp"

namespace {

void fuzz_values(const std::string& text) {
  const std::vector<std::string> values = isac::app::parse_values(text);
  if (values.empty() || values.size() > static_cast<std::size_t>(isac::app::kMaxSweepValues))
    std::abort();
  isac::app::check_numeric("uav.energy_j", values);
}

void fuzz_etas(const std::string& text) {
  const std::vector<double> etas = isac::app::parse_etas(text);
  for (std::size_t i = 0; i < etas.size(); ++i) {
    if (!(etas[i] >= 0.0 && etas[i] <= 1.0)) std::abort();
    if (std::count(etas.begin(), etas.end(), etas[i]) != 1) std::abort();
  }
}

void fuzz_names(const std::string& text) {
  std::vector<std::string> given;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) given.push_back(item);
  isac::app::check_names("--problems", given, {"hs071", "rosenbrock", "stage-n10"});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0:
        fuzz_values(text);
        break;
      case 1:
        fuzz_etas(text);
        break;
      default:
        fuzz_names(text);
        break;
    }
  } catch (const isac::app::UsageError&) {
  }
  return 0;
}
