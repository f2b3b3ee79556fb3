// The CRB-rate front of one stage or of a whole mission, traced with the constrained designs,
// beside the weighted-sum designs of every objective scaling (`isac pareto`).
//
// Two fronts, one per bound (design.objective):
//  - rate-floor: least CRB~ subject to Rbar >= F, at K - 2 floors evenly spaced between the
//    sensing-only end's rate and the comm-only end's;
//  - crb-cap: most Rbar subject to CRB~ <= C, at K - 2 caps evenly spaced in ln C between the
//    two ends' CRB~ (the CRB spans a factor, the rate a few per cent).
// Both share the ends: the sensing-only design (weighted, eta = 1; the low-rate end) and the
// comm-only one (eta = 0; the high-rate end). Each front lists its points in increasing rate.
// On an exact front the two agree: the minimiser of CRB~ at the floor F, if the floor is active,
// is the maximiser of Rbar at the cap C = CRB~(F) (docs/METHODS.md says where they differ).
//
// Warm starts (stage scope): each interior point starts from its neighbour's path, in the order
// in which the neighbour is feasible for it: floors from the comm-only end down (a design that
// meets a higher floor meets a lower one), caps from the sensing-only end up (one under a
// smaller cap is under a larger one). A start that misses the bound would make the designer
// begin from the extreme design instead (design/stage_design.hpp), losing the warm start.
//
// Mission scope: every point is a Monte Carlo point of `runs` missions (run_monte_carlo) with
// measurement noise and its own seed (task_seed(seed, point index)): the ends are the
// sensing-only and comm-only missions, the front points tradeoff missions whose
// design.objective is the front's bound, shared between stages as estimation/mission.hpp says
// (the running mission value at every stage; a stage out of reach is clipped). No warm start
// applies here: each stage problem depends on the noise of the earlier ones, and a constrained
// stage already starts from its extreme design when the straight path misses the bound.
// rate_avg_bps and crb_m2 are means over all runs (crb_m2 at the true target, as isac
// montecarlo reports it), mse_m2 the mean squared error of the final estimate, with the normal
// approximation of its 95% confidence interval, mse +- 1.96 s / sqrt(R) (s the sample standard
// deviation of the squared errors; none for R < 2), and the 95% percentile bootstrap intervals
// of the mean rate and the mean CRB (monte_carlo.hpp). Runs with a solver failure, runs that
// missed the bound, runs with a clipped stage and runs with a gross error are counted apart
// (solver_failures, infeasible_runs, clipped_runs, gross_error_runs), and included in the
// means. Every run's row is kept (run_rows), for pareto_runs.csv: which branch of a front a
// seed takes is read from them (scripts/mission_fronts.py).
//
// Knee (per front): with x = (Rbar - Rbar_sens) / (Rbar_comm - Rbar_sens) and y = (ln CRB~ -
// ln CRB~_sens) / (ln CRB~_comm - ln CRB~_sens), both 0 at the sensing end and 1 at the comm
// end, the front point farthest below the chord y = x (largest x - y): the most rate gained for
// the least relative CRB lost. The log makes it independent of the CRB's units and scale.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "isac/design/stage_design.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/estimation/monte_carlo.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"

namespace isac {

struct ParetoPoint {
  std::string kind;                      // "front" or "weighted:<scaling>"
  std::optional<DesignObjective> bound;  // a front's point: rate_floor or crb_cap; weighted: none
  double eta = 0.0;             // weighted points (and the front's ends: 1 and 0); NAN inside
  double rate_floor_bps = 0.0;  // the floor of a rate-floor point inside the front, else 0
  double crb_cap_m2 = 0.0;      // the cap of a crb-cap point inside the front, else 0
  double rate_avg_bps = 0.0;
  double crb_m2 = 0.0;  // stage: CRB~ at the design estimate; mission: mean CRB at the true target
  double crb_true_m2 = 0.0;  // at the true target, no prior (infinite if singular); mission: mean
  double energy_j = 0.0;
  bool success = false;     // mission: no run had a solver failure
  bool infeasible = false;  // the bound was missed (mission: by any run)
  std::string status;
  std::vector<std::vector<Vec2>> paths;  // stage scope only: per UAV
  // Mission scope (0 runs for a stage design).
  int runs = 0;
  double mse_m2 = NAN;
  double mse_ci_low_m2 = NAN;  // 95%, normal approximation (R >= 2)
  double mse_ci_high_m2 = NAN;
  int solver_failures = 0;
  int infeasible_runs = 0;
  int clipped_runs = 0;
  int gross_error_runs = 0;      // is_gross_error (monte_carlo.hpp)
  Interval rate_ci;              // of rate_avg_bps (undefined: a stage design, or R < 2)
  Interval crb_ci;               // of crb_m2
  std::vector<RunRow> run_rows;  // the missions of the point, in run order
};

struct ParetoFront {
  DesignObjective bound = DesignObjective::rate_floor;  // rate_floor or crb_cap
  std::vector<ParetoPoint> points;  // the ends and the K - 2 bounds, in increasing rate
  int knee = -1;                    // index into points (-1: fewer than 3, or no trade-off)
};

// The fronts `isac pareto` can trace: the constrained objectives rate-floor and crb-cap.
std::vector<DesignObjective> pareto_bounds();

// The largest ParetoOptions::end_slack (isac pareto --end-slack): a floor of half the comm-only
// rate is no longer an end.
inline constexpr double kMaxEndSlack = 0.499;

struct ParetoOptions {
  int points = 9;            // K: points of each front including the two ends (>= 2)
  std::vector<double> etas;  // weighted points per scaling (empty: 0, 0.1, ..., 1)
  std::vector<DesignObjective> bounds = pareto_bounds();  // fronts to trace (at least one)
  std::string method = "direct";                          // stage designer (make_stage_designer)
  DesignOptions design;  // stage scope (mission scope: MissionOptions::design)
  int runs = 1;          // mission scope: Monte Carlo runs per point (>= 1)
  int threads = 1;       // mission scope: run_monte_carlo's workers
  // Mission scope, when > 0: the ends completed lexicographically. The sensing end is the
  // crb-cap design at (1 + end_slack) x its sensing-only design's CRB~ (design.crb_cap_factor),
  // the comm end the rate-floor design at (1 - end_slack) x its comm-only design's rate
  // (design.rate_floor_fraction), stage by stage: an end is then the most rate at (nearly) the
  // least CRB~, not one of the many designs that tie on CRB~ with any rate (eta = 1 weighs the
  // rate by nothing). 0, the default: the weighted designs at eta 1 and 0 themselves, which
  // measure better at the truth when the stages design at a guess far off (the comm end's
  // second step then lowers the CRB~ at the guess, not at the target; docs/METHODS.md "The
  // ends completed lexicographically"). In [0, kMaxEndSlack]; the stage scope takes 0 only.
  double end_slack = 0.0;
};

struct ParetoResult {
  std::string scope;                  // "stage" or "mission"
  std::vector<ParetoFront> fronts;    // in the order of ParetoOptions::bounds
  std::vector<ParetoPoint> weighted;  // scaling by scaling, eta increasing
};

// The front of one stage of any fleet (stage 1, first_fleet_stage, from isac pareto), its
// crb_true_m2 at `true_targets` (per target, m; summed as C is). Throws std::invalid_argument
// for points < 2, an eta outside [0, 1], an unknown or repeated bound, no bound, or an unknown
// method.
ParetoResult trace_stage_front(const MultiUavStage& stage, const std::vector<Vec2>& true_targets,
                               const ParetoOptions& options);

// The front of whole missions of `scenario`: mission.method, mission.design and mission.seed
// (the base seed) are used, its approach and eta are set per point. Throws as
// trace_stage_front, for runs < 1, and as check_mission.
ParetoResult trace_mission_front(const Scenario& scenario, const MissionOptions& mission,
                                 const ParetoOptions& options);

// pareto.csv, one row per point (every front's points, then the weighted ones), with the
// columns of pareto_columns(): kind,eta,rate_floor_bps,rate_avg_bps,crb_m2,crb_true_m2,
// energy_j,success,infeasible,knee,scope,bound,crb_cap_m2,runs,mse_m2,mse_ci_low_m2,
// mse_ci_high_m2,solver_failures,infeasible_runs (the first ten as before the crb-cap and
// mission fronts), then rate_ci_low_bps,rate_ci_high_bps,crb_ci_low_m2,crb_ci_high_m2,
// clipped_runs,gross_error_runs. Empty cells: a NaN (eta inside a front, the MSE or an
// interval of a stage design).
std::vector<std::string> pareto_columns();
std::string pareto_csv(const ParetoResult& r);

// pareto_runs.csv (mission scope): one row per mission, `point` (the point's row in
// pareto.csv, 1 for the first), its kind, bound and eta, then run_columns() (monte_carlo.hpp).
std::string pareto_runs_csv(const ParetoResult& r);

}  // namespace isac
