#include "isac/estimation/mission.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "isac/design/design_keys.hpp"
#include "isac/estimation/fleet_mission.hpp"
#include "isac/problems/model/fleet.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/printable.hpp"

namespace isac {
namespace {

double distance(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

void check_options(const MissionOptions& o) {
  check_approach_and_eta(o.approach, o.eta);
  if (o.total_waypoints < 0 || o.total_waypoints > kMaxMissionWaypoints) {
    throw MissionOptionError("total_waypoints",
                             "total waypoints = " + std::to_string(o.total_waypoints) +
                                 " must lie in [0, " + std::to_string(kMaxMissionWaypoints) +
                                 "] (0: as many as the energy allows)");
  }
  try {
    make_stage_designer(o.method, o.design);  // throws for an unknown method or start family
  } catch (const std::invalid_argument& e) {
    throw MissionOptionError("method", e.what());
  }
}

// The least energy of N_tot waypoints as the mission splits them: the first stage of
// min(n_first, N_tot) waypoints plus the reserve the loop below keeps for the rest. The first
// stage's budget is only positive when this fits in E_tot - kEnergyMarginJ (later stages then
// fit too, as the reserve of the rest covers each next stage and its own reserve).
double least_total_energy_j(const UavParams& uav, int total, int n_first) {
  const int n = std::min(n_first, total);
  return least_stage_energy_j(uav, n) + (total > n ? least_stage_energy_j(uav, total - n) : 0.0);
}

// An N_tot that E_tot cannot fly is bad input, not a design problem with a negative budget.
void check_total_affordable(const UavParams& uav, int total, int n_first) {
  const double usable = uav.energy_j - kEnergyMarginJ;
  const double needed = least_total_energy_j(uav, total, n_first);
  if (needed <= usable) return;
  int most = 0;
  while (least_total_energy_j(uav, most + 1, n_first) <= usable) ++most;
  char text[400];
  std::snprintf(text, sizeof text,
                "total waypoints = %d need at least %.1f J (flown at the least power, with their "
                "hovers), more than uav.energy_j = %g J; at most %d waypoints fit (0: as many as "
                "the energy allows)",
                total, needed, uav.energy_j, most);
  throw MissionOptionError("total_waypoints", text);
}

// Where the mission stands between stages.
struct Flight {
  Vec2 position{};
  double energy_left_j = 0.0;
  Vec2 estimate{};
  std::vector<Vec2> waypoints;
  std::vector<Vec2> hover_points;
  std::vector<int> hover_indices;  // 1-based into waypoints; counted inside each stage (eq. 32)
  std::vector<RangeMeasurement> measurements;
};

// Flies one designed stage: appends its points, measures, re-estimates.
void fly_stage(const ModelConstants& k, const Scenario& sc, const MissionOptions& o,
               const std::vector<Vec2>& path, Flight& f, StageRecord& rec, std::mt19937_64& rng,
               MissionResult& result) {
  std::vector<Vec2> hovers;
  for (int i : hover_indices(static_cast<int>(path.size()), k.mu)) {
    hovers.push_back(path[i]);
    f.hover_indices.push_back(static_cast<int>(f.waypoints.size()) + i + 1);
  }
  rec.waypoints = static_cast<int>(path.size());
  rec.hover_points = static_cast<int>(hovers.size());
  rec.energy_j = path_energy_j(k, f.position, path, rec.hover_points);
  rec.target_estimate_before = f.estimate;
  f.energy_left_j -= rec.energy_j;
  f.position = path.empty() ? f.position : path.back();
  f.waypoints.insert(f.waypoints.end(), path.begin(), path.end());
  f.hover_points.insert(f.hover_points.end(), hovers.begin(), hovers.end());
  const auto m = measure_ranges(k, hovers, sc.scene.target, rng);
  f.measurements.insert(f.measurements.end(), m.begin(), m.end());
  const MleResult mle = estimate_target(k, f.measurements, o.mle);
  if (!mle.identifiable) {
    result.warnings.push_back("after stage " + std::to_string(result.stages.size() + 1) + ": " +
                              mle.geometry_warning);
  }
  f.estimate = mle.estimate;
  rec.target_estimate_after = mle.estimate;
  rec.grid_estimate_after = mle.grid_estimate;
  result.grid_estimate = mle.grid_estimate;
}

// The benchmarks comm-only and sensing-only are weighted designs at eta 0 and 1 whatever the
// scenario's design.objective; tradeoff and one-stage use it.
bool uses_objective(const std::string& approach) {
  return approach != "comm-only" && approach != "sensing-only";
}

StageSetup stage_setup(const Scenario& sc, const Flight& f, int n, double budget, double eta,
                       const std::string& approach) {
  StageSetup s;
  s.start = f.position;
  s.n_waypoints = n;
  s.energy_budget_j = budget;
  s.target_estimate = f.estimate;
  s.earlier_waypoints = f.waypoints;
  s.earlier_hover_points = f.hover_points;
  s.eta = eta;
  s.scaling = sc.design.scaling;
  if (uses_objective(approach)) {
    // The floor and cap bind the running mission values at every stage (stage.hpp).
    s.objective = sc.design.objective;
    s.rate_floor_bps = sc.design.rate_floor_bps;
    s.rate_floor_fraction = sc.design.rate_floor_fraction;
    s.crb_cap_m2 = sc.design.crb_cap_m2;
  }
  s.vstr_mps = sc.uav.vstr_mps;
  return s;
}

void design_and_fly(const ModelConstants& k, const Scenario& sc, const MissionOptions& o,
                    const StageDesigner& designer, int n, double reserve_j, Flight& f,
                    std::mt19937_64& rng, MissionResult& result) {
  StageRecord rec;
  rec.energy_budget_j = f.energy_left_j - reserve_j - kEnergyMarginJ;
  const StageSetup setup = stage_setup(sc, f, n, rec.energy_budget_j, result.eta, o.approach);
  // The single UAV is the U = T = 1 stage of the one designer.
  const MultiUavStage stage = fleet_stage_of(k, setup);
  rec.design = o.cache ? o.cache->design(designer, stage) : designer.design(stage);
  if (rec.design.bound_unreachable) {
    // Out of this stage's reach: clipped to the extreme design flown (finish() re-counts it as
    // infeasible if it is the last stage, whose running value is the mission's).
    rec.clipped = true;
    ++result.clipped_stages;
    if (!rec.design.extreme_success) result.solver_failure = true;
  } else if (rec.design.infeasible) {
    // Counted apart from solver failures; the best design found is flown (the mission goes on,
    // so the record shows how far from the bound it stays), and nothing is relaxed.
    ++result.infeasible_stages;
  } else if (!rec.design.success) {
    result.solver_failure = true;
  }
  if (rec.design.fell_back && !rec.design.infeasible) {
    result.warnings.push_back("stage " + std::to_string(result.stages.size() + 1) + ": " +
                              rec.design.method + " ended infeasible (" + rec.design.status +
                              "); its last feasible iterate was used");
  }
  fly_stage(k, sc, o, rec.design.waypoints(), f, rec, rng, result);
  result.stages.push_back(std::move(rec));
  if (o.on_stage)
    o.on_stage(result.stages.back(), static_cast<int>(result.stages.size()), f.energy_left_j);
}

// Clarification 7: towards the midpoint at Vstr, then stay, every mu-th waypoint a hover,
// until the next waypoint no longer fits in the energy.
std::vector<Vec2> straight_benchmark_path(const ModelConstants& k, const Scenario& sc) {
  const Vec2 goal{(sc.scene.target_guess[0] + k.user[0]) / 2,
                  (sc.scene.target_guess[1] + k.user[1]) / 2};
  const Vec2 base = sc.uav.base;
  const double length = distance(goal, base);
  const Vec2 u = length > 0 ? Vec2{(goal[0] - base[0]) / length, (goal[1] - base[1]) / length}
                            : Vec2{0.0, 0.0};
  std::vector<Vec2> path;
  double energy = 0.0;
  Vec2 prev = base;
  for (int i = 1;; ++i) {
    const double along = std::min(i * sc.uav.vstr_mps * k.flight_s, length);
    const Vec2 s{base[0] + along * u[0], base[1] + along * u[1]};
    const double speed = distance(s, prev) / k.flight_s;
    double step = k.flight_s * propulsion_power_w(k.power, speed);
    if (i % k.mu == 0) step += k.hover_s * k.hover_power_w();
    if (energy + step > sc.uav.energy_j) break;
    energy += step;
    path.push_back(s);
    prev = s;
  }
  return path;
}

void finish(const ModelConstants& k, const Scenario& sc, const Flight& f, MissionResult& r) {
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    StageRecord& s = r.stages[i];
    if (!s.clipped) continue;
    const bool last = i + 1 == r.stages.size();
    if (last) {
      // The last stage's running value is the mission's: the mission misses its bound.
      s.clipped = false;
      --r.clipped_stages;
      ++r.infeasible_stages;
      continue;
    }
    // "Infeasible_Constraint: rate floor X bit/s not met (mean rate Y bit/s); ..."
    const std::string& status = s.design.status;
    const std::size_t from = status.find(": ") + 2;
    const std::string what = status.substr(from, status.find(';') - from);
    r.warnings.push_back("stage " + std::to_string(i + 1) + ": " + what +
                         ": out of this stage's reach, flown as its " +
                         (sc.design.objective == "rate-floor" ? "comm-only" : "sensing-only") +
                         " design (bound clipped)");
  }
  r.waypoints = f.waypoints;
  r.hover_indices = f.hover_indices;
  for (const RangeMeasurement& m : f.measurements) r.measurements.push_back(m.range_m);
  r.target_true = sc.scene.target;
  r.target_estimate = f.estimate;
  r.metrics.crb_m2 = reported_crb(fim_of_points(k, f.hover_points, sc.scene.target));
  r.metrics.rate_avg_bps =
      f.waypoints.empty() ? 0.0 : rate_sum_bps(k, f.waypoints) / f.waypoints.size();
  r.metrics.energy_j = 0.0;
  for (const StageRecord& s : r.stages) r.metrics.energy_j += s.energy_j;
  r.metrics.estimate_error_m = distance(f.estimate, sc.scene.target);
  r.metrics.grid_estimate_error_m = distance(r.grid_estimate, sc.scene.target);
  if (!std::isfinite(r.metrics.crb_m2)) {
    r.warnings.push_back("the FIM at the true target is singular: the CRB is infinite");
  }
}

}  // namespace

double approach_eta(const std::string& approach, double eta) {
  if (approach == "comm-only") return 0.0;
  if (approach == "sensing-only") return 1.0;
  return eta;
}

double approach_eta(const MissionOptions& o) { return approach_eta(o.approach, o.eta); }

void check_approach_and_eta(const std::string& approach, double eta) {
  const auto approaches = mission_approaches();
  if (std::find(approaches.begin(), approaches.end(), approach) == approaches.end()) {
    std::string list;
    for (const std::string& a : approaches) list += (list.empty() ? "" : ", ") + a;
    throw MissionOptionError("approach",
                             "approach = '" + printable(approach) + "' is not one of: " + list);
  }
  if (!(eta >= 0.0 && eta <= 1.0)) {
    throw MissionOptionError("eta", "eta = " + std::to_string(eta) + " must lie in [0, 1]");
  }
}

std::vector<std::string> mission_approaches() {
  return {"tradeoff", "comm-only", "sensing-only", "straight", "one-stage"};
}

int largest_affordable_stage(const UavParams& uav, double energy_j) {
  int n = 0;
  while (least_stage_energy_j(uav, n + 1) <= energy_j) ++n;
  return n;
}

std::vector<StageSetup> stage_setups_of(const Scenario& sc, const MissionResult& r) {
  std::vector<StageSetup> setups;
  if (r.approach == "straight") return setups;
  const ModelConstants k = ModelConstants::from(sc);
  std::size_t total = 0;
  for (const StageRecord& rec : r.stages) total += static_cast<std::size_t>(rec.waypoints);
  if (total != r.waypoints.size()) {
    throw std::invalid_argument("stage_setups_of: the stages hold " + std::to_string(total) +
                                " waypoints, the mission " + std::to_string(r.waypoints.size()));
  }
  Flight f;
  f.position = sc.uav.base;
  std::size_t next = 0;
  for (const StageRecord& rec : r.stages) {
    f.estimate = rec.target_estimate_before;
    setups.push_back(stage_setup(sc, f, rec.waypoints, rec.energy_budget_j, r.eta, r.approach));
    const std::vector<Vec2> path(
        r.waypoints.begin() + static_cast<std::ptrdiff_t>(next),
        r.waypoints.begin() + static_cast<std::ptrdiff_t>(next + rec.waypoints));
    for (int i : hover_indices(rec.waypoints, k.mu)) f.hover_points.push_back(path[i]);
    f.waypoints.insert(f.waypoints.end(), path.begin(), path.end());
    if (!path.empty()) f.position = path.back();
    next += static_cast<std::size_t>(rec.waypoints);
  }
  return setups;
}

void check_mission(const Scenario& sc, const MissionOptions& o) {
  validate_scenario(sc);
  check_design_solver(sc);
  // The single-UAV runner flies the scenario's single-UAV keys; a fleet's arrays would be
  // ignored without a word (found by a newcomer's try). Until there is one mission runner, a
  // fleet goes to run_fleet_mission.
  if (const Fleet fleet = fleet_of(sc); !fleet.single()) {
    throw ScenarioError("the scenario is a fleet (" + fleet_description(fleet) +
                        "): run_mission flies one UAV; fly it with run_fleet_mission "
                        "(estimation/fleet_mission.hpp)");
  }
  check_options(o);
  if (o.approach != "straight" && o.total_waypoints > 0) {
    check_total_affordable(sc.uav, o.total_waypoints,
                           o.approach == "one-stage" ? o.total_waypoints : sc.design.n_stage);
  }
}

MissionResult run_mission(const Scenario& sc, const MissionOptions& o) {
  check_mission(sc, o);
  const ModelConstants k = ModelConstants::from(sc);
  MissionResult result;
  result.approach = o.approach;
  result.eta = approach_eta(o);
  result.method = o.method;
  result.solver = o.design.solver;
  result.seed = o.seed;
  std::mt19937_64 rng(o.seed);
  Flight f;
  f.position = sc.uav.base;
  f.energy_left_j = sc.uav.energy_j;
  f.estimate = sc.scene.target_guess;

  if (o.approach == "straight") {
    StageRecord rec;
    rec.energy_budget_j = sc.uav.energy_j;
    rec.design.method = "straight";
    rec.design.status = "Not_Optimised";
    rec.design.success = true;
    fly_stage(k, sc, o, straight_benchmark_path(k, sc), f, rec, rng, result);
    result.stages.push_back(std::move(rec));
    finish(k, sc, f, result);
    return result;
  }

  const auto designer = make_stage_designer(o.method, o.design);
  const int n_stage = sc.design.n_stage;
  if (o.approach == "one-stage") {
    // The same margin as the stage budget, so the least-energy path of n fits the budget.
    const int n = o.total_waypoints > 0
                      ? o.total_waypoints
                      : largest_affordable_stage(sc.uav, sc.uav.energy_j - kEnergyMarginJ);
    if (n > kMaxDesignWaypoints) {
      throw std::invalid_argument(
          "one-stage designs all " + std::to_string(n) + " waypoints at once, more than the " +
          std::to_string(kMaxDesignWaypoints) + " of the design budget; fly fewer (--n-total <= " +
          std::to_string(kMaxDesignWaypoints) + ", a smaller uav.energy_j) or use stages");
    }
    design_and_fly(k, sc, o, *designer, n, 0.0, f, rng, result);
  } else if (o.total_waypoints > 0) {
    for (int done = 0; done < o.total_waypoints;) {
      const int n = std::min(n_stage, o.total_waypoints - done);
      const int rest = o.total_waypoints - done - n;
      const double reserve = rest > 0 ? least_stage_energy_j(sc.uav, rest) : 0.0;
      design_and_fly(k, sc, o, *designer, n, reserve, f, rng, result);
      done += n;
    }
  } else {
    const double e_min = least_stage_energy_j(sc.uav, n_stage);
    while (f.energy_left_j > e_min) {
      // Every stage spends at least e_min > 0, and validate_scenario bounds E_tot by the
      // mission budget, so this cannot loop forever; the check guards that reasoning (1e308 J
      // once did: E - e_min == E in doubles).
      if (result.stages.size() * static_cast<std::size_t>(n_stage) >
          static_cast<std::size_t>(kMaxMissionWaypoints))
        throw std::logic_error("run_mission: more stages than the waypoint budget allows");
      design_and_fly(k, sc, o, *designer, n_stage, 0.0, f, rng, result);
    }
    const int n_last = largest_affordable_stage(sc.uav, f.energy_left_j - kEnergyMarginJ);
    if (n_last > 0) design_and_fly(k, sc, o, *designer, n_last, 0.0, f, rng, result);
  }
  finish(k, sc, f, result);
  return result;
}

}  // namespace isac
