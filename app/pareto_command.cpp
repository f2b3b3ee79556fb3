// `isac pareto`: the CRB-rate front of the first stage (estimation/pareto.hpp), with the
// weighted-sum designs of every scaling, as pareto.csv and pareto.png.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "isac/estimation/pareto.hpp"
#include "isac/problems/scenario_io.hpp"
#include "output.hpp"

namespace isac::app {

namespace {

struct ParetoFlags {
  ScenarioFlags scenario;
  std::optional<std::string> method;
  int n = 0;
  int points = 9;
  std::vector<double> etas;
  std::string out = "results/pareto";
};

bool plot_front(const ParetoResult& r, const std::filesystem::path& png) {
  Panel panel{
      "CRB-rate front of stage 1 (rate-floor designs) and weighted sums", "CRB~ (m^2)", true, {}};
  Series front{"front (rate floor)", {}, {}};
  for (const ParetoPoint& p : r.front) {
    if (p.infeasible) continue;
    front.x.push_back(p.rate_avg_bps / 1e6);
    front.y.push_back(p.crb_m2);
  }
  panel.series.push_back(front);
  for (const std::string& scaling : objective_scalings()) {
    Series s{"weighted:" + scaling, {}, {}};
    for (const ParetoPoint& p : r.weighted) {
      if (p.kind != s.name) continue;
      s.x.push_back(p.rate_avg_bps / 1e6);
      s.y.push_back(p.crb_m2);
    }
    panel.series.push_back(s);
  }
  if (r.knee >= 0) {
    const ParetoPoint& k = r.front[static_cast<std::size_t>(r.knee)];
    panel.series.push_back({"knee", {k.rate_avg_bps / 1e6}, {k.crb_m2}});
  }
  return plot_panels({panel}, "mean rate (Mbit/s)", png);
}

}  // namespace

Command add_pareto_command(CLI::App& root) {
  auto f = std::make_shared<ParetoFlags>();
  CLI::App* cmd = root.add_subcommand(
      "pareto",
      "Trace the CRB-rate front of stage 1 (rate-floor designs from the sensing-only to the "
      "comm-only design, each warm-started from its neighbour) beside the weighted designs of "
      "every design.scaling; mark the knee");
  add_scenario_flags(*cmd, f->scenario);
  cmd->add_option("--method", f->method,
                  "Stage designer: sca, direct or sca+direct "
                  "(default: design.method)");
  cmd->add_option("--n", f->n, "Waypoints (default: design.n_stage); energy from uav.energy_j")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--points", f->points, "Front points K, including both ends (>= 2)")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  cmd->add_option("--etas", f->etas, "Weights of the weighted points (default 0,0.1,...,1)")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--out", f->out, "Output folder: pareto.csv, pareto.png")->capture_default_str();
  return {cmd, [f] {
            const Scenario s = load_scenario(f->scenario);
            const ModelConstants k = ModelConstants::from(s);
            StageSetup setup = first_stage_setup(s);
            if (f->n > 0) setup.n_waypoints = f->n;
            ParetoOptions o;
            o.points = f->points;
            o.etas = f->etas;
            o.method = f->method.value_or(s.design.method);
            o.design = design_options(s, false);
            o.true_target = s.scene.target;
            const ParetoResult r = trace_stage_front(k, setup, o);
            const std::filesystem::path dir(f->out);
            write_file_atomically(dir / "pareto.csv", pareto_csv(r));
            plot_front(r, dir / "pareto.png");
            int failures = 0;
            for (const ParetoPoint& p : r.front) failures += p.success ? 0 : 1;
            for (const ParetoPoint& p : r.weighted) failures += p.success ? 0 : 1;
            const ParetoPoint& a = r.front.front();
            const ParetoPoint& b = r.front.back();
            std::cout << fmt::format(
                "front of stage 1 ({} waypoints, {}): {} points from {:.6g} m^2 at {:.6g} bit/s "
                "(sensing-only) to {:.6g} m^2 at {:.6g} bit/s (comm-only)\n",
                setup.n_waypoints, o.method, r.front.size(), a.crb_m2, a.rate_avg_bps, b.crb_m2,
                b.rate_avg_bps);
            if (r.knee >= 0) {
              const ParetoPoint& kp = r.front[static_cast<std::size_t>(r.knee)];
              std::cout << fmt::format("  knee: {:.6g} m^2 at {:.6g} bit/s\n", kp.crb_m2,
                                       kp.rate_avg_bps);
            }
            std::cout << fmt::format("  {} weighted points, {} designs without success\n",
                                     r.weighted.size(), failures)
                      << "  results in " << dir.string() << "/\n";
            return failures > 0 ? kExitSolverFailure : kExitOk;
          }};
}

}  // namespace isac::app
