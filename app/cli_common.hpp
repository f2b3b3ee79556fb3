// Flags and conventions shared by the `isac` subcommands.
//
// Exit codes: 0 success, 2 bad input (scenario, flags), 3 solver failure (or a failed check).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "isac/estimation/mission.hpp"
#include "isac/problems/scenario.hpp"

namespace isac::app {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitSolverFailure = 3;

// A bad-input error raised by a command (exit code 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ScenarioFlags {
  std::string file;               // --scenario FILE (empty: the embedded default)
  std::vector<std::string> sets;  // --set section.key=value, in order
};
void add_scenario_flags(CLI::App& cmd, ScenarioFlags& flags);
Scenario load_scenario(const ScenarioFlags& flags);

struct MissionFlags {
  std::string approach = "tradeoff";
  std::optional<double> eta;          // default: design.eta
  std::optional<std::string> method;  // default: design.method
  std::optional<std::string> solver;  // default: design.solver
  std::optional<std::uint64_t> seed;  // default: estimation.seed
  bool limited_memory = false;
};
void add_mission_flags(CLI::App& cmd, MissionFlags& flags, bool with_approach);
MissionOptions mission_options(const Scenario& s, const MissionFlags& flags);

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

// `isac solvers`: one solver a line, its name first, then its description (and "(not in this
// build)" for a solver whose library the build lacks).
std::string solver_list();

// One-line summary of a mission for stdout.
std::string mission_summary(const MissionResult& r);

}  // namespace isac::app
