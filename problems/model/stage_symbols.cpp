#include "isac/problems/model/stage_symbols.hpp"

#include <cmath>

namespace isac {

using expr::Expr;

StageSymbols::StageSymbols(Nlp& nlp, const ModelConstants& k, const std::vector<Vec2>& start_path)
    : k_(k),
      trajectory_(TrajectoryBlock::add(nlp, k.scene(), k.uav(), start_path)),
      sensing_(SensingBlock::add(nlp, k.scene())) {
  weights_ = nlp.add_parameters("weights", {"weight_crb", "weight_rate"}, {0.0, 0.0});
  rate_floor_block_ = nlp.add_parameters("rate_floor", 1, 0.0);
  crb_cap_block_ = nlp.add_parameters("crb_cap", 1, 1.0);
  const std::vector<Expr> w = nlp.expr(weights_);
  w_crb_ = w[0];
  w_rate_ = w[1];
  rate_floor_ = nlp.expr(rate_floor_block_)[0];
  crb_cap_ = nlp.expr(crb_cap_block_)[0];
  own_ = nlp.parameter_values();
}

void StageSymbols::set_parameters(ParameterValues& p, const StageSetup& setup,
                                  const StageData& data) const {
  trajectory_.set(p, setup.start, setup.energy_budget_j, data.earlier_rate_sum_bps,
                  data.earlier_count);
  sensing_.set(p, 0, setup.target_estimate, data.earlier_fim);
  p.set(weights_, {data.weights.crb, data.weights.rate});
  p.set(rate_floor_block_, {data.rate_floor_bps});
  // No cap (weighted objectives): any positive value, the constraint is not stated.
  p.set(crb_cap_block_, {std::isfinite(data.crb_cap_m2) ? data.crb_cap_m2 : 1.0});
}

void StageSymbols::set_weights(ParameterValues& p, double w_crb, double w_rate) const {
  p.set(weights_, {w_crb, w_rate});
}

std::vector<double> StageSymbols::parameter_values(const StageSetup& setup,
                                                   const StageData& data) const {
  ParameterValues p = own_;
  set_parameters(p, setup, data);
  return p.values();
}

Expr StageSymbols::rate_floor_margin(const Expr& rate) const {
  return (rate - rate_floor_) / k_.bandwidth_hz;
}

Expr StageSymbols::crb_cap_excess(const Expr& crb) const { return crb / crb_cap_ - 1.0; }

Expr StageSymbols::crb() const { return sensing_.crb(0, {trajectory_.hovers()}); }

Expr StageSymbols::crb_of(const std::vector<Expr>& hover_x,
                          const std::vector<Expr>& hover_y) const {
  return sensing_.crb(0, {HoverPoints{k_.uav(), hover_x, hover_y}});
}

Expr StageSymbols::rate_avg() const { return trajectory_.rate_avg(); }

Expr StageSymbols::objective(const Expr& crb, const Expr& rate, bool logarithmic) const {
  if (logarithmic) return w_crb_ * expr::log(crb) - w_rate_ * expr::log(rate);
  return w_crb_ * crb - w_rate_ * rate;
}

}  // namespace isac
