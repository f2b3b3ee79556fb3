#include "isac/problems/multi_uav_stage_nlp.hpp"

#include <stdexcept>
#include <string>

namespace isac {

using expr::Expr;

namespace {

void check_sizes(const MultiUavStage& s, const std::vector<std::vector<Vec2>>& paths) {
  const std::size_t u = s.uavs.size();
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("multi-UAV stage: " + what);
  };
  if (u == 0) fail("uavs is empty: expected at least one UAV");
  if (s.starts.size() != u || s.energy_budgets_j.size() != u || paths.size() != u) {
    fail("starts, energy_budgets_j and start paths must have one entry per UAV (" +
         std::to_string(u) + "), got " + std::to_string(s.starts.size()) + ", " +
         std::to_string(s.energy_budgets_j.size()) + " and " + std::to_string(paths.size()));
  }
  if (s.target_estimates.empty()) fail("target_estimates is empty: expected at least one target");
  for (std::size_t i = 0; i < u; ++i) {
    if (static_cast<int>(paths[i].size()) != s.n_waypoints) {
      fail("start path of uav[" + std::to_string(i) + "] has " + std::to_string(paths[i].size()) +
           " waypoints, expected n_waypoints = " + std::to_string(s.n_waypoints));
    }
  }
  if (!(s.min_separation_m >= 0.0)) {
    fail("min_separation_m = " + std::to_string(s.min_separation_m) + ": expected >= 0");
  }
}

}  // namespace

MultiUavStageNlp::MultiUavStageNlp(const MultiUavStage& stage,
                                   const std::vector<std::vector<Vec2>>& start_paths)
    : nlp_("multi_uav_P2") {
  check_sizes(stage, start_paths);
  const std::size_t n_uav = stage.uavs.size();
  for (std::size_t u = 0; u < n_uav; ++u) {
    // One UAV keeps the single-UAV names; several are prefixed uav1., uav2., ...
    const std::string prefix = n_uav == 1 ? "" : "uav" + std::to_string(u + 1) + ".";
    uavs_.push_back(TrajectoryBlock::add(nlp_, stage.scene, stage.uavs[u], start_paths[u], prefix));
  }
  const int n_targets = static_cast<int>(stage.target_estimates.size());
  sensing_ = SensingBlock::add(nlp_, stage.scene, n_targets);

  std::vector<HoverPoints> hovers;
  for (const TrajectoryBlock& t : uavs_) hovers.push_back(t.hovers());
  std::vector<Expr> crbs, rates;
  for (int j = 0; j < n_targets; ++j) crbs.push_back(sensing_.crb(j, hovers));
  for (const TrajectoryBlock& t : uavs_) rates.push_back(t.rate_avg());
  nlp_.minimize(stage.eta * expr::sum(crbs) -
                ((1.0 - stage.eta) / stage.scene.bandwidth_hz) * expr::sum(rates));
  for (const TrajectoryBlock& t : uavs_) {
    t.add_speed_limits(nlp_);
    t.add_energy_limit(nlp_);
  }
  if (stage.min_separation_m > 0.0) {
    const double d_sq = stage.min_separation_m * stage.min_separation_m;
    for (std::size_t a = 0; a < n_uav; ++a) {
      for (std::size_t b = a + 1; b < n_uav; ++b) {
        for (int i = 0; i < stage.n_waypoints; ++i) {
          const Expr dx = uavs_[a].x(i) - uavs_[b].x(i), dy = uavs_[a].y(i) - uavs_[b].y(i);
          nlp_.add_constraint((dx * dx + dy * dy) / d_sq, 1.0, kInfinity,
                              "separation_" + std::to_string(a + 1) + "_" + std::to_string(b + 1) +
                                  "_" + std::to_string(i + 1));
        }
      }
    }
  }

  ParameterValues p = nlp_.parameter_values();
  const Fim<double> prior = with_design_prior(stage.scene, Fim<double>{});
  for (std::size_t u = 0; u < n_uav; ++u) {
    uavs_[u].set(p, stage.starts[u], stage.energy_budgets_j[u], 0.0, 0);
  }
  for (int j = 0; j < n_targets; ++j) sensing_.set(p, j, stage.target_estimates[j], prior);
  nlp_.set_parameter_values(p);
}

std::vector<std::vector<Vec2>> MultiUavStageNlp::waypoints(const std::vector<double>& x) const {
  std::vector<std::vector<Vec2>> w;
  for (const TrajectoryBlock& t : uavs_) w.push_back(t.waypoints(x));
  return w;
}

std::vector<double> MultiUavStageNlp::variables(const std::vector<std::vector<Vec2>>& paths) const {
  std::vector<double> x(static_cast<std::size_t>(nlp_.n_variables()));
  for (std::size_t u = 0; u < uavs_.size(); ++u) uavs_[u].store(paths.at(u), x);
  return x;
}

}  // namespace isac
