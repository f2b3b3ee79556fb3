// The multi-stage mission (the paper's Algorithm 1) and its benchmarks (Section V).
//
// Algorithm 1 with clarification 6: stages of N_stg waypoints, each designed by P2(m) with the
// energy left E_m, flown, measured at its hovering points, and followed by an MLE update of the
// target estimate, until E_m <= E_min = least energy of an N_stg stage; then a last stage of
// N_lst waypoints, the largest N whose least energy fits in what is left.
// With a total waypoint count given (Fig. 9), stages of N_stg waypoints until N_tot is reached,
// each stage keeping back the least energy of the waypoints still to come.
//
// Approaches:  tradeoff (the given eta), comm-only (eta = 0), sensing-only (eta = 1), straight
// (clarification 7: fly at Vstr towards the midpoint of the initial estimate and the user,
// then stay, until the energy runs out), one-stage (all waypoints designed at once, no update).
//
// Objectives: tradeoff and one-stage design with the scenario's design.objective (weighted, or
// a rate floor / CRB cap on the running whole-mission Rbar / CRB~ at every stage: earlier
// stages are data, so the mission meets the bound whenever it ends); comm-only and
// sensing-only stay weighted at eta 0 and 1.
// A stage whose bound is out of its reach (even its comm-only design misses the floor, or its
// sensing-only design the cap: StageDesign::bound_unreachable) has its bound clipped to what
// it reaches: it flies that extreme design, which is the optimum of the clipped problem, and
// is counted in clipped_stages, not as infeasible. The mission's verdict is its last stage's:
// the last stage's running Rbar (CRB~) is the mission's, so a mission whose last stage cannot
// reach the bound misses it and that stage counts in infeasible_stages (docs/METHODS.md
// "Missions: how the bound is shared").
//
// Energy accounting: every stage's energy is evaluated with the exact P(V); the stage budget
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
#include "isac/estimation/measurements.hpp"
#include "isac/estimation/mle.hpp"
#include "isac/problems/model/stage.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

constexpr double kEnergyMarginJ = 1e-2;

struct StageRecord;

struct MissionOptions {
  std::string approach = "tradeoff";  // tradeoff | comm-only | sensing-only | straight | one-stage
  double eta = 0.8;                   // for tradeoff (the others fix their own)
  std::string method = "sca";         // stage_designer_names(): sca, direct, sca+direct, ...
  std::uint64_t seed = 1;             // measurement noise
  int total_waypoints = 0;            // N_tot; 0: as many as the energy allows
  DesignOptions design;
  MleOptions mle;
  // Optional memo of stage designs shared by missions of one scenario (a Monte Carlo point);
  // it must only ever see the same scenario and design options.
  std::shared_ptr<DesignCache> cache;
  // Optional progress: called after each stage is flown with the stage, its 1-based number and
  // the energy left, J.
  std::function<void(const StageRecord& stage, int number, double energy_left_j)> on_stage;
};

std::vector<std::string> mission_approaches();
// The weight an approach designs with: 0 for comm-only, 1 for sensing-only, else options.eta
// (straight does not design; its eta is reported as given).
double approach_eta(const MissionOptions& options);
// The same for any mission (one UAV or a fleet): the weight `approach` designs with.
double approach_eta(const std::string& approach, double eta);
// Throws MissionOptionError naming "approach" (not one of mission_approaches()) or "eta"
// (outside [0, 1]); the checks every mission runner shares.
void check_approach_and_eta(const std::string& approach, double eta);

struct StageRecord {
  int waypoints = 0;     // N_m
  int hover_points = 0;  // K_m
  Vec2 target_estimate_before{};
  Vec2 target_estimate_after{};
  Vec2 grid_estimate_after{};
  double energy_budget_j = 0.0;
  double energy_j = 0.0;
  StageDesign design;  // iterations, histories, status, solve time
  // The stage's bound was out of its reach and clipped (see the objectives above): the design
  // is infeasible for the mission's bound, but no design of the stage could meet it.
  bool clipped = false;
};

struct MissionMetrics {
  double crb_m2 = 0.0;  // at the true target over all hovering points, no prior (inf if singular)
  double rate_avg_bps = 0.0;
  double energy_j = 0.0;
  double estimate_error_m = 0.0;       // refined MLE
  double grid_estimate_error_m = 0.0;  // grid-only MLE
};

struct MissionResult {
  std::string approach;
  double eta = 0.0;
  std::string method;
  std::string solver;  // the NLP solver of the designs (DesignOptions::solver)
  std::uint64_t seed = 0;
  std::vector<Vec2> waypoints;       // s(1..N_tot), base excluded
  std::vector<int> hover_indices;    // 1-based indices into waypoints
  std::vector<double> measurements;  // one range per hovering point, in flight order, m
  Vec2 target_true{};
  Vec2 target_estimate{};
  Vec2 grid_estimate{};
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

// An option run_mission refuses. option() names the member ("approach", "eta", "method",
// "total_waypoints"), so that a front end can name the flag that set it.
class MissionOptionError : public std::invalid_argument {
 public:
  MissionOptionError(std::string option, const std::string& message)
      : std::invalid_argument(message), option_(std::move(option)) {}
  const std::string& option() const { return option_; }

 private:
  std::string option_;
};

// The checks run_mission makes before it flies, for callers that must fail before they start
// (run_monte_carlo, before its workers): ScenarioError for the scenario (validate_scenario),
// MissionOptionError for an unknown approach or method, eta outside [0, 1], N_tot outside
// [0, kMaxMissionWaypoints] or an N_tot the energy cannot fly (straight ignores N_tot), a
// one-stage design of more than kMaxDesignWaypoints; ScenarioError also for more waypoints
// than kMaxMissionWaypoints from the energy.
void check_mission(const Scenario& scenario, const MissionOptions& options);

// Throws as check_mission does.
MissionResult run_mission(const Scenario& scenario, const MissionOptions& options);

// The stage problems a flown mission solved, in order, rebuilt from its record: stage m starts
// at the last waypoint of stage m-1 with the budget and target estimate it was designed with,
// and earlier stages as data. Designing them again with the same method gives the same paths
// (designs are deterministic); with another method it replays the mission's problems (for
// benchmarks and regression tests of late, energy-tight stages). Empty for `straight`.
std::vector<StageSetup> stage_setups_of(const Scenario& scenario, const MissionResult& mission);

// N_lst: the largest number of waypoints whose least energy fits in `energy_j` (0 if none).
int largest_affordable_stage(const UavParams& uav, double energy_j);

}  // namespace isac
