// SCA benchmark of the one stage model: the SCA designer against the exact stage NLP solved
// directly by Ipopt, for one UAV and for fleets, from the same start paths, side by side in one
// run.
//
// A timed run that prints a table (not Google Benchmark: one design is the unit). Each case is
// designed --repeats times by each method, the methods alternating, and the median wall time
// is printed with the ratio of the medians (one run, so both methods see the same machine
// load). Cases:
//  - "1 UAV, stage 1": the default scenario's first stage (N = 25, eta 0.8), from the designers'
//    start paths;
//  - "2 UAVs, mirror": two UAVs from bases 500 m apart towards users 100 m apart, the target on
//    the axis, d_min = 300 m (binding), N = 10 and N = 25, eta 0.8, 12 kJ (N = 10) or
//    25 kJ (N = 25) each; start paths the single-UAV "user" paths clipped to their side of
//    the axis (separated);
//  - "3 UAVs, 2 targets": three UAVs and two targets, N = 25, d_min = 150 m, start paths
//    problems/model/fleet_paths.hpp "straight".
// Direct: MultiUavStageNlp by Ipopt (DesignOptions' tolerances) from the same start, with the
// objective scale hint of the single-UAV direct designer.
// SCA: the one ScaDesigner from those start paths (MultiUavStage::initial_paths).
//
//   build/release/bench/fleet_sca_bench [--repeats R]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace {

using namespace isac;

struct Run {
  double objective = 0.0;
  int iterations = 0, inner_iterations = 0;
  double seconds = 0.0;
  bool success = false;
  double min_distance_m = kInfinity;
};

struct Case {
  std::string name;
  MultiUavStage stage;
  std::vector<std::vector<Vec2>> paths;
};

Vec2 mirrored(const Vec2& p, double lx) { return {lx - p[0], p[1]}; }

Case mirror_case(int n, double budget_j) {
  const ModelConstants k = ModelConstants::from(default_scenario());
  const double lx = k.lx;
  UavConstants left = k.uav(), right = k.uav();
  left.user = {700.0, 1200.0};
  right.user = mirrored(left.user, lx);
  Case c;
  c.name = "2 UAVs, mirror, N = " + std::to_string(n);
  MultiUavStage& s = c.stage;
  s.scene = k.scene();
  s.uavs = {left, right};
  s.starts = {{500.0, 100.0}, mirrored({500.0, 100.0}, lx)};
  s.energy_budgets_j = {budget_j, budget_j};
  s.target_estimates = {{lx / 2.0, 450.0}};
  s.n_waypoints = n;
  s.eta = 0.8;
  s.min_separation_m = 300.0;
  UavStageStart setup;
  setup.start = s.starts[0];
  setup.n_waypoints = n;
  setup.energy_budget_j = budget_j;
  setup.target_estimate = s.target_estimates[0];
  std::vector<Vec2> a = start_path(ModelConstants(k.scene(), left), setup, "user"), b;
  for (Vec2& p : a) p[0] = std::min(p[0], lx / 2.0 - 160.0);
  for (const Vec2& p : a) b.push_back(mirrored(p, lx));
  c.paths = {a, b};
  return c;
}

Case three_uav_case() {
  const ModelConstants k = ModelConstants::from(default_scenario());
  Case c;
  c.name = "3 UAVs, 2 targets, N = 25";
  MultiUavStage& s = c.stage;
  s.scene = k.scene();
  UavConstants a = k.uav(), b = k.uav(), d = k.uav();
  a.user = {300.0, 1200.0};
  b.user = {1200.0, 1200.0};
  d.user = {750.0, 300.0};
  s.uavs = {a, b, d};
  s.starts = {{100.0, 100.0}, {1400.0, 100.0}, {750.0, 1400.0}};
  s.energy_budgets_j = {25000.0, 25000.0, 25000.0};
  s.target_estimates = {{500.0, 700.0}, {1000.0, 800.0}};
  s.n_waypoints = 25;
  s.eta = 0.8;
  s.min_separation_m = 150.0;
  c.paths = fleet_start_paths(s, "straight").paths;
  return c;
}

Case single_case() {
  Case c;
  c.name = "1 UAV, stage 1, N = 25";
  c.stage = first_fleet_stage(default_scenario());
  c.paths = design_start_paths(c.stage);
  return c;
}

Run run_fleet_sca(const Case& c) {
  const auto t0 = std::chrono::steady_clock::now();
  MultiUavStage from = c.stage;
  from.initial_paths = c.paths;
  const StageDesign d = ScaDesigner(DesignOptions{}).design(from);
  Run r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.objective = d.metrics.objective;
  r.iterations = d.iterations;
  r.inner_iterations = d.inner_iterations;
  r.success = d.success;
  r.min_distance_m = d.metrics.min_distance_m;
  return r;
}

Run run_reference(const Case& c) {
  Run r;
  const auto t0 = std::chrono::steady_clock::now();
  {
    const MultiUavStageNlp nlp(c.stage, c.paths);
    const CompiledNlp compiled(nlp.nlp());
    const std::vector<double> x0 = nlp.variables(c.paths);
    const MultiUavStageMetrics m0 = evaluate_multi_uav_stage(c.stage, c.paths);
    const double size =
        objective_magnitude(objective_weights(c.stage), m0.sensing_m2, m0.rate_avg_bps);
    SolveRequest request;
    request.start.x = x0;
    request.hints.objective_scale = direct_objective_scale(size);
    const SolveResult s =
        IpoptSolver(DesignOptions::default_solver_options()).solve_request(compiled, request);
    const MultiUavStageMetrics m = evaluate_multi_uav_stage(c.stage, nlp.waypoints(s.x));
    r.objective = m.objective;
    r.iterations = s.iterations;
    r.inner_iterations = s.iterations;
    r.success = s.success && m.feasible;
    r.min_distance_m = m.min_distance_m;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--repeats R]\n", argv[0]);
      return 2;
    }
  }
  if (repeats < 1) {
    std::fprintf(stderr, "--repeats = %d: expected >= 1\n", repeats);
    return 2;
  }
  const std::vector<Case> cases{single_case(), mirror_case(10, 12000.0), mirror_case(25, 25000.0),
                                three_uav_case()};
  std::printf("%-28s %-10s %14s %5s %6s %6s %10s %8s %9s\n", "case", "method", "J", "ok", "iter",
              "inner", "median ms", "ratio", "min d m");
  for (const Case& c : cases) {
    const MultiUavStageMetrics start = evaluate_multi_uav_stage(c.stage, c.paths);
    std::vector<double> t_sca, t_ref;
    Run sca, ref;
    for (int k = 0; k < repeats; ++k) {
      sca = run_fleet_sca(c);
      ref = run_reference(c);
      t_sca.push_back(sca.seconds);
      t_ref.push_back(ref.seconds);
    }
    const char* ref_name = "direct";
    const double ms_sca = 1e3 * median(t_sca), ms_ref = 1e3 * median(t_ref);
    std::printf("%-28s %-10s %14.8g %5s %6s %6s %10s %8s %9.1f\n", c.name.c_str(), "start",
                start.objective, start.feasible ? "feas" : "INFEAS", "", "", "", "",
                start.min_distance_m);
    std::printf("%-28s %-10s %14.8g %5s %6d %6d %10.1f %8.2f %9.1f\n", "", "fleet-sca",
                sca.objective, sca.success ? "yes" : "NO", sca.iterations, sca.inner_iterations,
                ms_sca, ms_sca / ms_ref, sca.min_distance_m);
    std::printf("%-28s %-10s %14.8g %5s %6d %6d %10.1f %8.2f %9.1f\n", "", ref_name, ref.objective,
                ref.success ? "yes" : "NO", ref.iterations, ref.inner_iterations, ms_ref, 1.0,
                ref.min_distance_m);
    std::printf("%-28s relative J difference (sca - %s) / |%s| = %.3g\n", "", ref_name, ref_name,
                (sca.objective - ref.objective) / std::abs(ref.objective));
  }
  std::printf(
      "ratio: median wall time of the method / that of the reference, same run; "
      "%d alternating repeats\n",
      repeats);
  return 0;
}
