// Designing one stage of several UAVs (issue 10): the multi-UAV P2 of
// problems/multi_uav_stage_nlp.hpp, solved directly or by SCA.
//
// Contract (the single-UAV StageDesigner's, per UAV)
//  - The waypoints returned are feasible under the exact model for every UAV (speed, box,
//    energy with the exact P(V), within kFeasibilityTolerance relative) and keep every pair of
//    UAVs at least min_separation_m apart at every slot (same tolerance); when a solver ends
//    on a point that is not, the best feasible point met is returned and `fell_back` is set.
//  - A solver failure is never hidden: `status` carries the solver's status, `success` false.
//  - Throws std::invalid_argument only for invalid input (the stage's sizes, an unknown method).
#pragma once

#include <string>
#include <vector>

#include "isac/problems/multi_uav_stage_nlp.hpp"
#include "isac/solvers/stage_design.hpp"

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
};

struct FleetDesignOptions {
  std::string method = "direct";  // "direct" | "sca"
  DesignOptions design;           // solver, its options, SCA options, starts
};

FleetStageDesign design_fleet_stage(const MultiUavStage& stage, const FleetDesignOptions& options);

}  // namespace isac
