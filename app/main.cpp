// isac: trajectory design for a UAV that serves a user and localises a target (ISAC).
//
//   isac solve | mission | montecarlo | sweep | merge | check  [flags]     (isac --help)
//
// Exit codes: 0 success, 2 bad input, 3 solver failure (or a failed derivative check).
#include <iostream>
#include <stdexcept>

#include "cli_common.hpp"
#include "isac/problems/scenario_io.hpp"

int main(int argc, char** argv) {
  using namespace isac::app;
  CLI::App root{
      "isac: UAV trajectory design for integrated sensing and communication.\n"
      "Scenario keys (for --set section.key=value and TOML files): isac keys"};
  root.require_subcommand(1);
  std::vector<Command> commands{add_solve_command(root),      add_mission_command(root),
                                add_montecarlo_command(root), add_sweep_command(root),
                                add_merge_command(root),      add_check_command(root)};
  CLI::App* keys = root.add_subcommand("keys", "List the scenario keys with defaults and meaning");
  CLI::App* solvers = root.add_subcommand(
      "solvers", "List the NLP solvers (for design.solver and --solver), one a line");
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = root.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (keys->parsed()) {
      std::cout << isac::scenario_key_help();
      return kExitOk;
    }
    if (solvers->parsed()) {
      std::cout << solver_list();
      return kExitOk;
    }
    for (const Command& c : commands) {
      if (c.app->parsed()) return c.run();
    }
  } catch (const isac::ScenarioError& e) {
    std::cerr << "isac: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const UsageError& e) {
    std::cerr << "isac: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "isac: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "isac: error: " << e.what() << "\n";
    return kExitSolverFailure;
  }
  return kExitBadInput;
}
