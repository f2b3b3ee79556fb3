#include "isac/problems/model/direct_stage_nlp.hpp"

namespace isac {

DirectStageNlp::DirectStageNlp(const ModelConstants& k, const StageSetup& setup,
                               const std::vector<Vec2>& start_path)
    : k_(k), nlp_("direct_P2"), symbols_(nlp_, k, start_path) {
  const StageSymbols& s = symbols_;
  const StageData data = stage_data(k, setup);
  const expr::Expr crb = s.crb(), rate = s.rate_avg();
  nlp_.minimize(s.objective(crb, rate, data.weights.logarithmic));
  s.trajectory().add_speed_limits(nlp_);
  s.trajectory().add_energy_limit(nlp_);
  // The exact rate and CRB~: a point that meets these meets the floor or cap exactly.
  if (setup.objective == "rate-floor") {
    nlp_.add_constraint(s.rate_floor_margin(rate), 0.0, kInfinity, "rate_floor");
  } else if (setup.objective == "crb-cap") {
    nlp_.add_constraint(s.crb_cap_excess(crb), -kInfinity, 0.0, "crb_cap");
  }
  ParameterValues p = nlp_.parameter_values();
  s.set_parameters(p, setup, data);
  nlp_.set_parameter_values(p);
}

ParameterValues DirectStageNlp::parameters(const StageSetup& setup) const {
  ParameterValues p = nlp_.parameter_values();
  symbols_.set_parameters(p, setup, stage_data(k_, setup));
  return p;
}

std::vector<double> DirectStageNlp::variables(const std::vector<Vec2>& waypoints) const {
  std::vector<double> x(static_cast<std::size_t>(nlp_.n_variables()));
  symbols_.store(waypoints, x);
  return x;
}

}  // namespace isac
