// The problem set of solver comparisons (`isac compare`, docs/SOLVERS.md): the Hock-Schittkowski
// problems with published optima (problems/testset/hock_schittkowski.hpp) and the project's own
// stage problem P2(1) (problems/model/multi_uav_stage_nlp.hpp, one UAV) at several sizes and
// weights, and two fleet stages.
//
// Contract
//  - One list, problem_set(), drives the `--problems` choices of `isac compare`, its listing
//    (`isac compare --list`) and the problem table of docs/SOLVERS.md (a test checks the
//    table names every entry). Names are unique, lower case, without commas.
//  - Every entry builds a fresh Nlp at its standard start. f_star is the published optimum
//    (NaN for the stage problems: none is known); x_star the published minimiser (may be
//    empty).
//  - Stage entries ("stage-n25-eta0.8") are the first stage of the default scenario with
//    design.n_stage = N and design.eta = eta. The stage energy is the scenario's E_tot = 35 kJ,
//    raised to 1.25 E_min(N) where that is more (N = 400 needs E_min = 89 kJ:
//    least_stage_energy_j).
//  - Fleet entries ("fleet-u2-n25", family "fleet", issue 10) are multi-UAV first stages on the
//    default scenario's constants.
//  - Both start from the straight start paths the designers start from
//    (problems/model/fleet_paths.hpp); their Nlp carries the entry's name. `stage` holds the
//    stage problem, so that a method (the SCA designer) runs on the same problem; HS entries
//    have none.
//  - objective_scale: the factor that brings the objective to order one at the start (1 for
//    the HS problems, 1 / objective_magnitude at the start paths for the stage problems):
//    certificates of results are computed at that scale, so that their tolerances mean the same
//    on every problem.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

struct ProblemEntry {
  std::string name;         // "hs071", "stage-n80-eta0.5"
  std::string family;       // "hock-schittkowski", "stage" or "fleet"
  std::string description;  // one line: sizes, constraint kinds, the source
  std::function<Nlp()> build;
  double f_star = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> x_star;
  double objective_scale = 1.0;
  std::shared_ptr<const MultiUavStage> stage;  // stage and fleet problems only
};

const std::vector<ProblemEntry>& problem_set();
std::vector<std::string> problem_set_names();
// The entry of that name; throws std::invalid_argument naming the valid ones.
const ProblemEntry& problem_set_entry(const std::string& name);

// The stage sizes and weights of the set (the list above is built from them).
const std::vector<int>& problem_set_stage_sizes();
const std::vector<double>& problem_set_stage_etas();

}  // namespace isac
