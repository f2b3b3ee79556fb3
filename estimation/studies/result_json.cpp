#include "isac/estimation/studies/result_json.hpp"

#include <cmath>
#include <sstream>

#include "isac/problems/model/fleet.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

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

json points(const std::vector<Vec2>& v) {
  json a = json::array();
  for (const Vec2& p : v) a.push_back(point(p));
  return a;
}

json uav_json(const std::vector<Vec2>& waypoints, const std::vector<int>& hover_indices,
              double energy_j, int user, double rate_avg_bps, const Vec2& base,
              const std::vector<std::vector<double>>& measurements) {
  json m = json::array();
  for (const auto& ranges : measurements) m.push_back(ranges);
  return {{"waypoints", points(waypoints)},
          {"hover_indices", hover_indices},
          {"energy_j", energy_j},
          {"user", user},
          {"rate_avg_bps", rate_avg_bps},
          {"base", point(base)},
          {"measurements", m}};
}

json target_json(const Vec2& truth, const Vec2& guess, const Vec2& estimate,
                 const Vec2& grid_estimate, double crb_m2, double estimate_error_m) {
  return {{"true", point(truth)},
          {"guess", point(guess)},
          {"estimate", point(estimate)},
          {"grid_estimate", point(grid_estimate)},
          {"crb_m2", finite_or_null(crb_m2)},
          {"estimate_error_m", estimate_error_m}};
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
  return {{"schema_version", kResultSchemaVersion},
          {"uavs",
           json::array({uav_json(r.waypoints, r.hover_indices, r.metrics.energy_j, 0,
                                 r.metrics.rate_avg_bps, scenario.uav.base, {r.measurements})})},
          {"targets", json::array({target_json(r.target_true, scenario.scene.target_guess,
                                               r.target_estimate, r.grid_estimate, r.metrics.crb_m2,
                                               r.metrics.estimate_error_m)})},
          {"approach", r.approach},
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

json mission_to_json(const FleetMissionResult& r, const Scenario& scenario) {
  const Fleet fleet = fleet_of(scenario);
  json uavs = json::array();
  for (std::size_t u = 0; u < r.uavs.size(); ++u) {
    const FleetUavResult& a = r.uavs[u];
    uavs.push_back(uav_json(a.waypoints, a.hover_indices, a.energy_j, a.user, a.rate_avg_bps,
                            fleet.uavs.at(u).base, a.measurements));
  }
  json targets = json::array();
  for (const FleetTargetResult& t : r.targets) {
    json j = target_json(t.true_position, t.guess, t.estimate, t.grid_estimate, t.crb_m2,
                         t.estimate_error_m);
    j["grid_estimate_error_m"] = t.grid_estimate_error_m;
    targets.push_back(j);
  }
  json users = json::array();
  for (std::size_t i = 0; i < r.users.size(); ++i) {
    users.push_back({{"position", point(fleet.users.at(i).position)},
                     {"velocity_mps", point(fleet.users.at(i).velocity_mps)},
                     {"uavs", r.users[i].uavs},
                     {"received_rate_bps", r.users[i].received_rate_bps}});
  }
  json stages = json::array();
  for (const FleetStageRecord& s : r.stages) {
    const StageDesign& d = s.design;
    stages.push_back({{"waypoints", s.waypoints},
                      {"hover_points", s.hover_points},
                      {"target_estimates_before", points(s.target_estimates_before)},
                      {"target_estimates_after", points(s.target_estimates_after)},
                      {"grid_estimates_after", points(s.grid_estimates_after)},
                      {"energy_budgets_j", s.energy_budgets_j},
                      {"energy_j", s.energy_j},
                      {"objective", finite_or_null(d.metrics.objective)},
                      {"design_crb_m2", numbers(d.metrics.crb_m2)},
                      {"design_rate_avg_bps", numbers(d.metrics.rate_avg_bps)},
                      {"design_min_distance_m", finite_or_null(d.metrics.min_distance_m)},
                      {"iterations", d.iterations},
                      {"inner_iterations", d.inner_iterations},
                      {"solve_s", d.solve_s},
                      {"method", d.method},
                      {"start", d.start},
                      {"status", d.status},
                      {"success", d.success},
                      {"fell_back", d.fell_back}});
  }
  std::size_t waypoints = 0, hover_points = 0;
  for (const FleetUavResult& a : r.uavs) {
    waypoints += a.waypoints.size();
    hover_points += a.hover_indices.size();
  }
  return {{"schema_version", kResultSchemaVersion},
          {"approach", r.approach},
          {"eta", r.eta},
          {"method", r.method},
          {"solver", r.solver},
          {"seed", r.seed},
          {"scenario", scenario_to_json(scenario)},
          {"uavs", uavs},
          {"targets", targets},
          {"users", users},
          {"stages", stages},
          {"metrics",
           {{"crb_sum_m2", finite_or_null(r.metrics.crb_sum_m2)},
            {"crb_worst_m2", finite_or_null(r.metrics.crb_worst_m2)},
            {"rate_sum_bps", r.metrics.rate_sum_bps},
            {"energy_j", r.metrics.energy_j},
            {"min_distance_m", finite_or_null(r.metrics.min_distance_m)},
            {"waypoints", waypoints},
            {"hover_points", hover_points}}},
          {"solver_failure", r.solver_failure},
          {"warnings", r.warnings}};
}

std::string trajectory_csv(const FleetMissionResult& r) {
  std::ostringstream os;
  os.precision(10);
  const std::size_t n_targets = r.targets.size();
  os << "uav,index,x_m,y_m,stage,hover";
  for (std::size_t j = 0; j < n_targets; ++j) os << ",range_target" << j << "_m";
  os << "\n";
  for (std::size_t u = 0; u < r.uavs.size(); ++u) {
    const FleetUavResult& a = r.uavs[u];
    std::size_t i = 0, hover = 0;
    for (std::size_t s = 0; s < r.stages.size(); ++s) {
      for (int k = 0; k < r.stages[s].waypoints; ++k, ++i) {
        const bool is_hover = hover < a.hover_indices.size() &&
                              static_cast<std::size_t>(a.hover_indices[hover]) == i + 1;
        os << u << "," << i + 1 << "," << a.waypoints[i][0] << "," << a.waypoints[i][1] << ","
           << s + 1 << "," << (is_hover ? 1 : 0);
        for (std::size_t j = 0; j < n_targets; ++j) {
          os << ",";
          if (is_hover) os << a.measurements[j][hover];
        }
        os << "\n";
        if (is_hover) ++hover;
      }
    }
  }
  return os.str();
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
