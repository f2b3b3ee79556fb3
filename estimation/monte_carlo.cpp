#include "isac/estimation/monte_carlo.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "isac/estimation/process_pool.hpp"
#include "isac/problems/scenario_io.hpp"

namespace isac {

RunRow run_row(int run, const MissionResult& m) {
  RunRow row;
  row.run = run;
  row.seed = m.seed;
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
    if (!s.design.from_cache) row.solve_s += s.design.solve_s;
  }
  row.solver_failure = m.solver_failure;
  row.infeasible = m.infeasible_stages > 0;
  return row;
}

std::string serialise(const RunRow& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%d %llu %a %a %a %a %a %d %d %d %d %a %d %d", r.run,
                static_cast<unsigned long long>(r.seed), r.error_sq_m2, r.grid_error_sq_m2,
                r.crb_m2, r.rate_avg_bps, r.energy_j, r.waypoints, r.hover_points, r.stages,
                r.iterations, r.solve_s, r.solver_failure ? 1 : 0, r.infeasible ? 1 : 0);
  return buf;
}

RunRow deserialise_run_row(const std::string& text) {
  RunRow r;
  unsigned long long seed = 0;
  int failure = 0, infeasible = 0;
  if (std::sscanf(text.c_str(), "%d %llu %la %la %la %la %la %d %d %d %d %la %d %d", &r.run, &seed,
                  &r.error_sq_m2, &r.grid_error_sq_m2, &r.crb_m2, &r.rate_avg_bps, &r.energy_j,
                  &r.waypoints, &r.hover_points, &r.stages, &r.iterations, &r.solve_s, &failure,
                  &infeasible) != 14) {
    throw std::runtime_error("malformed Monte Carlo row: " + text);
  }
  r.seed = seed;
  r.solver_failure = failure != 0;
  r.infeasible = infeasible != 0;
  return r;
}

MonteCarloResult run_monte_carlo(const Scenario& scenario, const MissionOptions& options, int runs,
                                 int threads, ProgressReporter* progress) {
  if (runs < 1) throw std::invalid_argument("runs = " + std::to_string(runs) + " must be >= 1");
  check_mission(scenario, options);  // bad input fails here, with its own type, not in a worker
  MissionOptions shared = options;
  if (!shared.cache) shared.cache = std::make_shared<DesignCache>();
  const auto texts = run_in_processes(
      runs, threads,
      [&](int r) {
        MissionOptions o = shared;
        o.seed = task_seed(options.seed, r);
        return serialise(run_row(r, run_mission(scenario, o)));
      },
      progress);
  MonteCarloResult result;
  for (const std::string& t : texts) result.rows.push_back(deserialise_run_row(t));
  result.summary = summarise(result.rows);
  result.eta = approach_eta(options);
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
    s.infeasible_runs += r.infeasible ? 1 : 0;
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
        "hover_points,stages,iterations,solve_s,solver_failure,infeasible\n";
  for (const RunRow& r : rows) {
    os << r.run << "," << r.seed << "," << r.error_sq_m2 << "," << r.grid_error_sq_m2 << ","
       << r.crb_m2 << "," << r.rate_avg_bps << "," << r.energy_j << "," << r.waypoints << ","
       << r.hover_points << "," << r.stages << "," << r.iterations << "," << r.solve_s << ","
       << (r.solver_failure ? 1 : 0) << "," << (r.infeasible ? 1 : 0) << "\n";
  }
  return os.str();
}

}  // namespace isac
