// The symbolic form of one single-UAV stage, shared by the direct NLP and the SCA subproblem:
// one TrajectoryBlock (the UAV's waypoints, speed, energy and rate), one SensingBlock (the
// target estimate and the earlier FIM) and the objective's parameters (weights, rate floor,
// CRB cap). A multi-UAV stage composes the same blocks (problems/model/trajectory_block.hpp,
// problems/model/sensing_block.hpp); this is the case of one UAV and one target.
//
// Every value is set by handle (`set_parameters`), so no code depends on the order in which the
// blocks were added. Everything but the waypoints is a parameter: one compiled problem serves
// any stage of the same length (a new target estimate, start or energy budget only changes
// parameter values).
#pragma once

#include <vector>

#include "isac/expr/expr.hpp"
#include "isac/problems/model/sensing_block.hpp"
#include "isac/problems/model/stage.hpp"
#include "isac/problems/model/trajectory_block.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

class StageSymbols {
 public:
  // Adds the waypoint variables (start: `start_path`, m) and the stage parameters to nlp:
  // the trajectory block's, the sensing block's (one target), then "weights" (weight_crb,
  // weight_rate), "rate_floor" and "crb_cap".
  StageSymbols(Nlp& nlp, const ModelConstants& k, const std::vector<Vec2>& start_path);

  const TrajectoryBlock& trajectory() const { return trajectory_; }
  const SensingBlock& sensing() const { return sensing_; }

  int n() const { return trajectory_.n(); }
  double length_scale_m() const { return trajectory_.length_scale_m(); }
  const ModelConstants& constants() const { return k_; }

  // Waypoint i in m, as expressions of the variables.
  const expr::Expr& x(int i) const { return trajectory_.x(i); }
  const expr::Expr& y(int i) const { return trajectory_.y(i); }
  // ||s(i) - s(i-1)||^2 / Tf^2, s(-1) the stage start, m^2/s^2.
  expr::Expr speed_sq(int i) const { return trajectory_.speed_sq(i); }

  expr::Expr crb() const;       // CRB~ of all hovering points so far, with prior, m^2
  expr::Expr rate_avg() const;  // Rbar over all waypoints so far, bit/s
  // The same two with this stage's hovering points / per-waypoint rates given (m, bit/s).
  expr::Expr crb_of(const std::vector<expr::Expr>& hover_x,
                    const std::vector<expr::Expr>& hover_y) const;
  expr::Expr rate_avg_of(const std::vector<expr::Expr>& rates_bps) const {
    return trajectory_.rate_avg_of(rates_bps);
  }
  // TrajectoryBlock::energy.
  expr::Expr energy(const std::vector<expr::Expr>* induced_factor = nullptr) const {
    return trajectory_.energy(induced_factor);
  }
  // J of the weights (parameters): w_crb crb - w_rate rate, or with `logarithmic`
  // (ObjectiveWeights, scaling "log") w_crb ln crb - w_rate ln rate.
  expr::Expr objective(const expr::Expr& crb, const expr::Expr& rate,
                       bool logarithmic = false) const;
  // The constraints of the constrained objectives (stage.hpp), of order one:
  //   rate floor  (rate - R_min) / B >= 0          crb cap  crb / C_max - 1 <= 0
  expr::Expr rate_floor_margin(const expr::Expr& rate) const;
  expr::Expr crb_cap_excess(const expr::Expr& crb) const;

  // Sets every parameter of the stage's blocks for `setup` (by handle).
  void set_parameters(ParameterValues& p, const StageSetup& setup, const StageData& data) const;
  // Overwrites the two weights (the SCA re-weights its linear model of the log objective at
  // every linearisation point).
  void set_weights(ParameterValues& p, double w_crb, double w_rate) const;
  // The values of the parameters this constructor added, in the Nlp's order (set by handle
  // inside): all parameters of a DirectStageNlp, for CompiledNlp::set_parameters; the leading
  // ones of an Nlp that adds more after them.
  std::vector<double> parameter_values(const StageSetup& setup, const StageData& data) const;
  expr::Expr energy_budget() const { return trajectory_.energy_budget(); }

  // Waypoints in m from a full variable vector of the Nlp (interleaved x, y in units of U, at
  // the trajectory block's place), and back.
  std::vector<Vec2> waypoints(const std::vector<double>& x) const {
    return trajectory_.waypoints(x);
  }
  void store(const std::vector<Vec2>& waypoints, std::vector<double>& x) const {
    trajectory_.store(waypoints, x);
  }

  const expr::Expr& target_x() const { return sensing_.target_x(0); }
  const expr::Expr& target_y() const { return sensing_.target_y(0); }
  const expr::Expr& start_x() const { return trajectory_.start_x(); }
  const expr::Expr& start_y() const { return trajectory_.start_y(); }

  const ParameterBlock& weights_block() const { return weights_; }
  const ParameterBlock& rate_floor_block() const { return rate_floor_block_; }
  const ParameterBlock& crb_cap_block() const { return crb_cap_block_; }

 private:
  ModelConstants k_;
  TrajectoryBlock trajectory_;
  SensingBlock sensing_;
  ParameterBlock weights_, rate_floor_block_, crb_cap_block_;
  expr::Expr w_crb_, w_rate_, rate_floor_, crb_cap_;
  ParameterValues own_;  // the parameters above, with their defaults
};

}  // namespace isac
