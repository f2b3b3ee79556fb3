// `isac pareto`: the CRB-rate fronts (rate floor, CRB cap) of the first stage or of whole
// missions (estimation/studies/pareto.hpp), with the weighted-sum designs of every scaling, as
// pareto.csv and pareto.png.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "budget.hpp"
#include "cli_common.hpp"
#include "isac/estimation/studies/pareto.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/printable.hpp"
#include "list_flags.hpp"
#include "output.hpp"

namespace isac::app {

namespace {

struct ParetoFlags {
  ScenarioFlags scenario;
  std::string scope = "stage";
  std::vector<DesignObjective> fronts = pareto_bounds();
  int points = 9;
  std::string etas;  // "a,b,c"; empty: the default weights
  std::optional<int> runs;
  std::optional<std::uint64_t> seed;
  std::optional<double> end_slack;
  int threads = 1;
  bool limited_memory = false;
  std::optional<double> time_limit_s;
  std::string out = "results/pareto";
};

bool plot_fronts(const ParetoResult& r, const std::filesystem::path& png) {
  const bool mission = r.scope == "mission";
  Panel panel{mission ? "CRB-rate fronts of whole missions (mean over runs) and weighted sums"
                      : "CRB-rate fronts of stage 1 and weighted sums",
              mission ? "CRB at the true target (m^2)" : "CRB~ (m^2)",
              true,
              {}};
  for (const ParetoFront& f : r.fronts) {
    Series s{fmt::format("front ({})", f.bound), {}, {}};
    for (const ParetoPoint& p : f.points) {
      if (p.infeasible) continue;
      s.x.push_back(p.rate_avg_bps / 1e6);
      s.y.push_back(p.crb_m2);
    }
    panel.series.push_back(s);
  }
  for (const ObjectiveScaling scaling : values_of<ObjectiveScaling>()) {
    Series s{fmt::format("weighted:{}", scaling), {}, {}};
    for (const ParetoPoint& p : r.weighted) {
      if (p.kind != s.name) continue;
      s.x.push_back(p.rate_avg_bps / 1e6);
      s.y.push_back(p.crb_m2);
    }
    panel.series.push_back(s);
  }
  for (const ParetoFront& f : r.fronts) {
    if (f.knee < 0) continue;
    const ParetoPoint& k = f.points[static_cast<std::size_t>(f.knee)];
    panel.series.push_back({fmt::format("knee ({})", f.bound), {k.rate_avg_bps / 1e6}, {k.crb_m2}});
  }
  return plot_panels({panel}, "mean rate (Mbit/s)", png);
}

// Flags that only mean something for whole missions, refused by name for a stage.
void check_scope(const ParetoFlags& f) {
  if (f.scope == "mission") return;
  const auto refuse = [&](const std::string& flag, const std::string& value) {
    throw UsageError(fmt::format(
        "{} {}: needs --scope mission (a stage design has no measurement noise to repeat)", flag,
        value));
  };
  if (f.runs) refuse("--runs", std::to_string(*f.runs));
  if (f.seed) refuse("--seed", std::to_string(*f.seed));
  if (f.end_slack)
    throw UsageError(
        fmt::format("--end-slack {}: needs --scope mission (a stage front's ends are "
                    "the weighted designs at eta 1 and 0)",
                    *f.end_slack));
}

}  // namespace

Command add_pareto_command(CLI::App& root) {
  auto f = std::make_shared<ParetoFlags>();
  CLI::App* cmd = root.add_subcommand(
      "pareto",
      "Trace the CRB-rate fronts of stage 1 or of whole missions (rate-floor and CRB-cap "
      "designs between the sensing-only and the comm-only design) beside the weighted designs of "
      "every design.scaling; mark the knees");
  add_scenario_flags(*cmd, f->scenario);
  add_design_flags(*cmd, f->scenario);
  add_key_flag(*cmd, f->scenario, "--n", "design.n_stage",
               "Waypoints of a stage (default: design.n_stage); energy from uav.energy_j");
  cmd->add_option("--scope", f->scope,
                  "stage: the first stage's designs; mission: whole missions (Monte Carlo "
                  "points of --runs missions with measurement noise)")
      ->check(CLI::IsMember({"stage", "mission"}))
      ->capture_default_str();
  add_enum_list_option(*cmd, "--fronts", f->fronts,
                       "Fronts to trace: rate-floor, crb-cap (default both)", pareto_bounds());
  cmd->add_option("--points", f->points, "Points of each front K, including both ends (>= 2)")
      ->check(integer_in(2, 1000))
      ->capture_default_str();
  cmd->add_option("--etas", f->etas,
                  "Weights of the weighted points in [0, 1], comma-separated, each once "
                  "(default 0,0.1,...,1)");
  cmd->add_option("--runs", f->runs,
                  fmt::format("--scope mission: missions per point, 1 to {} (default 1)", kMaxRuns))
      ->check(integer_in(1, kMaxRuns));
  cmd->add_option("--seed", f->seed,
                  "--scope mission: base seed, point i uses task_seed(seed, i) (default: "
                  "estimation.seed)")
      ->check(seed_value());
  cmd->add_option("--end-slack", f->end_slack,
                  "--scope mission: the ends completed lexicographically, the most rate at a "
                  "CRB~ within (1 + slack) x the sensing-only design's and the least CRB~ at a "
                  "rate within (1 - slack) x the comm-only design's, stage by stage; 0: the "
                  "weighted ends, eta 1 and 0 (the default)")
      ->check(number_in(0.0, kMaxEndSlack));
  cmd->add_option("--threads", f->threads,
                  fmt::format("--scope mission: worker processes, 0 to {} (default 1: this "
                              "process; 0: one per core)",
                              kMaxWorkers))
      ->check(integer_in(0, kMaxWorkers))
      ->capture_default_str();
  cmd->add_flag("--limited-memory", f->limited_memory,
                "direct: limited-memory quasi-Newton instead of the exact Hessian");
  add_time_limit_flag(*cmd, f->time_limit_s);
  cmd->add_option("--out", f->out, "Output folder: pareto.csv, pareto.png")
      ->check(non_empty_path())
      ->capture_default_str();
  cmd->footer(budget_line("pareto"));
  return {
      cmd, [f] {
        check_scope(*f);
        const std::vector<double> etas = parse_etas(f->etas);
        const std::vector<DesignObjective> fronts = f->fronts;
        for (std::size_t i = 0; i < fronts.size(); ++i) {
          if (std::find(fronts.begin(), fronts.begin() + i, fronts[i]) != fronts.begin() + i)
            throw UsageError(
                fmt::format("--fronts: {} is given twice; each front once", fronts[i]));
        }
        const Scenario s = load_scenario(f->scenario);
        const int runs = f->scope == "mission" ? f->runs.value_or(1) : 1;
        const std::size_t n_etas = f->etas.empty() ? 11 : etas.size();
        const double points = 2.0 + static_cast<double>(fronts.size()) * (f->points - 2) +
                              static_cast<double>(values_of<ObjectiveScaling>().size() * n_etas);
        check_budget("pareto",
                     fmt::format("(2 + {} fronts x ({} points - 2) + {} etas x 3 scalings) x {} "
                                 "runs",
                                 fronts.size(), f->points, n_etas, runs),
                     points * runs, "lower --points, --runs or the number of --etas");
        ParetoOptions o;
        o.points = f->points;
        o.etas = etas;
        o.bounds = fronts;
        o.method = s.design.method;
        o.design = design_options(s, f->limited_memory, f->time_limit_s);
        ParetoResult r;
        if (f->scope == "mission") {
          MissionFlags mf;
          mf.seed = f->seed;
          mf.limited_memory = f->limited_memory;
          mf.time_limit_s = f->time_limit_s;
          const MissionOptions m = mission_options(s, mf);
          o.runs = f->runs.value_or(1);
          o.threads = f->threads;
          if (f->end_slack) o.end_slack = *f->end_slack;
          r = trace_mission_front(s, m, o);
        } else {
          std::vector<Vec2> truth;
          for (const TargetParams& t : fleet_of(s).targets) truth.push_back(t.position);
          r = trace_stage_front(first_fleet_stage(s), truth, o);
        }
        const std::filesystem::path dir(f->out);
        std::vector<std::filesystem::path> outputs{dir / "pareto.csv", dir / "pareto.png"};
        if (r.scope == "mission") outputs.push_back(dir / "pareto_runs.csv");
        ResultFiles files(outputs);
        files.write(dir / "pareto.csv", pareto_csv(r));
        if (r.scope == "mission") files.write(dir / "pareto_runs.csv", pareto_runs_csv(r));
        plot_fronts(r, dir / "pareto.png");
        files.commit();
        // A stage front has no missions: a pareto_runs.csv left by an earlier mission front in
        // this folder is not this result's, so it goes.
        if (r.scope != "mission") {
          std::error_code ignored;
          std::filesystem::remove(dir / "pareto_runs.csv", ignored);
        }
        int failures = 0;
        int infeasible = 0;
        for (const ParetoFront& front : r.fronts) {
          for (const ParetoPoint& p : front.points) {
            failures += p.success ? 0 : 1;
            infeasible += p.infeasible ? 1 : 0;
          }
        }
        for (const ParetoPoint& p : r.weighted) failures += p.success ? 0 : 1;
        const std::string what =
            r.scope == "mission"
                ? fmt::format("whole missions ({} runs a point, {})", o.runs, o.method)
                : fmt::format("stage 1 ({} waypoints, {})", s.design.n_stage, o.method);
        for (const ParetoFront& front : r.fronts) {
          const ParetoPoint& a = front.points.front();
          const ParetoPoint& b = front.points.back();
          std::cout << fmt::format(
              "{} front of {}: {} points from {:.6g} m^2 at {:.6g} bit/s (sensing-only) to "
              "{:.6g} m^2 at {:.6g} bit/s (comm-only)\n",
              front.bound, what, front.points.size(), a.crb_m2, a.rate_avg_bps, b.crb_m2,
              b.rate_avg_bps);
          if (front.knee >= 0) {
            const ParetoPoint& kp = front.points[static_cast<std::size_t>(front.knee)];
            std::cout << fmt::format(
                "  knee: {:.6g} m^2 at {:.6g} bit/s{}\n", kp.crb_m2, kp.rate_avg_bps,
                std::isnan(kp.mse_m2) ? std::string() : fmt::format(", MSE {:.6g} m^2", kp.mse_m2));
          }
        }
        std::cout << fmt::format(
                         "  {} weighted points; {} points without success, {} front points "
                         "missed their bound\n",
                         r.weighted.size(), failures, infeasible)
                  << "  results in " << dir.string() << "/\n";
        return failures > 0 ? kExitSolverFailure : kExitOk;
      }};
}

}  // namespace isac::app
