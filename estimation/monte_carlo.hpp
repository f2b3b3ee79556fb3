// Monte Carlo over missions (clarification 9): each run flies the whole mission anew with its
// own noise; run r uses the seed task_seed(base seed, r), so results do not depend on the
// number of workers.
//
// Workers are processes (estimation/process_pool.hpp: Ipopt 3.11's MUMPS is not thread-safe);
// `threads` is their number (<= 0: one per core, 1: this process). Stage designs are memoised
// per worker (solvers/design_cache.hpp): the first stage of every run is the same problem.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "isac/estimation/mission.hpp"
#include "isac/estimation/parallel.hpp"

namespace isac {

struct RunRow {
  int run = 0;
  std::uint64_t seed = 0;
  double error_sq_m2 = 0.0;       // ||u_hat - u||^2, refined MLE
  double grid_error_sq_m2 = 0.0;  // grid-only MLE
  double crb_m2 = 0.0;
  double rate_avg_bps = 0.0;
  double energy_j = 0.0;
  int waypoints = 0;
  int hover_points = 0;
  int stages = 0;
  int iterations = 0;    // design iterations summed over stages
  double solve_s = 0.0;  // design time summed over the stages designed (not from the cache)
  bool solver_failure = false;
  bool infeasible = false;  // a stage missed its rate floor or CRB cap (counted apart)
};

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
};

struct MonteCarloResult {
  std::vector<RunRow> rows;  // in run order
  MonteCarloSummary summary;
  double eta = 0.0;  // the weight the approach used
};

MonteCarloResult run_monte_carlo(const Scenario& scenario, const MissionOptions& options, int runs,
                                 int threads, ProgressReporter* progress);

MonteCarloSummary summarise(const std::vector<RunRow>& rows);
RunRow run_row(int run, const MissionResult& m);
std::string serialise(const RunRow& row);  // exact (hexadecimal floats), one line
RunRow deserialise_run_row(const std::string& text);
std::string runs_csv(const std::vector<RunRow>& rows);

}  // namespace isac
