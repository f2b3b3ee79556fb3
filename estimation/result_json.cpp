#include "isac/estimation/result_json.hpp"

#include <cmath>
#include <sstream>

#include "isac/problems/scenario_io.hpp"

namespace isac {

using nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

namespace {

json point(const Vec2& p) { return json::array({p[0], p[1]}); }

json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(finite_or_null(x));
  return a;
}

}  // namespace

json mission_to_json(const MissionResult& r, const Scenario& scenario) {
  json waypoints = json::array();
  for (const Vec2& p : r.waypoints) waypoints.push_back(point(p));
  json stages = json::array();
  for (const StageRecord& s : r.stages) {
    stages.push_back({{"waypoints", s.waypoints},
                      {"hover_points", s.hover_points},
                      {"target_estimate_before", point(s.target_estimate_before)},
                      {"target_estimate_after", point(s.target_estimate_after)},
                      {"grid_estimate_after", point(s.grid_estimate_after)},
                      {"energy_budget_j", s.energy_budget_j},
                      {"energy_j", s.energy_j},
                      {"iterations", s.design.iterations},
                      {"objective_history", numbers(s.design.objective_history)},
                      {"crb_history_m2", numbers(s.design.crb_history)},
                      {"rate_history_bps", numbers(s.design.rate_history)},
                      {"solve_s", s.design.solve_s},
                      {"from_cache", s.design.from_cache},
                      {"method", s.design.method},
                      {"start", s.design.start},
                      {"inner_iterations", s.design.inner_iterations},
                      {"status", s.design.status},
                      {"success", s.design.success},
                      {"fell_back", s.design.fell_back},
                      {"infeasible", s.design.infeasible},
                      {"clipped", s.clipped}});
  }
  return {{"approach", r.approach},
          {"eta", r.eta},
          {"method", r.method},
          {"solver", r.solver},
          {"seed", r.seed},
          {"scenario", scenario_to_json(scenario)},
          {"waypoints", waypoints},
          {"hover_indices", r.hover_indices},
          {"measurements", r.measurements},
          {"target_true", point(r.target_true)},
          {"target_estimate", point(r.target_estimate)},
          {"target_grid_estimate", point(r.grid_estimate)},
          {"stages", stages},
          {"metrics",
           {{"crb_m2", finite_or_null(r.metrics.crb_m2)},
            {"rate_avg_bps", r.metrics.rate_avg_bps},
            {"energy_j", r.metrics.energy_j},
            {"estimate_error_m", r.metrics.estimate_error_m},
            {"grid_estimate_error_m", r.metrics.grid_estimate_error_m},
            {"waypoints", r.waypoints.size()},
            {"hover_points", r.hover_indices.size()}}},
          {"solver_failure", r.solver_failure},
          {"infeasible_stages", r.infeasible_stages},
          {"clipped_stages", r.clipped_stages},
          {"warnings", r.warnings}};
}

std::string trajectory_csv(const MissionResult& r) {
  std::ostringstream os;
  os.precision(10);
  os << "index,x_m,y_m,stage,hover,range_m\n";
  std::size_t i = 0, hover = 0;
  for (std::size_t s = 0; s < r.stages.size(); ++s) {
    for (int j = 0; j < r.stages[s].waypoints; ++j, ++i) {
      const bool is_hover = hover < r.hover_indices.size() &&
                            static_cast<std::size_t>(r.hover_indices[hover]) == i + 1;
      os << i + 1 << "," << r.waypoints[i][0] << "," << r.waypoints[i][1] << "," << s + 1 << ","
         << (is_hover ? 1 : 0) << ",";
      if (is_hover) os << r.measurements[hover++];
      os << "\n";
    }
  }
  return os.str();
}

}  // namespace isac
