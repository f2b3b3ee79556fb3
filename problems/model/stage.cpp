#include "isac/problems/model/stage.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "isac/problems/model/propulsion.hpp"

namespace isac {
namespace {

Vec2 midpoint(const Vec2& a, const Vec2& b) { return {(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0}; }

Vec2 unit(const Vec2& from, const Vec2& to, double& length) {
  const double dx = to[0] - from[0], dy = to[1] - from[1];
  length = std::hypot(dx, dy);
  // A start on the goal has no direction: fly along x (any direction would do).
  return length > 0.0 ? Vec2{dx / length, dy / length} : Vec2{1.0, 0.0};
}

// Clarification 2: waypoints at distance min(i step, length) from start towards goal, except
// that once at the goal the path keeps moving, back and forth by `hold_step_m`, instead of
// standing still. A stationary waypoint makes the SCA's linearisation (51a) at v' = 0 a zero
// lower bound, which pins delta = xi = 1: a feasible set without interior, on which Ipopt's
// restoration phase fails. Moving slowly also costs less power than hovering.
std::vector<Vec2> straight_path(const Vec2& start, const Vec2& goal, double step_m, int n,
                                double hold_step_m) {
  double length = 0.0;
  const Vec2 u = unit(start, goal, length);
  // Back towards the start when there is room, else beyond the goal.
  const double back = length >= hold_step_m ? -hold_step_m : hold_step_m;
  std::vector<Vec2> path;
  int at_goal = 0;
  for (int i = 1; i <= n; ++i) {
    double along = i * step_m;
    if (along >= length) along = length + (at_goal++ % 2 == 1 ? back : 0.0);
    path.push_back({start[0] + along * u[0], start[1] + along * u[1]});
  }
  return path;
}

// Every step exactly step_m long: towards the goal, then alternating between the last two
// points, so every segment is flown at the speed step_m / Tf.
std::vector<Vec2> even_step_path(const Vec2& start, const Vec2& goal, double step_m, int n) {
  double length = 0.0;
  const Vec2 u = unit(start, goal, length);
  const int full_steps = static_cast<int>(std::floor(length / step_m));
  std::vector<Vec2> path;
  for (int i = 1; i <= n; ++i) {
    double along = i * step_m;
    if (i > full_steps) {
      const int last = std::max(full_steps, 1);
      along = ((i - last) % 2 == 0 ? last : last - 1) * step_m;
    }
    path.push_back({start[0] + along * u[0], start[1] + along * u[1]});
  }
  return path;
}

// One step at the power-minimising speed, m.
double slow_step_m(const ModelConstants& k) {
  double v_best = 0.0;
  min_propulsion_power_w(k.power, k.vmax_mps, &v_best);
  return v_best * k.flight_s;
}

// The energy of a start path of the stage, with its hovers, J.
double stage_path_energy_j(const ModelConstants& k, const StageSetup& setup,
                           const std::vector<Vec2>& path) {
  const int n_hover = static_cast<int>(hover_indices(setup.n_waypoints, k.mu).size());
  return path_energy_j(k, setup.start, path, n_hover);
}

// Clamping into the area never lengthens a step (a box is convex): the speed limit and the
// energy of a path still hold after it.
Vec2 clamped_to_area(const ModelConstants& k, const Vec2& p) {
  return {std::clamp(p[0], 0.0, k.lx), std::clamp(p[1], 0.0, k.ly)};
}

// Towards `goal` at Vstr (back and forth once there), or at the power-minimising speed when
// that does not fit the budget.
std::vector<Vec2> path_towards(const ModelConstants& k, const StageSetup& setup, const Vec2& goal) {
  const int n = setup.n_waypoints;
  const double slow_step = slow_step_m(k);
  std::vector<Vec2> path =
      straight_path(setup.start, goal, setup.vstr_mps * k.flight_s, n, slow_step);
  if (stage_path_energy_j(k, setup, path) > setup.energy_budget_j) {
    path = even_step_path(setup.start, goal, slow_step, n);
  }
  // Stepping past a goal on the boundary can leave the area.
  for (Vec2& p : path) p = clamped_to_area(k, p);
  return path;
}

}  // namespace

std::vector<Vec2> initial_stage_path(const ModelConstants& k, const StageSetup& setup) {
  return path_towards(k, setup, midpoint(setup.target_estimate, k.user));
}

namespace {

// Towards the estimate until a circle of radius H about it, then round it at the
// power-minimising speed; points outside the area are clamped into it (clamping shortens no
// step beyond its length, so the speed limit still holds).
std::vector<Vec2> loop_path(const ModelConstants& k, const StageSetup& setup) {
  const int n = setup.n_waypoints;
  const Vec2 c = setup.target_estimate;
  const double radius = std::sqrt(k.altitude_sq);
  const double step = setup.vstr_mps * k.flight_s;
  const double slow_step = slow_step_m(k);
  std::vector<Vec2> path;
  Vec2 p = setup.start;
  double angle = std::atan2(p[1] - c[1], p[0] - c[0]);
  for (int i = 0; i < n; ++i) {
    const double dist = std::hypot(p[0] - c[0], p[1] - c[1]);
    if (dist > radius + step) {  // approach
      p = {p[0] + step * (c[0] - p[0]) / dist, p[1] + step * (c[1] - p[1]) / dist};
      angle = std::atan2(p[1] - c[1], p[0] - c[0]);
    } else {  // on (or onto) the circle: a chord of length at most slow_step
      angle += 2.0 * std::asin(std::min(1.0, slow_step / (2.0 * radius)));
      Vec2 q{c[0] + radius * std::cos(angle), c[1] + radius * std::sin(angle)};
      const double jump = std::hypot(q[0] - p[0], q[1] - p[1]);
      if (jump > step) q = {p[0] + step * (q[0] - p[0]) / jump, p[1] + step * (q[1] - p[1]) / jump};
      p = q;
    }
    p = clamped_to_area(k, p);
    path.push_back(p);
  }
  // Near a corner of the area, clamped circle points can coincide: a standing waypoint, which
  // makes the SCA's lifting degenerate (see straight_path). Then, and when the loop costs too
  // much, fly towards the estimate instead.
  bool standing = false;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Vec2& prev = i == 0 ? setup.start : path[i - 1];
    standing = standing || (path[i][0] == prev[0] && path[i][1] == prev[1]);
  }
  if (!standing && stage_path_energy_j(k, setup, path) <= setup.energy_budget_j) {
    return path;
  }
  return path_towards(k, setup, c);
}

}  // namespace

const std::vector<std::string>& start_families() {
  static const std::vector<std::string> families{"straight", "user", "estimate", "loop"};
  return families;
}

std::vector<Vec2> start_path(const ModelConstants& k, const StageSetup& setup,
                             const std::string& family) {
  if (family == "straight") return initial_stage_path(k, setup);
  if (family == "user") return path_towards(k, setup, k.user);
  if (family == "estimate") return path_towards(k, setup, setup.target_estimate);
  if (family == "loop") return loop_path(k, setup);
  std::string valid;
  for (const std::string& f : start_families()) valid += (valid.empty() ? "" : ", ") + f;
  throw std::invalid_argument("start family '" + family + "' is not one of: " + valid);
}

const std::vector<std::string>& objective_scalings() {
  static const std::vector<std::string> scalings{"paper", "reference", "log"};
  return scalings;
}

const std::vector<std::string>& design_objectives() {
  static const std::vector<std::string> objectives{"weighted", "rate-floor", "crb-cap"};
  return objectives;
}

namespace {

bool listed(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

std::string joined(const std::vector<std::string>& list) {
  std::string out;
  for (const std::string& i : list) out += (out.empty() ? "" : ", ") + i;
  return out;
}

}  // namespace

void check_objective(const StageSetup& s) {
  if (!listed(design_objectives(), s.objective)) {
    throw std::invalid_argument("stage design: objective '" + s.objective +
                                "' is not one of: " + joined(design_objectives()));
  }
  if (!listed(objective_scalings(), s.scaling)) {
    throw std::invalid_argument("stage design: scaling '" + s.scaling +
                                "' is not one of: " + joined(objective_scalings()));
  }
  if (!(std::isfinite(s.rate_floor_bps) && s.rate_floor_bps >= 0.0)) {
    throw std::invalid_argument("stage design: rate_floor_bps = " +
                                std::to_string(s.rate_floor_bps) + " must be a number >= 0");
  }
  if (!(s.rate_floor_fraction >= 0.0 && s.rate_floor_fraction <= 1.0)) {
    throw std::invalid_argument("stage design: rate_floor_fraction = " +
                                std::to_string(s.rate_floor_fraction) + " must lie in [0, 1]");
  }
  if (!(std::isfinite(s.crb_cap_m2) && s.crb_cap_m2 > 0.0)) {
    throw std::invalid_argument("stage design: crb_cap_m2 = " + std::to_string(s.crb_cap_m2) +
                                " must be a number > 0");
  }
}

double objective_value(const ObjectiveWeights& w, double crb_m2, double rate_bps) {
  if (w.logarithmic) return w.crb * std::log(crb_m2) - w.rate * std::log(rate_bps);
  return w.crb * crb_m2 - w.rate * rate_bps;
}

std::vector<Vec2> design_start_path(const ModelConstants& k, const StageSetup& setup) {
  if (!setup.initial_waypoints.empty()) return setup.initial_waypoints;
  std::vector<Vec2> best = initial_stage_path(k, setup);
  if (setup.objective == "weighted") return best;
  const StageData data = stage_data(k, setup);
  double least = evaluate_stage(k, setup, data, best).constraint_violation;
  for (const std::string& family : start_families()) {
    if (least <= kFeasibilityTolerance) break;
    std::vector<Vec2> path = start_path(k, setup, family);
    const double v = evaluate_stage(k, setup, data, path).constraint_violation;
    if (v < least) least = v, best = std::move(path);
  }
  return best;
}

StageSetup first_stage_setup(const Scenario& sc) {
  StageSetup s;
  s.start = sc.uav.base;
  s.n_waypoints = sc.design.n_stage;
  s.energy_budget_j = sc.uav.energy_j;
  s.target_estimate = sc.scene.target_guess;
  s.eta = sc.design.eta;
  s.scaling = sc.design.scaling;
  s.objective = sc.design.objective;
  s.rate_floor_bps = sc.design.rate_floor_bps;
  s.rate_floor_fraction = sc.design.rate_floor_fraction;
  s.crb_cap_m2 = sc.design.crb_cap_m2;
  s.vstr_mps = sc.uav.vstr_mps;
  return s;
}

ObjectiveWeights objective_weights(const ModelConstants& k, const StageSetup& setup) {
  if (setup.objective == "rate-floor") return {1.0, 0.0};
  if (setup.objective == "crb-cap") return {0.0, 1.0 / k.bandwidth_hz};
  if (setup.scaling == "log") return {setup.eta, 1.0 - setup.eta, true};
  if (setup.scaling != "reference") {
    return {setup.eta, (1.0 - setup.eta) / k.bandwidth_hz};
  }
  const std::vector<Vec2> path = initial_stage_path(k, setup);
  std::vector<Vec2> hovers = setup.earlier_hover_points;
  for (int i : hover_indices(setup.n_waypoints, k.mu)) hovers.push_back(path[i]);
  const double crb_ref =
      crb_of_fim(with_design_prior(k, fim_of_points(k, hovers, setup.target_estimate)));
  const double rate_ref = (rate_sum_bps(k, setup.earlier_waypoints) + rate_sum_bps(k, path)) /
                          static_cast<double>(setup.earlier_waypoints.size() + path.size());
  return {setup.eta / crb_ref, (1.0 - setup.eta) / rate_ref};
}

StageData stage_data(const ModelConstants& k, const StageSetup& setup) {
  StageData d;
  d.earlier_fim =
      with_design_prior(k, fim_of_points(k, setup.earlier_hover_points, setup.target_estimate));
  d.earlier_rate_sum_bps = rate_sum_bps(k, setup.earlier_waypoints);
  d.earlier_count = static_cast<int>(setup.earlier_waypoints.size());
  d.weights = objective_weights(k, setup);
  if (setup.objective == "rate-floor") d.rate_floor_bps = setup.rate_floor_bps;
  if (setup.objective == "crb-cap") d.crb_cap_m2 = setup.crb_cap_m2;
  return d;
}

double objective_magnitude(const ObjectiveWeights& w, const StageMetrics& m) {
  // ln CRB~ and ln Rbar can be near 0 (a CRB~ near 1 m^2); the log objective's gradient is
  // that of w_crb CRB~ / CRB~' - w_rate Rbar / Rbar', whose terms are of size w_crb + w_rate.
  if (w.logarithmic) return std::abs(w.crb) + std::abs(w.rate);
  return std::abs(w.crb * m.crb_design_m2) + std::abs(w.rate * m.rate_avg_bps);
}

StageMetrics evaluate_stage(const ModelConstants& k, const StageSetup& setup, const StageData& data,
                            const std::vector<Vec2>& waypoints) {
  StageMetrics m;
  const std::vector<int> hovers = hover_indices(static_cast<int>(waypoints.size()), k.mu);
  Fim<double> fim = data.earlier_fim;
  for (int i : hovers) {
    fim += fim_of_hover_point(k, waypoints[i][0], waypoints[i][1], setup.target_estimate[0],
                              setup.target_estimate[1]);
  }
  m.crb_design_m2 = crb_of_fim(fim);
  m.rate_avg_bps = (data.earlier_rate_sum_bps + rate_sum_bps(k, waypoints)) /
                   static_cast<double>(data.earlier_count + waypoints.size());
  m.objective = objective_value(data.weights, m.crb_design_m2, m.rate_avg_bps);
  m.energy_j = path_energy_j(k, setup.start, waypoints, static_cast<int>(hovers.size()));

  double worst = std::max(0.0, m.energy_j / setup.energy_budget_j - 1.0);
  Vec2 prev = setup.start;
  for (const Vec2& s : waypoints) {
    const double speed = std::hypot(s[0] - prev[0], s[1] - prev[1]) / k.flight_s;
    m.max_speed_mps = std::max(m.max_speed_mps, speed);
    worst = std::max({worst, speed / k.vmax_mps - 1.0, -s[0] / k.lx, s[0] / k.lx - 1.0,
                      -s[1] / k.ly, s[1] / k.ly - 1.0});
    prev = s;
  }
  if (data.rate_floor_bps > 0.0) {
    m.constraint_violation = 1.0 - m.rate_avg_bps / data.rate_floor_bps;
  } else if (std::isfinite(data.crb_cap_m2)) {
    m.constraint_violation = m.crb_design_m2 / data.crb_cap_m2 - 1.0;
  }
  if (!std::isfinite(m.constraint_violation)) m.constraint_violation = INFINITY;
  m.constraint_met = m.constraint_violation <= kFeasibilityTolerance;
  worst = std::max(worst, m.constraint_violation);
  m.max_relative_violation = std::isfinite(m.objective) ? worst : INFINITY;
  m.feasible = m.max_relative_violation <= kFeasibilityTolerance;
  return m;
}

}  // namespace isac
