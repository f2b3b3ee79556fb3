// Start paths of a multi-UAV stage (problems/model/multi_uav_stage_nlp.hpp), one family at a time:
// every UAV gets its start path of the family (problems/model/start_paths.hpp start_path),
// then the paths are pushed apart where two UAVs come closer than min_separation_m.
//
// Families (fleet_start_families(), start_families() of start_paths.hpp), per UAV
// with the target estimate nearest its start:
//   "straight"  eq. (60) per UAV: from its start towards the midpoint of its user and the
//               target estimate, at its Vstr (MultiUavStage::vstr_mps)
//   "user"      towards its user, then back and forth near it
//   "estimate"  towards the target estimate, then back and forth near it
//   "loop"      towards the estimate, then round a circle of radius H about it
// A moving user (user_tracks) is aimed at where it is at the middle slot of the stage.
//
// Separation (min_separation_m > 0, U > 1): slot by slot, a pair closer than d_min (1 + 1e-3)
// is pushed apart along the line joining them (along x when they coincide), each UAV by half
// the deficit, and the offset is carried to that UAV's later waypoints (so only the step into
// that slot gets longer; the rest of its path keeps its shape); points are clamped into the
// area; a few sweeps settle pairs that a push made too close. The pushed paths are kept only
// when every UAV still keeps its speed limit and energy budget under the exact model; when a
// UAV's pushed path does not (its steps were at Vmax, or its budget was tight), its own
// family path is kept and `separated` is false: the solver then starts from a point that
// violates the separation (Ipopt accepts infeasible starts) and the designer's fall-back has
// no feasible start to fall back to (design/stage_design.hpp).
#pragma once

#include <string>
#include <vector>

#include "isac/problems/model/multi_uav_stage_nlp.hpp"

namespace isac {

const std::vector<std::string>& fleet_start_families();

struct FleetStartPaths {
  std::vector<std::vector<Vec2>> paths;  // per UAV, n_waypoints, m
  // Every pair at least min_separation_m apart at every slot (true without a separation).
  bool separated = true;
  bool pushed = false;          // the separation pushes changed the family's paths
  double min_distance_m = 0.0;  // least distance of two UAVs over the slots (inf: U = 1)
  std::string note;             // what the separation step did, for statuses ("" : nothing)
};

// Throws std::invalid_argument naming the valid families for an unknown one, and for a stage
// that does not pass check_multi_uav_stage.
FleetStartPaths fleet_start_paths(const MultiUavStage& stage, const std::string& family);

}  // namespace isac
