// The fleet of a scenario resolved: every UAV, user and target as one list per kind, whether
// the scenario was written with the single-UAV keys ([uav], scene.user, scene.target) or with
// the arrays [[uav]], [[user]], [[target]] (scenario.hpp FleetParams).
//
// Contract
//  - fleet_of never returns an empty list: an array the scenario leaves empty is the one
//    element of the single-UAV keys (scenario.hpp). A valid scenario (validate_scenario) has
//    every uavs[u].user inside users, and the time slots (flight_s, hover_s, mu) of every UAV
//    equal: the UAVs fly in step, waypoint n of each at the same time.
//  - A scenario without arrays gives U = T = 1 with exactly the numbers of UavConstants::from
//    and SceneConstants::from, so single-UAV code and fleet code agree on it.
//  - Time: waypoint n (1-based, counted over the whole mission) is reached at
//    t_n = n Tf + floor((n - 1) / mu) Th (a hover at every mu-th waypoint, after arriving).
//    A moving user is at position + velocity t, held inside the area.
#pragma once

#include <string>
#include <vector>

#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

struct Fleet {
  std::vector<FleetUavParams> uavs;                         // U >= 1
  std::vector<UserParams> users;                            // >= 1
  std::vector<TargetParams> targets;                        // T >= 1
  double min_separation_m = 0.0;                            // design.min_separation_m
  TargetObjective target_objective = TargetObjective::sum;  // design.target_objective

  int n_uavs() const { return static_cast<int>(uavs.size()); }
  int n_targets() const { return static_cast<int>(targets.size()); }
  // One UAV, one fixed user, one plain target (TargetParams::plain): the paper's model.
  bool single() const;
};

Fleet fleet_of(const Scenario& scenario);

// The constants shared by the fleet (time slots from uavs[0], equal for all when valid) and
// UAV u's own, with its user's position at mission time 0.
SceneConstants scene_constants(const Scenario& scenario, const Fleet& fleet);
UavConstants uav_constants(const Fleet& fleet, int u);

// Mission time at waypoint n (1-based), s; a user's position then, m.
double waypoint_time_s(const SceneConstants& scene, int waypoint_number);
// The time of the range taken at hovering waypoint n: the middle of its hover,
// waypoint_time_s(n) + Th / 2, s (a moving target is measured where it is then).
double hover_time_s(const SceneConstants& scene, int waypoint_number);
Vec2 user_position_at(const UserParams& user, const SceneConstants& scene, double time_s);

}  // namespace isac
