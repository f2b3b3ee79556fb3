#include "isac/problems/testset/problem_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "isac/problems/model/fleet_paths.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario.hpp"
#include "isac/problems/testset/hock_schittkowski.hpp"

namespace isac {
namespace {

// Stage energies below 1.25 E_min(N) are raised to it: at N = 400 the scenario's 35 kJ is
// below the 89 kJ the shortest flight of 400 waypoints needs (infeasible), and at exactly
// E_min the only feasible path is the power-minimising one (no room to trade).
constexpr double kEnergyMargin = 1.25;

// An entry of a stage problem of any fleet, started from the straight start paths (those the
// designers start from), its objective scaled to order one there (objective_magnitude).
ProblemEntry stage_problem_entry(const std::string& name, const std::string& family,
                                 const std::string& description, const MultiUavStage& stage) {
  ProblemEntry e;
  e.name = name;
  e.family = family;
  e.description = description;
  const std::vector<std::vector<Vec2>> start = fleet_start_paths(stage, "straight").paths;
  const MultiUavStageMetrics m0 = evaluate_multi_uav_stage(stage, start);
  const double magnitude =
      objective_magnitude(objective_weights(stage), m0.sensing_m2, m0.rate_avg_bps);
  e.objective_scale = std::isfinite(magnitude) && magnitude > 0.0 ? 1.0 / magnitude : 1.0;
  e.stage = std::make_shared<const MultiUavStage>(stage);
  e.build = [stage, start, name] { return MultiUavStageNlp(stage, start, name).nlp(); };
  return e;
}

ProblemEntry stage_entry(int n, double eta) {
  Scenario s = default_scenario();
  s.design.n_stage = n;
  s.design.eta = eta;
  const double least = least_stage_energy_j(s.uav, n);
  s.uav.energy_j = std::max(s.uav.energy_j, kEnergyMargin * least);
  return stage_problem_entry(
      fmt::format("stage-n{}-eta{}", n, eta), "stage",
      fmt::format(
          "direct stage NLP P2(1), default scenario, N = {}, eta = {}, E = {:.0f} J; {} variables",
          n, eta, s.uav.energy_j, 2 * n),
      first_fleet_stage(s));
}

// A fleet on the default scenario's constants: UAV u from bases[u] serves users[u]; all sense
// the targets (estimates = positions here); 35 kJ per UAV, separation 100 m.
MultiUavStage fleet_stage(const std::vector<Vec2>& bases, const std::vector<Vec2>& users,
                          const std::vector<Vec2>& targets, int n, TargetObjective objective) {
  Scenario s = default_scenario();
  for (std::size_t u = 0; u < bases.size(); ++u) {
    FleetUavParams p;
    static_cast<UavParams&>(p) = s.uav;
    p.base = bases[u];
    p.user = static_cast<int>(u);
    s.fleet.uavs.push_back(p);
    s.fleet.users.push_back(UserParams{users[u], {0.0, 0.0}});
  }
  for (const Vec2& t : targets) s.fleet.targets.push_back(TargetParams{t, t});
  s.design.n_stage = n;
  s.design.min_separation_m = 100.0;
  s.design.target_objective = objective;
  return first_fleet_stage(s);
}

ProblemEntry fleet_entry(const std::string& name, const MultiUavStage& stage) {
  const MultiUavStageNlp probe(stage, fleet_start_paths(stage, "straight").paths, name);
  return stage_problem_entry(
      name, "fleet",
      fmt::format(
          "multi-UAV stage NLP, {} UAVs x {} targets, N = {} each, eta = {}, {} CRB~, separation "
          "{:.0f} m; {} variables, {} constraints",
          stage.uavs.size(), stage.target_estimates.size(), stage.n_waypoints, stage.eta,
          stage.target_objective, stage.min_separation_m, probe.nlp().n_variables(),
          probe.nlp().n_constraints()),
      stage);
}

std::vector<ProblemEntry> make_set() {
  std::vector<ProblemEntry> set;
  for (const HsProblem& p : hock_schittkowski_problems()) {
    ProblemEntry e;
    e.name = std::string(p.name);
    e.family = "hock-schittkowski";
    e.description = std::string(p.description) + " (Hock & Schittkowski 1981)";
    e.build = p.build;
    e.f_star = p.f_star;
    e.x_star = p.x_star;
    set.push_back(std::move(e));
  }
  for (const int n : problem_set_stage_sizes()) {
    for (const double eta : problem_set_stage_etas()) set.push_back(stage_entry(n, eta));
  }
  // Several UAVs (issue 10): the scenes of examples/two_uav_stage.cpp and of
  // bench/fleet_stage_bench.cpp's 3-UAV case, from the fleet's straight start paths.
  set.push_back(fleet_entry(
      "fleet-u2-n25",
      fleet_stage({{100.0, 100.0}, {1400.0, 100.0}}, {{1300.0, 1200.0}, {200.0, 1300.0}},
                  {{1200.0, 700.0}, {400.0, 900.0}}, 25, TargetObjective::sum)));
  set.push_back(
      fleet_entry("fleet-u3-n25-worst",
                  fleet_stage({{100.0, 100.0}, {750.0, 100.0}, {1400.0, 100.0}},
                              {{1300.0, 1200.0}, {200.0, 1300.0}, {750.0, 1400.0}},
                              {{1200.0, 700.0}, {400.0, 900.0}}, 25, TargetObjective::worst)));
  return set;
}

}  // namespace

const std::vector<int>& problem_set_stage_sizes() {
  static const std::vector<int> sizes = {25, 80, 400};
  return sizes;
}

const std::vector<double>& problem_set_stage_etas() {
  static const std::vector<double> etas = {0.2, 0.5, 0.8};
  return etas;
}

const std::vector<ProblemEntry>& problem_set() {
  static const std::vector<ProblemEntry> set = make_set();
  return set;
}

std::vector<std::string> problem_set_names() {
  std::vector<std::string> names;
  for (const ProblemEntry& e : problem_set()) names.push_back(e.name);
  return names;
}

const ProblemEntry& problem_set_entry(const std::string& name) {
  for (const ProblemEntry& e : problem_set()) {
    if (e.name == name) return e;
  }
  std::string valid;
  for (const ProblemEntry& e : problem_set()) valid += (valid.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument("unknown problem '" + name + "'; valid: " + valid);
}

}  // namespace isac
