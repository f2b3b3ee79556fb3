#include "isac/problems/direct_stage_nlp.hpp"

namespace isac {

DirectStageNlp::DirectStageNlp(const ModelConstants& k, const StageSetup& setup,
                               const std::vector<Vec2>& start_path)
    : nlp_("direct_P2"), symbols_(nlp_, k, start_path) {
  const StageSymbols& s = symbols_;
  nlp_.minimize(s.objective(s.crb(), s.rate_avg()));
  const double step_sq = k.vmax_mps * k.vmax_mps;
  for (int i = 0; i < s.n(); ++i) {
    nlp_.add_constraint(s.speed_sq(i) / step_sq, -kInfinity, 1.0, "speed_" + std::to_string(i + 1));
  }
  nlp_.add_constraint((s.energy() - s.energy_budget()) / kEnergyScaleJ, -kInfinity, 0.0, "energy");
  nlp_.p_values() = s.parameter_values(setup, stage_data(k, setup));
}

std::vector<double> DirectStageNlp::variables(const std::vector<Vec2>& waypoints) const {
  std::vector<double> x(static_cast<std::size_t>(nlp_.n_variables()));
  symbols_.store(waypoints, x.data());
  return x;
}

}  // namespace isac
