#include "budget.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "flag_values.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac::app {

const std::vector<WorkBudget>& work_budgets() {
  // The limits: a mission of the default scenario takes about 1 s here, a stage design
  // 0.1 to 1 s, so 1e6 mission runs are days on a cluster and 1e5 points of pareto the same
  // order; compare bounds its worst case in time, since its solves differ by orders.
  static const std::vector<WorkBudget> budgets{
      // solve and mission: the design and mission budgets of the scenario, checked by
      // validate_scenario and check_mission (problems/scenario/scenario_io.hpp).
      {"solve", "waypoints of the one stage design (design.n_stage, --n)", "waypoints",
       kMaxDesignWaypoints},
      {"mission", "waypoints of the mission (what uav.energy_j buys, or --n-total)", "waypoints",
       kMaxMissionWaypoints},
      {"montecarlo", "runs", "mission runs", 1e5},
      {"sweep", "values x approaches x runs", "mission runs", 1e6},
      {"pareto", "(2 + fronts x (points - 2) + etas x 3 scalings) x runs",
       "stage designs or missions", 1e5},
      {"compare", "problems x solvers x starts x time-limit", "s of solving at worst", 86400},
      {"check", "--points (each checks every derivative of both problems)", "points", 100},
  };
  return budgets;
}

const WorkBudget& work_budget(std::string_view command) {
  for (const WorkBudget& b : work_budgets()) {
    if (b.command == command) return b;
  }
  throw std::logic_error(fmt::format("no work budget for the command '{}'", command));
}

std::string budget_line(std::string_view command) {
  const WorkBudget& b = work_budget(command);
  return fmt::format("Work budget: {} <= {:g} {}", b.rule, b.limit, b.unit);
}

void check_budget(std::string_view command, const std::string& factors, double count,
                  std::string_view advice) {
  const WorkBudget& b = work_budget(command);
  if (count <= b.limit) return;
  throw UsageError(
      fmt::format("{}: {} = {:.6g} {}, more than the work budget of {:g} (docs/CLI.md \"Ranges and "
                  "budgets\"); {}",
                  command, factors, count, b.unit, b.limit, advice));
}

}  // namespace isac::app
