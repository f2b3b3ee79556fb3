// The result file of MODEL.md ("result.json") and the trajectory CSV, as data.
//
// Units: m, J, bit/s, m^2, s. Infinite CRBs (singular geometry) are written as null with a
// warning in "warnings" (JSON has no infinity).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "isac/estimation/mission.hpp"
#include "isac/problems/scenario.hpp"

namespace isac {

nlohmann::json mission_to_json(const MissionResult& result, const Scenario& scenario);

// One row per waypoint: index (1-based), x_m, y_m, stage (1-based), hover (0/1),
// measured range (m, empty when not a hovering point).
std::string trajectory_csv(const MissionResult& result);

// A number for JSON: null when not finite.
nlohmann::json finite_or_null(double v);

}  // namespace isac
