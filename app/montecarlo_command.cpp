// `isac montecarlo`, `isac sweep` (Monte Carlo over the values of one key, shardable) and
// `isac merge` (joins the shards of a sweep).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "isac/estimation/monte_carlo.hpp"
#include "isac/estimation/result_json.hpp"
#include "isac/problems/scenario_io.hpp"
#include "output.hpp"

namespace isac::app {

namespace {

struct MonteCarloFlags {
  ScenarioFlags scenario;
  MissionFlags mission;
  int n_total = 0;
  int runs = 0;  // 0: estimation.runs
  int threads = 0;
  bool quiet = false;
  std::string out = "results/montecarlo";
};

nlohmann::json summary_json(const MonteCarloSummary& s) {
  return {{"runs", s.runs},
          {"mse_m2", s.mse_m2},
          {"grid_mse_m2", s.grid_mse_m2},
          {"crb_m2_mean", finite_or_null(s.crb_m2_mean)},
          {"rate_avg_bps_mean", s.rate_avg_bps_mean},
          {"energy_j_mean", s.energy_j_mean},
          {"hover_points_mean", s.hover_points_mean},
          {"waypoints_mean", s.waypoints_mean},
          {"solve_s_mean", s.solve_s_mean},
          {"solver_failures", s.solver_failures},
          {"infeasible_runs", s.infeasible_runs}};
}

void add_monte_carlo_flags(CLI::App& cmd, MonteCarloFlags& f) {
  add_scenario_flags(cmd, f.scenario);
  cmd.add_option("--n-total", f.n_total, "Total waypoints N_tot (default 0: from the energy)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--runs", f.runs, "Monte Carlo runs (default: estimation.runs)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--threads", f.threads,
                 "Worker processes (default 0: one per core; 1: run in this process)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_flag("--quiet", f.quiet, "No progress on stderr");
}

// ---- sweep ---------------------------------------------------------------------------------

struct SweepFlags : MonteCarloFlags {
  std::string key = "uav.energy_j";
  std::string values = "10000:40000:5000";
  std::vector<std::string> approaches{"tradeoff", "comm-only", "sensing-only", "straight"};
  std::string shard;  // "i/n"
};

// "a,b,c" or "first:last:step".
std::vector<std::string> parse_values(const std::string& text) {
  std::vector<std::string> out;
  if (std::count(text.begin(), text.end(), ':') == 2) {
    double first = 0, last = 0, step = 0;
    char c1 = 0, c2 = 0;
    std::istringstream is(text);
    if (!(is >> first >> c1 >> last >> c2 >> step) || step <= 0 || last < first) {
      throw UsageError("--values = '" + text +
                       "': a range is first:last:step with step > 0 and last >= first");
    }
    // first + i step, not a running sum (which drifts: 0:1:0.1 gave 0.30000000000000004 and
    // 0.9999999999999999), written with 12 significant digits so that 0.1 steps stay 0.3, 1.
    const auto n = static_cast<long>(std::floor((last - first) / step + 1e-9));
    for (long i = 0; i <= n; ++i) out.push_back(fmt::format("{:.12g}", first + i * step));
    return out;
  }
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  if (out.empty()) throw UsageError("--values = '" + text + "' lists no value");
  return out;
}

std::pair<int, int> parse_shard(const std::string& text) {
  int i = 0, n = 0;
  char slash = 0;
  std::istringstream is(text);
  if (!(is >> i >> slash >> n) || slash != '/' || n < 1 || i < 1 || i > n || !is.eof()) {
    throw UsageError("--shard = '" + text + "': expected i/n with 1 <= i <= n");
  }
  return {i, n};
}

constexpr const char* kSweepHeader =
    "point,key,value,approach,method,eta,runs,mse_m2,grid_mse_m2,crb_m2_mean,rate_avg_bps_mean,"
    "energy_j_mean,hover_points_mean,waypoints_mean,solve_s_mean,solver_failures,infeasible_runs";

std::string sweep_row(int point, const std::string& key, const std::string& value,
                      const MissionOptions& o, double eta, const MonteCarloSummary& s) {
  return fmt::format(
      "{},{},{},{},{},{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},"
      "{:.6g},{},{}",
      point, key, value, o.approach, o.method, eta, s.runs, s.mse_m2, s.grid_mse_m2, s.crb_m2_mean,
      s.rate_avg_bps_mean, s.energy_j_mean, s.hover_points_mean, s.waypoints_mean, s.solve_s_mean,
      s.solver_failures, s.infeasible_runs);
}

struct SweepTable {
  std::string key;
  std::vector<std::string> rows;  // without the header, sorted by point
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

void write_sweep(const SweepTable& t, const std::filesystem::path& dir) {
  std::string csv = std::string(kSweepHeader) + "\n";
  for (const std::string& r : t.rows) csv += r + "\n";
  write_file_atomically(dir / "sweep.csv", csv);
  // One series per approach: sensing (MSE and CRB), rate, hovering points against the value.
  std::map<std::string, Series> mse, crb, rate, hovers;
  std::vector<std::string> order;
  for (const std::string& r : t.rows) {
    const auto c = split_csv(r);
    const std::string name = c[3] + " (" + c[4] + ")";
    if (!mse.count(name)) order.push_back(name);
    const double x = std::stod(c[2]);
    const auto add = [&](std::map<std::string, Series>& m, const std::string& label, double y) {
      Series& s = m[name];
      s.name = label;
      s.x.push_back(x);
      s.y.push_back(y);
    };
    const auto num = [](const std::string& s) { return s == "inf" ? INFINITY : std::stod(s); };
    add(mse, name + " MSE", num(c[7]));
    add(crb, name + " CRB", num(c[9]));
    add(rate, name, num(c[10]) / 1e6);
    add(hovers, name, num(c[12]));
  }
  Panel sensing{"Sensing: MSE of the MLE and CRB", "m^2", true, {}};
  Panel comm{"Communication: mean rate", "Mbit/s", false, {}};
  Panel hover{"Hovering points", "count", false, {}};
  for (const std::string& n : order) {
    sensing.series.push_back(mse[n]);
    sensing.series.push_back(crb[n]);
    comm.series.push_back(rate[n]);
    hover.series.push_back(hovers[n]);
  }
  plot_panels({sensing, comm, hover}, t.key, dir / "sweep.png");
}

}  // namespace

Command add_montecarlo_command(CLI::App& root) {
  auto f = std::make_shared<MonteCarloFlags>();
  CLI::App* cmd =
      root.add_subcommand("montecarlo", "Monte Carlo over missions (fresh noise per run)");
  add_monte_carlo_flags(*cmd, *f);
  add_mission_flags(*cmd, f->mission, true);
  cmd->add_option("--out", f->out, "Output folder: summary.json, runs.csv")->capture_default_str();
  return {cmd, [f] {
            const Scenario s = load_scenario(f->scenario);
            MissionOptions o = mission_options(s, f->mission);
            o.total_waypoints = f->n_total;
            const int runs = f->runs > 0 ? f->runs : s.estimation.runs;
            ProgressReporter progress(runs, {.label = "montecarlo", .quiet = f->quiet});
            const MonteCarloResult r = run_monte_carlo(s, o, runs, f->threads, &progress);
            const std::filesystem::path dir(f->out);
            nlohmann::json j = summary_json(r.summary);
            j["approach"] = o.approach;
            j["method"] = o.method;
            j["eta"] = r.eta;
            j["seed"] = o.seed;
            j["scenario"] = scenario_to_json(s);
            write_file_atomically(dir / "summary.json", j.dump(2) + "\n");
            write_file_atomically(dir / "runs.csv", runs_csv(r.rows));
            const MonteCarloSummary& m = r.summary;
            std::cout << fmt::format(
                "{} runs of {} ({}): MSE {:.6g} m^2 (grid {:.6g}), mean CRB {:.6g} m^2, mean rate "
                "{:.6g} bit/s, mean energy {:.1f} J, {} solver failures, {} runs infeasible "
                "(rate floor / CRB cap not met)\n  results in {}/\n",
                m.runs, o.approach, o.method, m.mse_m2, m.grid_mse_m2, m.crb_m2_mean,
                m.rate_avg_bps_mean, m.energy_j_mean, m.solver_failures, m.infeasible_runs,
                dir.string());
            return m.solver_failures + m.infeasible_runs > 0 ? kExitSolverFailure : kExitOk;
          }};
}

Command add_sweep_command(CLI::App& root) {
  auto f = std::make_shared<SweepFlags>();
  CLI::App* cmd = root.add_subcommand(
      "sweep", "Monte Carlo over the values of one scenario key, for several approaches");
  add_monte_carlo_flags(*cmd, *f);
  add_mission_flags(*cmd, f->mission, false);
  cmd->add_option("--key", f->key, "Scenario key to sweep")->capture_default_str();
  cmd->add_option("--values", f->values, "Values: a,b,c or first:last:step")->capture_default_str();
  cmd->add_option("--approaches", f->approaches, "Approaches to compare")
      ->delimiter(',')
      ->check(CLI::IsMember(mission_approaches()))
      ->capture_default_str();
  cmd->add_option("--shard", f->shard, "Run only part i of n (i/n), e.g. for a job array");
  cmd->add_option("--out", f->out, "Output folder: sweep.csv and sweep.png (or a shard's CSV)");
  return {cmd, [f] {
            const Scenario base = load_scenario(f->scenario);
            const auto values = parse_values(f->values);
            const auto [shard, shards] = f->shard.empty() ? std::pair{1, 1} : parse_shard(f->shard);
            // Check every point's scenario before the first (long) run.
            std::vector<Scenario> scenarios;
            for (const std::string& v : values) {
              Scenario s = base;
              apply_override(s, f->key + "=" + v);
              validate_scenario(s);
              scenarios.push_back(s);
            }
            const int runs = f->runs > 0 ? f->runs : base.estimation.runs;
            SweepTable table{f->key, {}};
            const int points = static_cast<int>(values.size() * f->approaches.size());
            int failures = 0;
            for (int p = 0; p < points; ++p) {
              if (p % shards != shard - 1) continue;
              const std::size_t vi = p / f->approaches.size(), ai = p % f->approaches.size();
              MissionFlags mf = f->mission;
              mf.approach = f->approaches[ai];
              MissionOptions o = mission_options(scenarios[vi], mf);
              o.total_waypoints = f->n_total;
              ProgressReporter progress(
                  runs, {.label = fmt::format("sweep point {}/{} ({} = {}, {})", p + 1, points,
                                              f->key, values[vi], o.approach),
                         .quiet = f->quiet});
              const MonteCarloResult r =
                  run_monte_carlo(scenarios[vi], o, runs, f->threads, &progress);
              failures += r.summary.solver_failures + r.summary.infeasible_runs;
              table.rows.push_back(sweep_row(p, f->key, values[vi], o, r.eta, r.summary));
            }
            const std::filesystem::path dir(f->out.empty() ? "results/sweep" : f->out);
            if (shards == 1) {
              write_sweep(table, dir);
              std::cout << "sweep of " << f->key << ": " << points << " points x " << runs
                        << " runs; results in " << dir.string() << "/sweep.csv and sweep.png\n";
            } else {
              std::string csv = std::string(kSweepHeader) + "\n";
              for (const std::string& r : table.rows) csv += r + "\n";
              const auto name = fmt::format("sweep-shard-{}-of-{}.csv", shard, shards);
              write_file_atomically(dir / name, csv);
              std::cout << "shard " << shard << "/" << shards << ": " << table.rows.size()
                        << " points; results in " << (dir / name).string()
                        << " (join with isac merge)\n";
            }
            return failures > 0 ? kExitSolverFailure : kExitOk;
          }};
}

Command add_merge_command(CLI::App& root) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>("results/sweep");
  CLI::App* cmd =
      root.add_subcommand("merge", "Join the shard CSVs of a sweep into sweep.csv/.png");
  cmd->add_option("shards", *files, "Shard CSV files written by isac sweep --shard")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", *out, "Output folder")->capture_default_str();
  return {
      cmd, [files, out] {
        std::map<int, std::string> rows;
        std::string key;
        for (const std::string& file : *files) {
          std::ifstream in(file);
          std::string line;
          std::getline(in, line);
          if (line != kSweepHeader) {
            throw UsageError(file + " is not a sweep CSV (its header differs from isac sweep's)");
          }
          while (std::getline(in, line)) {
            if (line.empty()) continue;
            const auto c = split_csv(line);
            const int point = std::stoi(c.at(0));
            if (!key.empty() && c.at(1) != key) {
              throw UsageError(file + " sweeps '" + c.at(1) + "', the others '" + key + "'");
            }
            key = c.at(1);
            if (!rows.emplace(point, line).second) {
              throw UsageError(file + ": point " + c.at(0) + " appears in two shards");
            }
          }
        }
        SweepTable t{key, {}};
        for (auto& [p, r] : rows) t.rows.push_back(r);
        write_sweep(t, *out);
        std::cout << "merged " << files->size() << " shards, " << t.rows.size()
                  << " points; results in " << *out << "/sweep.csv and sweep.png\n";
        return kExitOk;
      }};
}

}  // namespace isac::app
