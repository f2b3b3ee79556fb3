// isac: trajectory design for a UAV that serves a user and localises a target (ISAC).
//
//   isac solve | mission | montecarlo | sweep | merge | check | pareto | compare | keys  [flags]
//   (isac --help)
//
// Exit codes: 0 success, 2 bad input (also an output file that cannot be written), 3 solver
// failure (or a failed derivative check, or another run-time error).
#include <algorithm>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "cli_common.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/atomic_file.hpp"
#include "isac/support/printable.hpp"
#include "keys_command.hpp"

namespace {

using namespace isac::app;

int error(const std::string& message, int code) {
  std::cerr << "isac: error: " << message << "\n";
  return code;
}

// Levenshtein distance, for "did you mean" (the names are short).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// CLI11's message, where it is vague, told as what the user typed: a misspelt subcommand
// ("A subcommand is required" for `isac solv`) gets the nearest names; an option given twice
// ("At Most 1 required but received 2") is said so.
std::string parse_error_text(const CLI::App& root, int argc, char** argv,
                             const CLI::ParseError& e) {
  const std::string what = e.what();
  if (argc >= 2 && argv[1][0] != '-' && root.get_subcommands({}).size() > 0) {
    const std::string_view given(argv[1]);
    bool known = false;
    std::string near;
    for (const CLI::App* sub : root.get_subcommands({})) {
      const std::string& name = sub->get_name();
      known = known || name == given;
      if (name.starts_with(given) || given.starts_with(name) || edit_distance(given, name) <= 2)
        near += (near.empty() ? "" : "' or '") + name;
    }
    if (!known) {
      return "unknown subcommand '" + std::string(given) + "'" +
             (near.empty() ? "" : "; did you mean '" + near + "'?") + " (isac --help lists them)";
    }
  }
  if (const std::size_t at = what.find(": At Most 1 required but received ");
      at != std::string::npos) {
    return what.substr(0, at) + " is given " +
           what.substr(at + std::string_view(": At Most 1 required but received ").size()) +
           " times; give it once";
  }
  return what;
}

// Parses the command line and runs the chosen subcommand. Every bad input is meant to be
// refused by name before this returns; the handlers in main are the backstop.
int run(int argc, char** argv) {
  CLI::App root{
      "isac: UAV trajectory design for integrated sensing and communication.\n"
      "Scenario keys (for --set section.key=value and TOML files): isac keys"};
  root.require_subcommand(1);
  std::vector<Command> commands{
      add_solve_command(root),  add_mission_command(root), add_montecarlo_command(root),
      add_sweep_command(root),  add_merge_command(root),   add_check_command(root),
      add_pareto_command(root), add_compare_command(root), add_keys_command(root)};
  CLI::App* solvers = root.add_subcommand(
      "solvers", "List the NLP solvers (for design.solver and --solver), one a line");
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);  // --help
    // CLI11 echoes the offending argument as given; it may hold control bytes.
    std::cerr << "isac: error: " << isac::printable(parse_error_text(root, argc, argv, e), 300)
              << "\nRun with --help for more information.\n";
    return kExitBadInput;
  }
  if (solvers->parsed()) {
    std::cout << solver_list();
    return kExitOk;
  }
  for (const Command& c : commands) {
    if (c.app->parsed()) return c.run();
  }
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  // Past a file-size limit (ulimit -f) a write fails with EFBIG and is reported like a full
  // disk, instead of SIGXFSZ ending the program with a core dump.
  std::signal(SIGXFSZ, SIG_IGN);
  // Ctrl-C, kill or a closed terminal leave no temporary and no part of a result folder.
  isac::install_signal_cleanup();
  try {
    return run(argc, argv);
  } catch (const isac::UnknownKeyError& e) {
    const std::string what = e.what();
    return error(what + (what.ends_with('?') ? " " : "; ") + "isac keys lists every key",
                 kExitBadInput);
  } catch (const isac::ScenarioError& e) {
    return error(e.what(), kExitBadInput);
  } catch (const UsageError& e) {
    return error(e.what(), kExitBadInput);
  } catch (const isac::OutputError& e) {  // an output file that cannot be written
    return error(e.what(), kExitBadInput);
  } catch (const std::invalid_argument& e) {
    return error(e.what(), kExitBadInput);
  } catch (const std::filesystem::filesystem_error& e) {
    // "filesystem error: cannot create directories: Not a directory [a/b]" without its prefix.
    std::string what = e.what();
    if (const std::string prefix = "filesystem error: "; what.rfind(prefix, 0) == 0)
      what.erase(0, prefix.size());
    return error("cannot write the output: " + isac::printable(what, 400), kExitBadInput);
  } catch (const std::bad_alloc&) {
    return error("out of memory: the run asks for more memory than this machine has",
                 kExitSolverFailure);
  } catch (const std::length_error& e) {
    return error("a size beyond what the program can hold (" + isac::printable(e.what()) + ")",
                 kExitSolverFailure);
  } catch (const std::logic_error& e) {
    return error("internal error (a bug; please report it with the command line): " +
                     isac::printable(e.what()),
                 kExitSolverFailure);
  } catch (const std::exception& e) {
    return error(isac::printable(e.what(), 400), kExitSolverFailure);
  } catch (...) {
    return error("internal error: an unknown exception (a bug; please report it)",
                 kExitSolverFailure);
  }
}
