#include "isac/estimation/mission.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>

#include "isac/design/design_keys.hpp"
#include "isac/estimation/measurements.hpp"
#include "isac/estimation/target_truth.hpp"
#include "isac/estimation/track_smoother.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/model/target_design.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/printable.hpp"

namespace isac {
namespace {

double distance(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

void check_options(const MissionOptions& o) {
  check_eta(o.eta);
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

// An N_tot that some UAV's E_tot cannot fly is bad input, not a design problem with a negative
// budget.
void check_total_affordable(const Fleet& fleet, int total, int n_first) {
  for (int u = 0; u < fleet.n_uavs(); ++u) {
    const UavParams& uav = fleet.uavs[static_cast<std::size_t>(u)];
    const double usable = uav.energy_j - kEnergyMarginJ;
    const double needed = least_total_energy_j(uav, total, n_first);
    if (needed <= usable) continue;
    int most = 0;
    while (least_total_energy_j(uav, most + 1, n_first) <= usable) ++most;
    const std::string key =
        fleet.n_uavs() == 1 ? "uav.energy_j" : "uav[" + std::to_string(u) + "].energy_j";
    char text[400];
    std::snprintf(text, sizeof text,
                  "total waypoints = %d need at least %.1f J (flown at the least power, with "
                  "their hovers), more than %s = %g J; at most %d waypoints fit (0: as many as "
                  "the energy allows)",
                  total, needed, key.c_str(), uav.energy_j, most);
    throw MissionOptionError("total_waypoints", text);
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
struct Flight {
  Fleet fleet;
  MultiUavStage first_stage;  // first_fleet_stage(scenario): the one reading of the scenario
  std::vector<UavFlight> uavs;
  // Per target: the track (p0, v) the tracker holds (the prior's mean before any range), its grid
  // search's, the prior, and where the next design puts the target (the track at design_time_s).
  std::vector<TargetMotion> tracks, grid_tracks;
  std::vector<TargetPrior> priors;
  std::vector<TargetTruth> truths;  // per target: where it really is (drawn as the mission flies)
  std::vector<Vec2> estimates;
  int robust = 0;  // design.robust: the posterior points a stage designs for (0: the track)
  RobustCriterion robust_criterion = RobustCriterion::mean_information;  // what it makes of them
  const SceneConstants& scene() const { return first_stage.scene; }
  const UavConstants& constants(int u) const { return first_stage.uavs[u]; }
};

// Where the next stage's design aims a moving target's start paths and reports its estimate: the
// track at the middle of a stage of N_stg waypoints from where the fleet stands (a still target is
// where it is at any time). The design's FIM takes each hovering slot against the track at that
// slot's time (stage_problem's target_tracks).
double design_time_s(const Flight& f) {
  return design_time_s(f.scene(), static_cast<int>(f.uavs[0].waypoints.size()),
                       f.first_stage.n_waypoints);
}

void place_targets_for_design(Flight& f) {
  const double t = design_time_s(f);
  f.estimates.clear();
  for (const TargetMotion& track : f.tracks) f.estimates.push_back(track.at(t));
}

Flight take_off(const Scenario& sc, std::uint64_t seed) {
  Flight f;
  f.fleet = fleet_of(sc);
  f.first_stage = first_fleet_stage(sc);
  for (int u = 0; u < f.fleet.n_uavs(); ++u) {
    UavFlight uf;
    uf.position = f.fleet.uavs[u].base;
    uf.energy_left_j = f.fleet.uavs[u].energy_j;
    uf.by_target.resize(f.fleet.targets.size());
    for (int j = 0; j < f.fleet.n_targets(); ++j) uf.streams.emplace_back(stream_seed(seed, u, j));
    f.uavs.push_back(std::move(uf));
  }
  for (int j = 0; j < f.fleet.n_targets(); ++j) {
    const TargetParams& t = f.fleet.targets[j];
    f.truths.emplace_back(t, stream_seed(seed, 0, j));
    f.priors.push_back(prior_of(t));
    f.tracks.push_back({t.guess, t.guess_velocity_mps});
  }
  f.grid_tracks = f.tracks;
  f.robust = sc.design.robust;
  f.robust_criterion = sc.design.robust_criterion;
  place_targets_for_design(f);
  return f;
}

bool moves(const UserParams& u) { return u.velocity_mps[0] != 0.0 || u.velocity_mps[1] != 0.0; }

// UAV u's constants for what a flown stage is charged (uav.energy_charging): the design's, or
// with the V^2 parasite term.
UavConstants charged_constants(const Flight& f, int u) {
  UavConstants c = f.constants(u);
  c.power = charged_propulsion(c.power, f.fleet.uavs[u].energy_charging);
  return c;
}

// UAV u's constants with its user where it is at waypoint n (1-based over the mission).
UavConstants serving_at(const Flight& f, int u, int n) {
  UavConstants c = f.constants(u);
  const UserParams& user = f.fleet.users.at(static_cast<std::size_t>(f.fleet.uavs[u].user));
  if (moves(user)) c.user = user_position_at(user, f.scene(), waypoint_time_s(f.scene(), n));
  return c;
}

// Sum of UAV u's rates over all its waypoints so far, its user where it was then.
double rate_sum_of(const Flight& f, int u) {
  double r = 0.0;
  const std::vector<Vec2>& w = f.uavs[u].waypoints;
  for (std::size_t i = 0; i < w.size(); ++i)
    r += rate_bps(f.scene(), serving_at(f, u, static_cast<int>(i) + 1), w[i][0], w[i][1]);
  return r;
}

// The benchmarks comm-only and sensing-only are weighted designs at eta 0 and 1 whatever the
// scenario's design.objective; tradeoff and one-stage use it.
bool uses_objective(Approach approach) {
  return approach != Approach::comm_only && approach != Approach::sensing_only;
}

// What the stage's design knows of the targets (problems/model/target_design.hpp): the fleet's
// hovering points so far with their times, the tracks, the priors and design.robust.
TargetKnowledge knowledge_of(const Flight& f) {
  TargetKnowledge k;
  k.scene = f.scene();
  for (int u = 0; u < f.fleet.n_uavs(); ++u) {
    k.uavs.push_back(f.constants(u));
    std::vector<TimedHover> hovers;
    const UavFlight& uf = f.uavs[u];
    for (std::size_t i = 0; i < uf.hover_points.size(); ++i)
      hovers.push_back({uf.hover_points[i], hover_time_s(f.scene(), uf.hover_indices[i]),
                        f.constants(u).altitude_sq});
    k.hovers.push_back(std::move(hovers));
  }
  k.tracks = f.tracks;
  k.priors = f.priors;
  k.robust = f.robust;
  k.robust_criterion = f.robust_criterion;
  k.earlier_waypoints = static_cast<int>(f.uavs[0].waypoints.size());
  return k;
}

// The stage problem of n waypoints at the fleet's state. What does not change between stages
// (constants, Vstr of the start paths, separation, target objective, objective) is
// first_fleet_stage's.
MultiUavStage stage_problem(const Flight& f, int n, const std::vector<double>& budgets, double eta,
                            Approach approach) {
  const int n_uavs = f.fleet.n_uavs();
  MultiUavStage st = f.first_stage;
  st.energy_budgets_j = budgets;
  st.target_estimates = f.estimates;
  st.n_waypoints = n;
  st.eta = eta;
  if (!uses_objective(approach)) {
    st.objective = DesignObjective::weighted;
    st.rate_floor_fraction = 0.0;
    st.crb_cap_factor = 0.0;
  }
  st.user_tracks.clear();
  st.starts.clear();
  for (int u = 0; u < n_uavs; ++u) st.starts.push_back(f.uavs[u].position);
  const int earlier = static_cast<int>(f.uavs[0].waypoints.size());
  if (earlier > 0) {
    st.earlier_waypoints = earlier;
    for (int u = 0; u < n_uavs; ++u) st.earlier_rate_sums_bps.push_back(rate_sum_of(f, u));
  }
  design_targets(knowledge_of(f), n, st);
  if (std::any_of(f.fleet.users.begin(), f.fleet.users.end(), moves)) {
    for (int u = 0; u < n_uavs; ++u) {
      std::vector<Vec2> track;
      for (int i = 1; i <= n; ++i) track.push_back(serving_at(f, u, earlier + i).user);
      st.user_tracks.push_back(track);
    }
  }
  return st;
}

// Flies the stage's paths (one per UAV, all of the same length): appends them, measures every
// target from every UAV's hovering points, and re-estimates each target by the fused MLE.
void fly_stage(const MissionOptions& o, const std::vector<std::vector<Vec2>>& paths, Flight& f,
               StageRecord& rec, MissionResult& result) {
  const int n_uavs = f.fleet.n_uavs();
  const int n = paths.empty() ? 0 : static_cast<int>(paths[0].size());
  const std::vector<int> hovers = hover_indices(n, f.scene().mu);
  rec.waypoints = n;
  rec.hover_points = static_cast<int>(hovers.size());
  rec.target_estimates_before = f.estimates;
  rec.target_tracks_before = f.tracks;
  // Every UAV hovers at the same times (the same waypoints flown, the same slots): the true
  // paths are drawn there, and at the stage's end, in time order (target_truth.hpp).
  const int before = static_cast<int>(f.uavs[0].waypoints.size());
  std::vector<double> times;  // of the stage's hovers, for every UAV
  for (int i : hovers) times.push_back(hover_time_s(f.scene(), before + i + 1));
  std::vector<double> drawn = times;
  if (n > 0) drawn.push_back(waypoint_time_s(f.scene(), before + n));
  for (TargetTruth& truth : f.truths) truth.advance_through(drawn);
  for (int u = 0; u < n_uavs; ++u) {
    UavFlight& uf = f.uavs[u];
    const std::vector<Vec2>& path = paths[u];
    if (static_cast<int>(path.size()) != n)
      throw std::logic_error("run_mission: the stage's paths differ in length");
    std::vector<Vec2> points;
    for (int i : hovers) {
      points.push_back(path[i]);
      uf.hover_indices.push_back(before + i + 1);
    }
    const double energy =
        path_energy_j(f.scene(), f.constants(u), uf.position, path, rec.hover_points);
    const double charged = f.fleet.uavs[u].energy_charging == EnergyCharging::exact
                               ? energy
                               : path_energy_j(f.scene(), charged_constants(f, u), uf.position,
                                               path, rec.hover_points);
    rec.energy_j.push_back(energy);
    rec.charged_energy_j.push_back(charged);
    uf.energy_left_j -= charged;
    if (!path.empty()) uf.position = path.back();
    uf.waypoints.insert(uf.waypoints.end(), path.begin(), path.end());
    uf.hover_points.insert(uf.hover_points.end(), points.begin(), points.end());
    const ModelConstants k(f.scene(), f.constants(u));
    for (int j = 0; j < f.fleet.n_targets(); ++j) {
      TargetTruth& truth = f.truths[j];
      std::vector<Vec2> at;
      for (const double t : times) at.push_back(truth.at(t));
      const auto m = measure_ranges(k, points, times, at, uf.streams[j]);
      uf.by_target[j].insert(uf.by_target[j].end(), m.begin(), m.end());
    }
  }
  for (int j = 0; j < f.fleet.n_targets(); ++j) {
    std::vector<UavMeasurements> all;
    for (int u = 0; u < n_uavs; ++u)
      all.push_back({f.constants(u).altitude_sq, f.uavs[u].by_target[j]});
    TrackOptions track_options;
    track_options.mle = o.mle;
    const TrackEstimate track =
        estimate_track(f.scene(), all, f.priors[j], {f.scene().lx, f.scene().ly}, track_options);
    if (!track.identifiable) {
      result.warnings.push_back("after stage " + std::to_string(result.stages.size() + 1) +
                                (f.fleet.single() ? "" : ", target " + std::to_string(j)) + ": " +
                                track.geometry_warning);
    }
    f.tracks[j] = {track.position_m, track.velocity_mps};
    f.grid_tracks[j] = {track.grid_position_m, track.grid_velocity_mps};
  }
  place_targets_for_design(f);
  const double t = design_time_s(f);
  for (int j = 0; j < f.fleet.n_targets(); ++j) {
    rec.target_estimates_after.push_back(f.estimates[j]);
    rec.grid_estimates_after.push_back(f.grid_tracks[j].at(t));
  }
}

void report_stage(const MissionOptions& o, const Flight& f, const MissionResult& result) {
  if (!o.on_stage) return;
  std::vector<double> left;
  for (const UavFlight& uf : f.uavs) left.push_back(uf.energy_left_j);
  o.on_stage(result.stages.back(), static_cast<int>(result.stages.size()), left);
}

// Adds the work of a plan designed and not kept to the kept one's (iterations and times; the
// histories and evaluation counts stay the kept plan's own).
void add_work(const StageDesign& from, StageDesign& to) {
  to.iterations += from.iterations;
  to.inner_iterations += from.inner_iterations;
  if (!from.from_cache) to.solve_s += from.solve_s;
  to.inner_solve_s += from.inner_solve_s;
  to.evaluation_s += from.evaluation_s;
  to.linear_solver_s += from.linear_solver_s;
}

// The waypoints of a stage's plan that it did not fly (per UAV; empty without a tail).
std::vector<std::vector<Vec2>> plan_tail(const StageRecord& rec) {
  std::vector<std::vector<Vec2>> tail;
  if (rec.planned_waypoints <= rec.waypoints) return tail;
  for (const std::vector<Vec2>& p : rec.design.paths)
    tail.emplace_back(p.begin() + rec.waypoints, p.end());
  return tail;
}

// A re-plan no longer than the previous plan's tail starts from that tail, cut to its length
// (nothing without a tail, or for a longer plan, which takes the designer's start families: a
// tail extended by staying at its end costs P(0) a waypoint and made SCA's first subproblem
// infeasible on an energy-tight last stage).
void start_from(MultiUavStage& st, const std::vector<std::vector<Vec2>>& tail) {
  if (tail.empty() || static_cast<int>(tail.front().size()) < st.n_waypoints) return;
  st.initial_paths = tail;
  for (std::vector<Vec2>& p : st.initial_paths) p.resize(static_cast<std::size_t>(st.n_waypoints));
}

// Whether plan a's design is kept before plan b's (their metrics m with one objective's
// weights). The design's rank first (a solver success before another feasible point before an
// infeasible one, design_rank). Among equal ranks, plans of a relative bound
// (design.rate_floor_fraction, design.crb_cap_factor) meet bounds of their own: the plan whose
// extreme design set the better bound (the higher floor, the lower cap) is kept, as the bound
// asks the most of the best extreme plan (a lower floor would always buy a lower CRB~); between
// equal bounds, and for fixed ones, the one ranking rule.
bool plan_before(const MultiUavStage& stage, const StageDesign& a, const MultiUavStageMetrics& ma,
                 const StageDesign& b, const MultiUavStageMetrics& mb) {
  const int rank_a = design_rank(ma, a.success);
  const int rank_b = design_rank(mb, b.success);
  if (rank_a != rank_b) return rank_a < rank_b;
  if (std::isfinite(a.relative_bound) && std::isfinite(b.relative_bound) &&
      a.relative_bound != b.relative_bound) {
    const bool floor = stage.objective == DesignObjective::rate_floor;
    return floor ? a.relative_bound > b.relative_bound : a.relative_bound < b.relative_bound;
  }
  return ranks_before(ma, a.success, mb, b.success);
}

// Designs a stage with the given energy budgets (per UAV, J) once per plan length in `plans`
// (waypoints; several: the mission horizon's candidate tails), keeps the best plan, and flies
// its first n_flown waypoints (the rest: the forecast tail). Plans of different lengths are
// ranked by plan_before (the one ranking rule, ranks_before, on the objective with the first
// plan's weights, so that a reference scaling, whose references depend on the length, compares
// them on one scale; a relative bound by its extreme design first); the kept design's
// iterations and times are those of all the plans.
void design_and_fly(const MissionOptions& o, const StageDesigner& designer,
                    const std::vector<int>& plans, int n_flown, std::vector<double> budgets_j,
                    Flight& f, MissionResult& result,
                    const std::vector<std::vector<Vec2>>& start_paths = {},
                    double held_bound = std::numeric_limits<double>::quiet_NaN()) {
  StageRecord rec;
  rec.energy_budgets_j = std::move(budgets_j);
  rec.plans_tried = plans;
  std::optional<FleetObjectiveWeights> weights;
  std::optional<MultiUavStageMetrics> best_metrics;
  for (const int n_planned : plans) {
    MultiUavStage st = stage_problem(f, n_planned, rec.energy_budgets_j, result.eta, o.approach);
    start_from(st, start_paths);
    st.held_bound = held_bound;
    StageDesign d = o.cache ? o.cache->design(designer, st) : designer.design(st);
    if (!weights) weights = objective_weights(st);
    MultiUavStageMetrics m = d.metrics;
    m.objective = objective_value(*weights, m.sensing_m2, m.rate_avg_bps);
    if (!best_metrics || plan_before(st, d, m, rec.design, *best_metrics)) {
      if (best_metrics) add_work(rec.design, d);
      rec.design = std::move(d);
      rec.planned_waypoints = n_planned;
      best_metrics = m;
    } else {
      add_work(d, rec.design);
    }
  }
  if (plans.size() > 1) {
    std::string tried;
    for (const int n : plans) tried += (tried.empty() ? "" : ",") + std::to_string(n);
    rec.design.status = "plan of " + std::to_string(rec.planned_waypoints) + " kept (" + tried +
                        " tried): " + rec.design.status;
  }
  const std::string number = std::to_string(result.stages.size() + 1);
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
  if (!rec.design.metrics.feasible && !rec.design.infeasible && !rec.design.bound_unreachable) {
    result.warnings.push_back("stage " + number + ": no feasible design met (" + rec.design.status +
                              "); its least-violating point was flown");
  }
  if (rec.design.fell_back && !rec.design.infeasible) {
    result.warnings.push_back("stage " + number + ": " + rec.design.method + " ended infeasible (" +
                              rec.design.status + "); its last feasible iterate was used");
  }
  // A kept plan shorter than n_flown (the promised tail of a last stage) is flown whole.
  n_flown = std::min(n_flown, rec.planned_waypoints);
  std::vector<std::vector<Vec2>> flown = rec.design.paths;
  for (std::vector<Vec2>& path : flown) {
    if (static_cast<int>(path.size()) < n_flown)
      throw std::logic_error("run_mission: a design holds fewer waypoints than are flown");
    path.resize(static_cast<std::size_t>(n_flown));
  }
  fly_stage(o, flown, f, rec, result);
  result.stages.push_back(std::move(rec));
  report_stage(o, f, result);
}

// Designs a stage of n waypoints, every UAV keeping back reserve_j[u] for the waypoints still to
// come (empty: nothing) and kEnergyMarginJ, and flies it.
void design_and_fly(const MissionOptions& o, const StageDesigner& designer, int n,
                    const std::vector<double>& reserve_j, Flight& f, MissionResult& result) {
  std::vector<double> budgets;
  for (std::size_t u = 0; u < f.uavs.size(); ++u)
    budgets.push_back(f.uavs[u].energy_left_j - (reserve_j.empty() ? 0.0 : reserve_j[u]) -
                      kEnergyMarginJ);
  design_and_fly(o, designer, {n}, n, std::move(budgets), f, result);
}

// Clarification 7 for UAV u: towards the midpoint of its user and the target guess nearest its
// base at Vstr, then stay; as many waypoints as its energy affords.
std::vector<Vec2> straight_path(const Flight& f, int u) {
  const FleetUavParams& p = f.fleet.uavs[u];
  const UavConstants k = charged_constants(f, u);  // it flies until the charged energy runs out
  const Vec2 base = p.base;
  Vec2 guess = f.fleet.targets[0].guess;
  for (const TargetParams& t : f.fleet.targets)
    if (distance(t.guess, base) < distance(guess, base)) guess = t.guess;
  const Vec2 goal{(guess[0] + k.user[0]) / 2, (guess[1] + k.user[1]) / 2};
  const double length = distance(goal, base);
  const Vec2 dir = length > 0 ? Vec2{(goal[0] - base[0]) / length, (goal[1] - base[1]) / length}
                              : Vec2{0.0, 0.0};
  std::vector<Vec2> path;
  double energy = 0.0;
  Vec2 prev = base;
  const SceneConstants& scene = f.scene();
  for (int i = 1;; ++i) {
    const double along = std::min(i * p.vstr_mps * scene.flight_s, length);
    const Vec2 s{base[0] + along * dir[0], base[1] + along * dir[1]};
    const double speed = distance(s, prev) / scene.flight_s;
    double step = scene.flight_s * propulsion_power_w(k.power, speed);
    if (i % scene.mu == 0) step += scene.hover_s * k.hover_power_w();
    if (energy + step > p.energy_j) break;
    energy += step;
    path.push_back(s);
    prev = s;
  }
  return path;
}

void fly_straight(const MissionOptions& o, Flight& f, MissionResult& result) {
  std::vector<std::vector<Vec2>> paths;
  std::size_t n = std::numeric_limits<std::size_t>::max();
  for (int u = 0; u < f.fleet.n_uavs(); ++u) {
    paths.push_back(straight_path(f, u));
    n = std::min(n, paths.back().size());
  }
  for (auto& p : paths) p.resize(n);  // in step: as far as the UAV with the fewest
  StageRecord rec;
  for (const FleetUavParams& u : f.fleet.uavs) rec.energy_budgets_j.push_back(u.energy_j);
  rec.design.method = "straight";
  rec.design.status = "Not_Optimised";
  rec.design.success = true;
  rec.design.paths = paths;
  rec.planned_waypoints = static_cast<int>(n);
  rec.plans_tried = {rec.planned_waypoints};
  fly_stage(o, paths, f, rec, result);
  result.stages.push_back(std::move(rec));
}

// The clipped stages before the last get a warning; a clipped last stage misses the mission's
// bound (its running value is the mission's) and counts as infeasible.
void settle_clipped_stages(const Scenario& sc, MissionResult& r) {
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    StageRecord& s = r.stages[i];
    if (!s.clipped) continue;
    if (i + 1 == r.stages.size()) {
      s.clipped = false;
      --r.clipped_stages;
      ++r.infeasible_stages;
      continue;
    }
    r.warnings.push_back(
        "stage " + std::to_string(i + 1) + ": " + s.design.bound_missed +
        ": out of this stage's reach, flown as its " +
        (sc.design.objective == DesignObjective::rate_floor ? "comm-only" : "sensing-only") +
        " design (bound clipped)");
  }
}

void finish(const Scenario& sc, Flight& f, MissionResult& r) {
  settle_clipped_stages(sc, r);
  const int n_uavs = f.fleet.n_uavs();
  r.metrics = {};
  for (int u = 0; u < n_uavs; ++u) {
    const UavFlight& uf = f.uavs[u];
    MissionUav out;
    out.user = f.fleet.uavs[u].user;
    out.waypoints = uf.waypoints;
    out.hover_indices = uf.hover_indices;
    for (const auto& ms : uf.by_target) {
      std::vector<double> ranges;
      for (const RangeMeasurement& m : ms) ranges.push_back(m.range_m);
      out.measurements.push_back(ranges);
    }
    for (const StageRecord& s : r.stages) {
      out.energy_j += s.energy_j[u];
      out.charged_energy_j += s.charged_energy_j[u];
    }
    out.rate_avg_bps = uf.waypoints.empty() ? 0.0 : rate_sum_of(f, u) / uf.waypoints.size();
    r.metrics.energy_j += out.energy_j;
    r.metrics.charged_energy_j += out.charged_energy_j;
    if (f.fleet.uavs[u].energy_charging == EnergyCharging::v2) {
      r.warnings.push_back(
          (n_uavs > 1 ? "UAV " + std::to_string(u) + ": " : std::string()) +
          "flown stages charged with the V^2 parasite term (uav.energy_charging = v2): " +
          std::to_string(out.charged_energy_j) + " J charged, " + std::to_string(out.energy_j) +
          " J flown under the exact P(V) of the designs, of uav.energy_j = " +
          std::to_string(f.fleet.uavs[u].energy_j) + " J");
    }
    r.metrics.rate_sum_bps += out.rate_avg_bps;
    r.uavs.push_back(std::move(out));
  }
  r.metrics.rate_mean_bps = r.metrics.rate_sum_bps / n_uavs;
  r.metrics.waypoints = static_cast<int>(f.uavs[0].waypoints.size());
  r.metrics.hover_points = static_cast<int>(f.uavs[0].hover_indices.size());
  r.users.assign(f.fleet.users.size(), {});
  for (int u = 0; u < n_uavs; ++u) {
    MissionUser& user = r.users.at(static_cast<std::size_t>(f.fleet.uavs[u].user));
    user.uavs.push_back(u);
    user.received_rate_bps += r.uavs[u].rate_avg_bps;
  }
  const TargetKnowledge flown = knowledge_of(f);  // every hovering point with its time
  std::vector<TimedHover> hovers;                 // every UAV's
  for (const std::vector<TimedHover>& of_uav : flown.hovers)
    hovers.insert(hovers.end(), of_uav.begin(), of_uav.end());
  for (int j = 0; j < f.fleet.n_targets(); ++j) {
    MissionTarget t;
    const TargetParams& target = f.fleet.targets[j];
    TargetTruth& truth = f.truths[j];
    t.truth = truth.mean_motion();
    t.prior = f.priors[j];
    t.tracked = !target.plain();
    t.estimated_velocity_mps = f.tracks[j].velocity_mps;
    // At the end of the mission (a still target: its position, and its estimate, exactly; with
    // process noise the path was drawn there with the last stage).
    const double t_end =
        r.metrics.waypoints > 0 ? waypoint_time_s(f.scene(), r.metrics.waypoints) : 0.0;
    t.true_position = truth.at(t_end);
    t.true_path = truth.drawn();
    t.guess = target.guess;
    t.estimate = f.tracks[j].at(t_end);
    t.grid_estimate = f.grid_tracks[j].at(t_end);
    if (truth.noisy()) {
      std::vector<Vec2> at;
      for (const TimedHover& h : hovers) at.push_back(truth.at(h.time_s));
      const NoisyCrb bound = noisy_position_crb(f.scene(), hovers, at, t.prior, t_end);
      t.crb_m2 = bound.crb_m2;
      t.posterior_crb_m2 = bound.posterior_crb_m2;
    } else if (t.prior.estimates_velocity()) {
      const Eigen::Matrix4d info = track_information(f.scene(), hovers, t.truth);
      t.crb_m2 = position_crb_m2(info, true, t_end);
      t.posterior_crb_m2 = position_crb_m2(info + prior_information(t.prior), true, t_end);
    } else {
      Fim<double> fim;
      for (int u = 0; u < n_uavs; ++u)
        fim += fim_of_points(f.scene(), f.constants(u), seen_from(flown.hovers[u], t.truth),
                             t.truth.position);
      t.crb_m2 = reported_crb(fim);
      t.posterior_crb_m2 = t.crb_m2;
      if (t.prior.position_std_m > 0.0) {
        Eigen::Matrix4d info = Eigen::Matrix4d::Zero();
        info(0, 0) = fim.a, info(1, 1) = fim.b, info(0, 1) = info(1, 0) = fim.c;
        t.posterior_crb_m2 = position_crb_m2(info + prior_information(t.prior), false, t_end);
      }
    }
    t.estimate_error_m = distance(t.estimate, t.true_position);
    t.grid_estimate_error_m = distance(t.grid_estimate, t.true_position);
    if (!std::isfinite(t.crb_m2)) {
      r.warnings.push_back((f.fleet.single() ? "" : "target " + std::to_string(j) + ": ") +
                           "the FIM at the true target is singular: the CRB is infinite");
    }
    r.metrics.crb_sum_m2 += t.crb_m2;
    r.metrics.crb_worst_m2 = std::max(r.metrics.crb_worst_m2, t.crb_m2);
    r.metrics.error_sq_m2 += t.estimate_error_m * t.estimate_error_m;
    r.metrics.grid_error_sq_m2 += t.grid_estimate_error_m * t.grid_estimate_error_m;
    r.targets.push_back(t);
  }
  r.metrics.min_distance_m = std::numeric_limits<double>::infinity();
  const std::size_t slots = f.uavs[0].waypoints.size();
  for (int a = 0; a < n_uavs; ++a)
    for (int b = a + 1; b < n_uavs; ++b)
      for (std::size_t i = 0; i < slots; ++i)
        r.metrics.min_distance_m = std::min(
            r.metrics.min_distance_m, distance(f.uavs[a].waypoints[i], f.uavs[b].waypoints[i]));
  if (n_uavs > 1 && slots > 0 && f.fleet.min_separation_m > 0.0 &&
      r.metrics.min_distance_m < f.fleet.min_separation_m * (1.0 - kFeasibilityTolerance)) {
    r.warnings.push_back(
        "two UAVs came within " + std::to_string(r.metrics.min_distance_m) +
        " m of each other, less than design.min_separation_m = " +
        std::to_string(f.fleet.min_separation_m) + " m" +
        (r.approach == Approach::straight ? " (straight keeps no separation)" : ""));
  }
}

// The most waypoints `energy_j` buys when every segment is flown at the speed `share` of the way
// from the least-power speed V* to Vmax (0: V*, E_min's count; 1: Vmax), with the hovers.
int waypoints_at_cruise(const UavParams& uav, double share, double energy_j) {
  double v_star = 0.0;
  min_propulsion_power_w(uav.power, uav.vmax_mps, &v_star);
  const double speed = v_star + share * (uav.vmax_mps - v_star);
  return waypoints_affordable_at_power(uav, propulsion_power_w(uav.power, speed), energy_j);
}

// design.horizon "mission" (the top of mission.hpp): every stage designs the rest of the mission
// and flies its first min(N_stg, plan) waypoints, until nothing more is affordable.
void fly_mission_horizon(const MissionOptions& o, const StageDesigner& designer, int n_stage,
                         Flight& f, MissionResult& result) {
  const Fleet& fleet = f.fleet;
  const int n_uavs = fleet.n_uavs();
  // The tail the previous plan promised. A plan that spent its whole budget leaves, after its
  // stage, exactly the tail's energy plus kEnergyMarginJ; an energy-tight tail (every waypoint at
  // the least power) then costs E_min of the tail to round-off, and the next stage, keeping the
  // margin back again, would afford one waypoint fewer than the plan that was flown (seen: a
  // rate floor met by the plan, missed by 0.3% when its last waypoint was dropped). Such a tail
  // is honoured when it fits in half the margin, with a budget of its least energy: the margin
  // is eaten into by less than kEnergyMarginJ / 2 once, never beyond it.
  int promised = 0;
  // The re-plan starts from the plan it revises: the previous plan's tail (seen: without it, a
  // CRB cap the previous plan met was missed by its last stage, whose sensing-only design from
  // the straight start ended at 2.3x the cap).
  std::vector<std::vector<Vec2>> tail;
  // A relative floor (cap) the previous stage met, which the re-plan holds (MultiUavStage).
  double held_bound = std::numeric_limits<double>::quiet_NaN();
  for (;;) {
    int n_plan = std::numeric_limits<int>::max();
    for (int u = 0; u < n_uavs; ++u) {
      n_plan = std::min(
          n_plan,
          o.total_waypoints > 0
              ? o.total_waypoints - static_cast<int>(f.uavs[0].waypoints.size())
              : largest_affordable_stage(fleet.uavs[u], f.uavs[u].energy_left_j - kEnergyMarginJ));
    }
    std::vector<double> budgets;
    for (int u = 0; u < n_uavs; ++u) budgets.push_back(f.uavs[u].energy_left_j - kEnergyMarginJ);
    bool promise_fits = o.total_waypoints == 0 && n_plan < promised;
    for (int u = 0; u < n_uavs && promise_fits; ++u)
      promise_fits = least_stage_energy_j(fleet.uavs[u], promised) <=
                     f.uavs[u].energy_left_j - kEnergyMarginJ / 2;
    if (promise_fits) {
      n_plan = promised;
      for (int u = 0; u < n_uavs; ++u)
        budgets[u] = std::max(budgets[u], least_stage_energy_j(fleet.uavs[u], promised));
    }
    if (n_plan <= 0) return;
    if (n_plan > kMaxDesignWaypoints) {
      throw std::invalid_argument(
          "design.horizon = \"mission\" designs each stage with the rest of the mission, " +
          std::to_string(n_plan) + " waypoints" + (n_uavs > 1 ? " of every UAV" : "") +
          " at the first stage, more than the " + std::to_string(kMaxDesignWaypoints) +
          " of the design budget; fly fewer (--n-total <= " + std::to_string(kMaxDesignWaypoints) +
          ", less energy: uav.energy_j) or design.horizon = \"stage\"");
    }
    // Each stage flies at least one waypoint, which costs energy (or counts against N_tot), so
    // the plan shrinks and the loop ends.
    const int n_flown = std::min(n_stage, n_plan);
    std::vector<int> plans{n_plan};
    if (promised > 0 && promised < n_plan) plans.push_back(promised);
    // A relative floor (cap) is each plan's own (f times its comm-only design's rate, its
    // sensing-only design's CRB~): plan_before keeps the plan of the best extreme design.
    if (o.total_waypoints == 0 && n_plan > n_stage) {
      for (const double share : {0.5, 1.0}) {
        int n = std::numeric_limits<int>::max();
        for (int u = 0; u < n_uavs; ++u)
          n = std::min(n, waypoints_at_cruise(fleet.uavs[u], share, budgets[u]));
        n = std::max(n, n_stage);
        if (std::find(plans.begin(), plans.end(), n) == plans.end()) plans.push_back(n);
      }
    }
    design_and_fly(o, designer, plans, n_flown, budgets, f, result, tail, held_bound);
    const StageRecord& flown = result.stages.back();
    // A stage without a relative bound of its own (clipped, out of reach) keeps the held one.
    if (std::isfinite(flown.design.relative_bound)) held_bound = flown.design.relative_bound;
    // A plan flown whole was the rest of the mission (the last stage, as Algorithm 1's N_lst);
    // energy it left unspent is not flown as a further stage of leftover waypoints (seen: one such
    // waypoint, far from the user, pulled a rate floor the plan met below it in 81 of 100 runs).
    if (flown.planned_waypoints <= flown.waypoints) return;
    promised = flown.planned_waypoints - flown.waypoints;
    tail = plan_tail(flown);
  }
}

}  // namespace

double approach_eta(Approach approach, double eta) {
  switch (approach) {
    case Approach::comm_only:
      return 0.0;
    case Approach::sensing_only:
      return 1.0;
    case Approach::tradeoff:
    case Approach::straight:
    case Approach::one_stage:
      break;
  }
  return eta;
}

double approach_eta(const MissionOptions& o) { return approach_eta(o.approach, o.eta); }

void check_eta(double eta) {
  if (!(eta >= 0.0 && eta <= 1.0)) {
    throw MissionOptionError("eta", "eta = " + std::to_string(eta) + " must lie in [0, 1]");
  }
}

int largest_affordable_stage(const UavParams& uav, double energy_j) {
  return waypoints_affordable_at_power(uav, min_propulsion_power_w(uav.power, uav.vmax_mps),
                                       energy_j);
}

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

std::vector<MultiUavStage> stage_problems_of(const Scenario& sc, const MissionResult& r) {
  std::vector<MultiUavStage> stages;
  if (r.approach == Approach::straight) return stages;
  Flight f = take_off(sc, r.seed);
  if (r.uavs.size() != f.uavs.size())
    throw std::invalid_argument("stage_problems_of: the mission has " +
                                std::to_string(r.uavs.size()) + " UAVs, the scenario " +
                                std::to_string(f.uavs.size()));
  std::size_t next = 0;
  std::vector<std::vector<Vec2>> tail;  // the previous plan's (the mission horizon's start)
  for (const StageRecord& rec : r.stages) {
    f.estimates = rec.target_estimates_before;
    if (!rec.target_tracks_before.empty()) f.tracks = rec.target_tracks_before;
    stages.push_back(
        stage_problem(f, rec.planned_waypoints, rec.energy_budgets_j, r.eta, r.approach));
    start_from(stages.back(), tail);
    tail = plan_tail(rec);
    for (std::size_t u = 0; u < f.uavs.size(); ++u) {
      const std::vector<Vec2>& all = r.uavs[u].waypoints;
      if (next + static_cast<std::size_t>(rec.waypoints) > all.size())
        throw std::invalid_argument("stage_problems_of: the stages hold more waypoints than UAV " +
                                    std::to_string(u) + "'s " + std::to_string(all.size()));
      const std::vector<Vec2> path(all.begin() + static_cast<std::ptrdiff_t>(next),
                                   all.begin() + static_cast<std::ptrdiff_t>(next + rec.waypoints));
      UavFlight& uf = f.uavs[u];
      for (int i : hover_indices(rec.waypoints, f.scene().mu)) {
        uf.hover_points.push_back(path[i]);
        uf.hover_indices.push_back(static_cast<int>(uf.waypoints.size()) + i + 1);
      }
      uf.waypoints.insert(uf.waypoints.end(), path.begin(), path.end());
      if (!path.empty()) uf.position = path.back();
    }
    next += static_cast<std::size_t>(rec.waypoints);
  }
  return stages;
}

void check_mission(const Scenario& sc, const MissionOptions& o) {
  validate_scenario(sc);
  check_design_solver(sc);
  check_options(o);
  if (o.approach != Approach::straight && o.total_waypoints > 0) {
    // one-stage and the mission horizon design all N_tot waypoints at once.
    check_total_affordable(
        fleet_of(sc), o.total_waypoints,
        o.approach == Approach::one_stage || sc.design.horizon == DesignHorizon::mission
            ? o.total_waypoints
            : sc.design.n_stage);
  }
}

MissionResult run_mission(const Scenario& sc, const MissionOptions& o) {
  check_mission(sc, o);
  MissionResult result;
  result.approach = o.approach;
  result.eta = approach_eta(o);
  result.method = o.method;  // straight designs nothing; its stage says so
  result.solver = o.design.solver;
  result.seed = o.seed;
  Flight f = take_off(sc, o.seed);
  const Fleet& fleet = f.fleet;
  const int n_uavs = fleet.n_uavs();

  if (o.approach == Approach::straight) {
    fly_straight(o, f, result);
    finish(sc, f, result);
    return result;
  }

  // The fewest waypoints any UAV can afford with left(u) J.
  const auto fewest = [&](auto left) {
    int n = std::numeric_limits<int>::max();
    for (int u = 0; u < n_uavs; ++u)
      n = std::min(n, largest_affordable_stage(fleet.uavs[u], left(u)));
    return n;
  };
  const auto designer = make_stage_designer(o.method, o.design);
  const int n_stage = sc.design.n_stage;
  if (o.approach == Approach::one_stage) {
    // The same margin as the stage budget, so the least-energy path of n fits the budget.
    const int n = o.total_waypoints > 0
                      ? o.total_waypoints
                      : fewest([&](int u) { return fleet.uavs[u].energy_j - kEnergyMarginJ; });
    if (n > kMaxDesignWaypoints) {
      throw std::invalid_argument(
          "one-stage designs all " + std::to_string(n) + " waypoints" +
          (n_uavs > 1 ? " of every UAV" : "") + " at once, more than the " +
          std::to_string(kMaxDesignWaypoints) + " of the design budget; fly fewer (--n-total <= " +
          std::to_string(kMaxDesignWaypoints) + ", less energy: uav.energy_j) or use stages");
    }
    if (n > 0) design_and_fly(o, *designer, n, {}, f, result);
  } else if (sc.design.horizon == DesignHorizon::mission) {
    fly_mission_horizon(o, *designer, n_stage, f, result);
  } else if (o.total_waypoints > 0) {
    for (int done = 0; done < o.total_waypoints;) {
      const int n = std::min(n_stage, o.total_waypoints - done);
      const int rest = o.total_waypoints - done - n;
      std::vector<double> reserve;
      for (const FleetUavParams& u : fleet.uavs)
        reserve.push_back(rest > 0 ? least_stage_energy_j(u, rest) : 0.0);
      design_and_fly(o, *designer, n, reserve, f, result);
      done += n;
    }
  } else {
    std::vector<double> e_min;
    for (const FleetUavParams& u : fleet.uavs) e_min.push_back(least_stage_energy_j(u, n_stage));
    const auto every_uav_affords_a_stage = [&] {
      for (int u = 0; u < n_uavs; ++u)
        if (!(f.uavs[u].energy_left_j > e_min[u])) return false;
      return true;
    };
    while (every_uav_affords_a_stage()) {
      // Every stage spends at least min_u e_min > 0 per UAV, and validate_scenario bounds each
      // E_tot by the mission budget, so this cannot loop forever; the check guards that
      // reasoning (1e308 J once did: E - e_min == E in doubles).
      if (result.stages.size() * static_cast<std::size_t>(n_stage) >
          static_cast<std::size_t>(kMaxMissionWaypoints))
        throw std::logic_error("run_mission: more stages than the waypoint budget allows");
      design_and_fly(o, *designer, n_stage, {}, f, result);
    }
    const int n_last = fewest([&](int u) { return f.uavs[u].energy_left_j - kEnergyMarginJ; });
    if (n_last > 0) design_and_fly(o, *designer, n_last, {}, f, result);
  }
  finish(sc, f, result);
  return result;
}

}  // namespace isac
