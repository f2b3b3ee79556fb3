// Designing one stage of several UAVs (issue 10): the multi-UAV P2 of
// problems/model/multi_uav_stage_nlp.hpp, solved directly or by SCA.
//
// Contract (the single-UAV StageDesigner's, per UAV)
//  - The waypoints returned are feasible under the exact model for every UAV (speed, box,
//    energy with the exact P(V), within kFeasibilityTolerance relative) and keep every pair of
//    UAVs at least min_separation_m apart at every slot (same tolerance); when a solver ends
//    on a point that is not, the best feasible point met is returned and `fell_back` is set.
//    The points met are the start paths (problems/model/fleet_paths.hpp) and every solver end
//    point; the solver's inner iterates are not seen. Only when none of them is feasible (a
//    separation the start paths could not keep and no solve reached) is an infeasible point
//    returned: the one of least violation, with `feasible` false and `success` false.
//  - A solver failure is never hidden: `status` carries the solver's status, `success` false.
//  - Throws std::invalid_argument only for invalid input (the stage's sizes, an unknown method
//    or start family).
//
// Method "direct": the exact NLP by the solver of options.design.solver (the registry of
// solvers/solver_registry.hpp; its options by the registry's names) from every start family
// of options.design.starts (empty: {"straight", "user"}, DirectDesigner's default), each with
// the objective scale hint of the single-UAV direct designer and, when the solver fails and has
// one, its robust strategy; the best feasible design that reports success is kept (ties: the
// earlier family), else the best feasible one. One compiled NLP per stage shape and thread is
// reused (options.design.reuse_compiled_nlp). With U = 1, T = 1, a fixed user and "sum" it is
// the single-UAV direct designer without its last rung (the SCA rescue).
// Method "sca": the fleet SCA (design/fleet_sca.hpp, design_fleet_stage_sca) from each start
// family of options.design.starts ("straight" by default), the best kept by the same rule.
#pragma once

#include <string>
#include <vector>

#include "isac/design/stage_design.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"

namespace isac {

struct FleetStageDesign {
  std::string method;                        // "direct" | "sca"
  std::vector<std::vector<Vec2>> waypoints;  // per UAV, s_u(1..N), m
  double objective = 0.0;                    // J of the stage NLP at the design
  std::vector<double> crb_m2;                // per target: CRB~ with earlier stages and prior, m^2
  std::vector<double> rate_avg_bps;          // per UAV: running Rbar of its user, bit/s
  std::vector<double> energy_j;              // per UAV: exact energy of the stage, J
  double min_distance_m = 0.0;  // least distance between two UAVs over the slots (inf: U = 1)
  int iterations = 0;           // solver (direct) or SCA iterations
  int inner_iterations = 0;     // NLP solver iterations in total
  std::string status;
  std::string start;  // the start family of the design kept
  bool success = false;
  bool fell_back = false;
  double solve_s = 0.0;
  // The exact-model check of the design kept (evaluate_multi_uav_stage): false only in the
  // case the contract names (no feasible point met).
  bool feasible = false;
  double max_relative_violation = 0.0;
};

struct FleetDesignOptions {
  std::string method = "direct";  // "direct" | "sca"
  DesignOptions design;           // solver, its options, SCA options, starts
};

// The fleet's design methods, "direct" first.
std::vector<std::string> fleet_design_methods();

FleetStageDesign design_fleet_stage(const MultiUavStage& stage, const FleetDesignOptions& options);

}  // namespace isac
