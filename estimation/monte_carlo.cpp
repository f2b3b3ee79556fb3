#include "isac/estimation/monte_carlo.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <variant>

#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/solvers/ipopt_solver.hpp"
#include "isac/support/process_pool.hpp"

namespace isac {

RunRow run_row(int run, const MissionResult& m) {
  RunRow row;
  row.run = run;
  row.seed = m.seed;
  row.error_sq_m2 = m.metrics.error_sq_m2;
  row.grid_error_sq_m2 = m.metrics.grid_error_sq_m2;
  row.crb_m2 = m.metrics.crb_sum_m2;
  row.rate_avg_bps = m.metrics.rate_mean_bps;
  row.energy_j = m.metrics.energy_j;
  row.charged_energy_j = m.metrics.charged_energy_j;
  row.waypoints = m.metrics.waypoints;
  row.hover_points = m.metrics.hover_points;
  row.stages = static_cast<int>(m.stages.size());
  for (const StageRecord& s : m.stages) {
    row.iterations += s.design.iterations;
    if (!s.design.from_cache) row.solve_s += s.design.solve_s;
  }
  row.solver_failure = m.solver_failure;
  row.infeasible = m.infeasible_stages > 0;
  row.clipped_stages = m.clipped_stages;
  row.crb_worst_m2 = m.metrics.crb_worst_m2;
  row.rate_sum_bps = m.metrics.rate_sum_bps;
  row.min_distance_m = m.metrics.min_distance_m;
  for (const MissionUav& u : m.uavs) row.uav_rates_bps.push_back(u.rate_avg_bps);
  for (const MissionUser& u : m.users) row.user_rates_bps.push_back(u.received_rate_bps);
  for (const MissionTarget& t : m.targets) {
    row.target_crbs_m2.push_back(t.crb_m2);
    row.posterior_crb_m2 += t.posterior_crb_m2;
  }
  return row;
}

RunRow run_and_count(int run, const Scenario& scenario, const MissionOptions& options) {
  // A run designs in this thread only, so the thread's counters around it are the run's.
  const IpoptSolver::MumpsRetries before = IpoptSolver::thread_mumps_retries();
  RunRow row = run_row(run, run_mission(scenario, options));
  const IpoptSolver::MumpsRetries after = IpoptSolver::thread_mumps_retries();
  row.mumps_retries_failure = static_cast<int>(after.after_failure - before.after_failure);
  row.mumps_retries_inaccurate =
      static_cast<int>(after.after_inaccurate_success - before.after_inaccurate_success);
  return row;
}

namespace {

// ---- the run-row column table --------------------------------------------------------------

// A list (per UAV, user or target) is one cell, its numbers joined by ';' (no ' ' or ',', so a
// record line and a CSV row stay one field per column).
using RunField = std::variant<int*, std::uint64_t*, double*, bool*, std::vector<double>*>;

struct RunColumn {
  const char* name;
  RunField (*field)(RunRow&);
};

const std::vector<RunColumn>& run_table() {
  static const std::vector<RunColumn> table{
      {"run", [](RunRow& r) -> RunField { return &r.run; }},
      {"seed", [](RunRow& r) -> RunField { return &r.seed; }},
      {"error_sq_m2", [](RunRow& r) -> RunField { return &r.error_sq_m2; }},
      {"grid_error_sq_m2", [](RunRow& r) -> RunField { return &r.grid_error_sq_m2; }},
      {"crb_m2", [](RunRow& r) -> RunField { return &r.crb_m2; }},
      {"rate_avg_bps", [](RunRow& r) -> RunField { return &r.rate_avg_bps; }},
      {"energy_j", [](RunRow& r) -> RunField { return &r.energy_j; }},
      {"waypoints", [](RunRow& r) -> RunField { return &r.waypoints; }},
      {"hover_points", [](RunRow& r) -> RunField { return &r.hover_points; }},
      {"stages", [](RunRow& r) -> RunField { return &r.stages; }},
      {"iterations", [](RunRow& r) -> RunField { return &r.iterations; }},
      {"solve_s", [](RunRow& r) -> RunField { return &r.solve_s; }},
      {"solver_failure", [](RunRow& r) -> RunField { return &r.solver_failure; }},
      {"infeasible", [](RunRow& r) -> RunField { return &r.infeasible; }},
      {"crb_worst_m2", [](RunRow& r) -> RunField { return &r.crb_worst_m2; }},
      {"rate_sum_bps", [](RunRow& r) -> RunField { return &r.rate_sum_bps; }},
      {"min_distance_m", [](RunRow& r) -> RunField { return &r.min_distance_m; }},
      {"uav_rates_bps", [](RunRow& r) -> RunField { return &r.uav_rates_bps; }},
      {"user_rates_bps", [](RunRow& r) -> RunField { return &r.user_rates_bps; }},
      {"target_crbs_m2", [](RunRow& r) -> RunField { return &r.target_crbs_m2; }},
      {"mumps_retries_failure", [](RunRow& r) -> RunField { return &r.mumps_retries_failure; }},
      {"mumps_retries_inaccurate",
       [](RunRow& r) -> RunField { return &r.mumps_retries_inaccurate; }},
      {"clipped_stages", [](RunRow& r) -> RunField { return &r.clipped_stages; }},
      {"charged_energy_j", [](RunRow& r) -> RunField { return &r.charged_energy_j; }},
      {"posterior_crb_m2", [](RunRow& r) -> RunField { return &r.posterior_crb_m2; }},
  };
  return table;
}

std::string join_row(const RunRow& row, char separator) {
  RunRow r = row;  // the table hands out mutable references
  std::string line;
  for (const RunColumn& c : run_table()) {
    if (&c != &run_table().front()) line += separator;
    std::visit(
        [&](auto* p) {
          if constexpr (std::is_same_v<decltype(p), bool*>) {
            line += *p ? '1' : '0';
          } else if constexpr (std::is_same_v<decltype(p), std::vector<double>*>) {
            for (std::size_t i = 0; i < p->size(); ++i)
              line += fmt::format("{}{}", i ? ";" : "", (*p)[i]);
          } else {
            line += fmt::format("{}", *p);  // doubles: shortest exact form, inf, nan
          }
        },
        c.field(r));
  }
  return line;
}

template <class T>
bool read_whole(std::string_view s, T& out) {
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

// A ';'-joined list, each number read whole (an empty cell is the empty list).
bool read_whole(std::string_view s, std::vector<double>& out) {
  out.clear();
  if (s.empty()) return true;
  for (std::size_t from = 0;;) {
    const std::size_t end = s.find(';', from);
    double v = 0.0;
    if (!read_whole(s.substr(from, end == std::string_view::npos ? end : end - from), v))
      return false;
    out.push_back(v);
    if (end == std::string_view::npos) return true;
    from = end + 1;
  }
}

}  // namespace

const std::vector<std::string>& run_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const RunColumn& c : run_table()) n.emplace_back(c.name);
    return n;
  }();
  return names;
}

std::string serialise(const RunRow& r) { return join_row(r, ' '); }

RunRow deserialise_run_row(const std::string& text) {
  std::vector<std::string_view> cells;
  const std::string_view line(text);
  for (std::size_t from = 0;;) {
    const std::size_t space = line.find(' ', from);
    cells.push_back(line.substr(from, space == std::string_view::npos ? space : space - from));
    if (space == std::string_view::npos) break;
    from = space + 1;
  }
  const auto& table = run_table();
  const auto shown = [&] { return text.substr(0, 200); };
  if (cells.size() != table.size()) {
    throw std::runtime_error(fmt::format("malformed Monte Carlo row ({} fields, expected {}): {}",
                                         cells.size(), table.size(), shown()));
  }
  RunRow r;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const std::string_view s = cells[i];
    bool ok = false;
    std::visit(
        [&](auto* p) {
          if constexpr (std::is_same_v<decltype(p), bool*>) {
            ok = s == "0" || s == "1";
            *p = s == "1";
          } else {
            ok = read_whole(s, *p);
          }
        },
        table[i].field(r));
    if (!ok) {
      throw std::runtime_error(fmt::format("malformed Monte Carlo row: field {} ({}) = '{}': {}",
                                           i + 1, table[i].name, s.substr(0, 40), shown()));
    }
  }
  return r;
}

std::string runs_csv(const std::vector<RunRow>& rows) {
  std::string csv;
  for (const std::string& n : run_columns()) csv += (csv.empty() ? "" : ",") + n;
  csv += '\n';
  for (const RunRow& r : rows) csv += join_row(r, ',') + '\n';
  return csv;
}

MonteCarloResult run_monte_carlo(const Scenario& scenario, const MissionOptions& options, int runs,
                                 int threads, ProgressReporter* progress) {
  return std::move(run_monte_carlos({{scenario, options, runs}}, threads, progress).front());
}

std::vector<MonteCarloResult> run_monte_carlos(const std::vector<MonteCarloJob>& jobs, int threads,
                                               ProgressReporter* progress) {
  // Bad input fails here, with its own type, not in a worker.
  std::vector<MissionOptions> shared;
  std::vector<std::pair<std::size_t, int>> tasks;  // (job, run), in job order then run order
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const MonteCarloJob& job = jobs[j];
    if (job.runs < 1) {
      throw std::invalid_argument("runs = " + std::to_string(job.runs) + " must be >= 1");
    }
    check_mission(job.scenario, job.options);
    shared.push_back(job.options);
    if (!shared.back().cache) shared.back().cache = std::make_shared<DesignCache>();
    for (int r = 0; r < job.runs; ++r) tasks.emplace_back(j, r);
  }
  const auto texts = run_in_processes(
      static_cast<int>(tasks.size()), threads,
      [&](int t) {
        const auto [j, r] = tasks[static_cast<std::size_t>(t)];
        MissionOptions o = shared[j];
        o.seed = task_seed(jobs[j].options.seed, r);
        return serialise(run_and_count(r, jobs[j].scenario, o));
      },
      progress);
  std::vector<MonteCarloResult> results(jobs.size());
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    results[tasks[t].first].rows.push_back(deserialise_run_row(texts[t]));
  }
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    results[j].summary = summarise(results[j].rows);
    results[j].eta = approach_eta(jobs[j].options);
  }
  return results;
}

bool is_gross_error(const RunRow& row) { return row.error_sq_m2 > kGrossErrorFactor * row.crb_m2; }

MonteCarloSummary summarise(const std::vector<RunRow>& rows) {
  MonteCarloSummary s;
  s.runs = static_cast<int>(rows.size());
  if (rows.empty()) return s;
  std::vector<double> err, crb, rate, posterior;
  double ok_err = 0.0, ok_crb = 0.0, ok_rate = 0.0, fine_err = 0.0;
  s.min_distance_m = std::numeric_limits<double>::infinity();
  // Every run of one scenario has as many UAVs, users and targets; sums per entry.
  const auto add_to = [](std::vector<double>& sum, const std::vector<double>& v) {
    if (sum.size() < v.size()) sum.resize(v.size(), 0.0);
    for (std::size_t i = 0; i < v.size(); ++i) sum[i] += v[i];
  };
  for (const RunRow& r : rows) {
    s.crb_worst_m2_mean += r.crb_worst_m2;
    s.rate_sum_bps_mean += r.rate_sum_bps;
    s.min_distance_m = std::min(s.min_distance_m, r.min_distance_m);
    add_to(s.uav_rates_bps_mean, r.uav_rates_bps);
    add_to(s.user_rates_bps_mean, r.user_rates_bps);
    add_to(s.target_crbs_m2_mean, r.target_crbs_m2);
    s.mse_m2 += r.error_sq_m2;
    s.grid_mse_m2 += r.grid_error_sq_m2;
    s.crb_m2_mean += r.crb_m2;
    s.rate_avg_bps_mean += r.rate_avg_bps;
    s.energy_j_mean += r.energy_j;
    s.hover_points_mean += r.hover_points;
    s.waypoints_mean += r.waypoints;
    s.solve_s_mean += r.solve_s;
    s.solver_failures += r.solver_failure ? 1 : 0;
    s.mumps_retries_failure += r.mumps_retries_failure;
    s.mumps_retries_inaccurate += r.mumps_retries_inaccurate;
    s.infeasible_runs += r.infeasible ? 1 : 0;
    s.clipped_runs += r.clipped_stages > 0 ? 1 : 0;
    if (is_gross_error(r)) {
      ++s.gross_error_runs;
    } else {
      fine_err += r.error_sq_m2;
    }
    err.push_back(r.error_sq_m2);
    crb.push_back(r.crb_m2);
    rate.push_back(r.rate_avg_bps);
    posterior.push_back(r.posterior_crb_m2);
    s.posterior_crb_m2_mean += r.posterior_crb_m2;
    if (r.solver_failure || r.infeasible) continue;
    ++s.successful_runs;
    ok_err += r.error_sq_m2;
    ok_crb += r.crb_m2;
    ok_rate += r.rate_avg_bps;
  }
  const double n = static_cast<double>(rows.size());
  s.mse_m2 /= n;
  s.grid_mse_m2 /= n;
  s.crb_m2_mean /= n;
  s.posterior_crb_m2_mean /= n;
  s.mse_over_posterior_crb = s.mse_m2 / s.posterior_crb_m2_mean;
  s.rate_avg_bps_mean /= n;
  s.energy_j_mean /= n;
  s.hover_points_mean /= n;
  s.waypoints_mean /= n;
  s.solve_s_mean /= n;
  s.crb_worst_m2_mean /= n;
  s.rate_sum_bps_mean /= n;
  for (auto* v : {&s.uav_rates_bps_mean, &s.user_rates_bps_mean, &s.target_crbs_m2_mean})
    for (double& x : *v) x /= n;
  s.mse_over_crb = s.mse_m2 / s.crb_m2_mean;
  const double k = s.successful_runs;  // 0: the means below are 0/0 = NaN, as documented
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.mse_m2_successful = k > 0 ? ok_err / k : nan;
  s.crb_m2_mean_successful = k > 0 ? ok_crb / k : nan;
  s.rate_avg_bps_mean_successful = k > 0 ? ok_rate / k : nan;
  s.mse_over_crb_successful = k > 0 ? ok_err / ok_crb : nan;
  const double fine = n - s.gross_error_runs;
  s.mse_m2_without_gross = fine > 0 ? fine_err / fine : nan;
  const auto cis =
      bootstrap_percentile(rows.size(),
                           {mean_of(err), mean_of(crb), ratio_of_means(err, crb), mean_of(rate),
                            ratio_of_means(err, posterior)},
                           {.resamples = kBootstrapResamples, .confidence = kConfidence});
  s.mse_m2_ci = cis[0];
  s.crb_m2_mean_ci = cis[1];
  s.mse_over_crb_ci = cis[2];
  s.rate_avg_bps_mean_ci = cis[3];
  s.mse_over_posterior_crb_ci = cis[4];
  return s;
}

}  // namespace isac
