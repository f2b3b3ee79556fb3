// Checks of a scenario's design keys that need a layer above the scenarios: design.solver
// against the solver catalog (solvers/solver_catalog.hpp). The scenario layer checks every
// key's form (validate_scenario); solvers/ knows nothing of scenarios, so the catalog is
// applied here, where both are known.
#pragma once

#include "isac/problems/scenario/scenario.hpp"

namespace isac {

// Throws ScenarioError naming design.solver, its value and the catalog's names when the
// scenario's solver is not in the catalog. Every front end that takes a scenario calls it after
// validate_scenario (check_mission does; the isac program does for every
// command).
void check_design_solver(const Scenario& scenario);

}  // namespace isac
