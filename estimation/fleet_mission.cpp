#include "isac/estimation/fleet_mission.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "isac/design/design_keys.hpp"
#include "isac/estimation/measurements.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/printable.hpp"

namespace isac {
namespace {

double distance(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

void check_options(const FleetMissionOptions& o) {
  check_approach_and_eta(o.approach, o.eta);
  const std::vector<std::string> methods = stage_designer_names();
  if (std::find(methods.begin(), methods.end(), o.method) == methods.end()) {
    std::string list;
    for (const std::string& m : methods) list += (list.empty() ? "" : ", ") + m;
    throw MissionOptionError("method", "method = '" + printable(o.method) +
                                           "' is not one of the stage designers: " + list);
  }
}

// One UAV between stages.
struct UavFlight {
  Vec2 position{};
  double energy_left_j = 0.0;
  std::vector<Vec2> waypoints;
  std::vector<Vec2> hover_points;
  std::vector<int> hover_indices;                        // 1-based into waypoints
  std::vector<std::vector<RangeMeasurement>> by_target;  // all its measurements, per target
  std::vector<std::mt19937_64> streams;                  // per target
};

// Where the fleet stands between stages.
struct FleetFlight {
  MultiUavStage first_stage;  // first_fleet_stage(scenario)
  SceneConstants scene;       // first_stage's
  std::vector<UavConstants> uavs;
  std::vector<UavFlight> flights;
  std::vector<Vec2> estimates;  // per target
};

// UAV u's user at waypoint n (1-based over the mission).
UavConstants serving_at(const Fleet& fleet, const FleetFlight& f, int u, int n) {
  UavConstants c = f.uavs[u];
  const UserParams& user = fleet.users.at(static_cast<std::size_t>(fleet.uavs[u].user));
  if (user.velocity_mps[0] != 0.0 || user.velocity_mps[1] != 0.0)
    c.user = user_position_at(user, f.scene, waypoint_time_s(f.scene, n));
  return c;
}

// Sum of UAV u's rates over its waypoints [from, to) (0-based), its user where it is then.
double rate_sum_of(const Fleet& fleet, const FleetFlight& f, int u, std::size_t from,
                   std::size_t to) {
  double r = 0.0;
  const std::vector<Vec2>& w = f.flights[u].waypoints;
  for (std::size_t i = from; i < to; ++i) {
    r += rate_bps(f.scene, serving_at(fleet, f, u, static_cast<int>(i) + 1), w[i][0], w[i][1]);
  }
  return r;
}

bool any_user_moves(const Fleet& fleet) {
  return std::any_of(fleet.users.begin(), fleet.users.end(), [](const UserParams& u) {
    return u.velocity_mps[0] != 0.0 || u.velocity_mps[1] != 0.0;
  });
}

// The stage problem of n waypoints at the fleet's state.
// What does not change between stages (constants, Vstr of the start paths, separation, target
// objective) is first_fleet_stage's, the one reading of a scenario into a stage.
MultiUavStage stage_problem(const Fleet& fleet, const FleetFlight& f, int n,
                            const std::vector<double>& budgets, double eta) {
  const int n_uavs = fleet.n_uavs();
  MultiUavStage st = f.first_stage;
  st.energy_budgets_j = budgets;
  st.target_estimates = f.estimates;
  st.n_waypoints = n;
  st.eta = eta;
  st.user_tracks.clear();
  const int earlier = static_cast<int>(f.flights[0].waypoints.size());
  st.starts.clear();
  for (int u = 0; u < n_uavs; ++u) st.starts.push_back(f.flights[u].position);
  if (earlier > 0) {
    st.earlier_waypoints = earlier;
    for (const Vec2& t : f.estimates) {
      Fim<double> fim;
      for (int u = 0; u < n_uavs; ++u)
        fim += fim_of_points(f.scene, f.uavs[u], f.flights[u].hover_points, t);
      st.earlier_fims.push_back(fim);
    }
    for (int u = 0; u < n_uavs; ++u)
      st.earlier_rate_sums_bps.push_back(
          rate_sum_of(fleet, f, u, 0, f.flights[u].waypoints.size()));
  }
  if (any_user_moves(fleet)) {
    for (int u = 0; u < n_uavs; ++u) {
      std::vector<Vec2> track;
      for (int i = 1; i <= n; ++i) track.push_back(serving_at(fleet, f, u, earlier + i).user);
      st.user_tracks.push_back(track);
    }
  }
  return st;
}

// Flies the stage's paths (one per UAV, all of rec.waypoints): appends them, measures every
// target from every UAV's hovering points, and re-estimates each target by the fused MLE.
void fly_stage(const Fleet& fleet, const FleetMissionOptions& o,
               const std::vector<std::vector<Vec2>>& paths, FleetFlight& f, FleetStageRecord& rec,
               FleetMissionResult& result) {
  const int n_uavs = fleet.n_uavs();
  const int n = paths.empty() ? 0 : static_cast<int>(paths[0].size());
  const std::vector<int> hovers = hover_indices(n, f.scene.mu);
  rec.waypoints = n;
  rec.hover_points = static_cast<int>(hovers.size());
  rec.target_estimates_before = f.estimates;
  for (int u = 0; u < n_uavs; ++u) {
    UavFlight& uf = f.flights[u];
    const std::vector<Vec2>& path = paths[u];
    if (static_cast<int>(path.size()) != n) {
      throw std::logic_error("run_fleet_mission: the stage's paths differ in length");
    }
    std::vector<Vec2> points;
    for (int i : hovers) {
      points.push_back(path[i]);
      uf.hover_indices.push_back(static_cast<int>(uf.waypoints.size()) + i + 1);
    }
    const double energy = path_energy_j(f.scene, f.uavs[u], uf.position, path, rec.hover_points);
    rec.energy_j.push_back(energy);
    uf.energy_left_j -= energy;
    if (!path.empty()) uf.position = path.back();
    uf.waypoints.insert(uf.waypoints.end(), path.begin(), path.end());
    uf.hover_points.insert(uf.hover_points.end(), points.begin(), points.end());
    const ModelConstants k(f.scene, f.uavs[u]);
    for (int j = 0; j < fleet.n_targets(); ++j) {
      const auto m = measure_ranges(k, points, fleet.targets[j].position, uf.streams[j]);
      uf.by_target[j].insert(uf.by_target[j].end(), m.begin(), m.end());
    }
  }
  for (int j = 0; j < fleet.n_targets(); ++j) {
    std::vector<UavMeasurements> all;
    for (int u = 0; u < n_uavs; ++u)
      all.push_back({f.uavs[u].altitude_sq, f.flights[u].by_target[j]});
    const MleResult mle = estimate_target_fused(f.scene, all, o.mle);
    if (!mle.identifiable) {
      result.warnings.push_back("after stage " + std::to_string(result.stages.size() + 1) +
                                ", target " + std::to_string(j) + ": " + mle.geometry_warning);
    }
    f.estimates[j] = mle.estimate;
    rec.target_estimates_after.push_back(mle.estimate);
    rec.grid_estimates_after.push_back(mle.grid_estimate);
  }
}

void design_and_fly(const Fleet& fleet, const FleetMissionOptions& o, int n, FleetFlight& f,
                    FleetMissionResult& result) {
  FleetStageRecord rec;
  for (const UavFlight& uf : f.flights)
    rec.energy_budgets_j.push_back(uf.energy_left_j - kEnergyMarginJ);
  const MultiUavStage st = stage_problem(fleet, f, n, rec.energy_budgets_j, result.eta);
  rec.design = make_stage_designer(o.method, o.design)->design(st);
  const std::string number = std::to_string(result.stages.size() + 1);
  if (!rec.design.success) result.solver_failure = true;
  if (!rec.design.metrics.feasible) {
    result.warnings.push_back("stage " + number + ": no feasible design met (" + rec.design.status +
                              "); its least-violating point was flown");
  }
  if (rec.design.fell_back) {
    result.warnings.push_back("stage " + number + ": " + rec.design.method +
                              " did not end on a feasible point (" + rec.design.status +
                              "); the best feasible point met was flown");
  }
  fly_stage(fleet, o, rec.design.paths, f, rec, result);
  result.stages.push_back(std::move(rec));
  if (o.on_stage) {
    std::vector<double> left;
    for (const UavFlight& uf : f.flights) left.push_back(uf.energy_left_j);
    o.on_stage(result.stages.back(), static_cast<int>(result.stages.size()), left);
  }
}

// Clarification 7 for UAV u: towards the midpoint of its user and the target guess nearest its
// base at Vstr, then stay; as many waypoints as its energy affords.
std::vector<Vec2> straight_path(const Fleet& fleet, const FleetFlight& f, int u) {
  const FleetUavParams& p = fleet.uavs[u];
  const UavConstants& k = f.uavs[u];
  const Vec2 base = p.base;
  Vec2 guess = fleet.targets[0].guess;
  for (const TargetParams& t : fleet.targets)
    if (distance(t.guess, base) < distance(guess, base)) guess = t.guess;
  const Vec2 goal{(guess[0] + k.user[0]) / 2, (guess[1] + k.user[1]) / 2};
  const double length = distance(goal, base);
  const Vec2 dir = length > 0 ? Vec2{(goal[0] - base[0]) / length, (goal[1] - base[1]) / length}
                              : Vec2{0.0, 0.0};
  std::vector<Vec2> path;
  double energy = 0.0;
  Vec2 prev = base;
  for (int i = 1;; ++i) {
    const double along = std::min(i * p.vstr_mps * f.scene.flight_s, length);
    const Vec2 s{base[0] + along * dir[0], base[1] + along * dir[1]};
    const double speed = distance(s, prev) / f.scene.flight_s;
    double step = f.scene.flight_s * propulsion_power_w(k.power, speed);
    if (i % f.scene.mu == 0) step += f.scene.hover_s * k.hover_power_w();
    if (energy + step > p.energy_j) break;
    energy += step;
    path.push_back(s);
    prev = s;
  }
  return path;
}

void finish(const Fleet& fleet, const FleetFlight& f, FleetMissionResult& r) {
  const int n_uavs = fleet.n_uavs();
  const double inf = std::numeric_limits<double>::infinity();
  r.metrics = {};
  for (int u = 0; u < n_uavs; ++u) {
    const UavFlight& uf = f.flights[u];
    FleetUavResult out;
    out.user = fleet.uavs[u].user;
    out.waypoints = uf.waypoints;
    out.hover_indices = uf.hover_indices;
    for (const auto& ms : uf.by_target) {
      std::vector<double> ranges;
      for (const RangeMeasurement& m : ms) ranges.push_back(m.range_m);
      out.measurements.push_back(ranges);
    }
    for (const FleetStageRecord& s : r.stages) out.energy_j += s.energy_j[u];
    out.rate_avg_bps = uf.waypoints.empty()
                           ? 0.0
                           : rate_sum_of(fleet, f, u, 0, uf.waypoints.size()) / uf.waypoints.size();
    r.metrics.energy_j += out.energy_j;
    r.metrics.rate_sum_bps += out.rate_avg_bps;
    r.uavs.push_back(std::move(out));
  }
  r.users.assign(fleet.users.size(), {});
  for (int u = 0; u < n_uavs; ++u) {
    FleetUserResult& user = r.users.at(static_cast<std::size_t>(fleet.uavs[u].user));
    user.uavs.push_back(u);
    user.received_rate_bps += r.uavs[u].rate_avg_bps;
  }
  for (int j = 0; j < fleet.n_targets(); ++j) {
    FleetTargetResult t;
    t.true_position = fleet.targets[j].position;
    t.guess = fleet.targets[j].guess;
    t.estimate = f.estimates[j];
    t.grid_estimate = r.stages.empty() ? t.guess : r.stages.back().grid_estimates_after[j];
    Fim<double> fim;
    for (int u = 0; u < n_uavs; ++u)
      fim += fim_of_points(f.scene, f.uavs[u], f.flights[u].hover_points, t.true_position);
    t.crb_m2 = reported_crb(fim);
    t.estimate_error_m = distance(t.estimate, t.true_position);
    t.grid_estimate_error_m = distance(t.grid_estimate, t.true_position);
    if (!std::isfinite(t.crb_m2)) {
      r.warnings.push_back("target " + std::to_string(j) +
                           ": the FIM at the true target is singular: the CRB is infinite");
    }
    r.metrics.crb_sum_m2 += t.crb_m2;
    r.metrics.crb_worst_m2 = std::max(r.metrics.crb_worst_m2, t.crb_m2);
    r.targets.push_back(t);
  }
  r.metrics.min_distance_m = inf;
  const std::size_t slots = f.flights[0].waypoints.size();
  for (int a = 0; a < n_uavs; ++a) {
    for (int b = a + 1; b < n_uavs; ++b) {
      for (std::size_t i = 0; i < slots; ++i) {
        r.metrics.min_distance_m =
            std::min(r.metrics.min_distance_m,
                     distance(f.flights[a].waypoints[i], f.flights[b].waypoints[i]));
      }
    }
  }
  if (n_uavs > 1 && slots > 0 && fleet.min_separation_m > 0.0 &&
      r.metrics.min_distance_m < fleet.min_separation_m * (1.0 - kFeasibilityTolerance)) {
    r.warnings.push_back("two UAVs came within " + std::to_string(r.metrics.min_distance_m) +
                         " m of each other, less than design.min_separation_m = " +
                         std::to_string(fleet.min_separation_m) + " m" +
                         (r.approach == "straight" ? " (straight keeps no separation)" : ""));
  }
}

}  // namespace

std::string fleet_description(const Fleet& fleet) {
  const auto count = [](std::size_t n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
  };
  return count(fleet.uavs.size(), "UAV") + ", " + count(fleet.users.size(), "user") + ", " +
         count(fleet.targets.size(), "target");
}

std::uint64_t stream_seed(std::uint64_t seed, int uav, int target) {
  if (uav == 0 && target == 0) return seed;
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(uav), static_cast<std::uint32_t>(target)};
  std::uint32_t words[2];
  seq.generate(words, words + 2);
  return (static_cast<std::uint64_t>(words[0]) << 32) | words[1];
}

void check_fleet_mission(const Scenario& sc, const FleetMissionOptions& o) {
  validate_scenario(sc);
  check_design_solver(sc);
  // Every scaling is the stage model's; the floor and the cap also need the designer's bound
  // handling (comm-only or sensing-only first, a bound out of reach clipped), which the fleet
  // designer does not have yet (docs/MULTI_UAV.md "Objective").
  if (sc.design.objective != "weighted") {
    throw ScenarioError("design.objective = '" + printable(sc.design.objective) +
                        "': a fleet mission designs with 'weighted' only (rate-floor and crb-cap "
                        "need the single-UAV designer's bound handling)");
  }
  check_options(o);
}

FleetMissionResult run_fleet_mission(const Scenario& sc, const FleetMissionOptions& o) {
  check_fleet_mission(sc, o);
  const Fleet fleet = fleet_of(sc);
  const int n_uavs = fleet.n_uavs();
  FleetMissionResult result;
  result.approach = o.approach;
  result.eta = approach_eta(o.approach, o.eta);
  result.method = o.method;  // as run_mission (straight designs nothing; its stage says so)
  result.solver = o.design.solver;
  result.seed = o.seed;

  FleetFlight f;
  f.first_stage = first_fleet_stage(sc);
  f.scene = f.first_stage.scene;
  f.uavs = f.first_stage.uavs;
  for (int u = 0; u < n_uavs; ++u) {
    UavFlight uf;
    uf.position = fleet.uavs[u].base;
    uf.energy_left_j = fleet.uavs[u].energy_j;
    uf.by_target.resize(fleet.targets.size());
    for (int j = 0; j < fleet.n_targets(); ++j) uf.streams.emplace_back(stream_seed(o.seed, u, j));
    f.flights.push_back(std::move(uf));
  }
  for (const TargetParams& t : fleet.targets) f.estimates.push_back(t.guess);

  // The fewest waypoints any UAV can afford with `left(u)` J.
  const auto fewest = [&](auto left) {
    int n = std::numeric_limits<int>::max();
    for (int u = 0; u < n_uavs; ++u)
      n = std::min(n, largest_affordable_stage(fleet.uavs[u], left(u)));
    return n;
  };

  if (o.approach == "straight") {
    std::vector<std::vector<Vec2>> paths;
    std::size_t n = std::numeric_limits<std::size_t>::max();
    for (int u = 0; u < n_uavs; ++u) {
      paths.push_back(straight_path(fleet, f, u));
      n = std::min(n, paths.back().size());
    }
    for (auto& p : paths) p.resize(n);  // in step: as far as the UAV with the fewest
    FleetStageRecord rec;
    for (const FleetUavParams& u : fleet.uavs) rec.energy_budgets_j.push_back(u.energy_j);
    rec.design.method = "straight";
    rec.design.status = "Not_Optimised";
    rec.design.success = true;
    rec.design.paths = paths;
    fly_stage(fleet, o, paths, f, rec, result);
    result.stages.push_back(std::move(rec));
    finish(fleet, f, result);
    return result;
  }

  if (o.approach == "one-stage") {
    const int n = fewest([&](int u) { return fleet.uavs[u].energy_j - kEnergyMarginJ; });
    if (n > kMaxDesignWaypoints) {
      throw std::invalid_argument("one-stage designs all " + std::to_string(n) +
                                  " waypoints of every UAV at once, more "
                                  "than the " +
                                  std::to_string(kMaxDesignWaypoints) +
                                  " of the design budget; give the "
                                  "UAVs less energy (uav[K].energy_j) or use stages");
    }
    if (n > 0) design_and_fly(fleet, o, n, f, result);
    finish(fleet, f, result);
    return result;
  }

  const int n_stage = sc.design.n_stage;
  std::vector<double> e_min;
  for (const FleetUavParams& u : fleet.uavs) e_min.push_back(least_stage_energy_j(u, n_stage));
  const auto every_uav_affords_a_stage = [&] {
    for (int u = 0; u < n_uavs; ++u)
      if (!(f.flights[u].energy_left_j > e_min[u])) return false;
    return true;
  };
  while (every_uav_affords_a_stage()) {
    // Every stage spends at least min_u e_min > 0 per UAV and validate_scenario bounds each
    // E_tot by the mission budget; the check guards that reasoning (as run_mission's).
    if (result.stages.size() * static_cast<std::size_t>(n_stage) >
        static_cast<std::size_t>(kMaxMissionWaypoints))
      throw std::logic_error("run_fleet_mission: more stages than the waypoint budget allows");
    design_and_fly(fleet, o, n_stage, f, result);
  }
  const int n_last = fewest([&](int u) { return f.flights[u].energy_left_j - kEnergyMarginJ; });
  if (n_last > 0) design_and_fly(fleet, o, n_last, f, result);
  finish(fleet, f, result);
  return result;
}

}  // namespace isac
