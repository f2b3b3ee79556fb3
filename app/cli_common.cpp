#include "cli_common.hpp"

#include <fmt/format.h>

#include "isac/problems/scenario_io.hpp"
#include "isac/problems/solver_catalog.hpp"
#include "isac/solvers/solver_registry.hpp"
#include "isac/solvers/stage_design.hpp"

namespace isac::app {

void add_scenario_flags(CLI::App& cmd, ScenarioFlags& flags) {
  cmd.add_option("--scenario", flags.file, "Scenario file (TOML); default: the embedded default")
      ->check(CLI::ExistingFile);
  cmd.add_option("--set", flags.sets,
                 "Override a scenario key, e.g. --set uav.energy_j=20000 (repeatable)")
      ->take_all();
}

Scenario load_scenario(const ScenarioFlags& flags) {
  return isac::load_scenario(flags.file, flags.sets);
}

void add_mission_flags(CLI::App& cmd, MissionFlags& flags, bool with_approach) {
  if (with_approach) {
    cmd.add_option("--approach", flags.approach,
                   "tradeoff | comm-only | sensing-only | straight | one-stage")
        ->check(CLI::IsMember(mission_approaches()));
  }
  cmd.add_option("--eta", flags.eta, "Weight of the CRB in [0, 1] (default: design.eta)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--method", flags.method,
                 "sca | direct | sca+direct (SCA, then direct from its solution; the better "
                 "is kept) (default: design.method)")
      ->check(CLI::IsMember(stage_designer_names()));
  cmd.add_option("--solver", flags.solver,
                 "NLP solver of the method (isac solvers lists them) (default: design.solver)")
      ->check(CLI::IsMember(solver_names()));
  cmd.add_option("--seed", flags.seed, "Measurement-noise seed (default: estimation.seed)");
  cmd.add_flag("--limited-memory", flags.limited_memory,
               "direct: limited-memory quasi-Newton instead of the exact Hessian");
}

MissionOptions mission_options(const Scenario& s, const MissionFlags& flags) {
  MissionOptions o;
  o.approach = flags.approach;
  o.eta = flags.eta.value_or(s.design.eta);
  o.method = flags.method.value_or(s.design.method);
  o.seed = flags.seed.value_or(static_cast<std::uint64_t>(s.estimation.seed));
  o.design.exact_hessian = !flags.limited_memory;
  o.design.solver = flags.solver.value_or(s.design.solver);
  const std::vector<std::string> starts = split_list(s.design.starts);
  if (starts != std::vector<std::string>{"auto"}) o.design.starts = starts;
  return o;
}

std::string solver_list() {
  std::string out;
  for (const SolverEntry& e : solver_catalog()) {
    const std::string name(e.name);
    out += fmt::format("{:<14} {}{}\n", name, e.description,
                       solver_available(name) ? "" : " (not in this build)");
  }
  return out;
}

std::string mission_summary(const MissionResult& r) {
  int iterations = 0;
  double solve_s = 0.0;
  for (const StageRecord& s : r.stages) {
    iterations += s.design.iterations;
    solve_s += s.design.solve_s;
  }
  return fmt::format(
      "{} (eta {}, {}): {} stages, {} waypoints, {} hovering points\n"
      "  CRB {:.6g} m^2 at the true target, estimate error {:.4g} m (grid {:.4g} m)\n"
      "  mean rate {:.6g} bit/s, energy {:.1f} J, {} design iterations, {:.3f} s",
      r.approach, r.eta, r.method, r.stages.size(), r.waypoints.size(), r.hover_indices.size(),
      r.metrics.crb_m2, r.metrics.estimate_error_m, r.metrics.grid_estimate_error_m,
      r.metrics.rate_avg_bps, r.metrics.energy_j, iterations, solve_s);
}

}  // namespace isac::app
