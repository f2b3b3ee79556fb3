#include "cli_common.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>

#include "isac/design/design_keys.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/solvers/solver_catalog.hpp"
#include "isac/solvers/solver_registry.hpp"
#include "isac/support/printable.hpp"

namespace isac::app {

void add_scenario_flags(CLI::App& cmd, ScenarioFlags& flags) {
  cmd.add_option("--scenario", flags.file, "Scenario file (TOML); default: the embedded default")
      ->check(CLI::ExistingFile);
  cmd.add_option("--set", flags.sets,
                 "Override a scenario key, e.g. --set uav.energy_j=20000, or a fleet element's, "
                 "--set 'uav[1].energy_j=20000' (0-based; repeatable)")
      ->take_all();
}

void add_key_flag(CLI::App& cmd, ScenarioFlags& flags, const std::string& flag,
                  const std::string& key, const std::string& help) {
  cmd.add_option_function<std::string>(
      flag,
      [&flags, flag, key](const std::string& v) {
        flags.key_flags.push_back({flag, key, v});
      },
      help + " (sets " + key + "; its rules apply)");
}

Scenario load_scenario(const ScenarioFlags& flags) {
  Scenario s = isac::load_scenario(flags.file, flags.sets);
  // The scenario was valid before each flag, so an error after it is the flag's.
  for (const KeyFlag& f : flags.key_flags) {
    try {
      apply_override(s, f.key + "=" + f.value);
      validate_scenario(s);
      if (f.key == "design.solver") check_design_solver(s);
    } catch (const ScenarioError& e) {
      throw UsageError(fmt::format("{} {}: {}", f.flag, printable(f.value), e.what()));
    }
  }
  // The solver catalog lives with the solvers, above the scenario layer's own checks.
  check_design_solver(s);
  return s;
}

namespace {

// `text` read whole by std::from_chars (no spaces, no '+', no hex, no trailing characters).
template <class T>
std::optional<T> read_whole(const std::string& text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [stop, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || stop != end) return std::nullopt;
  return value;
}

}  // namespace

std::optional<double> read_number(const std::string& text) {
  const std::optional<double> x = read_whole<double>(text);
  if (x && std::isfinite(*x)) return x;
  return std::nullopt;
}

CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const std::optional<long long> n = read_whole<long long>(text);
        if (n && *n >= lo && *n <= hi) return {};
        return fmt::format("expected an integer from {} to {}, not '{}'", lo, hi, printable(text));
      },
      fmt::format("INT in [{}, {}]", lo, hi));
}

CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (read_whole<std::uint64_t>(text)) return {};
        return fmt::format(
            "expected an integer from 0 to {} (a seed is a 64-bit unsigned integer), "
            "not '{}'",
            std::numeric_limits<std::uint64_t>::max(), printable(text));
      },
      "UINT64");
}

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? "expected a path, not ''" : std::string();
      },
      "PATH");
}

CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const std::optional<double> x = read_whole<double>(text);
        if (x && std::isfinite(*x) && *x >= lo && *x <= hi) return {};
        return fmt::format("expected a number from {} to {}, not '{}'", lo, hi, printable(text));
      },
      fmt::format("NUMBER in [{}, {}]", lo, hi));
}

void add_design_flags(CLI::App& cmd, ScenarioFlags& scenario) {
  add_key_flag(
      cmd, scenario, "--method", "design.method",
      "sca | direct | sca+direct (SCA, then direct from its solution; the better is kept)");
  add_key_flag(cmd, scenario, "--solver", "design.solver",
               "NLP solver of the method (isac solvers lists them; nlopt-mma and nlopt-ccsaq are "
               "slow: minutes per stage design, up to --time-limit)");
}

void add_mission_flags(CLI::App& cmd, MissionFlags& flags, ScenarioFlags& scenario,
                       bool with_approach) {
  if (with_approach) {
    add_enum_option(cmd, "--approach", flags.approach, names_text<Approach>(" | "));
  }
  add_key_flag(cmd, scenario, "--eta", "design.eta", "Weight of the CRB in [0, 1]");
  add_design_flags(cmd, scenario);
  cmd.add_option("--seed", flags.seed,
                 "Measurement-noise seed, 0 to 2^64 - 1 (default: estimation.seed)")
      ->check(seed_value());
  cmd.add_flag("--limited-memory", flags.limited_memory,
               "direct: limited-memory quasi-Newton instead of the exact Hessian");
  add_time_limit_flag(cmd, flags.time_limit_s);
}

void check_limited_memory(const Scenario& s, bool limited_memory) {
  if (!limited_memory) return;
  if (s.design.method == "sca") {
    throw UsageError(
        "--limited-memory applies to the direct NLP (design.method = direct or sca+direct), "
        "not to design.method = sca, whose subproblems are convex with their exact Hessian");
  }
  if (s.design.solver != "ipopt") {
    throw UsageError(fmt::format(
        "--limited-memory applies to the solver ipopt only, not to design.solver = {} ({})",
        printable(s.design.solver),
        s.design.solver == "ipopt-lbfgs" ? "limited memory already"
                                         : "its algorithm uses no Hessian"));
  }
}

void add_time_limit_flag(CLI::App& cmd, std::optional<double>& seconds) {
  cmd.add_option("--time-limit", seconds,
                 fmt::format("Time limit of one solve, s, 0.01 to {:g} (default {:g}; NLopt's "
                             "mma and ccsaq may need more on large stages)",
                             kMaxSolveTimeLimitS, kDefaultSolveTimeLimitS))
      ->check(number_in(0.01, kMaxSolveTimeLimitS));
}

DesignOptions design_options(const Scenario& s, bool limited_memory,
                             std::optional<double> time_limit_s) {
  check_limited_memory(s, limited_memory);
  DesignOptions d;
  d.exact_hessian = !limited_memory;
  d.solver = s.design.solver;  // --solver is a key flag: already in the scenario
  const std::vector<std::string> starts = split_list(s.design.starts);
  if (starts != std::vector<std::string>{"auto"}) d.starts = starts;
  // Without the flag make_solver applies its default limit.
  if (time_limit_s) d.solver_options[solver_time_limit_option(d.solver)] = *time_limit_s;
  return d;
}

MissionOptions mission_options(const Scenario& s, const MissionFlags& flags) {
  MissionOptions o;
  o.approach = flags.approach;
  o.eta = s.design.eta;
  o.method = s.design.method;
  o.seed = flags.seed.value_or(s.estimation.seed);
  o.design = design_options(s, flags.limited_memory, flags.time_limit_s);
  return o;
}

void check_mission_flags(const Scenario& s, const MissionOptions& o, std::string_view total_flag) {
  try {
    check_mission(s, o);
  } catch (const MissionOptionError& e) {
    if (e.option() != "total_waypoints") throw;
    throw UsageError(fmt::format("{}: {}", total_flag, e.what()));
  }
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
  const MissionMetrics& m = r.metrics;
  if (r.uavs.size() == 1 && r.targets.size() == 1) {
    return fmt::format(
        "{} (eta {}, {}): {} stages, {} waypoints, {} hovering points\n"
        "  CRB {:.6g} m^2 at the true target, estimate error {:.4g} m (grid {:.4g} m)\n"
        "  mean rate {:.6g} bit/s, energy {:.1f} J, {} design iterations, {:.3f} s",
        r.approach, r.eta, r.method, r.stages.size(), m.waypoints, m.hover_points, m.crb_sum_m2,
        r.targets[0].estimate_error_m, r.targets[0].grid_estimate_error_m, m.rate_mean_bps,
        m.energy_j, iterations, solve_s);
  }
  const auto count = [](std::size_t n, const char* what) {
    return fmt::format("{} {}{}", n, what, n == 1 ? "" : "s");
  };
  std::string out = fmt::format("{} (eta {}, {}): {}, {}, {}, {} each", r.approach, r.eta, r.method,
                                count(r.uavs.size(), "UAV"), count(r.targets.size(), "target"),
                                count(r.stages.size(), "stage"),
                                count(static_cast<std::size_t>(m.waypoints), "waypoint"));
  for (std::size_t j = 0; j < r.targets.size(); ++j) {
    out +=
        fmt::format("\n  target {}: CRB {:.6g} m^2 at the true position, estimate error {:.4g} m",
                    j, r.targets[j].crb_m2, r.targets[j].estimate_error_m);
  }
  for (std::size_t u = 0; u < r.uavs.size(); ++u) {
    out += fmt::format("\n  UAV {} (user {}): mean rate {:.6g} bit/s, energy {:.1f} J", u,
                       r.uavs[u].user, r.uavs[u].rate_avg_bps, r.uavs[u].energy_j);
  }
  out += fmt::format("\n  least distance between UAVs {:.4g} m, {} design iterations, {:.3f} s",
                     m.min_distance_m, iterations, solve_s);
  return out;
}

}  // namespace isac::app
