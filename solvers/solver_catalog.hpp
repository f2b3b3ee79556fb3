// The names and one-line descriptions of the NLP solvers the project can run, in the order
// `isac solvers` lists them.
//
// Contract
//  - One list, with the solvers: the scenario key design.solver takes its choices from it
//    (design/design_keys.hpp check_design_solver; the scenario layer below checks only the
//    name's form), and
//    solvers/solver_registry.hpp builds a solver for every name in it
//    (tests/solver_registry_test.cpp checks both ways). A name stays valid in
//    every build, so scenario files are portable; a build without the solver's library refuses
//    it when the solver is made (solver_available says which).
#pragma once

#include <string_view>
#include <vector>

namespace isac {

struct SolverEntry {
  std::string_view name;
  std::string_view description;
};

const std::vector<SolverEntry>& solver_catalog();

}  // namespace isac
