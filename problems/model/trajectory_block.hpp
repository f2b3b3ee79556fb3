// TrajectoryBlock: one UAV's stage in an Nlp, its waypoint variables and the parameters of its
// flight, and the model terms that belong to one UAV (speed, area, energy, rate to its user).
//
// A problem with several UAVs adds one block per UAV; a single UAV's stage is the case of one
// (problems/model/multi_uav_stage_nlp.hpp). Everything is reached by handle: the block knows where
// its variables and parameters sit in the Nlp, so `waypoints(x)` reads a solution and `set(p, ...)`
// fills the parameters wherever the block lies.
//
// Waypoints are decision variables in units of U = kWaypointUnitSteps Vmax Tf, two of the
// longest steps (90 m for the default UAV). The unit sets the size of the Hessian the solver
// sees: a speed constraint ||s(i) - s(i-1)||^2 / (Vmax Tf)^2 <= 1 has curvature 2 (U / (Vmax
// Tf))^2 lambda in these variables. In units of the area (L = 1500 m, as before) that was
// ~2200 lambda; with Ipopt's least-squares multiplier estimates of either sign it gave
// negative curvature of ~1e3-1e4, regularisation and crawling steps (docs/METHODS.md:
// measured on stage_solve_bench, direct 181 -> 34 Ipopt iterations per solve, SCA 265 -> 116,
// with the same designs). Everything else about the stage is a parameter, so one compiled
// problem serves any stage of the same length: a new start or energy budget only changes
// parameter values.
//
// Blocks added (names carry the prefix given to `add`; "" for the single UAV):
//   variables   waypoints               2N: x1, y1, x2, y2, ... in units of U
//   parameters  start                   s(0) of the stage (start_x, start_y), m
//               energy_budget           E_m, J
//               earlier_rate_sum        sum of R(n) over this UAV's earlier waypoints, bit/s
//               inverse_waypoint_count  1 / (waypoints flown before + N)
#pragma once

#include <string>
#include <vector>

#include "isac/expr/expr.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

// U in longest steps Vmax Tf (see above; 2 measured best of 1, 2, 3.3, 6.7 and 33).
constexpr double kWaypointUnitSteps = 2.0;

// Scale of the energy constraint (J): constraint values of order one.
constexpr double kEnergyScaleJ = 1e4;

// Hovering points of one UAV as expressions (m), with the constants of the UAV that flies
// them (its altitude enters the FIM).
struct HoverPoints {
  UavConstants uav;
  std::vector<expr::Expr> x, y;
};

class TrajectoryBlock {
 public:
  // Adds N = start_path.size() waypoints (start values: start_path, m) and the parameters
  // above to nlp.
  static TrajectoryBlock add(Nlp& nlp, const SceneConstants& scene, const UavConstants& uav,
                             const std::vector<Vec2>& start_path, const std::string& prefix = "");

  int n() const { return static_cast<int>(x_.size()); }
  double length_scale_m() const { return length_; }
  const SceneConstants& scene() const { return scene_; }
  const UavConstants& uav() const { return uav_; }
  const std::string& prefix() const { return prefix_; }

  // Waypoint i in m, as expressions of the variables; the stage start (parameters), m.
  const expr::Expr& x(int i) const { return x_[i]; }
  const expr::Expr& y(int i) const { return y_[i]; }
  const expr::Expr& start_x() const { return sx_; }
  const expr::Expr& start_y() const { return sy_; }
  // ||s(i) - s(i-1)||^2 / Tf^2, s(-1) the stage start, m^2/s^2.
  expr::Expr speed_sq(int i) const;
  // Tf sum P(V_i) + Th K P(0) with smoothed V^3 (clarification 5); `induced` replaces the
  // induced-power terms when given (the SCA's delta lifting: PI delta_i per waypoint).
  expr::Expr energy(const std::vector<expr::Expr>* induced_factor = nullptr) const;
  const expr::Expr& energy_budget() const { return energy_budget_; }
  // This stage's hovering points (waypoints mu, 2 mu, ...).
  HoverPoints hovers() const;
  // R at waypoint i to this UAV's user at UavConstants::user (fixed), bit/s. A moving user is
  // not the block's: MultiUavStageNlp adds a `user_track` parameter block and evaluates the
  // rate at each slot's position itself (problems/model/multi_uav_stage_nlp.cpp), so a variant
  // built from the blocks alone serves the user where it stands at time 0.
  expr::Expr rate(int i) const;
  // Rbar of this UAV's user over all its waypoints so far, bit/s; with the stage's
  // per-waypoint rates given (the SCA's lower bounds).
  expr::Expr rate_avg() const;
  expr::Expr rate_avg_of(const std::vector<expr::Expr>& rates_bps) const;

  // The limits of P2(m): speed_1..N (||s(i) - s(i-1)||^2 / (Vmax Tf)^2 <= 1) and the energy
  // (E - E_m) / kEnergyScaleJ <= 0 (with `induced` as in energy()). The box is the bounds.
  void add_speed_limits(Nlp& nlp) const;
  void add_energy_limit(Nlp& nlp, const std::vector<expr::Expr>* induced_factor = nullptr) const;

  // The parameter values of the stage: start (m), budget (J), and the earlier waypoints of
  // this UAV as their rate sum (bit/s) and count.
  void set(ParameterValues& p, const Vec2& start, double energy_budget_j,
           double earlier_rate_sum_bps, int earlier_count) const;

  // Waypoints in m from a full variable vector of the Nlp, and back.
  std::vector<Vec2> waypoints(const std::vector<double>& x) const;
  void store(const std::vector<Vec2>& waypoints, std::vector<double>& x) const;

  const VariableBlock& waypoint_block() const { return waypoints_; }
  const ParameterBlock& start_block() const { return start_; }
  const ParameterBlock& energy_budget_block() const { return budget_; }
  const ParameterBlock& earlier_rate_sum_block() const { return rate_sum_block_; }
  const ParameterBlock& inverse_waypoint_count_block() const { return inv_count_block_; }

 private:
  SceneConstants scene_;
  UavConstants uav_;
  std::string prefix_;
  double length_ = 0.0;
  VariableBlock waypoints_;
  ParameterBlock start_, budget_, rate_sum_block_, inv_count_block_;
  std::vector<expr::Expr> x_, y_;
  expr::Expr sx_, sy_, energy_budget_, rate_sum_, inv_count_;
};

}  // namespace isac
