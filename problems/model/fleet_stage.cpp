#include "isac/problems/model/fleet_stage.hpp"

#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/target_design.hpp"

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
  stage.crb_cap_factor = s.design.crb_cap_factor;
  // Moving targets, priors, design.robust: stage 1 at the priors' means (nothing for plain
  // targets without design.robust). A moving guess is aimed at where it is mid-stage.
  TargetKnowledge knowledge;
  knowledge.scene = stage.scene;
  knowledge.uavs = stage.uavs;
  knowledge.hovers.assign(stage.uavs.size(), {});
  for (const TargetParams& target : fleet.targets) {
    knowledge.tracks.push_back({target.guess, target.guess_velocity_mps});
    knowledge.priors.push_back(prior_of(target));
  }
  knowledge.robust = s.design.robust;
  knowledge.robust_criterion = s.design.robust_criterion;
  design_targets(knowledge, stage.n_waypoints, stage);
  const double t = design_time_s(stage.scene, 0, stage.n_waypoints);
  for (std::size_t j = 0; j < knowledge.tracks.size(); ++j)
    stage.target_estimates[j] = knowledge.tracks[j].at(t);
  return stage;
}

}  // namespace isac
