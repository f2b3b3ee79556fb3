#include "isac/estimation/studies/result_json.hpp"

#include <cmath>
#include <sstream>

#include "isac/problems/model/fleet.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {

using nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json numbers_or_null(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(finite_or_null(x));
  return a;
}

namespace {

json point(const Vec2& p) { return json::array({p[0], p[1]}); }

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

json stage_json(const StageRecord& s, bool one_uav_one_target) {
  const StageDesign& d = s.design;
  double energy_j = 0.0, charged_j = 0.0;
  for (double e : s.energy_j) energy_j += e;
  for (double e : s.charged_energy_j) charged_j += e;
  json j = {{"waypoints", s.waypoints},
            {"planned_waypoints", s.planned_waypoints},
            {"plans_tried", s.plans_tried},
            {"hover_points", s.hover_points},
            {"target_estimates_before", points(s.target_estimates_before)},
            {"target_estimates_after", points(s.target_estimates_after)},
            {"grid_estimates_after", points(s.grid_estimates_after)},
            {"energy_budgets_j", s.energy_budgets_j},
            {"energies_j", s.energy_j},
            {"energy_j", energy_j},
            {"charged_energies_j", s.charged_energy_j},
            {"charged_energy_j", charged_j},
            {"objective", finite_or_null(d.metrics.objective)},
            {"design_crb_m2", numbers_or_null(d.metrics.crb_m2)},
            {"design_rate_avg_bps", numbers_or_null(d.metrics.rate_avg_bps)},
            {"design_min_distance_m", finite_or_null(d.metrics.min_distance_m)},
            {"iterations", d.iterations},
            {"objective_history", numbers_or_null(d.objective_history)},
            {"crb_history_m2", numbers_or_null(d.crb_history)},
            {"rate_history_bps", numbers_or_null(d.rate_history)},
            {"solve_s", d.solve_s},
            {"from_cache", d.from_cache},
            {"method", d.method},
            {"start", d.start},
            {"inner_iterations", d.inner_iterations},
            {"status", d.status},
            {"success", d.success},
            {"fell_back", d.fell_back},
            {"infeasible", d.infeasible},
            {"clipped", s.clipped}};
  if (one_uav_one_target) {
    j["target_estimate_before"] = point(s.target_estimates_before.at(0));
    j["target_estimate_after"] = point(s.target_estimates_after.at(0));
    j["grid_estimate_after"] = point(s.grid_estimates_after.at(0));
    j["energy_budget_j"] = s.energy_budgets_j.at(0);
  }
  return j;
}

}  // namespace

json mission_to_json(const MissionResult& r, const Scenario& scenario) {
  const Fleet fleet = fleet_of(scenario);
  const bool one = r.uavs.size() == 1 && r.targets.size() == 1;
  json uavs = json::array();
  for (std::size_t u = 0; u < r.uavs.size(); ++u) {
    const MissionUav& a = r.uavs[u];
    uavs.push_back(uav_json(a.waypoints, a.hover_indices, a.energy_j, a.user, a.rate_avg_bps,
                            fleet.uavs.at(u).base, a.measurements));
    uavs.back()["charged_energy_j"] = a.charged_energy_j;
  }
  json targets = json::array();
  for (const MissionTarget& t : r.targets) {
    json j = target_json(t.true_position, t.guess, t.estimate, t.grid_estimate, t.crb_m2,
                         t.estimate_error_m);
    j["grid_estimate_error_m"] = t.grid_estimate_error_m;
    if (t.tracked) {  // a moving target or one with a prior (a plain one's record is as it was)
      j["positions_at"] = "end of the mission";
      j["position_at_time_0"] = point(t.truth.position);
      j["velocity_mps"] = point(t.truth.velocity_mps);
      j["estimated_velocity_mps"] = point(t.estimated_velocity_mps);
      j["velocity_estimated"] = t.prior.estimates_velocity();
      j["posterior_crb_m2"] = finite_or_null(t.posterior_crb_m2);
      if (t.prior.has_process_noise()) {
        j["accel_noise_mps2"] = t.prior.accel_noise_mps2;
        json path = json::array();  // the true state at every hover time and the end
        for (const TargetState& x : t.true_path)
          path.push_back({{"time_s", x.time_s},
                          {"position", point(x.position_m)},
                          {"velocity_mps", point(x.velocity_mps)}});
        j["true_path"] = path;
      }
    }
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
  for (const StageRecord& s : r.stages) stages.push_back(stage_json(s, one));
  const MissionMetrics& m = r.metrics;
  const std::size_t n_uavs = r.uavs.size();
  json out = {{"schema_version", kResultSchemaVersion},
              {"approach", name_of(r.approach)},
              {"eta", r.eta},
              {"method", r.method},
              {"solver", r.solver},
              {"seed", r.seed},
              {"scenario", scenario_to_json(scenario)},
              {"uavs", uavs},
              {"targets", targets},
              {"users", users},
              {"stages", stages},
              // crb_m2 is C (the sum over targets), rate_avg_bps R (the mean over UAVs),
              // estimate_error_m the root of the summed squared errors: MODEL.md's numbers for
              // one UAV and one target; waypoints and hover_points are summed over the UAVs.
              {"metrics",
               {{"crb_m2", finite_or_null(m.crb_sum_m2)},
                {"crb_sum_m2", finite_or_null(m.crb_sum_m2)},
                {"crb_worst_m2", finite_or_null(m.crb_worst_m2)},
                {"rate_avg_bps", m.rate_mean_bps},
                {"rate_sum_bps", m.rate_sum_bps},
                {"energy_j", m.energy_j},
                {"charged_energy_j", m.charged_energy_j},
                {"estimate_error_m", std::sqrt(m.error_sq_m2)},
                {"grid_estimate_error_m", std::sqrt(m.grid_error_sq_m2)},
                {"min_distance_m", finite_or_null(m.min_distance_m)},
                {"waypoints", m.waypoints * n_uavs},
                {"hover_points", m.hover_points * n_uavs}}},
              {"solver_failure", r.solver_failure},
              {"infeasible_stages", r.infeasible_stages},
              {"clipped_stages", r.clipped_stages},
              {"warnings", r.warnings}};
  if (one) {
    const MissionUav& a = r.uavs[0];
    const MissionTarget& t = r.targets[0];
    out["waypoints"] = points(a.waypoints);
    out["hover_indices"] = a.hover_indices;
    out["measurements"] = a.measurements.at(0);
    out["target_true"] = point(t.true_position);
    out["target_estimate"] = point(t.estimate);
    out["target_grid_estimate"] = point(t.grid_estimate);
  }
  return out;
}

std::string trajectory_csv(const MissionResult& r) {
  std::ostringstream os;
  os.precision(10);
  const std::size_t n_targets = r.targets.size();
  os << "uav,index,x_m,y_m,stage,hover";
  for (std::size_t j = 0; j < n_targets; ++j) os << ",range_target" << j << "_m";
  os << "\n";
  for (std::size_t u = 0; u < r.uavs.size(); ++u) {
    const MissionUav& a = r.uavs[u];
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

}  // namespace isac
