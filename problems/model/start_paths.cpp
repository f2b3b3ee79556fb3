#include "isac/problems/model/start_paths.hpp"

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
double stage_path_energy_j(const ModelConstants& k, const UavStageStart& setup,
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
std::vector<Vec2> path_towards(const ModelConstants& k, const UavStageStart& setup,
                               const Vec2& goal) {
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

// Towards the estimate until a circle of radius H about it, then round it at the
// power-minimising speed; points outside the area are clamped into it (clamping shortens no
// step beyond its length, so the speed limit still holds).
std::vector<Vec2> loop_path(const ModelConstants& k, const UavStageStart& setup) {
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

std::vector<Vec2> start_path(const ModelConstants& k, const UavStageStart& setup,
                             const std::string& family) {
  if (family == "straight") return path_towards(k, setup, midpoint(setup.target_estimate, k.user));
  if (family == "user") return path_towards(k, setup, k.user);
  if (family == "estimate") return path_towards(k, setup, setup.target_estimate);
  if (family == "loop") return loop_path(k, setup);
  std::string valid;
  for (const std::string& f : start_families()) valid += (valid.empty() ? "" : ", ") + f;
  throw std::invalid_argument("start family '" + family + "' is not one of: " + valid);
}

}  // namespace isac
