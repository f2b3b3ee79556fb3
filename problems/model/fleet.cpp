#include "isac/problems/model/fleet.hpp"

#include <algorithm>

namespace isac {

bool Fleet::single() const {
  return uavs.size() == 1 && users.size() == 1 && targets.size() == 1 &&
         users[0].velocity_mps[0] == 0.0 && users[0].velocity_mps[1] == 0.0 && targets[0].plain();
}

Fleet fleet_of(const Scenario& s) {
  Fleet f;
  f.uavs = s.fleet.uavs;
  if (f.uavs.empty()) {
    FleetUavParams u;
    static_cast<UavParams&>(u) = s.uav;
    u.user = 0;
    f.uavs.push_back(u);
  }
  f.users = s.fleet.users;
  if (f.users.empty()) f.users.push_back(UserParams{s.scene.user, {0.0, 0.0}});
  f.targets = s.fleet.targets;
  if (f.targets.empty()) f.targets.push_back(TargetParams{s.scene.target, s.scene.target_guess});
  f.min_separation_m = s.design.min_separation_m;
  f.target_objective = s.design.target_objective;
  return f;
}

SceneConstants scene_constants(const Scenario& scenario, const Fleet& fleet) {
  Scenario s = scenario;
  s.uav = fleet.uavs.at(0);  // the time slots are every UAV's (validate_scenario)
  return SceneConstants::from(s);
}

UavConstants uav_constants(const Fleet& fleet, int u) {
  const FleetUavParams& p = fleet.uavs.at(static_cast<std::size_t>(u));
  UavConstants k;
  k.altitude_sq = p.altitude_m * p.altitude_m;
  k.vmax_mps = p.vmax_mps;
  k.user = fleet.users.at(static_cast<std::size_t>(p.user)).position;
  k.power = p.power;
  k.base = p.base;
  k.energy_j = p.energy_j;
  return k;
}

double waypoint_time_s(const SceneConstants& scene, int n) {
  return n * scene.flight_s + ((n - 1) / scene.mu) * scene.hover_s;
}

double hover_time_s(const SceneConstants& scene, int n) {
  return waypoint_time_s(scene, n) + 0.5 * scene.hover_s;
}

Vec2 user_position_at(const UserParams& user, const SceneConstants& scene, double t) {
  return {std::clamp(user.position[0] + user.velocity_mps[0] * t, 0.0, scene.lx),
          std::clamp(user.position[1] + user.velocity_mps[1] * t, 0.0, scene.ly)};
}

}  // namespace isac
