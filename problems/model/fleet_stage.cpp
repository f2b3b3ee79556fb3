#include "isac/problems/model/fleet_stage.hpp"

#include "isac/problems/model/fleet.hpp"

namespace isac {

MultiUavStage first_fleet_stage(const Scenario& s) {
  const Fleet fleet = fleet_of(s);
  MultiUavStage stage;
  stage.scene = scene_constants(s, fleet);
  bool moving = false;
  for (const UserParams& user : fleet.users)
    moving = moving || user.velocity_mps[0] != 0.0 || user.velocity_mps[1] != 0.0;
  for (int u = 0; u < fleet.n_uavs(); ++u) {
    const FleetUavParams& p = fleet.uavs[static_cast<std::size_t>(u)];
    stage.uavs.push_back(uav_constants(fleet, u));
    stage.starts.push_back(p.base);
    stage.energy_budgets_j.push_back(p.energy_j);
    stage.vstr_mps.push_back(p.vstr_mps);
    if (!moving) continue;
    std::vector<Vec2> track;
    for (int n = 1; n <= s.design.n_stage; ++n)
      track.push_back(user_position_at(fleet.users[static_cast<std::size_t>(p.user)], stage.scene,
                                       waypoint_time_s(stage.scene, n)));
    stage.user_tracks.push_back(std::move(track));
  }
  for (const TargetParams& target : fleet.targets) stage.target_estimates.push_back(target.guess);
  stage.n_waypoints = s.design.n_stage;
  stage.eta = s.design.eta;
  stage.min_separation_m = fleet.min_separation_m;
  stage.target_objective = fleet.target_objective;
  stage.objective = s.design.objective;
  stage.scaling = s.design.scaling;
  stage.rate_floor_bps = s.design.rate_floor_bps;
  stage.rate_floor_fraction = s.design.rate_floor_fraction;
  stage.crb_cap_m2 = s.design.crb_cap_m2;
  return stage;
}

}  // namespace isac
