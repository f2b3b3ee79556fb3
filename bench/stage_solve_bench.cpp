// Stage-solve benchmark: how reliably and how fast each method designs one stage of P2(m).
//
// A timed run that prints tables (not Google Benchmark: one solve is the unit, and the point
// is the success count and the split of the time, not a statistical timing of a tiny loop).
//
// Cases (bench/stage_cases.hpp; every case is a stage problem plus the scenario it belongs to):
//  - "first":  stage 1 from the base on the default scenario, N = 25, 80, 400 (--sizes), eta = 0,
//  0.5, 1, budgets 1.1 E_min(N) (tight) and 1.6 E_min(N).
//  - "mission": every stage of missions flown with `sca` on the default scenario at
//              E_tot = 10, 20 and 35 kJ, approaches tradeoff (eta 0.8), comm-only and
//              sensing-only, seeds 1..--seeds: late, energy-tight stages included.
// For each method it prints the successes, fall-backs and SCA iteration limits, iterations per
// solve, the wall time per solve and per Ipopt iteration, split into the project's
// evaluations, MUMPS (factorisations and back-solves) and the rest (Ipopt, set-up), and the
// growth of the time with N (log-log slope over the "first" cases).
//
//   build/release/bench/stage_solve_bench [--methods sca,direct,sca+direct] [--seeds S]
//       [--sizes 25,80,400,2000] [--families first,mission] [--list-failures] [--reuse on|off]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "stage_cases.hpp"

namespace {

using namespace isac;
using isac_bench::Case;
using isac_bench::split;

struct Outcome {
  const Case* c = nullptr;
  StageDesign d;
};

struct Totals {
  int solves = 0, successes = 0, fell_back = 0, iteration_limits = 0;
  long inner_iterations = 0;
  double solve_s = 0, inner_s = 0, eval_s = 0, linear_s = 0;
  void add(const StageDesign& d) {
    ++solves;
    successes += d.success ? 1 : 0;
    fell_back += d.fell_back ? 1 : 0;
    iteration_limits += d.status.find("Iteration_Limit") != std::string::npos ? 1 : 0;
    inner_iterations += d.inner_iterations;
    solve_s += d.solve_s;
    inner_s += d.inner_solve_s;
    eval_s += d.evaluation_s;
    linear_s += d.linear_solver_s;
  }
};

void print_totals_header() {
  std::printf(
      "| method | family | solves | success | fell back | SCA it. limit | Ipopt it./solve | "
      "ms/solve | us/Ipopt it. | evaluations | MUMPS | rest of Ipopt | outside Ipopt |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

void print_totals(const std::string& method, const std::string& family, const Totals& t) {
  const double it = std::max<long>(1, t.inner_iterations);
  const double per_it_us = 1e6 * t.inner_s / it;
  const auto share = [&](double part) { return t.solve_s > 0 ? 100.0 * part / t.solve_s : 0.0; };
  std::printf(
      "| %s | %s | %d | %d | %d | %d | %.1f | %.1f | %.0f | %.0f%% | %.0f%% | %.0f%% | %.0f%% |\n",
      method.c_str(), family.c_str(), t.solves, t.successes, t.fell_back, t.iteration_limits,
      static_cast<double>(t.inner_iterations) / std::max(1, t.solves),
      1e3 * t.solve_s / std::max(1, t.solves), per_it_us, share(t.eval_s), share(t.linear_s),
      share(t.inner_s - t.eval_s - t.linear_s), share(t.solve_s - t.inner_s));
}

// Least-squares slope of log(time) against log(N) over the "first" cases of one method.
double log_log_slope(const std::vector<Outcome>& outcomes) {
  std::map<int, std::pair<double, int>> by_n;
  for (const Outcome& o : outcomes) {
    if (o.c->family != "first") continue;
    auto& [sum, count] = by_n[o.c->stage.n_waypoints];
    sum += o.d.solve_s;
    ++count;
  }
  if (by_n.size() < 2) return NAN;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [n, v] : by_n) {
    const double x = std::log(static_cast<double>(n)), y = std::log(v.first / v.second);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double m = static_cast<double>(by_n.size());
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

}  // namespace

int main(int argc, char** argv) {
  isac_bench::CaseFlags flags;
  bool list_failures = false;
  DesignOptions design;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "stage_solve_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (flags.parse(a, value)) continue;
    if (a == "--sca-proximal") {
      design.sca_proximal = std::atof(value().c_str());
    } else if (a == "--sca-curvature") {
      design.sca_crb_curvature = value() == "on";
    } else if (a == "--starts") {
      design.starts = split(value());
    } else if (a == "--reuse") {
      // The compiled-problem caches of direct and sca (DesignOptions::reuse_compiled_nlp).
      design.reuse_compiled_nlp = value() == "on";
    } else if (a == "--sca-warm-start") {
      design.sca.warm_start = value() == "on";
    } else if (a == "--solver") {
      design.solver = value();
    } else if (a == "--ipopt") {
      // name=value; a number when it parses as one, else a string.
      const std::string v = value();
      const auto eq = v.find('=');
      const std::string name = v.substr(0, eq), text = v.substr(eq + 1);
      char* end = nullptr;
      const double number = std::strtod(text.c_str(), &end);
      if (end && *end == '\0' && !text.empty()) {
        design.solver_options[name] = number;
      } else {
        design.solver_options[name] = text;
      }
    } else if (a == "--list-failures") {
      list_failures = true;
    } else {
      std::fprintf(stderr,
                   "usage: stage_solve_bench %s [--sca-proximal RHO] [--sca-curvature on|off] "
                   "[--sca-warm-start on|off] [--reuse on|off] [--starts "
                   "straight,user,estimate,loop] [--ipopt "
                   "NAME=VALUE] [--list-failures]\n",
                   isac_bench::CaseFlags::kUsage);
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Case> cases = flags.cases();
  const double collect_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%zu cases (collected in %.1f s)\n\n", cases.size(), collect_s);

  std::map<std::string, std::vector<Outcome>> results;
  for (const std::string& method : flags.methods) {
    const auto designer = make_stage_designer(method, design);
    for (const Case& c : cases) {
      results[method].push_back({&c, designer->design(c.stage)});
    }
  }

  print_totals_header();
  for (const std::string& method : flags.methods) {
    Totals all;
    std::map<std::string, Totals> by_family;
    std::map<int, Totals> by_n;
    for (const Outcome& o : results[method]) {
      all.add(o.d);
      by_family[o.c->family].add(o.d);
      if (o.c->family == "first") by_n[o.c->stage.n_waypoints].add(o.d);
    }
    for (const auto& [f, t] : by_family) print_totals(method, f, t);
    for (const auto& [n, t] : by_n) print_totals(method, "first N=" + std::to_string(n), t);
    print_totals(method, "all", all);
  }
  std::printf("\nstart kept (multistart):");
  for (const std::string& method : flags.methods) {
    std::map<std::string, int> wins;
    for (const Outcome& o : results[method]) ++wins[o.d.start];
    std::printf(" %s:", method.c_str());
    for (const auto& [start, count] : wins) std::printf(" %s %d", start.c_str(), count);
    std::printf(";");
  }
  std::printf("\nlog-log slope of the solve time against N (first-stage cases):");
  for (const std::string& method : flags.methods) {
    std::printf(" %s %.2f;", method.c_str(), log_log_slope(results[method]));
  }
  std::printf("\n");

  const auto write_csv = [&](std::FILE* f) {
    std::fprintf(f,
                 "method,family,case,success,fell_back,status,objective,iterations,"
                 "inner_iterations,solve_s\n");
    for (const std::string& method : flags.methods) {
      for (const Outcome& o : results[method]) {
        std::fprintf(f, "%s,%s,\"%s\",%d,%d,\"%s\",%.12g,%d,%d,%.6f\n", method.c_str(),
                     o.c->family.c_str(), o.c->label.c_str(), o.d.success, o.d.fell_back,
                     o.d.status.c_str(), o.d.metrics.objective, o.d.iterations,
                     o.d.inner_iterations, o.d.solve_s);
      }
    }
  };
  if (!flags.csv.empty() && !isac_bench::write_file(flags.csv, "stage_solve_bench", write_csv))
    return 1;
  if (cases.size() == 1) {  // one case: its objective history, for diagnosis
    for (const std::string& method : flags.methods) {
      std::printf("\nhistory of %s:", method.c_str());
      for (double j : results[method][0].d.objective_history) std::printf(" %.9g", j);
      std::printf("\n");
    }
  }
  if (list_failures) {
    std::printf("\nFailures:\n");
    for (const std::string& method : flags.methods) {
      for (const Outcome& o : results[method]) {
        const bool limit = o.d.status.find("Iteration_Limit") != std::string::npos;
        if (o.d.success && !o.d.fell_back && !limit) continue;
        std::printf("  %s | %s | %s | %.2f s | J %.9g\n", method.c_str(), o.c->label.c_str(),
                    o.d.status.c_str(), o.d.solve_s, o.d.metrics.objective);
      }
    }
  }
  return 0;
}
