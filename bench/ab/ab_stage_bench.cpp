// Stage-solve A/B benchmark: this tree's stage designers against a baseline commit's, in one
// program and one run.
//
// bench/CMakeLists.txt extracts the baseline's expr/, problems/ and solvers/ (git archive of
// ISAC_BENCH_BASELINE, 910c651 for scripts/bench_stage_ab.sh) and compiles them with
// -Disac=isac_base, together with a second copy of ab_stage_case.cpp; so
// `isac::ab_design_stage` runs this tree's make_stage_designer(method) and
// `isac_base::ab_design_stage` the baseline's.
//
// The cases are those of bench/stage_solve_bench.cpp (bench/stage_cases.hpp), built with this
// tree ("first": stage 1 on the default scenario at N = --sizes; "mission": every stage of
// sca-flown missions, seeds 1..--seeds). Each case is handed to both versions as plain data
// (the scenario is default_scenario() with the same uav.energy_j, design.n_stage and
// design.eta; the StageSetup field by field) and designed by both, alternating which goes
// first from one case to the next, so a burst of load from other jobs hits both alike.
//
// Per method and family it prints, for base and new: solves, successes (success, not fell
// back, no Iteration_Limit in the status), Ipopt iterations per solve, ms per solve (the
// designs' solve_s), the ratios new / base of the total time and of the iterations, and the
// objectives compared over the cases where both designs are feasible.
//
//   build/release/bench/ab_stage_bench [--methods sca,direct,sca+direct] [--seeds S]
//       [--sizes 25,80,400] [--families first,mission] [--only TEXT] [--csv FILE]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "bench/ab/ab_stage_case.hpp"
#include "bench/stage_cases.hpp"
#include "solvers/allocator_tuning.hpp"
#define isac isac_base
#include "bench/ab/ab_stage_case.hpp"
#undef isac

namespace {

using isac_bench::Case;
using isac_bench::split;

#ifndef ISAC_AB_BASELINE_NAME
#define ISAC_AB_BASELINE_NAME "baseline"
#endif

isac_ab::StageCase to_plain(const Case& c) {
  isac_ab::StageCase p;
  p.uav_energy_j = c.scenario.uav.energy_j;
  p.design_n_stage = c.scenario.design.n_stage;
  p.design_eta = c.scenario.design.eta;
  const isac::MultiUavStage& s = c.stage;
  p.start = s.starts.at(0);
  p.n_waypoints = s.n_waypoints;
  p.energy_budget_j = s.energy_budgets_j.at(0);
  p.target_estimate = s.target_estimates.at(0);
  p.earlier_waypoints = c.earlier_waypoints;
  p.earlier_hover_points = c.earlier_hover_points;
  p.eta = s.eta;
  p.scaling = s.scaling;
  p.vstr_mps = s.vstr_mps.empty() ? 20.0 : s.vstr_mps.at(0);
  if (!s.initial_paths.empty()) p.initial_waypoints = s.initial_paths.at(0);
  return p;
}

bool clean(const isac_ab::StageOutcome& o) {
  return o.success && !o.fell_back && o.status.find("Iteration_Limit") == std::string::npos;
}

struct Pair {
  const Case* c = nullptr;
  isac_ab::StageOutcome base, neu;
  bool base_first = false;
};

struct Side {
  int solves = 0, successes = 0;
  long inner_iterations = 0;
  double solve_s = 0, wall_s = 0;
  void add(const isac_ab::StageOutcome& o) {
    ++solves;
    successes += clean(o) ? 1 : 0;
    inner_iterations += o.inner_iterations;
    solve_s += o.solve_s;
    wall_s += o.wall_s;
  }
};

struct Row {
  Side base, neu;
  int both_feasible = 0, better = 0, worse = 0;
  double rel_sum = 0;
  void add(const Pair& p) {
    base.add(p.base);
    neu.add(p.neu);
    if (p.base.feasible && p.neu.feasible && p.base.objective != 0.0) {
      const double rel = (p.neu.objective - p.base.objective) / std::abs(p.base.objective);
      ++both_feasible;
      rel_sum += rel;
      better += rel < -1e-6 ? 1 : 0;
      worse += rel > 1e-6 ? 1 : 0;
    }
  }
};

void print_header() {
  std::printf(
      "| method | family | solves | success base | success new | Ipopt it./solve base | "
      "Ipopt it./solve new | it. new/base | ms/solve base | ms/solve new | time new/base | "
      "both feasible | mean (J_new - J_base)/abs(J_base) | new better | new worse |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

void print_row(const std::string& method, const std::string& family, const Row& r) {
  const double n = std::max(1, r.base.solves);
  const auto ratio = [](double a, double b) { return b > 0 ? a / b : NAN; };
  std::printf(
      "| %s | %s | %d | %d | %d | %.1f | %.1f | %.2f | %.1f | %.1f | %.2f | %d | %+.2e | %d | %d "
      "|\n",
      method.c_str(), family.c_str(), r.base.solves, r.base.successes, r.neu.successes,
      static_cast<double>(r.base.inner_iterations) / n,
      static_cast<double>(r.neu.inner_iterations) / n,
      ratio(static_cast<double>(r.neu.inner_iterations),
            static_cast<double>(r.base.inner_iterations)),
      1e3 * r.base.solve_s / n, 1e3 * r.neu.solve_s / n, ratio(r.neu.solve_s, r.base.solve_s),
      r.both_feasible, r.both_feasible > 0 ? r.rel_sum / r.both_feasible : NAN, r.better, r.worse);
}

double load_average() {
  double load = NAN;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = NAN;
    std::fclose(f);
  }
  return load;
}

}  // namespace

int main(int argc, char** argv) {
  isac_bench::CaseFlags flags;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "ab_stage_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (flags.parse(a, value)) continue;
    std::fprintf(stderr, "usage: ab_stage_bench %s\n", isac_bench::CaseFlags::kUsage);
    return a == "--help" || a == "-h" ? 0 : 2;
  }

  // Both versions run in this process: the allocator tuning of this tree (IpoptSolver calls it
  // before its first solve) is set up front, so it applies to every solve of either version.
  isac::tune_allocator_for_solvers();

  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Case> cases = flags.cases();
  std::vector<isac_ab::StageCase> plain;
  for (const Case& c : cases) plain.push_back(to_plain(c));
  const double collect_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double load_before = load_average();
  std::fprintf(stderr, "ab_stage_bench: %zu cases (collected in %.1f s), methods", cases.size(),
               collect_s);
  for (const std::string& m : flags.methods) std::fprintf(stderr, " %s", m.c_str());
  std::fprintf(stderr, "\n");

  std::map<std::string, std::vector<Pair>> results;
  const auto run0 = std::chrono::steady_clock::now();
  for (const std::string& method : flags.methods) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      Pair p;
      p.c = &cases[i];
      p.base_first = i % 2 == 1;
      if (p.base_first) {
        p.base = isac_base::ab_design_stage(method, plain[i]);
        p.neu = isac::ab_design_stage(method, plain[i]);
      } else {
        p.neu = isac::ab_design_stage(method, plain[i]);
        p.base = isac_base::ab_design_stage(method, plain[i]);
      }
      std::fprintf(stderr, "  [%s %zu/%zu] %s: base %.3f s (%d it.%s), new %.3f s (%d it.%s)\n",
                   method.c_str(), i + 1, cases.size(), cases[i].label.c_str(), p.base.solve_s,
                   p.base.inner_iterations, clean(p.base) ? "" : ", not clean", p.neu.solve_s,
                   p.neu.inner_iterations, clean(p.neu) ? "" : ", not clean");
      results[method].push_back(p);
    }
  }
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - run0).count();

  std::printf(
      "\nab_stage_bench: this tree (new) against %s (base), %zu cases, %.0f s of solves; load "
      "%.2f before, %.2f after\n",
      ISAC_AB_BASELINE_NAME, cases.size(), run_s, load_before, load_average());
  std::printf(
      "Both versions run in this one process, alternating which designs a case first. This "
      "tree's allocator tuning (solvers/allocator_tuning.hpp) applies to the baseline's solves "
      "too, which can flags.only make the baseline faster: the time ratios are conservative.\n"
      "success: success, not fell back, no Iteration_Limit in the status. Times: the designs' "
      "solve_s (wall). Ratios: totals new / totals base. J compared over the cases where both "
      "designs are feasible (J is minimised: new better = relative difference < -1e-6).\n\n");
  print_header();
  for (const std::string& method : flags.methods) {
    Row all;
    std::map<std::string, Row> by_family;
    std::map<int, Row> by_n;
    for (const Pair& p : results[method]) {
      all.add(p);
      by_family[p.c->family].add(p);
      if (p.c->family == "first") by_n[p.c->stage.n_waypoints].add(p);
    }
    for (const auto& [f, r] : by_family) {
      print_row(method, f, r);
      if (f == "first" && by_n.size() > 1) {
        for (const auto& [n, rn] : by_n) print_row(method, "first N=" + std::to_string(n), rn);
      }
    }
    if (by_family.size() > 1) print_row(method, "all", all);
  }

  const auto write_csv = [&](std::FILE* f) {
    std::fprintf(f,
                 "method,family,case,side,first,success,fell_back,status,feasible,objective,"
                 "iterations,inner_iterations,solve_s,wall_s\n");
    for (const std::string& method : flags.methods) {
      for (const Pair& p : results[method]) {
        for (const bool is_base : {true, false}) {
          const isac_ab::StageOutcome& o = is_base ? p.base : p.neu;
          std::fprintf(f, "%s,%s,\"%s\",%s,%d,%d,%d,\"%s\",%d,%.12g,%d,%d,%.6f,%.6f\n",
                       method.c_str(), p.c->family.c_str(), p.c->label.c_str(),
                       is_base ? "base" : "new", is_base == p.base_first, o.success, o.fell_back,
                       o.status.c_str(), o.feasible, o.objective, o.iterations, o.inner_iterations,
                       o.solve_s, o.wall_s);
        }
      }
    }
  };
  if (!flags.csv.empty() && !isac_bench::write_file(flags.csv, "ab_stage_bench", write_csv))
    return 1;
  return 0;
}
