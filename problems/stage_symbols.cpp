#include "isac/problems/stage_symbols.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace isac {

using expr::Expr;

StageSymbols::StageSymbols(Nlp& nlp, const ModelConstants& k, const std::vector<Vec2>& start_path)
    : k_(k), length_(kWaypointUnitSteps * k.vmax_mps * k.flight_s) {
  for (int i = 0; i < static_cast<int>(start_path.size()); ++i) {
    const std::string id = std::to_string(i + 1);
    const Expr ux = nlp.add_variable("x" + id, 0.0, k.lx / length_, start_path[i][0] / length_);
    const Expr uy = nlp.add_variable("y" + id, 0.0, k.ly / length_, start_path[i][1] / length_);
    x_.push_back(length_ * ux);
    y_.push_back(length_ * uy);
  }
  first_parameter_ = nlp.n_parameters();
  sx_ = nlp.add_parameter("start_x", 0.0);
  sy_ = nlp.add_parameter("start_y", 0.0);
  tx_ = nlp.add_parameter("target_x", 0.0);
  ty_ = nlp.add_parameter("target_y", 0.0);
  fa_ = nlp.add_parameter("earlier_fim_a", 0.0);
  fb_ = nlp.add_parameter("earlier_fim_b", 0.0);
  fc_ = nlp.add_parameter("earlier_fim_c", 0.0);
  fdet_ = nlp.add_parameter("earlier_fim_det", 0.0);
  rate_sum_ = nlp.add_parameter("earlier_rate_sum", 0.0);
  inv_count_ = nlp.add_parameter("inverse_waypoint_count", 0.0);
  weight_parameter_ = nlp.n_parameters();
  w_crb_ = nlp.add_parameter("weight_crb", 0.0);
  w_rate_ = nlp.add_parameter("weight_rate", 0.0);
  energy_budget_ = nlp.add_parameter("energy_budget", 0.0);
  rate_floor_ = nlp.add_parameter("rate_floor", 0.0);
  crb_cap_ = nlp.add_parameter("crb_cap", 1.0);
}

std::vector<double> StageSymbols::parameter_values(const StageSetup& setup,
                                                   const StageData& data) const {
  return {setup.start[0], setup.start[1], setup.target_estimate[0], setup.target_estimate[1],
          data.earlier_fim.a, data.earlier_fim.b, data.earlier_fim.c, data.earlier_fim.det, data.earlier_rate_sum_bps,
          1.0 / static_cast<double>(data.earlier_count + n()), data.weights.crb, data.weights.rate,
          setup.energy_budget_j, data.rate_floor_bps,
          // No cap (weighted objectives): any positive value, the constraint is not stated.
          std::isfinite(data.crb_cap_m2) ? data.crb_cap_m2 : 1.0};
}

void StageSymbols::set_weights(std::vector<double>& p, double w_crb, double w_rate) const {
  p.at(static_cast<std::size_t>(weight_parameter_ - first_parameter_)) = w_crb;
  p.at(static_cast<std::size_t>(weight_parameter_ - first_parameter_ + 1)) = w_rate;
}

Expr StageSymbols::rate_floor_margin(const Expr& rate) const {
  return (rate - rate_floor_) / k_.bandwidth_hz;
}

Expr StageSymbols::crb_cap_excess(const Expr& crb) const { return crb / crb_cap_ - 1.0; }

Expr StageSymbols::speed_sq(int i) const {
  const Expr dx = i == 0 ? x_[0] - sx_ : x_[i] - x_[i - 1];
  const Expr dy = i == 0 ? y_[0] - sy_ : y_[i] - y_[i - 1];
  return (dx * dx + dy * dy) / (k_.flight_s * k_.flight_s);
}

Expr StageSymbols::crb() const {
  std::vector<Expr> hx, hy;
  for (int i : hover_indices(n(), k_.mu)) hx.push_back(x_[i]), hy.push_back(y_[i]);
  return crb_of(hx, hy);
}

Expr StageSymbols::crb_of(const std::vector<Expr>& hover_x,
                          const std::vector<Expr>& hover_y) const {
  Fim<Expr> f{fa_, fb_, fc_, fdet_};
  for (std::size_t j = 0; j < hover_x.size(); ++j) {
    f += fim_of_hover_point(k_, hover_x[j], hover_y[j], tx_, ty_);
  }
  return crb_of_fim(f);
}

Expr StageSymbols::rate_avg() const {
  std::vector<Expr> rates;
  for (int i = 0; i < n(); ++i) rates.push_back(rate_bps(k_, x_[i], y_[i]));
  return rate_avg_of(rates);
}

Expr StageSymbols::rate_avg_of(const std::vector<Expr>& rates_bps) const {
  std::vector<Expr> terms{rate_sum_};
  terms.insert(terms.end(), rates_bps.begin(), rates_bps.end());
  return expr::sum(terms) * inv_count_;
}

Expr StageSymbols::energy(const std::vector<Expr>* induced_factor) const {
  const PropulsionParams& p = k_.power;
  std::vector<Expr> terms;
  for (int i = 0; i < n(); ++i) {
    if (!induced_factor) {
      terms.push_back(propulsion_power_from_speed_sq(p, speed_sq(i), k_.cubic_smoothing_mps));
    } else {
      // P(V) with its induced term PI delta(V) replaced by PI delta_i (eq. 44).
      PropulsionParams no_induced = p;
      no_induced.pi = 0.0;
      terms.push_back(
          propulsion_power_from_speed_sq(no_induced, speed_sq(i), k_.cubic_smoothing_mps) +
          p.pi * (*induced_factor)[i]);
    }
  }
  const int n_hover = static_cast<int>(hover_indices(n(), k_.mu).size());
  return k_.flight_s * expr::sum(terms) + k_.hover_s * n_hover * k_.hover_power_w();
}

Expr StageSymbols::objective(const Expr& crb, const Expr& rate, bool logarithmic) const {
  if (logarithmic) return w_crb_ * expr::log(crb) - w_rate_ * expr::log(rate);
  return w_crb_ * crb - w_rate_ * rate;
}

std::vector<Vec2> StageSymbols::waypoints(const double* vars) const {
  std::vector<Vec2> w(static_cast<std::size_t>(n()));
  for (int i = 0; i < n(); ++i) w[i] = {length_ * vars[2 * i], length_ * vars[2 * i + 1]};
  return w;
}

void StageSymbols::store(const std::vector<Vec2>& waypoints, double* vars) const {
  for (int i = 0; i < n(); ++i) {
    vars[2 * i] = waypoints[i][0] / length_;
    vars[2 * i + 1] = waypoints[i][1] / length_;
  }
}

}  // namespace isac
