// `isac montecarlo`, `isac sweep` (Monte Carlo over the values of one key, shardable) and
// `isac merge` (joins the shards of a sweep).
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "budget.hpp"
#include "cli_common.hpp"
#include "isac/estimation/monte_carlo.hpp"
#include "isac/estimation/studies/result_json.hpp"
#include "isac/estimation/studies/sweep_file.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/printable.hpp"
#include "list_flags.hpp"
#include "output.hpp"
#include "slurm_env.hpp"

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

nlohmann::json interval_json(const Interval& ci) {
  return {{"lo", finite_or_null(ci.lo)}, {"hi", finite_or_null(ci.hi)}};
}

// Means over all runs, the counts, the 95% bootstrap intervals (over all runs) and the means
// over the successful runs (monte_carlo.hpp). Non-finite values are null.
nlohmann::json summary_json(const MonteCarloSummary& s) {
  return {{"runs", s.runs},
          {"mse_m2", s.mse_m2},
          {"grid_mse_m2", s.grid_mse_m2},
          {"crb_m2_mean", finite_or_null(s.crb_m2_mean)},
          {"mse_over_crb", finite_or_null(s.mse_over_crb)},
          {"rate_avg_bps_mean", s.rate_avg_bps_mean},
          {"energy_j_mean", s.energy_j_mean},
          {"hover_points_mean", s.hover_points_mean},
          {"waypoints_mean", s.waypoints_mean},
          {"solve_s_mean", s.solve_s_mean},
          {"solver_failures", s.solver_failures},
          {"mumps_retries",
           {{"after_failure", s.mumps_retries_failure},
            {"after_inaccurate_success", s.mumps_retries_inaccurate}}},
          {"infeasible_runs", s.infeasible_runs},
          {"clipped_runs", s.clipped_runs},
          {"gross_errors",
           {{"factor", kGrossErrorFactor},
            {"rule", "squared error > factor x the run's CRB (e.g. a mirror-image estimate)"},
            {"runs", s.gross_error_runs},
            {"mse_m2_without", finite_or_null(s.mse_m2_without_gross)}}},
          {"successful_runs", s.successful_runs},
          {"posterior_crb",
           {{"rule", "with the prior's information (moving targets; = crb_m2 without a prior)"},
            {"crb_m2_mean", finite_or_null(s.posterior_crb_m2_mean)},
            {"mse_over_crb", finite_or_null(s.mse_over_posterior_crb)},
            {"mse_over_crb_ci", interval_json(s.mse_over_posterior_crb_ci)}}},
          {"confidence_intervals",
           {{"confidence", kConfidence},
            {"method", "percentile bootstrap over all runs"},
            {"resamples", kBootstrapResamples},
            {"mse_m2", interval_json(s.mse_m2_ci)},
            {"crb_m2_mean", interval_json(s.crb_m2_mean_ci)},
            {"mse_over_crb", interval_json(s.mse_over_crb_ci)},
            {"rate_avg_bps_mean", interval_json(s.rate_avg_bps_mean_ci)}}},
          {"successful",
           {{"runs", s.successful_runs},
            {"mse_m2", finite_or_null(s.mse_m2_successful)},
            {"crb_m2_mean", finite_or_null(s.crb_m2_mean_successful)},
            {"mse_over_crb", finite_or_null(s.mse_over_crb_successful)},
            {"rate_avg_bps_mean", finite_or_null(s.rate_avg_bps_mean_successful)}}},
          {"fleet",
           {{"crb_worst_m2_mean", finite_or_null(s.crb_worst_m2_mean)},
            {"rate_sum_bps_mean", s.rate_sum_bps_mean},
            {"min_distance_m", finite_or_null(s.min_distance_m)},
            {"uav_rates_bps_mean", s.uav_rates_bps_mean},
            {"user_rates_bps_mean", s.user_rates_bps_mean},
            {"target_crbs_m2_mean", numbers_or_null(s.target_crbs_m2_mean)}}}};
}

// "[lo, hi]" with 4 significant digits, or "[undefined]" (fewer than 2 runs).
std::string ci_text(const Interval& ci) {
  return ci.defined() ? fmt::format("[{:.4g}, {:.4g}]", ci.lo, ci.hi) : std::string("[undefined]");
}

void add_monte_carlo_flags(CLI::App& cmd, MonteCarloFlags& f) {
  add_scenario_flags(cmd, f.scenario);
  cmd.add_option("--n-total", f.n_total,
                 fmt::format("Total waypoints N_tot, 0 to {} (default 0: from the energy)",
                             kMaxMissionWaypoints))
      ->check(integer_in(0, kMaxMissionWaypoints));
  cmd.add_option("--runs", f.runs,
                 fmt::format("Monte Carlo runs, 1 to {} (default: estimation.runs)", kMaxRuns))
      ->check(integer_in(1, kMaxRuns));
  cmd.add_option("--threads", f.threads,
                 fmt::format("Worker processes, 0 to {} (default 0: one per core; 1: run in this "
                             "process)",
                             kMaxWorkers))
      ->check(integer_in(0, kMaxWorkers));
  cmd.add_flag("--quiet", f.quiet, "No progress on stderr");
}

// ---- sweep ---------------------------------------------------------------------------------

struct SweepFlags : MonteCarloFlags {
  std::string key = "uav.energy_j";
  std::string values = "10000:40000:5000";
  std::vector<Approach> approaches{Approach::tradeoff, Approach::comm_only, Approach::sensing_only,
                                   Approach::straight};
  std::string shard;          // "i/n"; empty: the Slurm job array's task, else the whole sweep
  bool common_noise = false;  // every point takes the base seed (common random numbers)
};

SweepShard parse_shard(const std::string& text) {
  int i = 0, n = 0;
  char slash = 0;
  std::istringstream is(text);
  if (!(is >> i >> slash >> n) || slash != '/' || n < 1 || i < 1 || i > n || !is.eof()) {
    throw UsageError("--shard = '" + printable(text) + "': expected i/n with 1 <= i <= n");
  }
  return {i, n};
}

// Keys that every point of a sweep shares whatever the key says, so a sweep over them would
// be ignored: refused with the flag that sets them.
void check_sweepable(const std::string& key, const SweepFlags& f) {
  if (key == "estimation.seed" && f.mission.seed) {
    throw UsageError(fmt::format(
        "--key estimation.seed with --seed {}: --seed gives every point its base seed, so the "
        "key would not vary; drop --seed to sweep the scenario's seed",
        *f.mission.seed));
  }
  if (key == "estimation.runs") {
    throw UsageError(
        "--key estimation.runs: a sweep runs every point --runs times (default: the base "
        "scenario's estimation.runs), so the key cannot vary between points; run one sweep per "
        "run count, or give --runs");
  }
}

// Everything that changes a sweep's results, for the sweep id of its shard files (so that
// merge refuses shards of different sweeps). Not --threads, --quiet or --out.
std::string sweep_description(const SweepFlags& f, const Scenario& base,
                              const std::vector<std::string>& values, int runs) {
  std::string d = scenario_to_json(base).dump();
  d += "\nkey=" + f.key + "\nruns=" + std::to_string(runs) +
       "\nn_total=" + std::to_string(f.n_total) + "\nvalues=";
  for (const std::string& v : values) d += v + ",";
  d += "\napproaches=";
  for (const Approach a : f.approaches) d += fmt::format("{},", a);
  // --eta and --method are key flags: already in the scenario (design.eta, design.method).
  const MissionFlags& m = f.mission;
  d += fmt::format("\nseed={}\nlimited_memory={}\ncommon_noise={}",
                   m.seed ? std::to_string(*m.seed) : "-", m.limited_memory, f.common_noise);
  // Only when given, so that the ids of sweeps without it stay those they had.
  if (m.time_limit_s) d += fmt::format("\ntime_limit_s={:.17g}", *m.time_limit_s);
  return d;
}

// The shard to run: --shard, else the Slurm job array's task, else the whole sweep.
SweepShard resolve_shard(const std::string& flag, std::string& note) {
  if (!flag.empty()) {  // the array variables are not even parsed
    const SweepShard s = parse_shard(flag);
    if (std::getenv("SLURM_ARRAY_TASK_ID") != nullptr) {
      note = "--shard " + flag + " given; the Slurm job array variables are ignored";
    }
    return s;
  }
  const auto slurm = slurm_array_shard([](const char* n) { return std::getenv(n); });
  if (slurm) {
    note = fmt::format("shard {}/{} from the Slurm job array ({})", slurm->shard.index,
                       slurm->shard.count, slurm->description);
    return slurm->shard;
  }
  return {1, 1};
}

std::vector<SweepRow> read_shard_files(const std::vector<std::string>& files,
                                       std::vector<std::pair<std::string, SweepShardFile>>& out) {
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw UsageError(file + ": cannot be opened");
    out.emplace_back(file, read_sweep_shard(in, file));
  }
  return merge_sweep_shards(out);
}

// sweep.csv, then sweep.png: one series per approach, sensing (MSE and CRB), rate and hovering
// points against the value. Values were checked to be numbers when read or given.
void write_sweep(const std::string& key, const std::vector<SweepRow>& rows,
                 const std::filesystem::path& dir) {
  const std::string csv = sweep_csv(rows);
  std::map<std::string, Series> mse, crb, rate, hovers;
  std::vector<std::string> order;
  for (const SweepRow& r : rows) {
    const std::string name = fmt::format("{} ({})", r.approach, r.method);
    if (!mse.count(name)) order.push_back(name);
    double x = 0.0;
    std::from_chars(r.value.data(), r.value.data() + r.value.size(), x);
    const auto add = [&](std::map<std::string, Series>& m, const std::string& label, double y) {
      Series& s = m[name];
      s.name = label;
      s.x.push_back(x);
      s.y.push_back(y);
    };
    add(mse, name + " MSE", r.summary.mse_m2);
    add(crb, name + " CRB", r.summary.crb_m2_mean);
    add(rate, name, r.summary.rate_avg_bps_mean / 1e6);
    add(hovers, name, r.summary.hover_points_mean);
  }
  ResultFiles files({dir / "sweep.csv", dir / "sweep.png"});
  files.write(dir / "sweep.csv", csv);
  Panel sensing{"Sensing: MSE of the MLE and CRB", "m^2", true, {}};
  Panel comm{"Communication: mean rate", "Mbit/s", false, {}};
  Panel hover{"Hovering points", "count", false, {}};
  for (const std::string& n : order) {
    sensing.series.push_back(mse[n]);
    sensing.series.push_back(crb[n]);
    comm.series.push_back(rate[n]);
    hover.series.push_back(hovers[n]);
  }
  plot_panels({sensing, comm, hover}, key, dir / "sweep.png");
  files.commit();
}

}  // namespace

Command add_montecarlo_command(CLI::App& root) {
  auto f = std::make_shared<MonteCarloFlags>();
  CLI::App* cmd =
      root.add_subcommand("montecarlo", "Monte Carlo over missions (fresh noise per run)");
  add_monte_carlo_flags(*cmd, *f);
  add_mission_flags(*cmd, f->mission, f->scenario, true);
  cmd->add_option("--out", f->out, "Output folder: summary.json, runs.csv")
      ->check(non_empty_path())
      ->capture_default_str();
  cmd->footer(budget_line("montecarlo"));
  return {cmd, [f] {
            const Scenario s = load_scenario(f->scenario);
            MissionOptions o = mission_options(s, f->mission);
            o.total_waypoints = f->n_total;
            check_mission_flags(s, o, "--n-total");
            const int runs = f->runs > 0 ? f->runs : s.estimation.runs;
            check_budget("montecarlo", fmt::format("{} runs", runs), runs, "lower --runs");
            ProgressReporter progress(runs, {.label = "montecarlo", .quiet = f->quiet});
            const MonteCarloResult r = run_monte_carlo(s, o, runs, f->threads, &progress);
            const std::filesystem::path dir(f->out);
            nlohmann::json j = summary_json(r.summary);
            j["approach"] = name_of(o.approach);
            j["method"] = o.method;
            j["eta"] = r.eta;
            j["seed"] = o.seed;
            j["scenario"] = scenario_to_json(s);
            ResultFiles files({dir / "summary.json", dir / "runs.csv"});
            files.write(dir / "summary.json", j.dump(2) + "\n");
            files.write(dir / "runs.csv", runs_csv(r.rows));
            files.commit();
            const MonteCarloSummary& m = r.summary;
            // One line with every mean over all runs and its 95% bootstrap interval (the
            // first line's layout is what scripts/compare_baseline.sh reads), then the means
            // over the successful runs when some runs failed.
            std::cout << fmt::format(
                "{} runs of {} ({}): MSE {:.6g} m^2 {} (grid {:.6g}), mean CRB {:.6g} m^2 {}, "
                "MSE/CRB {:.4g} {}, mean rate {:.6g} bit/s {}, mean energy {:.1f} J, {} solver "
                "failures, {} runs infeasible (rate floor / CRB cap not met), {} successful; "
                "[95% bootstrap CI over all runs]\n",
                m.runs, o.approach, o.method, m.mse_m2, ci_text(m.mse_m2_ci), m.grid_mse_m2,
                m.crb_m2_mean, ci_text(m.crb_m2_mean_ci), m.mse_over_crb,
                ci_text(m.mse_over_crb_ci), m.rate_avg_bps_mean, ci_text(m.rate_avg_bps_mean_ci),
                m.energy_j_mean, m.solver_failures, m.infeasible_runs, m.successful_runs);
            if (m.successful_runs < m.runs) {
              std::cout << fmt::format(
                  "  over the {} successful runs: MSE {:.6g} m^2, mean CRB {:.6g} m^2, MSE/CRB "
                  "{:.4g}, mean rate {:.6g} bit/s\n",
                  m.successful_runs, m.mse_m2_successful, m.crb_m2_mean_successful,
                  m.mse_over_crb_successful, m.rate_avg_bps_mean_successful);
            }
            if (m.gross_error_runs > 0) {
              std::cout << fmt::format(
                  "  {} runs with a gross error (squared error > {:g} x their CRB, e.g. the "
                  "mirror image); MSE without them {:.6g} m^2\n",
                  m.gross_error_runs, kGrossErrorFactor, m.mse_m2_without_gross);
            }
            std::cout << "  results in " << dir.string() << "/\n";
            return m.solver_failures + m.infeasible_runs > 0 ? kExitSolverFailure : kExitOk;
          }};
}

Command add_sweep_command(CLI::App& root) {
  auto f = std::make_shared<SweepFlags>();
  CLI::App* cmd = root.add_subcommand(
      "sweep", "Monte Carlo over the values of one scenario key, for several approaches");
  add_monte_carlo_flags(*cmd, *f);
  add_mission_flags(*cmd, f->mission, f->scenario, false);
  cmd->add_option("--key", f->key, "Scenario key to sweep")->capture_default_str();
  cmd->add_option("--values", f->values, "Values: a,b,c or first:last:step")->capture_default_str();
  add_enum_list_option(*cmd, "--approaches", f->approaches, "Approaches to compare")
      ->default_str("[" + names_of_list(f->approaches) + "]");
  cmd->add_option("--shard", f->shard,
                  "Run only part i of n (i/n); default: the Slurm job array task's "
                  "(SLURM_ARRAY_TASK_ID/_MIN/_MAX), else all");
  cmd->add_flag("--common-noise", f->common_noise,
                "Every point takes the base seed (common random numbers, for a paired comparison "
                "of the points); default: each point its own seed from the base seed, the key, "
                "the value and the approach (independent samples)");
  cmd->add_option("--out", f->out, "Output folder: sweep.csv and sweep.png (or a shard's CSV)")
      ->check(non_empty_path());
  cmd->footer(budget_line("sweep"));
  return {
      cmd, [f] {
        // Parse and check everything (values, shard, every point's scenario) before the
        // first (long) run and before any file is written.
        const Scenario base = load_scenario(f->scenario);
        try {
          scenario_value(base, f->key);
        } catch (const UnknownKeyError& e) {
          throw UsageError(std::string("--key: ") + e.what());
        }
        check_sweepable(f->key, *f);
        for (const KeyFlag& k : f->scenario.key_flags) {
          if (k.key == f->key)
            throw UsageError(fmt::format(
                "{} sets {}, the key this sweep varies (--key); give one of them", k.flag, k.key));
        }
        const auto values = parse_values(f->values);
        check_numeric(f->key, values);
        // The budget before the points' scenarios are made and checked (cheap, but 1000 of them).
        const int runs = f->runs > 0 ? f->runs : base.estimation.runs;
        check_budget("sweep",
                     fmt::format("{} values x {} approaches x {} runs", values.size(),
                                 f->approaches.size(), runs),
                     static_cast<double>(values.size()) * f->approaches.size() * runs,
                     "sweep fewer values, approaches or runs");
        std::string shard_note;
        const SweepShard shard = resolve_shard(f->shard, shard_note);
        std::vector<Scenario> scenarios;
        for (const std::string& v : values) {
          Scenario s = base;
          try {
            apply_override(s, f->key + "=" + v);
            validate_scenario(s);
          } catch (const ScenarioError& e) {
            throw UsageError("--values item '" + printable(v) + "': " + e.what());
          }
          for (const Approach a : f->approaches) {
            MissionFlags mf = f->mission;
            mf.approach = a;
            MissionOptions o = mission_options(s, mf);
            o.total_waypoints = f->n_total;
            check_mission_flags(s, o, "--n-total");
          }
          scenarios.push_back(s);
        }
        const int points = static_cast<int>(values.size() * f->approaches.size());
        if (!shard_note.empty()) std::cout << shard_note << "\n" << std::flush;
        std::vector<SweepRow> rows;
        int failures = 0;
        for (int p = 0; p < points; ++p) {
          if (!in_shard(p, shard)) continue;
          const std::size_t vi = p / f->approaches.size(), ai = p % f->approaches.size();
          MissionFlags mf = f->mission;
          mf.approach = f->approaches[ai];
          MissionOptions o = mission_options(scenarios[vi], mf);
          o.total_waypoints = f->n_total;
          if (!f->common_noise) {
            double value = 0.0;  // checked to read whole by check_numeric
            std::from_chars(values[vi].data(), values[vi].data() + values[vi].size(), value);
            o.seed = point_seed(o.seed, f->key, value, name_of(o.approach));
          }
          ProgressReporter progress(
              runs, {.label = fmt::format("sweep point {}/{} ({} = {}, {})", p + 1, points, f->key,
                                          values[vi], o.approach),
                     .quiet = f->quiet});
          const MonteCarloResult r = run_monte_carlo(scenarios[vi], o, runs, f->threads, &progress);
          failures += r.summary.solver_failures + r.summary.infeasible_runs;
          rows.push_back({.point = p,
                          .key = f->key,
                          .value = values[vi],
                          .approach = o.approach,
                          .method = o.method,
                          .eta = r.eta,
                          .seed = o.seed,
                          .summary = r.summary});
        }
        const std::filesystem::path dir(f->out.empty() ? "results/sweep" : f->out);
        if (shard.count == 1) {
          write_sweep(f->key, rows, dir);
          std::cout << "sweep of " << f->key << ": " << points << " points x " << runs
                    << " runs; results in " << dir.string() << "/sweep.csv and sweep.png\n";
        } else {
          const ShardRecord record{shard, points,
                                   sweep_id(sweep_description(*f, base, values, runs))};
          const std::string name = shard_file_name(shard);
          write_file_atomically(dir / name, sweep_shard_csv(record, rows));
          std::cout << "shard " << shard.index << "/" << shard.count << " of sweep "
                    << record.sweep_id << ": " << rows.size() << " of " << points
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
  cmd->add_option("shards", *files, "Shard CSV files written by isac sweep --shard (all n of them)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", *out, "Output folder")->capture_default_str();
  return {cmd, [files, out] {
            // Every shard is read and checked (complete, one sweep, none missing or twice)
            // before sweep.csv is written.
            std::vector<std::pair<std::string, SweepShardFile>> shards;
            const std::vector<SweepRow> rows = read_shard_files(*files, shards);
            write_sweep(rows.empty() ? std::string("value") : rows.front().key, rows, *out);
            std::cout << "merged " << shards.size() << " shards of sweep "
                      << shards.front().second.record.sweep_id << ", " << rows.size()
                      << " points; results in " << *out << "/sweep.csv and sweep.png\n";
            return kExitOk;
          }};
}

}  // namespace isac::app
