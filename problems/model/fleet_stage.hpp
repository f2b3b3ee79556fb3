// The first stage of a fleet scenario as a MultiUavStage (problems/model/multi_uav_stage_nlp.hpp):
// the one place that reads a Scenario's fleet into the stage a fleet design starts from.
//
// Contract
//  - `scenario` is valid (validate_scenario). Every UAV starts at its base with all its energy
//    (uav[k].energy_j) as the stage's budget and its vstr_mps as the straight start's speed;
//    the targets' estimates are their guesses; n_waypoints = design.n_stage, eta, separation,
//    target objective, objective, scaling, floor and cap from the design keys.
//  - Moving users (a velocity != 0): user_tracks holds every UAV's user at each slot n = 1..N,
//    user_position_at(user, scene, waypoint_time_s(scene, n)); with fixed users it is empty.
//  - A single-UAV scenario gives U = T = 1 with UavConstants::from's numbers (fleet_of).
//  - Moving targets, priors and design.robust (issue 22): target_tracks and target_states as
//    problems/model/target_design.hpp sets them at the priors' means; each estimate is the guess
//    moved by its guess velocity to the middle of the stage (plain targets: the guess).
#pragma once

#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

MultiUavStage first_fleet_stage(const Scenario& scenario);

}  // namespace isac
