#include "isac/problems/model/trajectory_block.hpp"

#include <stdexcept>

namespace isac {

using expr::Expr;

TrajectoryBlock TrajectoryBlock::add(Nlp& nlp, const SceneConstants& scene, const UavConstants& uav,
                                     const std::vector<Vec2>& start_path,
                                     const std::string& prefix) {
  TrajectoryBlock b;
  b.scene_ = scene;
  b.uav_ = uav;
  b.prefix_ = prefix;
  b.length_ = kWaypointUnitSteps * uav.vmax_mps * scene.flight_s;
  std::vector<VariableSpec> specs;
  for (int i = 0; i < static_cast<int>(start_path.size()); ++i) {
    const std::string id = std::to_string(i + 1);
    specs.push_back({prefix + "x" + id, 0.0, scene.lx / b.length_, start_path[i][0] / b.length_});
    specs.push_back({prefix + "y" + id, 0.0, scene.ly / b.length_, start_path[i][1] / b.length_});
  }
  b.waypoints_ = nlp.add_variables(prefix + "waypoints", specs);
  const std::vector<Expr> u = nlp.expr(b.waypoints_);
  for (std::size_t i = 0; i + 1 < u.size(); i += 2) {
    b.x_.push_back(b.length_ * u[i]);
    b.y_.push_back(b.length_ * u[i + 1]);
  }
  b.start_ =
      nlp.add_parameters(prefix + "start", {prefix + "start_x", prefix + "start_y"}, {0.0, 0.0});
  b.budget_ = nlp.add_parameters(prefix + "energy_budget", 1);
  b.rate_sum_block_ = nlp.add_parameters(prefix + "earlier_rate_sum", 1);
  b.inv_count_block_ = nlp.add_parameters(prefix + "inverse_waypoint_count", 1);
  const std::vector<Expr> start = nlp.expr(b.start_);
  b.sx_ = start[0];
  b.sy_ = start[1];
  b.energy_budget_ = nlp.expr(b.budget_)[0];
  b.rate_sum_ = nlp.expr(b.rate_sum_block_)[0];
  b.inv_count_ = nlp.expr(b.inv_count_block_)[0];
  return b;
}

Expr TrajectoryBlock::speed_sq(int i) const {
  const Expr dx = i == 0 ? x_[0] - sx_ : x_[i] - x_[i - 1];
  const Expr dy = i == 0 ? y_[0] - sy_ : y_[i] - y_[i - 1];
  return (dx * dx + dy * dy) / (scene_.flight_s * scene_.flight_s);
}

Expr TrajectoryBlock::energy(const std::vector<Expr>* induced_factor) const {
  const PropulsionParams& p = uav_.power;
  std::vector<Expr> terms;
  for (int i = 0; i < n(); ++i) {
    if (!induced_factor) {
      terms.push_back(propulsion_power_from_speed_sq(p, speed_sq(i), uav_.cubic_smoothing_mps));
    } else {
      // P(V) with its induced term PI delta(V) replaced by PI delta_i (eq. 44).
      PropulsionParams no_induced = p;
      no_induced.pi = 0.0;
      terms.push_back(
          propulsion_power_from_speed_sq(no_induced, speed_sq(i), uav_.cubic_smoothing_mps) +
          p.pi * (*induced_factor)[i]);
    }
  }
  const int n_hover = static_cast<int>(hover_indices(n(), scene_.mu).size());
  return scene_.flight_s * expr::sum(terms) + scene_.hover_s * n_hover * uav_.hover_power_w();
}

HoverPoints TrajectoryBlock::hovers() const {
  HoverPoints h{uav_, {}, {}};
  for (int i : hover_indices(n(), scene_.mu)) h.x.push_back(x_[i]), h.y.push_back(y_[i]);
  return h;
}

Expr TrajectoryBlock::rate(int i) const { return rate_bps(scene_, uav_, x_[i], y_[i]); }

Expr TrajectoryBlock::rate_avg() const {
  std::vector<Expr> rates;
  for (int i = 0; i < n(); ++i) rates.push_back(rate(i));
  return rate_avg_of(rates);
}

Expr TrajectoryBlock::rate_avg_of(const std::vector<Expr>& rates_bps) const {
  std::vector<Expr> terms{rate_sum_};
  terms.insert(terms.end(), rates_bps.begin(), rates_bps.end());
  return expr::sum(terms) * inv_count_;
}

void TrajectoryBlock::add_speed_limits(Nlp& nlp) const {
  const double vmax_sq = uav_.vmax_mps * uav_.vmax_mps;
  for (int i = 0; i < n(); ++i) {
    nlp.add_constraint(speed_sq(i) / vmax_sq, -kInfinity, 1.0,
                       prefix_ + "speed_" + std::to_string(i + 1));
  }
}

void TrajectoryBlock::add_energy_limit(Nlp& nlp, const std::vector<Expr>* induced_factor) const {
  nlp.add_constraint((energy(induced_factor) - energy_budget_) / kEnergyScaleJ, -kInfinity, 0.0,
                     prefix_ + "energy");
}

void TrajectoryBlock::set(ParameterValues& p, const Vec2& start, double energy_budget_j,
                          double earlier_rate_sum_bps, int earlier_count) const {
  p.set(start_, {start[0], start[1]});
  p.set(budget_, {energy_budget_j});
  p.set(rate_sum_block_, {earlier_rate_sum_bps});
  p.set(inv_count_block_, {1.0 / static_cast<double>(earlier_count + n())});
}

std::vector<Vec2> TrajectoryBlock::waypoints(const std::vector<double>& x) const {
  const std::span<const double> u = waypoints_.of(x);
  std::vector<Vec2> w(static_cast<std::size_t>(n()));
  for (int i = 0; i < n(); ++i) w[i] = {length_ * u[2 * i], length_ * u[2 * i + 1]};
  return w;
}

void TrajectoryBlock::store(const std::vector<Vec2>& waypoints, std::vector<double>& x) const {
  if (static_cast<int>(waypoints.size()) != n()) {
    throw std::invalid_argument("trajectory block '" + waypoints_.name + "' has " +
                                std::to_string(n()) + " waypoints, got " +
                                std::to_string(waypoints.size()));
  }
  const std::span<double> u = waypoints_.of(x);
  for (int i = 0; i < n(); ++i) {
    u[2 * i] = waypoints[i][0] / length_;
    u[2 * i + 1] = waypoints[i][1] / length_;
  }
}

}  // namespace isac
