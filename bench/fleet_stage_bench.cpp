// Fleet stage benchmark (issue 10, deliverable 7): how long the direct method takes to design
// one stage of several UAVs, against the single-UAV stage of the same length as the ratio
// reference, measured side by side in one run.
//
// A timed run that prints a table (not Google Benchmark: one design is the unit). Cases, all
// first stages on the default scenario's constants (eta 0.8, 35 kJ per UAV, from the bases):
//   1 UAV x 1 target, N = 25     the single-UAV direct designer (make_stage_designer)
//   3 UAVs x 2 targets, N = 25   bases (100, 100), (750, 100), (1400, 100); users (1300, 1200),
//                                (200, 1300), (750, 1400); targets (1200, 700), (400, 900);
//                                separation 100 m
//   1 UAV x 1 target, N = 80     the single-UAV direct designer
//   2 UAVs x 1 target, N = 80    bases (100, 100), (1400, 100); users (1300, 1200),
//                                (200, 1300); target (1200, 700); separation 100 m
// Both methods use their default starts (straight and user) and reuse their compiled NLP
// after the first design of a shape; the first design of each case (with the build and
// compilation) is reported apart, the rest as the median of --rounds rounds, the cases
// alternating within each round (so machine load hits them alike). Ratios are of the medians.
//
//   build/release/bench/fleet_stage_bench [--rounds 5]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_stage.hpp"

namespace {

using namespace isac;

struct Run {
  double solve_s = 0.0;
  int iterations = 0;
  bool success = false;
  std::string start;
};

struct Case {
  std::string label;
  int uavs = 1, targets = 1, n = 0, variables = 0, constraints = 0;
  std::string reference;  // label of the single-UAV case of the same N ("" for those)
  std::function<Run()> design;
  Run first;
  std::vector<Run> runs;
};

MultiUavStage fleet_stage(const Scenario& sc, const std::vector<Vec2>& bases,
                          const std::vector<Vec2>& users, const std::vector<Vec2>& targets, int n) {
  const ModelConstants k = ModelConstants::from(sc);
  MultiUavStage s;
  s.scene = k.scene();
  for (std::size_t u = 0; u < bases.size(); ++u) {
    UavConstants c = k.uav();
    c.user = users[u];
    s.uavs.push_back(c);
    s.starts.push_back(bases[u]);
    s.energy_budgets_j.push_back(sc.uav.energy_j);
    s.vstr_mps.push_back(sc.uav.vstr_mps);
  }
  s.target_estimates = targets;
  s.n_waypoints = n;
  s.eta = sc.design.eta;
  s.min_separation_m = 100.0;
  return s;
}

Case single_case(const Scenario& sc, int n) {
  Case c;
  c.label = "1 UAV x 1 target, N = " + std::to_string(n);
  c.n = n;
  MultiUavStage stage = first_fleet_stage(sc);  // one UAV: a fleet of one
  stage.n_waypoints = n;
  c.variables = 2 * n;
  c.constraints = n + 1;
  c.design = [stage] {
    const StageDesign d = make_stage_designer("direct")->design(stage);
    return Run{d.solve_s, d.inner_iterations, d.success, d.start};
  };
  return c;
}

Case fleet_case(const MultiUavStage& stage, const std::string& reference) {
  Case c;
  c.uavs = static_cast<int>(stage.uavs.size());
  c.targets = static_cast<int>(stage.target_estimates.size());
  c.n = stage.n_waypoints;
  c.label = std::to_string(c.uavs) + " UAVs x " + std::to_string(c.targets) + " target" +
            (c.targets > 1 ? "s" : "") + ", N = " + std::to_string(c.n);
  c.reference = reference;
  const MultiUavStageNlp nlp(
      stage,
      std::vector<std::vector<Vec2>>(stage.uavs.size(), std::vector<Vec2>(c.n, stage.starts[0])));
  c.variables = nlp.nlp().n_variables();
  c.constraints = nlp.nlp().n_constraints();
  c.design = [stage] {
    const StageDesign d = make_stage_designer("direct")->design(stage);
    return Run{d.solve_s, d.inner_iterations, d.success, d.start};
  };
  return c;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rounds" && i + 1 < argc) {
      rounds = std::atoi(argv[++i]);
      if (rounds < 1) {
        std::fprintf(stderr, "fleet_stage_bench: --rounds = %s: expected >= 1\n", argv[i]);
        return 2;
      }
    } else {
      std::fprintf(stderr, "usage: fleet_stage_bench [--rounds R]\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  const Scenario sc = default_scenario();
  std::vector<Case> cases;
  cases.push_back(single_case(sc, 25));
  cases.push_back(fleet_case(fleet_stage(sc, {{100.0, 100.0}, {750.0, 100.0}, {1400.0, 100.0}},
                                         {{1300.0, 1200.0}, {200.0, 1300.0}, {750.0, 1400.0}},
                                         {{1200.0, 700.0}, {400.0, 900.0}}, 25),
                             cases[0].label));
  cases.push_back(single_case(sc, 80));
  cases.push_back(
      fleet_case(fleet_stage(sc, {{100.0, 100.0}, {1400.0, 100.0}},
                             {{1300.0, 1200.0}, {200.0, 1300.0}}, {{1200.0, 700.0}}, 80),
                 cases[2].label));

  for (Case& c : cases) c.first = c.design();  // builds and compiles each shape
  for (int r = 0; r < rounds; ++r) {
    for (Case& c : cases) c.runs.push_back(c.design());
  }

  std::printf("fleet_stage_bench: direct designs, %d rounds after a first design per case\n\n",
              rounds);
  std::printf(
      "| case | variables | constraints | success | start kept | Ipopt it./design | first design "
      "(with compile), s | median design, s | ms / Ipopt it. | time ratio | iteration ratio "
      "|\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    std::vector<double> t, it;
    int successes = 0;
    for (const Run& r : c.runs) {
      t.push_back(r.solve_s);
      it.push_back(r.iterations);
      successes += r.success ? 1 : 0;
    }
    const double med_t = median(t), med_it = median(it);
    std::string ratio_t = "1 (reference)", ratio_it = "1 (reference)";
    for (const Case& ref : cases) {
      if (ref.label != c.reference) continue;
      std::vector<double> rt, rit;
      for (const Run& r : ref.runs) rt.push_back(r.solve_s), rit.push_back(r.iterations);
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f", med_t / median(rt));
      ratio_t = buf;
      std::snprintf(buf, sizeof buf, "%.2f", med_it / median(rit));
      ratio_it = buf;
    }
    std::printf("| %s | %d | %d | %d/%zu | %s | %.0f | %.3f | %.3f | %.2f | %s | %s |\n",
                c.label.c_str(), c.variables, c.constraints, successes, c.runs.size(),
                c.runs.back().start.c_str(), med_it, c.first.solve_s, med_t,
                1e3 * med_t / std::max(1.0, med_it), ratio_t.c_str(), ratio_it.c_str());
  }
  return 0;
}
