// Monte Carlo over missions (clarification 9): each run flies the whole mission anew with its
// own noise; run r uses the seed task_seed(base seed, r), so results do not depend on the
// number of workers.
//
// Workers are processes (support/process_pool.hpp: Ipopt 3.11's MUMPS is not thread-safe);
// `threads` is their number (<= 0: one per core, 1: this process). Stage designs are memoised
// per worker (design/design_cache.hpp): the first stage of every run is the same problem.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "isac/estimation/bootstrap.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/support/parallel.hpp"

namespace isac {

// One mission of any fleet (a single UAV is the fleet of one: then crb_m2 is its CRB and
// rate_avg_bps its mean rate, MODEL.md's numbers).
struct RunRow {
  int run = 0;
  std::uint64_t seed = 0;
  double error_sq_m2 = 0.0;       // sum over targets of ||u_hat_j - u_j||^2, refined MLE, m^2
  double grid_error_sq_m2 = 0.0;  // the same of the grid-only MLE
  double crb_m2 = 0.0;            // C: sum over targets of their CRB, m^2
  double rate_avg_bps = 0.0;      // R: mean over UAVs of their mean rates, bit/s
  double energy_j = 0.0;          // exact P(V), J
  double charged_energy_j = 0.0;  // as charged (uav.energy_charging), J
  int waypoints = 0;
  int hover_points = 0;
  int stages = 0;
  int iterations = 0;    // design iterations summed over stages
  double solve_s = 0.0;  // design time summed over the stages designed (not from the cache)
  bool solver_failure = false;
  bool infeasible = false;             // a stage missed its rate floor or CRB cap (counted apart)
  double crb_worst_m2 = 0.0;           // max over targets, m^2
  double rate_sum_bps = 0.0;           // sum over UAVs, bit/s
  double min_distance_m = 0.0;         // least distance of two UAVs at a slot (inf: one UAV), m
  std::vector<double> uav_rates_bps;   // per UAV: its mean rate, bit/s
  std::vector<double> user_rates_bps;  // per user: received (sum of its UAVs'), bit/s
  std::vector<double> target_crbs_m2;  // per target: its CRB, m^2
  // Solves on the project's LDL^T that Ipopt ran again with MUMPS during the run
  // (IpoptSolver::thread_mumps_retries): after a failure status, after an inaccurate success.
  int mumps_retries_failure = 0;
  int mumps_retries_inaccurate = 0;
  // Stages whose rate floor or CRB cap was out of their reach and clipped (not infeasible:
  // estimation/mission.hpp).
  int clipped_stages = 0;
  // Sum over targets of their posterior (Bayesian) CRB, with the prior's information
  // (estimation/tracking.hpp; crb_m2 when no target has a prior), m^2.
  double posterior_crb_m2 = 0.0;
};

// A run is successful when it had neither a solver failure nor an infeasible stage. Means are
// given over all runs (the honest figure: a failed run is still a mission flown) and over the
// successful runs (NaN when there is none); a run with both a failure and an infeasible stage
// counts in both counts. MSE/CRB is the ratio of the means, mse_m2 / crb_m2_mean, over the
// same runs. The intervals are 95% percentile bootstrap intervals over all runs
// (estimation/bootstrap.hpp: kBootstrapResamples resamples of the runs, its fixed seed;
// undefined, NaN, with fewer than 2 runs).
struct MonteCarloSummary {
  int runs = 0;
  double mse_m2 = 0.0;
  double grid_mse_m2 = 0.0;
  double crb_m2_mean = 0.0;  // mean over runs; infinite if any run's CRB is
  double rate_avg_bps_mean = 0.0;
  double energy_j_mean = 0.0;
  double hover_points_mean = 0.0;
  double waypoints_mean = 0.0;
  double solve_s_mean = 0.0;
  int solver_failures = 0;
  int infeasible_runs = 0;  // runs with a stage that missed its rate floor or CRB cap
  int clipped_runs = 0;     // runs with a clipped stage (not infeasible; counted apart)
  int successful_runs = 0;  // runs with neither a solver failure nor an infeasible stage
  double mse_over_crb = 0.0;
  Interval mse_m2_ci;
  Interval crb_m2_mean_ci;
  Interval mse_over_crb_ci;
  Interval rate_avg_bps_mean_ci;
  double mse_m2_successful = 0.0;  // the means over the successful runs only
  double crb_m2_mean_successful = 0.0;
  double mse_over_crb_successful = 0.0;
  double rate_avg_bps_mean_successful = 0.0;
  // The fleet's numbers (one UAV, one target: crb_worst = crb, rate_sum = rate_avg, no
  // distance): means over all runs, and the least UAV distance of any run (inf: one UAV).
  double crb_worst_m2_mean = 0.0;
  double rate_sum_bps_mean = 0.0;
  double min_distance_m = 0.0;
  std::vector<double> uav_rates_bps_mean;   // per UAV
  std::vector<double> user_rates_bps_mean;  // per user
  std::vector<double> target_crbs_m2_mean;  // per target
  // Over all runs: solves retried with MUMPS (RunRow).
  int mumps_retries_failure = 0;
  int mumps_retries_inaccurate = 0;
  // Gross errors, counted apart so that one cannot decide a mean unseen: runs whose squared
  // error exceeds kGrossErrorFactor times their own CRB (is_gross_error), typically an MLE on
  // the target's mirror image across the line of the hovering points. mse_m2_without_gross is
  // the MSE of the other runs (NaN when every run is one).
  int gross_error_runs = 0;
  double mse_m2_without_gross = 0.0;
  // The posterior CRB (RunRow::posterior_crb_m2): its mean over all runs and MSE over it (the
  // ratio of the means), with bootstrap intervals as above; crb_m2's figures without a prior.
  double posterior_crb_m2_mean = 0.0;
  double mse_over_posterior_crb = 0.0;
  Interval mse_over_posterior_crb_ci;
};

// 25 x the CRB is a 5-sigma error: a run of an efficient estimator exceeds it with probability
// at most P(chi^2_1 > 25) = 5.7e-7 (all the variance along one axis; less when it is spread),
// so in 10^4 runs a false count is unlikely (0.006 expected), while a mirror image lies
// 10^3-10^6 CRBs away.
inline constexpr double kGrossErrorFactor = 25.0;
bool is_gross_error(const RunRow& row);

inline constexpr int kBootstrapResamples = 2000;
inline constexpr double kConfidence = 0.95;

struct MonteCarloResult {
  std::vector<RunRow> rows;  // in run order
  MonteCarloSummary summary;
  double eta = 0.0;  // the weight the approach used
};

MonteCarloResult run_monte_carlo(const Scenario& scenario, const MissionOptions& options, int runs,
                                 int threads, ProgressReporter* progress);

// One Monte Carlo of a batch: `runs` missions of `options` on `scenario`.
struct MonteCarloJob {
  Scenario scenario;
  MissionOptions options;
  int runs = 1;
};

// Several Monte Carlos whose runs share one pool of `threads` workers, so that a batch of
// small ones (a front of one run a point) keeps every worker busy. Result j equals
// run_monte_carlo(jobs[j].scenario, jobs[j].options, jobs[j].runs, ...) whatever the worker
// count: run r of job j is seeded task_seed(jobs[j].options.seed, r). Every job is checked
// (check_mission) before any mission flies; progress advances once per run.
std::vector<MonteCarloResult> run_monte_carlos(const std::vector<MonteCarloJob>& jobs, int threads,
                                               ProgressReporter* progress);

MonteCarloSummary summarise(const std::vector<RunRow>& rows);
RunRow run_row(int run, const MissionResult& m);
// run_mission(scenario, options) as a row, with the MUMPS retries of its solves.
RunRow run_and_count(int run, const Scenario& scenario, const MissionOptions& options);

// One column table (monte_carlo.cpp) drives the three below: a worker's record, runs.csv and
// the reader. Real fields are written in the shortest form that reads back exactly (so a record
// and a runs.csv row both round-trip), inf and nan as such; flags as 0 or 1.
const std::vector<std::string>& run_columns();
std::string serialise(const RunRow& row);  // the fields separated by ' ', one line
// Reads serialise()'s line: exactly run_columns().size() fields, each read whole; throws
// std::runtime_error naming the first bad field.
RunRow deserialise_run_row(const std::string& text);
std::string runs_csv(const std::vector<RunRow>& rows);  // header run_columns(), ',' separated

}  // namespace isac
