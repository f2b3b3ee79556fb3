// The multi-stage mission (the paper's Algorithm 1) of U >= 1 UAVs and T >= 1 targets, and its
// benchmarks (Section V). A single UAV is the fleet of one: there is one runner and one record.
//
// Stages (MODEL.md clarification 6, per UAV, in step)
//  - Every stage, every UAV flies the same number of waypoints (the time slots are common,
//    problems/model/fleet.hpp), each with its own budget: the energy it has left minus
//    kEnergyMarginJ (and minus the reserve of the waypoints still to come with N_tot). Stages of
//    N_stg = design.n_stage continue while EVERY UAV has more left than E_min,u(N_stg), its
//    least energy of a stage; then one last stage of N_lst = min over u of the largest N whose
//    least energy fits in what UAV u has left minus the margin (0: none).
//  - With a total waypoint count N_tot (Fig. 9): stages of N_stg waypoints until N_tot is
//    reached, each UAV keeping back the least energy of the waypoints still to come.
//  - After a stage every UAV measures, at its hovering points of the stage, the range to every
//    target (eq. 17-19 with its own altitude), and each target gets one fused MLE
//    (estimate_target_fused) from all measurements of all UAVs so far.
//  - The next stage is designed at the new estimates, with the earlier stages as data: per
//    target the FIM of every UAV's earlier hovering points at the new estimate, per UAV the sum
//    of its earlier rates (with a moving user: at the user's position at each waypoint's time).
//  - Noise: one seed per mission; UAV u's measurements of target j come from their own stream
//    std::mt19937_64(stream_seed(seed, u, j)), drawn in flight order, so a draw never depends on
//    how many UAVs or targets there are. Stream (0, 0) is seeded with `seed` itself.
//
// Approaches: tradeoff (the given eta), comm-only (eta 0), sensing-only (eta 1), straight (each
// UAV flies at its Vstr towards the midpoint of its user (at time 0) and the target guess
// nearest its base, then stays; a hover at every mu-th waypoint; all UAVs fly as many waypoints
// as the UAV that can afford the fewest: clarification 7 per UAV, no design), one-stage (all
// waypoints in one design, no update).
//
// Horizon (design.horizon, docs/METHODS.md "Mission-level design"): with "stage" each stage is
// designed alone, as above. With "mission" (the default: it measures better on the default
// objective) stage m is designed jointly with a forecast of the
// rest of the mission: the plan holds at most every waypoint the energy left still buys (the
// largest N whose least energy fits in what every UAV has left minus kEnergyMarginJ; with N_tot
// the waypoints still to come), at the current target estimates, with stage + tail energy within
// what is left. The tail's hovering points enter the FIM and its waypoints the mean rate, so a
// floor or cap binds the forecast final mission value. Only the first min(N_stg, N_plan)
// waypoints are flown; then the mission re-plans with the new estimates, starting from the
// previous plan's tail, until a plan is flown whole (the last stage, as Algorithm 1's N_lst).
// Each stage designs up to four plan lengths (the most the energy left buys at the least-power
// speed, at half-way to Vmax and at Vmax, and the tail the previous plan promised) and keeps
// the best (mission.cpp plan_before: with design.rate_floor_fraction or design.crb_cap_factor,
// whose bound is each plan's own, the plan of the best extreme design; such a bound is held
// from stage to stage, MultiUavStage::held_bound; docs/METHODS.md); a promised tail that round-off
// alone would make unaffordable gets a budget of its least energy (at most kEnergyMarginJ / 2 above
// the usual one). The plan hovers at every mu-th waypoint from the stage's start: the tail's hovers
// are where Algorithm 1 puts them when mu divides N_stg (the default, 25 and 5), and a forecast off
// by less than mu waypoints per later stage otherwise; what is flown always hovers at every mu-th
// waypoint of its own stage. one-stage and straight have no later stages: the horizon does not
// apply.
//
// Objectives: tradeoff and one-stage design with the scenario's design.objective (weighted, or a
// rate floor / CRB cap on the running whole-mission R and C at every stage: earlier stages are
// data, so the mission meets the bound whenever it ends; for a fleet R is the mean over the UAVs
// of their mean rates and C the sum or the worst of the targets' CRB~, docs/MULTI_UAV.md);
// comm-only and sensing-only stay weighted at eta 0 and 1.
// A stage whose bound is out of its reach (even its comm-only design misses the floor, or its
// sensing-only design the cap: StageDesign::bound_unreachable) has its bound clipped to what it
// reaches: it flies that extreme design, which is the optimum of the clipped problem, and is
// counted in clipped_stages, not as infeasible. The mission's verdict is its last stage's: a
// mission whose last stage cannot reach the bound misses it and that stage counts in
// infeasible_stages (docs/METHODS.md "Missions: how the bound is shared").
//
// Energy accounting: every stage's energy is evaluated with the exact P(V) and charged so
// (uav.energy_charging = exact), or charged with the V^2 parasite term (v2: public code's
// accounting, MODEL.md; designs still use the exact P(V), and the energy left, budgets, stage
// counts and straight's length follow the charged energy; a warning names both); the stage budget
// handed to the designer is the energy left minus kEnergyMarginJ, so round-off in a solver's
// constraint never makes the sum of the stages exceed E_tot.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "isac/design/design_cache.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/estimation/approach.hpp"
#include "isac/estimation/measurements.hpp"
#include "isac/estimation/mle.hpp"
#include "isac/estimation/tracking.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

constexpr double kEnergyMarginJ = 1e-2;

struct StageRecord;

struct MissionOptions {
  Approach approach = Approach::tradeoff;
  double eta = 0.8;            // for tradeoff (the others fix their own)
  std::string method = "sca";  // stage_designer_names(): sca, direct, sca+direct, ...
  std::uint64_t seed = 1;      // measurement noise (see the top of the file)
  int total_waypoints = 0;     // N_tot per UAV; 0: as many as the energy allows
  DesignOptions design;
  MleOptions mle;
  // Optional memo of stage designs shared by missions of one scenario (a Monte Carlo point);
  // it must only ever see the same scenario and design options.
  std::shared_ptr<DesignCache> cache;
  // Optional progress: after each stage is flown, with its 1-based number and the energy each
  // UAV has left, J.
  std::function<void(const StageRecord& stage, int number,
                     const std::vector<double>& energy_left_j)>
      on_stage;
};

// The weight an approach designs with: 0 for comm-only, 1 for sensing-only, else options.eta
// (straight does not design; its eta is reported as given).
double approach_eta(const MissionOptions& options);
double approach_eta(Approach approach, double eta);
// Throws MissionOptionError naming "eta" when it lies outside [0, 1].
void check_eta(double eta);

struct StageRecord {
  int waypoints = 0;  // N_m, flown by every UAV
  // The waypoints designed with the stage: N_m, or with design.horizon "mission" N_m and the
  // forecast tail (design.paths holds them all; the first N_m are flown).
  int planned_waypoints = 0;
  // The plan lengths designed, in order (one: N_m; the mission horizon tries several and keeps
  // the best, planned_waypoints).
  std::vector<int> plans_tried;
  int hover_points = 0;  // K_m of every UAV
  // Per target, before and after the stage's fused MLE (grid: its grid search alone): where the
  // design puts it, the track's position at the design time of the next stage (a still target's
  // estimate; tracking.hpp and the top of the file).
  std::vector<Vec2> target_estimates_before, target_estimates_after, grid_estimates_after;
  // Per target, the track (p0 and v at mission time 0) the stage was designed with: the prior's
  // mean at stage 1, then the tracker's estimate after the stage before.
  std::vector<TargetMotion> target_tracks_before;
  std::vector<double> energy_budgets_j;  // per UAV, handed to the designer
  std::vector<double> energy_j;          // per UAV, exact P(V)
  // Per UAV, what the battery was charged: energy_j, or with uav.energy_charging = v2 the
  // stage's energy with the V^2 parasite term.
  std::vector<double> charged_energy_j;
  StageDesign design;  // straight: method "straight", nothing solved
  // The stage's bound was out of its reach and clipped (see the objectives above): the design
  // is infeasible for the mission's bound, but no design of the stage could meet it.
  bool clipped = false;
};

struct MissionUav {
  int user = 0;                    // index of the user it serves
  std::vector<Vec2> waypoints;     // s_u(1..N_tot), base excluded, m
  std::vector<int> hover_indices;  // 1-based into waypoints
  // Per target: one measured range per hovering point, in flight order, m.
  std::vector<std::vector<double>> measurements;
  double energy_j = 0.0;          // exact, all stages
  double charged_energy_j = 0.0;  // what the battery was charged, all stages (uav.energy_charging)
  double rate_avg_bps = 0.0;      // mean over its waypoints of its rate to its user
};

// A still target's positions are its only position; a moving one's (scenario.hpp TargetParams)
// are taken at the end of the mission, the time of the last waypoint (what a tracker reports:
// where the target is now).
struct MissionTarget {
  Vec2 true_position{};
  Vec2 guess{};
  Vec2 estimate{};       // the last fused MLE (refined): the track's position at the end
  Vec2 grid_estimate{};  // its grid search alone
  // The CRB of the position the tracker estimates, at the true track over every UAV's hovering
  // points, no prior (inf when singular): of p0 alone when the velocity is known (a still
  // target: eq. 28), of the position at the end from (p0, v) when it is estimated.
  double crb_m2 = 0.0;
  // The same with the prior's information (tracking.hpp position_crb_m2 of J0 + F): the posterior
  // (Bayesian) CRB; crb_m2 when there is no prior.
  double posterior_crb_m2 = 0.0;
  // The motion and what was known of it: the true velocity, the tracker's, and its prior.
  TargetMotion truth;  // position at mission time 0 and velocity (with process noise: the mean)
  // With process noise (TargetParams::accel_noise_mps2): the true state at every hover time and
  // at every stage's end, the mission's included (estimation/target_truth.hpp); empty without.
  std::vector<TargetState> true_path;
  Vec2 estimated_velocity_mps{};
  TargetPrior prior;
  bool tracked = false;  // not a plain still target (TargetParams with motion or a prior)
  double estimate_error_m = 0.0;
  double grid_estimate_error_m = 0.0;
};

struct MissionUser {
  std::vector<int> uavs;           // the UAVs serving it
  double received_rate_bps = 0.0;  // sum of their mean rates (one channel each, FDMA)
};

// The mission's numbers. With one UAV and one target crb_sum_m2 = crb_worst_m2 is MODEL.md's
// crb_m2 and rate_mean_bps = rate_sum_bps its rate_avg_bps.
struct MissionMetrics {
  double crb_sum_m2 = 0.0;        // C: sum over targets of their CRB (inf if one is)
  double crb_worst_m2 = 0.0;      // max over targets
  double rate_mean_bps = 0.0;     // R: mean over UAVs of their mean rates
  double rate_sum_bps = 0.0;      // sum over UAVs (= over users, received)
  double energy_j = 0.0;          // all UAVs, exact P(V)
  double charged_energy_j = 0.0;  // all UAVs, as charged (= energy_j unless uav.energy_charging)
  // sum over targets of ||u_hat_j - u_j||^2 (refined MLE, and its grid search alone), m^2: the
  // squared error whose mean the CRB sum bounds.
  double error_sq_m2 = 0.0;
  double grid_error_sq_m2 = 0.0;
  // Least distance between two UAVs at a common slot (waypoints 1..N_tot; the bases are not a
  // slot), m; +inf with one UAV.
  double min_distance_m = 0.0;
  int waypoints = 0;     // per UAV
  int hover_points = 0;  // per UAV
};

struct MissionResult {
  Approach approach = Approach::tradeoff;
  double eta = 0.0;
  std::string method;
  std::string solver;  // the NLP solver of the designs (DesignOptions::solver)
  std::uint64_t seed = 0;
  std::vector<MissionUav> uavs;
  std::vector<MissionTarget> targets;
  std::vector<MissionUser> users;
  std::vector<StageRecord> stages;
  MissionMetrics metrics;
  bool solver_failure = false;  // a stage's solver did not report success (not infeasible)
  // Stages whose rate floor or CRB cap (design.objective) could not be met: counted apart
  // from solver failures, never relaxed (the best design found is flown).
  int infeasible_stages = 0;
  // Stages before the last whose bound was out of reach and clipped (not infeasible).
  int clipped_stages = 0;
  std::vector<std::string> warnings;
};

// An option run_mission refuses. option() names the member ("eta", "method",
// "total_waypoints"), so that a front end can name the flag that set it.
class MissionOptionError : public std::invalid_argument {
 public:
  MissionOptionError(std::string option, const std::string& message)
      : std::invalid_argument(message), option_(std::move(option)) {}
  const std::string& option() const { return option_; }

 private:
  std::string option_;
};

// "2 UAVs, 2 users, 1 target": the fleet's size, for messages.
std::string fleet_description(const Fleet& fleet);

// The seed of the noise stream of UAV u's measurements of target j (see the top).
std::uint64_t stream_seed(std::uint64_t seed, int uav, int target);

// The checks run_mission makes before it flies, for callers that must fail before they start
// (run_monte_carlo, before its workers): ScenarioError for the scenario (validate_scenario,
// check_design_solver), MissionOptionError for an unknown method, eta outside
// [0, 1], N_tot outside [0, kMaxMissionWaypoints] or an N_tot that some UAV's energy cannot fly
// (straight ignores N_tot).
void check_mission(const Scenario& scenario, const MissionOptions& options);

// Throws as check_mission does, and std::invalid_argument for a one-stage design of more than
// kMaxDesignWaypoints per UAV.
MissionResult run_mission(const Scenario& scenario, const MissionOptions& options);

// The stage problems a flown mission solved, in order, rebuilt from its record: stage m starts
// where stage m-1 ended, with the budgets and target estimates it was designed with and the
// earlier stages as data. Designing them again with the same method gives the same paths
// (designs are deterministic; with design.horizon "mission" each is the kept plan, started from
// the previous plan's tail); with another method it replays the mission's problems (for
// benchmarks and regression tests of late, energy-tight stages). Empty for `straight`.
std::vector<MultiUavStage> stage_problems_of(const Scenario& scenario,
                                             const MissionResult& mission);

// N_lst: the largest number of waypoints whose least energy fits in `energy_j` (0 if none).
int largest_affordable_stage(const UavParams& uav, double energy_j);

}  // namespace isac
