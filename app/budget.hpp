// The work budget of every command (docs/CLI.md "Ranges and budgets"): one rule per command
// counts, from its flags and scenario alone, the missions, stage designs or solves it will
// start, and one limit bounds that count. The check runs before anything is designed or
// written, and its error gives the product and each factor, so the user sees which to lower.
//
// Each solve has a time limit besides (--time-limit, default kDefaultSolveTimeLimitS of
// solvers/solver_registry.hpp), so a budget of counts is a budget of time.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace isac::app {

struct WorkBudget {
  std::string_view command;  // "sweep"
  std::string_view rule;     // "values x approaches x runs"
  std::string_view unit;     // "mission runs"
  double limit = 0.0;
};

// Every command that designs or solves, in the order of docs/CLI.md.
const std::vector<WorkBudget>& work_budgets();
// std::logic_error for a command without a budget.
const WorkBudget& work_budget(std::string_view command);

// "Work budget: values x approaches x runs <= 1e+06 mission runs", for the command's --help
// and docs/CLI.md (tests/cli_test.cpp keeps them equal).
std::string budget_line(std::string_view command);

// Throws UsageError when count > the command's limit:
// "sweep: 301 values x 4 approaches x 1000 runs = 1.204e+06 mission runs, more than the work
// budget of 1e+06 (docs/CLI.md \"Ranges and budgets\"); <advice>". `factors` is the rule with
// the numbers ("301 values x 4 approaches x 1000 runs").
void check_budget(std::string_view command, const std::string& factors, double count,
                  std::string_view advice);

}  // namespace isac::app
