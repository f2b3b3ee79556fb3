// A first multi-UAV stage (issue 10, deliverable 2, minimal): U trajectory blocks, one shared
// sensing block over T targets, as one exact NLP.
//
//   min   eta sum_j CRB~_j(S_1..S_U) - (1 - eta) / B sum_u Rbar_u(S_u)
//   s.t.  per UAV u: speed_1..N, energy (TrajectoryBlock::add_speed_limits / add_energy_limit),
//         box as bounds
//         per pair a < b and slot i: ||s_a(i) - s_b(i)||^2 / d_min^2 >= 1     (min_separation_m >
//         0)
// CRB~_j sums the hovering points of every UAV about target j (SensingBlock), with the design
// prior; every UAV serves its own user (UavConstants::user). A first stage: no earlier
// waypoints (earlier FIM = prior, no earlier rate). With U = 1 and T = 1 the objective is the
// single-UAV direct NLP's with the paper scaling (tests/multi_uav_stage_test.cpp). Not yet
// here: earlier stages, the worst-CRB objective, SCA, the mission and the scenario keys.
#pragma once

#include <string>
#include <vector>

#include "isac/problems/nlp.hpp"
#include "isac/problems/sensing_block.hpp"
#include "isac/problems/trajectory_block.hpp"

namespace isac {

struct MultiUavStage {
  SceneConstants scene;
  std::vector<UavConstants> uavs;        // UavConstants::user: the user it serves at time 0
  std::vector<Vec2> starts;              // s_u(0), m, one per UAV
  std::vector<double> energy_budgets_j;  // E_u, J, one per UAV
  std::vector<Vec2> target_estimates;    // m, one per target
  int n_waypoints = 0;
  double eta = 0.5;
  double min_separation_m = 0.0;  // 0: no separation constraint
  // "sum": eta sum_j CRB~_j; "worst": eta max_j CRB~_j (an epigraph variable).
  std::string target_objective = "sum";
  // Earlier stages (empty: the first stage). Per target: the FIM of every UAV's earlier
  // hovering points at its estimate, without the design prior (the NLP adds it). Per UAV: the
  // sum of R(n) over its earlier waypoints, bit/s. Every UAV flew earlier_waypoints before.
  std::vector<Fim<double>> earlier_fims;
  std::vector<double> earlier_rate_sums_bps;
  int earlier_waypoints = 0;
  // Moving users (optional): per UAV, its user's position at each of the stage's n_waypoints
  // slots, m (problems/fleet.hpp user_position_at). Empty: every user at UavConstants::user.
  std::vector<std::vector<Vec2>> user_tracks;
};

class MultiUavStageNlp {
 public:
  // start_paths: one path of n_waypoints per UAV (m). Throws std::invalid_argument naming the
  // field when the sizes do not agree.
  MultiUavStageNlp(const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& start_paths);

  const Nlp& nlp() const { return nlp_; }
  const std::vector<TrajectoryBlock>& trajectories() const { return uavs_; }
  const SensingBlock& sensing() const { return sensing_; }
  // Waypoints of every UAV (m) from a variable vector, and back.
  std::vector<std::vector<Vec2>> waypoints(const std::vector<double>& x) const;
  std::vector<double> variables(const std::vector<std::vector<Vec2>>& paths) const;

 private:
  Nlp nlp_;
  std::vector<TrajectoryBlock> uavs_;
  SensingBlock sensing_;
};

}  // namespace isac
