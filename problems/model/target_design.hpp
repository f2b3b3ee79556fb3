// What a stage's design knows of the targets (issue 22, docs/MOVING_TARGETS.md): the parts of a
// MultiUavStage that the targets' tracks, priors and design.robust set. The mission (each stage,
// from its tracker) and first_fleet_stage (stage 1, from the scenario's priors) both call it, so
// `isac mission`, `check`, `solve` and a stage `pareto` see a target alike.
//
// design_targets(knowledge, n, stage) sets afresh (whatever the stage held before), for a stage
// of n waypoints after knowledge.earlier_waypoints:
//  - earlier_fims (when earlier_waypoints > 0, or a target with a known velocity has a position
//    prior): per target the earlier hovering points' information about its position along its
//    track (the velocity taken as known), plus, for a known velocity, the position prior's
//    1 / s_p^2 (then the stage's CRB~ is the posterior CRB of p0);
//  - for moving targets, targets whose velocity is estimated, or design.robust > 0:
//    target_tracks, each hovering slot against the track at the slot's time (hover_time_s);
//  - for targets whose velocity is estimated: target_states, the posterior CRB's state
//    information (the prior's, the design prior I / L^2 on the position, the earlier hovering
//    points' along the track) and the time of the CRB, the end of the n waypoints (the stage,
//    or with the mission horizon the plan: the mission's end, where the mission reports it);
//  - with design.robust = K every part is the mean over K points of the posterior
//    N(track, (J0 + F_earlier)^-1) over (p0, v), or over p0 alone when the velocity is known
//    (n = 4 or 2 parameters): the cubature points track +- sqrt(n) L e_i (L L^T the covariance;
//    they hold its mean and covariance exactly) when K = 2n, else K draws from a generator
//    seeded by the target and earlier_waypoints (a replayed stage draws the same);
//  - with design.robust_criterion = expected-crb (targets whose velocity is known):
//    robust_criterion and earlier_sample_fims, each point's own earlier information (the
//    position prior and the earlier hovering points seen from that point), so that the stage's
//    CRB~ is the mean over the points of each point's CRB~.
// Still targets without design.robust add nothing: the still stage, bit for bit.
#pragma once

#include <vector>

#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"

namespace isac {

struct TargetKnowledge {
  SceneConstants scene;
  std::vector<UavConstants> uavs;
  std::vector<std::vector<TimedHover>> hovers;  // per UAV, every hovering point flown, in order
  std::vector<TargetMotion> tracks;             // per target: the track the design sees
  std::vector<TargetPrior> priors;              // per target
  int robust = 0;                               // design.robust
  RobustCriterion robust_criterion = RobustCriterion::mean_information;  // design.robust_criterion
  int earlier_waypoints = 0;                                             // flown by every UAV
};

void design_targets(const TargetKnowledge& knowledge, int n, MultiUavStage& stage);

// Hovering points as seen from a target standing still at the track's p0: each moved by -v t_k
// (a range at t_k to p0 + v t_k is a range from h_k - v t_k to p0; the points themselves, bit for
// bit, when v = 0).
std::vector<Vec2> seen_from(const std::vector<TimedHover>& hovers, const TargetMotion& track);

// When a stage's design looks at a moving target for its start paths and its reported estimate:
// the middle of a stage of n_stage waypoints after earlier_waypoints, s.
double design_time_s(const SceneConstants& scene, int earlier_waypoints, int n_stage);

}  // namespace isac
