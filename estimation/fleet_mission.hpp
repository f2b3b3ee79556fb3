// The multi-stage mission of several UAVs (issue 10): Algorithm 1 flown by a fleet, with one
// fused MLE per target after every stage, and its benchmarks.
//
// Stages (the single-UAV rule of estimation/mission.hpp, per UAV, in step)
//  - Every stage, every UAV flies the same number of waypoints (the time slots are common,
//    problems/model/fleet.hpp), each with its own budget: the energy it has left minus
//    kEnergyMarginJ. Stages of N_stg = design.n_stage continue while EVERY UAV has more left
//    than E_min,u(N_stg) (its least energy of a stage, MODEL.md clarification 6); then one last
//    stage of N_lst = min over u of the largest N whose least energy fits in what UAV u has left
//    minus the margin (the UAV with the least energy sizes it; 0: none). With U = 1 this is
//    run_mission's rule exactly.
//  - After a stage every UAV measures, at its hovering points of the stage, the range to every
//    target (eq. 17-19 with its own altitude: each UAV's noise from its own geometry), and each
//    target gets one fused MLE (estimate_target_fused) from all measurements of all UAVs so far.
//  - The next stage is designed at the new estimates, with the earlier stages as data: per
//    target the FIM of every UAV's earlier hovering points at the new estimate (summed over
//    UAVs), per UAV the sum of its earlier rates (with a moving user: at the user's position at
//    each waypoint's time).
//  - Noise: one seed per mission; UAV u's measurements of target j come from their own stream
//    std::mt19937_64(stream_seed(seed, u, j)), drawn in flight order, so a draw never depends
//    on how many UAVs or targets there are. Stream (0, 0) is seeded with `seed` itself: a U = 1
//    mission draws exactly run_mission's noise.
//
// Approaches: tradeoff (the given eta), comm-only (eta 0), sensing-only (eta 1), straight (each
// UAV flies at its Vstr towards the midpoint of its user (at time 0) and the target guess
// nearest its base, then stays there; a hover at every mu-th waypoint; all UAVs fly as many
// waypoints as the UAV that can afford the fewest: MODEL.md clarification 7 per UAV, no
// design, no separation constraint), one-stage (all waypoints in one design, N = the same min
// over UAVs of what each can afford, no update).
//
// Designs go through make_stage_designer (design/stage_design.hpp) with design.objective
// "weighted" only and design.scaling "paper" (the fleet model, docs/MULTI_UAV.md).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "isac/design/stage_design.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/estimation/mle.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

struct FleetStageRecord;

struct FleetMissionOptions {
  std::string approach = "tradeoff";  // mission_approaches()
  double eta = 0.8;                   // for tradeoff (the others fix their own)
  std::string method = "direct";      // stage_designer_names(): sca, direct, sca+direct, ...
  std::uint64_t seed = 1;             // measurement noise (see the top of the file)
  DesignOptions design;
  MleOptions mle;
  // Optional progress: after each stage is flown, with its 1-based number and the energy each
  // UAV has left, J.
  std::function<void(const FleetStageRecord& stage, int number,
                     const std::vector<double>& energy_left_j)>
      on_stage;
};

struct FleetStageRecord {
  int waypoints = 0;     // N_m, flown by every UAV
  int hover_points = 0;  // K_m of every UAV
  // Per target, before and after the stage's fused MLE (grid: its grid search alone).
  std::vector<Vec2> target_estimates_before, target_estimates_after, grid_estimates_after;
  std::vector<double> energy_budgets_j;  // per UAV, handed to the designer
  std::vector<double> energy_j;          // per UAV, exact P(V)
  StageDesign design;                    // straight: method "straight", nothing solved
};

struct FleetUavResult {
  int user = 0;                    // index of the user it serves
  std::vector<Vec2> waypoints;     // s_u(1..N_tot), base excluded, m
  std::vector<int> hover_indices;  // 1-based into waypoints
  // Per target: one measured range per hovering point, in flight order, m.
  std::vector<std::vector<double>> measurements;
  double energy_j = 0.0;      // exact, all stages
  double rate_avg_bps = 0.0;  // mean over its waypoints of its rate to its user
};

struct FleetTargetResult {
  Vec2 true_position{};
  Vec2 guess{};
  Vec2 estimate{};       // the last fused MLE (refined)
  Vec2 grid_estimate{};  // its grid search alone
  // At the true position over every UAV's hovering points, no prior (inf when singular).
  double crb_m2 = 0.0;
  double estimate_error_m = 0.0;
  double grid_estimate_error_m = 0.0;
};

struct FleetUserResult {
  std::vector<int> uavs;           // the UAVs serving it
  double received_rate_bps = 0.0;  // sum of their mean rates (one channel each, FDMA)
};

struct FleetMetrics {
  double crb_sum_m2 = 0.0;    // sum over targets (inf if one is)
  double crb_worst_m2 = 0.0;  // max over targets
  double rate_sum_bps = 0.0;  // sum over UAVs of their mean rates (= over users, received)
  double energy_j = 0.0;      // all UAVs
  // Least distance between two UAVs at a common slot (waypoints 1..N_tot; the bases are not a
  // slot), m; +inf with one UAV.
  double min_distance_m = 0.0;
};

struct FleetMissionResult {
  std::string approach;
  double eta = 0.0;
  std::string method;
  std::string solver;
  std::uint64_t seed = 0;
  std::vector<FleetUavResult> uavs;
  std::vector<FleetTargetResult> targets;
  std::vector<FleetUserResult> users;
  std::vector<FleetStageRecord> stages;
  FleetMetrics metrics;
  bool solver_failure = false;  // a stage's design did not report success
  std::vector<std::string> warnings;
};

// "2 UAVs, 2 users, 1 target": the fleet's size, for messages (a command refusing a fleet).
std::string fleet_description(const Fleet& fleet);

// The seed of the noise stream of UAV u's measurements of target j (see the top).
std::uint64_t stream_seed(std::uint64_t seed, int uav, int target);

// The checks run_fleet_mission makes before it flies: ScenarioError for the scenario
// (validate_scenario, and design.objective other than "weighted"),
// MissionOptionError for an unknown approach or method, eta outside [0, 1].
void check_fleet_mission(const Scenario& scenario, const FleetMissionOptions& options);

// Throws as check_fleet_mission does, and std::invalid_argument for a one-stage design of more
// than kMaxDesignWaypoints per UAV or a method the designers lack in this build. Any
// scenario (U = 1 too: the same stages as run_mission).
FleetMissionResult run_fleet_mission(const Scenario& scenario, const FleetMissionOptions& options);

}  // namespace isac
