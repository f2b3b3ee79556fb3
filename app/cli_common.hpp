// Flags and conventions shared by the `isac` subcommands.
//
// Exit codes: 0 success, 2 bad input (scenario, flags, an output path that cannot be written,
// a full disk), 3 solver failure (or a failed check).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "flag_values.hpp"
#include "isac/estimation/mission.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac::app {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitSolverFailure = 3;

// --threads: worker processes at most (each is a process with its own solver).
constexpr int kMaxWorkers = 256;

// A flag whose value is one of an enum's names (support/named_enum.hpp), parsed into `value` once
// CLI11 has checked it against `allowed` (default: every name); the error lists the names.
template <NamedEnum E>
CLI::Option* add_enum_option(CLI::App& cmd, const std::string& flag, E& value,
                             const std::string& help,
                             const std::vector<E>& allowed = values_of<E>()) {
  std::vector<std::string> names;
  for (E e : allowed) names.emplace_back(name_of(e));
  return cmd
      .add_option_function<std::string>(
          flag, [&value](const std::string& text) { value = *enum_named<E>(text); }, help)
      ->check(CLI::IsMember(names));
}

// The same for a comma-separated list of names ("--fronts rate-floor,crb-cap").
template <NamedEnum E>
CLI::Option* add_enum_list_option(CLI::App& cmd, const std::string& flag, std::vector<E>& values,
                                  const std::string& help,
                                  const std::vector<E>& allowed = values_of<E>()) {
  std::vector<std::string> names;
  for (E e : allowed) names.emplace_back(name_of(e));
  return cmd
      .add_option_function<std::vector<std::string>>(
          flag,
          [&values](const std::vector<std::string>& texts) {
            values.clear();
            for (const std::string& text : texts) values.push_back(*enum_named<E>(text));
          },
          help)
      ->delimiter(',')
      ->check(CLI::IsMember(names));
}

// "a,b,c": the names of `values`, in order (a list flag's default in its help).
template <NamedEnum E>
std::string names_of_list(const std::vector<E>& values) {
  std::string text;
  for (E e : values) text += (text.empty() ? "" : ",") + std::string(name_of(e));
  return text;
}

// A flag that stands for a scenario key (--eta for design.eta, --n for design.n_stage). Its
// value is applied as that key's override after the --set ones, so it is read and checked by
// the key's own rules (one rule for the flag and the key), and an error names the flag too:
// "--n 2: design.n_stage = 2 must be >= uav.mu = 5 ...".
struct KeyFlag {
  std::string flag;  // "--eta"
  std::string key;   // "design.eta"
  std::string value;
};

struct ScenarioFlags {
  std::string file;                // --scenario FILE (empty: the embedded default)
  std::vector<std::string> sets;   // --set section.key=value, in order
  std::vector<KeyFlag> key_flags;  // given flags that stand for keys, in order
};
void add_scenario_flags(CLI::App& cmd, ScenarioFlags& flags);
// Adds `flag` as a stand-in for `key` (see KeyFlag).
void add_key_flag(CLI::App& cmd, ScenarioFlags& flags, const std::string& flag,
                  const std::string& key, const std::string& help);
// The default scenario, the file, the --set overrides, validation, then each key flag (and
// validation again, so that an error is blamed on the flag that caused it).
Scenario load_scenario(const ScenarioFlags& flags);

// Flag values are checked as strings before CLI11 converts them, so that "1e3", "-1", "0x10",
// "nan" or "5 apples" get a message naming the range instead of "Could not convert" or a
// silent wrap-around (CLI11 reads "-1" as the uint64 2^64 - 1).
// An integer in decimal digits (an optional '-'), lo <= n <= hi.
CLI::Validator integer_in(long long lo, long long hi);
// A decimal integer in [0, 2^64 - 1]: the seeds, which are uint64.
CLI::Validator seed_value();
// A path that is not empty ("--out ''" would write into the current folder).
CLI::Validator non_empty_path();
// A finite number, lo <= x <= hi.
CLI::Validator number_in(double lo, double hi);

struct MissionFlags {
  Approach approach = Approach::tradeoff;
  std::optional<std::uint64_t> seed;  // default: estimation.seed
  bool limited_memory = false;
  std::optional<double> time_limit_s;  // --time-limit; default: kDefaultSolveTimeLimitS
};

// --limited-memory changes only the direct NLP's Hessian with Ipopt: refused (naming the method
// or solver) with design.method = sca, or a solver other than ipopt (ipopt-lbfgs is limited
// memory already; the NLopt solvers use no Hessian), instead of being ignored.
void check_limited_memory(const Scenario& s, bool limited_memory);

// --time-limit of the commands that design: seconds per solve, for every solver (Ipopt's
// max_cpu_time, which this program makes a wall-clock limit, or NLopt's max_time_s).
// Default: kDefaultSolveTimeLimitS (solvers/solver_registry.hpp).
void add_time_limit_flag(CLI::App& cmd, std::optional<double>& seconds);
// The key flags of the stage designers: --method (design.method) and --solver
// (design.solver); every command that designs has them (add_mission_flags, pareto).
void add_design_flags(CLI::App& cmd, ScenarioFlags& scenario);
// --approach (when with_approach), --seed, --limited-memory, --time-limit, the key flag --eta
// (design.eta) and the design flags.
void add_mission_flags(CLI::App& cmd, MissionFlags& flags, ScenarioFlags& scenario,
                       bool with_approach);
// The stage designers' options of the scenario (design.solver, design.starts), one definition
// for every subcommand that designs.
// Checks --limited-memory (check_limited_memory) and sets the time limit of every solve.
DesignOptions design_options(const Scenario& s, bool limited_memory,
                             std::optional<double> time_limit_s = std::nullopt);
MissionOptions mission_options(const Scenario& s, const MissionFlags& flags);

// check_mission, with an error about N_tot told as the flag that set it (`total_flag`,
// e.g. "--n-total"): "--n-total: total waypoints = 1000 need at least ...".
void check_mission_flags(const Scenario& s, const MissionOptions& o, std::string_view total_flag);

// A subcommand: its CLI11 node and what it does once parsed (returns the exit code).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_solve_command(CLI::App& root);
Command add_mission_command(CLI::App& root);
Command add_montecarlo_command(CLI::App& root);
Command add_sweep_command(CLI::App& root);
Command add_merge_command(CLI::App& root);
Command add_check_command(CLI::App& root);
Command add_pareto_command(CLI::App& root);
Command add_compare_command(CLI::App& root);

// `isac solvers`: one solver a line, its name first, then its description (and "(not in this
// build)" for a solver whose library the build lacks).
std::string solver_list();

// One-line summary of a mission for stdout.
std::string mission_summary(const MissionResult& r);

}  // namespace isac::app
