#include "isac/problems/direct_stage_nlp.hpp"

namespace isac {

DirectStageNlp::DirectStageNlp(const ModelConstants& k, const StageSetup& setup,
                               const std::vector<Vec2>& start_path)
    : nlp_("direct_P2"), symbols_(nlp_, k, start_path) {
  const StageSymbols& s = symbols_;
  const StageData data = stage_data(k, setup);
  const expr::Expr crb = s.crb(), rate = s.rate_avg();
  nlp_.minimize(s.objective(crb, rate, data.weights.logarithmic));
  const double step_sq = k.vmax_mps * k.vmax_mps;
  for (int i = 0; i < s.n(); ++i) {
    nlp_.add_constraint(s.speed_sq(i) / step_sq, -kInfinity, 1.0, "speed_" + std::to_string(i + 1));
  }
  nlp_.add_constraint((s.energy() - s.energy_budget()) / kEnergyScaleJ, -kInfinity, 0.0, "energy");
  // The exact rate and CRB~: a point that meets these meets the floor or cap exactly.
  if (setup.objective == "rate-floor") {
    nlp_.add_constraint(s.rate_floor_margin(rate), 0.0, kInfinity, "rate_floor");
  } else if (setup.objective == "crb-cap") {
    nlp_.add_constraint(s.crb_cap_excess(crb), -kInfinity, 0.0, "crb_cap");
  }
  nlp_.p_values() = s.parameter_values(setup, data);
}

std::vector<double> DirectStageNlp::variables(const std::vector<Vec2>& waypoints) const {
  std::vector<double> x(static_cast<std::size_t>(nlp_.n_variables()));
  symbols_.store(waypoints, x.data());
  return x;
}

}  // namespace isac
