#include "isac/design/design_keys.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/solvers/solver_catalog.hpp"
#include "isac/support/printable.hpp"

namespace isac {

void check_design_solver(const Scenario& scenario) {
  const std::string& name = scenario.design.solver;
  const auto& c = solver_catalog();
  if (std::any_of(c.begin(), c.end(), [&](const SolverEntry& e) { return e.name == name; })) return;
  std::string names;
  for (const SolverEntry& e : c)
    names += (names.empty() ? "\"" : ", \"") + std::string(e.name) + "\"";
  throw ScenarioError(
      fmt::format("design.solver = \"{}\" is not allowed; use one of {}", printable(name), names));
}

}  // namespace isac
