#include "isac/problems/problem_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "isac/problems/direct_stage_nlp.hpp"
#include "isac/problems/hock_schittkowski.hpp"
#include "isac/problems/propulsion.hpp"
#include "isac/problems/scenario.hpp"

namespace isac {
namespace {

// Stage energies below 1.25 E_min(N) are raised to it: at N = 400 the scenario's 35 kJ is
// below the 89 kJ the shortest flight of 400 waypoints needs (infeasible), and at exactly
// E_min the only feasible path is the power-minimising one (no room to trade).
constexpr double kEnergyMargin = 1.25;

ProblemEntry stage_entry(int n, double eta) {
  Scenario s = default_scenario();
  s.design.n_stage = n;
  s.design.eta = eta;
  const double least = least_stage_energy_j(s.uav, n);
  s.uav.energy_j = std::max(s.uav.energy_j, kEnergyMargin * least);
  auto stage = std::make_shared<StageInstance>();
  stage->constants = ModelConstants::from(s);
  stage->setup = first_stage_setup(s);
  ProblemEntry e;
  e.name = fmt::format("stage-n{}-eta{}", n, eta);
  e.family = "stage";
  e.description = fmt::format(
      "direct stage NLP P2(1), default scenario, N = {}, eta = {}, E = {:.0f} J; {} variables", n,
      eta, s.uav.energy_j, 2 * n);
  const std::vector<Vec2> start = initial_stage_path(stage->constants, stage->setup);
  const StageData data = stage_data(stage->constants, stage->setup);
  const StageMetrics m0 = evaluate_stage(stage->constants, stage->setup, data, start);
  const double magnitude = objective_magnitude(data.weights, m0);
  e.objective_scale = std::isfinite(magnitude) && magnitude > 0.0 ? 1.0 / magnitude : 1.0;
  e.stage = stage;
  e.build = [stage, start] { return DirectStageNlp(stage->constants, stage->setup, start).nlp(); };
  return e;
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
