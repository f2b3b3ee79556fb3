// One side of the stage-solve A/B benchmark: see ab_stage_case.hpp. Uses only interfaces that
// exist in every version compared (default_scenario, ModelConstants::from, StageSetup,
// make_stage_designer, StageDesign's success, fell_back, status, metrics, iteration counts and
// solve_s).
#include "bench/ab/ab_stage_case.hpp"

#include <chrono>
#include <map>
#include <memory>

#include "problems/scenario.hpp"
#include "problems/stage.hpp"
#include "solvers/stage_design.hpp"

namespace isac {

isac_ab::StageOutcome ab_design_stage(const std::string& method, const isac_ab::StageCase& c) {
  static std::map<std::string, std::unique_ptr<StageDesigner>> designers;
  std::unique_ptr<StageDesigner>& designer = designers[method];
  if (!designer) designer = make_stage_designer(method);

  Scenario sc = default_scenario();
  sc.uav.energy_j = c.uav_energy_j;
  sc.design.n_stage = c.design_n_stage;
  sc.design.eta = c.design_eta;
  const ModelConstants k = ModelConstants::from(sc);
  StageSetup s;
  s.start = c.start;
  s.n_waypoints = c.n_waypoints;
  s.energy_budget_j = c.energy_budget_j;
  s.target_estimate = c.target_estimate;
  s.earlier_waypoints = c.earlier_waypoints;
  s.earlier_hover_points = c.earlier_hover_points;
  s.eta = c.eta;
  s.scaling = c.scaling;
  s.vstr_mps = c.vstr_mps;
  s.initial_waypoints = c.initial_waypoints;

  const auto t0 = std::chrono::steady_clock::now();
  const StageDesign d = designer->design(k, s);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  isac_ab::StageOutcome o;
  o.success = d.success;
  o.fell_back = d.fell_back;
  o.status = d.status;
  o.objective = d.metrics.objective;
  o.feasible = d.metrics.feasible;
  o.iterations = d.iterations;
  o.inner_iterations = d.inner_iterations;
  o.solve_s = d.solve_s;
  o.wall_s = wall;
  return o;
}

}  // namespace isac
