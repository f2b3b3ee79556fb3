// The symbolic form of one stage, shared by the direct NLP and the SCA subproblem.
//
// Waypoints are decision variables in units of U = kWaypointUnitSteps Vmax Tf, two of the
// longest steps (90 m for the default UAV). The unit sets the size of the Hessian the solver
// sees: a speed constraint ||s(i) - s(i-1)||^2 / (Vmax Tf)^2 <= 1 has curvature 2 (U / (Vmax
// Tf))^2 lambda in these variables. In units of the area (L = 1500 m, as before) that was
// ~2200 lambda; with Ipopt's least-squares multiplier estimates of either sign it gave
// negative curvature of ~1e3-1e4, regularisation and crawling steps (docs/METHODS.md:
// measured on stage_solve_bench, direct 181 -> 34 Ipopt iterations per solve, SCA 265 -> 116,
// with the same designs). Everything else about the stage is a
// parameter, so one compiled problem serves any stage of the same length: a new target
// estimate, start or energy budget only changes parameter values.
#pragma once

#include <vector>

#include "isac/expr/expr.hpp"
#include "isac/problems/nlp.hpp"
#include "isac/problems/stage.hpp"

namespace isac {

// U in longest steps Vmax Tf (see above; 2 measured best of 1, 2, 3.3, 6.7 and 33).
constexpr double kWaypointUnitSteps = 2.0;

class StageSymbols {
 public:
  // Adds the waypoint variables (start: `start_path`, m) and the stage parameters to nlp.
  StageSymbols(Nlp& nlp, const ModelConstants& k, const std::vector<Vec2>& start_path);

  int n() const { return static_cast<int>(x_.size()); }
  double length_scale_m() const { return length_; }
  const ModelConstants& constants() const { return k_; }

  // Waypoint i in m, as expressions of the variables.
  const expr::Expr& x(int i) const { return x_[i]; }
  const expr::Expr& y(int i) const { return y_[i]; }
  // ||s(i) - s(i-1)||^2 / Tf^2, s(-1) the stage start, m^2/s^2.
  expr::Expr speed_sq(int i) const;

  expr::Expr crb() const;       // CRB~ of all hovering points so far, with prior, m^2
  expr::Expr rate_avg() const;  // Rbar over all waypoints so far, bit/s
  // The same two with this stage's hovering points / per-waypoint rates given (m, bit/s).
  expr::Expr crb_of(const std::vector<expr::Expr>& hover_x,
                    const std::vector<expr::Expr>& hover_y) const;
  expr::Expr rate_avg_of(const std::vector<expr::Expr>& rates_bps) const;
  // Tf sum P(V_i) + Th K P(0) with smoothed V^3 (clarification 5); `induced` replaces the
  // induced-power terms when given (the SCA's delta lifting: PI delta_i per waypoint).
  expr::Expr energy(const std::vector<expr::Expr>* induced_factor = nullptr) const;
  // J of the weights (parameters): w_crb crb - w_rate rate, or with `logarithmic`
  // (ObjectiveWeights, scaling "log") w_crb ln crb - w_rate ln rate.
  expr::Expr objective(const expr::Expr& crb, const expr::Expr& rate,
                       bool logarithmic = false) const;
  // The constraints of the constrained objectives (stage.hpp), of order one:
  //   rate floor  (rate - R_min) / B >= 0          crb cap  crb / C_max - 1 <= 0
  expr::Expr rate_floor_margin(const expr::Expr& rate) const;
  expr::Expr crb_cap_excess(const expr::Expr& crb) const;
  // Overwrites the two weight parameters in a vector of parameter_values (the SCA re-weights
  // its linear model of the log objective at every linearisation point).
  void set_weights(std::vector<double>& parameters, double w_crb, double w_rate) const;

  // Parameter values of the stage, in the order the constructor added them.
  std::vector<double> parameter_values(const StageSetup& setup, const StageData& data) const;
  expr::Expr energy_budget() const { return energy_budget_; }

  // Conversion between variable vectors (interleaved x0, y0, x1, y1, ..., in units of U) and
  // waypoints in m. The waypoint variables are the first 2n entries of the Nlp.
  std::vector<Vec2> waypoints(const double* vars) const;
  void store(const std::vector<Vec2>& waypoints, double* vars) const;

  const expr::Expr& target_x() const { return tx_; }
  const expr::Expr& target_y() const { return ty_; }
  const expr::Expr& start_x() const { return sx_; }
  const expr::Expr& start_y() const { return sy_; }

 private:
  ModelConstants k_;
  double length_;
  std::vector<expr::Expr> x_, y_;
  expr::Expr sx_, sy_, tx_, ty_, fa_, fb_, fc_, fdet_, rate_sum_, inv_count_, w_crb_, w_rate_;
  expr::Expr energy_budget_, rate_floor_, crb_cap_;
  int first_parameter_ = 0;
  int weight_parameter_ = 0;  // index of weight_crb; weight_rate follows
};

}  // namespace isac
