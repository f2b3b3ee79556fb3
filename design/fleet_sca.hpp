// SCA for one stage of several UAVs (issue 10): the paper's Section IV loop (ScaSolver, generic
// over ScaProblem) on the multi-UAV subproblem of problems/model/multi_uav_sca_problem.hpp.
//
// Contract (design/fleet_stage_design.hpp's, for method "sca")
//  - From start paths that are feasible under the exact model (speed, box, energy of every
//    UAV, and the separation at every slot), every iterate is feasible and the true objective
//    J never increases (the subproblem's feasible set lies inside the exact one; omega = 0 is
//    a candidate of the line search). The loop stops when |J(l) - J(l-1)| <=
//    options.sca.relative_tolerance |J(l-1)| ("Converged") or after options.sca.max_iterations
//    ("Iteration_Limit", still a success: the last iterate is feasible and no worse).
//  - From start paths that are not feasible, the iterates reduce the violation first
//    (ScaSolver); a design that ends infeasible is returned as such: success false, a status
//    "Infeasible: ...". No feasible point was met then, so there is nothing to fall back to
//    (fell_back stays false: SCA never leaves a feasible iterate).
//  - An inner solver failure is never hidden: the status carries it, success false.
//  - With a solver that has no first-order test of its own (NlpSolver::tests_first_order), the
//    final point is certified as a KKT point of the subproblem linearised at it (the same
//    first-order conditions as the exact stage's, lifted); a point that is not is a failure.
//  - `options`: solver, solver_options, sca (tolerance, iteration cap, line search),
//    sca_proximal and sca_crb_curvature are used; the start families are the caller's (the
//    start paths). Throws std::invalid_argument for a stage whose sizes do not agree.
#pragma once

#include <vector>

#include "isac/design/fleet_stage_design.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/solvers/sca_solver.hpp"

namespace isac {

// SCA from the given start paths. `trace`, when given, receives the SCA run (every iterate's
// J, step and metrics: see MultiUavScaProblem::metrics). The design's `start` is "given".
FleetStageDesign design_fleet_stage_sca(const MultiUavStage& stage,
                                        const std::vector<std::vector<Vec2>>& start_paths,
                                        const DesignOptions& options, ScaResult* trace = nullptr);

// Method "sca" of design_fleet_stage: SCA from the start paths of every family of
// options.starts (problems/model/fleet_paths.hpp; empty: {"straight"}, ScaDesigner's default), the
// best kept as design_fleet_stage's direct method keeps it (feasible successes first, then
// feasible points by J, then the least violation; ties: the earlier family). Iterations and
// times are the sums; the status names every family's outcome. Throws std::invalid_argument
// for an unknown family or a stage that check_multi_uav_stage refuses.
FleetStageDesign design_fleet_stage_sca(const MultiUavStage& stage, const DesignOptions& options);

}  // namespace isac
