// `isac compare`: problems of the problem set through NLP solvers and the SCA method, from
// several starts (estimation/studies/solver_compare.hpp); compare.csv, profiles.csv and the
// Dolan-More performance profiles as profiles.png.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "budget.hpp"
#include "cli_common.hpp"
#include "isac/estimation/studies/solver_compare.hpp"
#include "isac/problems/testset/problem_set.hpp"
#include "isac/solvers/solver_registry.hpp"
#include "isac/support/printable.hpp"
#include "list_flags.hpp"
#include "output.hpp"

namespace isac::app {

namespace {

struct CompareFlags {
  std::vector<std::string> problems;
  std::vector<std::string> solvers;
  int starts = 1;
  double time_limit_s = 60.0;
  int max_evaluations = 3000;
  double kkt_tolerance = 1e-4;
  double objective_tolerance = 1e-5;
  bool list = false;
  bool quiet = false;
  std::string out = "results/compare";
};

std::string problem_list() {
  std::string out;
  for (const ProblemEntry& e : problem_set()) {
    out += fmt::format("{:<18} {}{}\n", e.name, e.description,
                       std::isfinite(e.f_star) ? fmt::format("; f* = {:.10g}", e.f_star) : "");
  }
  for (const std::string& c : compare_contenders()) {
    if (compare_is_method(c)) {
      out += fmt::format(
          "{:<18} method: the SCA stage designer (inner solver ipopt), on the "
          "stage problems only (--solvers {})\n",
          c, c);
    }
  }
  return out;
}

// The profiles as step plots of rho_s(tau) over log2(tau), one panel per family and metric.
bool plot_profiles(const std::vector<PerformanceProfile>& profiles,
                   const std::filesystem::path& png) {
  std::vector<std::pair<std::string, std::string>> panels;
  double tau_max = 2.0;
  for (const PerformanceProfile& p : profiles) {
    const std::pair<std::string, std::string> key{p.family, p.metric};
    if (std::find(panels.begin(), panels.end(), key) == panels.end()) panels.push_back(key);
    tau_max = std::max(tau_max, 2.0 * p.tau.back());
  }
  if (panels.empty()) {
    // No profile to draw: an older profiles.png must not pass for this run's.
    std::error_code ec;
    std::filesystem::remove(png, ec);
    return false;
  }
  std::ostringstream gp;
  gp.precision(10);
  int block = 0;
  for (const PerformanceProfile& p : profiles) {
    gp << "$p" << block++ << " << EOD\n";
    for (std::size_t i = 0; i < p.tau.size(); ++i) {
      gp << std::log2(p.tau[i]) << " " << p.fraction[i] << "\n";
    }
    gp << std::log2(tau_max) << " " << p.fraction.back() << "\nEOD\n";
  }
  gp << "set terminal pngcairo size 900," << 320 * panels.size() + 60 << " noenhanced\n"
     << "set multiplot layout " << panels.size() << ",1\nset grid\nset key outside right\n"
     << "set xlabel 'log2(tau): within 2^x times the least cost of any solver'\n"
     << "set ylabel 'fraction solved'\nset yrange [0:1.05]\nset xrange [0:" << std::log2(tau_max)
     << "]\n";
  for (const auto& [family, metric] : panels) {
    gp << "set title "
       << gnuplot_quoted(fmt::format("performance profile: {} problems, cost = {}", family,
                                     metric == "wall_s" ? "solve time (s)" : "evaluations"))
       << "\nplot ";
    bool first = true;
    for (std::size_t k = 0; k < profiles.size(); ++k) {
      if (profiles[k].family != family || profiles[k].metric != metric) continue;
      gp << (first ? "" : ", ") << "$p" << k << " with steps lw 2 title "
         << gnuplot_quoted(profiles[k].solver);
      first = false;
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return run_gnuplot(gp.str(), png);
}

}  // namespace

Command add_compare_command(CLI::App& root) {
  auto f = std::make_shared<CompareFlags>();
  CLI::App* cmd = root.add_subcommand(
      "compare",
      "Run test problems (Hock-Schittkowski, the stage NLP) through NLP solvers and the SCA "
      "method from several starts; certify every result; write compare.csv, profiles.csv and "
      "Dolan-More performance profiles (profiles.png)");
  cmd->add_option("--problems", f->problems,
                  "Problems by name, comma-separated (default: all; --list shows them)")
      ->delimiter(',');
  cmd->add_option("--solvers", f->solvers,
                  "Solvers (isac solvers) and the method sca, comma-separated (default: all in "
                  "this build)")
      ->delimiter(',');
  cmd->add_option("--starts", f->starts,
                  "Starts per problem: the standard start and K - 1 deterministic perturbations")
      ->check(integer_in(1, 100))
      ->capture_default_str();
  cmd->add_option("--time-limit", f->time_limit_s, "Time limit of one solve, s")
      ->check(number_in(0.01, 86400.0))
      ->capture_default_str();
  cmd->add_option("--max-evaluations", f->max_evaluations,
                  "Iteration (Ipopt) or evaluation (NLopt) limit of one solve")
      ->check(integer_in(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--kkt-tolerance", f->kkt_tolerance,
                  "Solved: the certificate's scaled KKT residuals at most this")
      ->check(number_in(1e-14, 1.0))
      ->capture_default_str();
  cmd->add_option("--objective-tolerance", f->objective_tolerance,
                  "Solved: |f - f*| <= this max(1, |f*|) where f* is published")
      ->check(number_in(1e-14, 1.0))
      ->capture_default_str();
  cmd->add_flag("--list", f->list, "List the problems and methods, one a line, and exit");
  cmd->add_flag("--quiet", f->quiet, "No progress on stderr (default: a line per solve)");
  cmd->add_option("--out", f->out, "Output folder: compare.csv, profiles.csv, profiles.png")
      ->check(non_empty_path())
      ->capture_default_str();
  cmd->footer(budget_line("compare"));
  return {
      cmd, [f] {
        if (f->list) {
          std::cout << problem_list();
          return kExitOk;
        }
        check_names("--problems", f->problems, problem_set_names());
        check_names("--solvers", f->solvers, compare_contenders());
        for (const std::string& s : f->solvers) {
          if (!compare_is_method(s) && !solver_available(s)) {
            throw UsageError(fmt::format(
                "--solvers: '{}' is not in this build (configure with -DISAC_WITH_NLOPT=ON)", s));
          }
        }
        // The worst case: every solve runs to its time limit (the defaults: all problems and
        // every contender of this build, an upper bound since sca takes only stage problems).
        std::size_t contenders = f->solvers.size();
        if (contenders == 0) {
          for (const std::string& c : compare_contenders())
            contenders += compare_is_method(c) || solver_available(c) ? 1 : 0;
        }
        const std::size_t problems =
            f->problems.empty() ? problem_set().size() : f->problems.size();
        check_budget("compare",
                     fmt::format("{} problems x {} solvers x {} starts x {:g} s", problems,
                                 contenders, f->starts, f->time_limit_s),
                     static_cast<double>(problems * contenders) * f->starts * f->time_limit_s,
                     "lower --starts or --time-limit, or name fewer --problems or --solvers");
        CompareOptions o;
        o.problems = f->problems;
        o.solvers = f->solvers;
        o.starts = f->starts;
        o.time_limit_s = f->time_limit_s;
        o.max_evaluations = f->max_evaluations;
        o.kkt_tolerance = f->kkt_tolerance;
        o.objective_tolerance = f->objective_tolerance;
        const bool quiet = f->quiet;
        const std::vector<CompareRow> rows = run_comparison(o, [quiet](const CompareRow& r) {
          if (quiet) return;
          std::cerr << fmt::format("compare: {} / {} / start {}: {} f = {:.10g} ({}, {:.3f} s)\n",
                                   r.problem, r.solver, r.start, r.verdict, r.objective,
                                   r.solved ? "solved" : "not solved", r.wall_s);
        });
        const std::vector<PerformanceProfile> profiles = performance_profiles(rows);
        const std::filesystem::path dir(f->out);
        ResultFiles files({dir / "compare.csv", dir / "profiles.csv", dir / "profiles.png"});
        files.write(dir / "compare.csv", compare_csv(rows));
        files.write(dir / "profiles.csv", profiles_csv(profiles));
        plot_profiles(profiles, dir / "profiles.png");
        files.commit();
        std::map<std::string, std::pair<int, int>> tally;  // solver: solved, runs
        std::vector<std::string> order;
        for (const CompareRow& r : rows) {
          if (!tally.count(r.solver)) order.push_back(r.solver);
          tally[r.solver].first += r.solved ? 1 : 0;
          tally[r.solver].second += 1;
        }
        std::cout << fmt::format("{} solves of {} problems, {} starts each:\n", rows.size(),
                                 o.problems.empty() ? problem_set().size() : o.problems.size(),
                                 o.starts);
        for (const std::string& s : order) {
          std::cout << fmt::format("  {:<14} solved {} of {}\n", s, tally[s].first,
                                   tally[s].second);
        }
        std::cout << "  results in " << dir.string() << "/\n";
        return kExitOk;
      }};
}

}  // namespace isac::app
