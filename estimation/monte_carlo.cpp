#include "estimation/monte_carlo.hpp"

#include <sstream>
#include <stdexcept>

namespace isac {

MonteCarloResult run_monte_carlo(const Scenario& scenario, const MissionOptions& options, int runs,
                                 int threads, ProgressReporter* progress) {
  if (runs < 1) throw std::invalid_argument("runs = " + std::to_string(runs) + " must be >= 1");
  MonteCarloResult result;
  result.rows.resize(static_cast<std::size_t>(runs));
  run_parallel(
      runs, threads,
      [&](int r) {
        MissionOptions o = options;
        o.seed = task_seed(options.seed, r);
        const MissionResult m = run_mission(scenario, o);
        RunRow& row = result.rows[r];
        row.run = r;
        row.seed = o.seed;
        row.error_sq_m2 = m.metrics.estimate_error_m * m.metrics.estimate_error_m;
        row.grid_error_sq_m2 = m.metrics.grid_estimate_error_m * m.metrics.grid_estimate_error_m;
        row.crb_m2 = m.metrics.crb_m2;
        row.rate_avg_bps = m.metrics.rate_avg_bps;
        row.energy_j = m.metrics.energy_j;
        row.waypoints = static_cast<int>(m.waypoints.size());
        row.hover_points = static_cast<int>(m.hover_indices.size());
        row.stages = static_cast<int>(m.stages.size());
        for (const StageRecord& s : m.stages) {
          row.iterations += s.design.iterations;
          row.solve_s += s.design.solve_s;
        }
        row.solver_failure = m.solver_failure;
        if (r == 0) result.first_run = m;
      },
      progress);
  result.summary = summarise(result.rows);
  return result;
}

MonteCarloSummary summarise(const std::vector<RunRow>& rows) {
  MonteCarloSummary s;
  s.runs = static_cast<int>(rows.size());
  if (rows.empty()) return s;
  for (const RunRow& r : rows) {
    s.mse_m2 += r.error_sq_m2;
    s.grid_mse_m2 += r.grid_error_sq_m2;
    s.crb_m2_mean += r.crb_m2;
    s.rate_avg_bps_mean += r.rate_avg_bps;
    s.energy_j_mean += r.energy_j;
    s.hover_points_mean += r.hover_points;
    s.waypoints_mean += r.waypoints;
    s.solve_s_mean += r.solve_s;
    s.solver_failures += r.solver_failure ? 1 : 0;
  }
  const double n = static_cast<double>(rows.size());
  s.mse_m2 /= n;
  s.grid_mse_m2 /= n;
  s.crb_m2_mean /= n;
  s.rate_avg_bps_mean /= n;
  s.energy_j_mean /= n;
  s.hover_points_mean /= n;
  s.waypoints_mean /= n;
  s.solve_s_mean /= n;
  return s;
}

std::string runs_csv(const std::vector<RunRow>& rows) {
  std::ostringstream os;
  os.precision(10);
  os << "run,seed,error_sq_m2,grid_error_sq_m2,crb_m2,rate_avg_bps,energy_j,waypoints,"
        "hover_points,stages,iterations,solve_s,solver_failure\n";
  for (const RunRow& r : rows) {
    os << r.run << "," << r.seed << "," << r.error_sq_m2 << "," << r.grid_error_sq_m2 << ","
       << r.crb_m2 << "," << r.rate_avg_bps << "," << r.energy_j << "," << r.waypoints << ","
       << r.hover_points << "," << r.stages << "," << r.iterations << "," << r.solve_s << ","
       << (r.solver_failure ? 1 : 0) << "\n";
  }
  return os.str();
}

}  // namespace isac
