// The result file of MODEL.md ("result.json") and the trajectory CSV, as data.
//
// Units: m, J, bit/s, m^2, s. Infinite CRBs (singular geometry) are written as null with a
// warning in "warnings" (JSON has no infinity).
//
// schema_version (an integer, in every result.json since issue 10; a file without it is
// version 1): 2 added "uavs" (per UAV: waypoints, hover_indices, energy_j, user,
// rate_avg_bps, base, measurements per target), "targets" (per target: true, guess,
// estimate, grid_estimate, crb_m2, estimate_error_m, grid_estimate_error_m) and "users".
// One writer for every mission (a single UAV is the fleet of one): the fleet form always, and
// for one UAV and one target also MODEL.md's version-1 fields (waypoints, hover_indices,
// measurements, target_true, target_estimate, target_grid_estimate, the stages' scalar
// estimates and budget, metrics.crb_m2 / rate_avg_bps / estimate_error_m /
// grid_estimate_error_m), unchanged (docs/MULTI_UAV.md "Missions and fused estimation").
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "isac/estimation/mission.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

constexpr int kResultSchemaVersion = 2;

// schema_version, approach, eta, method, solver, seed, scenario, uavs, targets, users, stages
// (per-UAV and per-target arrays inside), metrics, solver_failure, infeasible_stages,
// clipped_stages, warnings; and the version-1 fields above for one UAV and one target.
nlohmann::json mission_to_json(const MissionResult& result, const Scenario& scenario);

// One row per UAV and waypoint, UAV by UAV: uav (0-based, as in scenario indices), index
// (1-based), x_m, y_m, stage (1-based), hover (0/1), then range_target<j>_m for every target j
// (0-based; empty when not a hovering point).
std::string trajectory_csv(const MissionResult& result);

// A number for JSON: null when not finite; and an array of them.
nlohmann::json finite_or_null(double v);
nlohmann::json numbers_or_null(const std::vector<double>& v);

}  // namespace isac
