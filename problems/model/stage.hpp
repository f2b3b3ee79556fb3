// One stage of the mission: the data of P2(m) (eq. 40) and its evaluation with numbers.
//
// Stage m designs N_m waypoints from `start` (the base, or the last waypoint of stage m-1)
// with the energy left E_m. Earlier stages are fixed data: their waypoints count in the mean
// rate (eq. 33) and their hovering points in the FIM (eqs. 35-39), evaluated at the current
// target estimate. The objective is
//     J = w_crb CRB~ - w_rate Rbar,
// with the weights of clarification 3 ("paper": w_crb = eta, w_rate = (1 - eta) / B;
// "reference": w_crb = eta / CRB_ref, w_rate = (1 - eta) / Rbar_ref, the refs evaluated on the
// stage's initial straight path), or, with scaling "log" (a project option, docs/METHODS.md),
//     J = eta ln(CRB~ / 1 m^2) - (1 - eta) ln(Rbar / 1 bit/s),
// which is free of units and of the size of either term: multiplying the CRB or the rate by a
// constant (more energy, another channel) adds a constant to J and leaves its minimiser where
// it was, so eta is the exchange rate between relative changes (at an interior optimum,
// eta dCRB/CRB = (1 - eta) dRbar/Rbar along the front) at every energy.
// CRB~ carries the weak design prior of clarification 10.
//
// Constrained objectives (design.objective, MODEL.md "Constrained designs"):
//   "rate-floor": min CRB~ s.t. Rbar >= R_min     (weights w_crb = 1, w_rate = 0)
//   "crb-cap":    max Rbar s.t. CRB~ <= C_max     (weights w_crb = 0, w_rate = 1 / B)
// Rbar and CRB~ are those above: with earlier stages as data, so in a mission the floor binds
// the running mission average and the cap the CRB~ of all hovering points so far, at every
// stage (the mission meets its floor or cap whenever it ends). A stage that cannot meet it is
// infeasible (StageMetrics::constraint_met false); nothing relaxes it.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "isac/problems/model/isac_model.hpp"

namespace isac {

struct StageSetup {
  Vec2 start{};                            // s(0) of the stage, m
  int n_waypoints = 0;                     // N_m
  double energy_budget_j = 0.0;            // E_m
  Vec2 target_estimate{};                  // the target position used in design, m
  std::vector<Vec2> earlier_waypoints;     // all waypoints of earlier stages, in flight order
  std::vector<Vec2> earlier_hover_points;  // all hovering points of earlier stages
  double eta = 0.5;                        // weight of the CRB, [0, 1]
  std::string scaling = "paper";           // objective_scalings(): paper, reference, log
  std::string objective = "weighted";      // design_objectives(): weighted, rate-floor, crb-cap
  double rate_floor_bps = 0.0;             // R_min of "rate-floor", bit/s
  double crb_cap_m2 = 1.0;                 // C_max of "crb-cap", m^2
  double vstr_mps = 20.0;                  // speed of the initial straight path (eq. 60)
  std::vector<Vec2> initial_waypoints;     // optional start path for the solver (empty: straight)

  // "rate-floor", when > 0: R_min = this fraction of the stage's comm-only design's Rbar
  // (the designer makes that design first; rate_floor_bps is then ignored), in [0, 1].
  double rate_floor_fraction = 0.0;
};

// The one list of each (the scenario keys' choices are built from them).
const std::vector<std::string>& objective_scalings();
const std::vector<std::string>& design_objectives();

// Stage 1 of the scenario: from the base with all the energy, the initial target estimate, the
// scenario's eta, N_stg, scaling, objective (with its floor or cap) and Vstr.
StageSetup first_stage_setup(const Scenario& scenario);

struct ObjectiveWeights {
  double crb = 0.0;   // 1/m^2 (dimensionless when logarithmic)
  double rate = 0.0;  // s/bit (dimensionless when logarithmic)
  // J = crb ln CRB~ - rate ln Rbar (scaling "log") instead of crb CRB~ - rate Rbar.
  bool logarithmic = false;
};

// J of the weights at (CRB~, Rbar).
double objective_value(const ObjectiveWeights& w, double crb_m2, double rate_bps);

// Numbers the stage problems take as parameters (everything that is not a waypoint).
struct StageData {
  Fim<double> earlier_fim;  // FIM of earlier hovering points at the estimate, plus the prior
  double earlier_rate_sum_bps = 0.0;
  int earlier_count = 0;  // waypoints flown before this stage
  ObjectiveWeights weights;
  // The constraint of a constrained objective; a bound that does not apply is 0 (floor) or
  // infinite (cap), so the stage problems can take both as parameters.
  double rate_floor_bps = 0.0;
  double crb_cap_m2 = INFINITY;
};

// Throws std::invalid_argument naming the field for an unknown objective or scaling, or a
// floor / cap that is not a finite number >= 0 / > 0.
void check_objective(const StageSetup& setup);

// The straight initial path of eq. (60) with clarification 2: from the start towards the
// midpoint m of the target estimate and the user, s0(i) = start + min(i Vstr Tf, L) u, except
// that waypoints past m move back and forth along u at the power-minimising speed instead of
// standing on m (a project rule: a zero velocity makes the SCA's lifting degenerate, see
// stage.cpp). When that path needs more energy than E_m (late, short stages), every segment is
// flown at the power-minimising speed instead: the path then costs exactly the least energy,
// so it fits whenever any path of N_m waypoints does.
std::vector<Vec2> initial_stage_path(const ModelConstants& k, const StageSetup& setup);

// Start families for multistart (design.starts). Each gives a path of N_m waypoints from the
// stage start that keeps the speed limit and the box, and fits the energy budget whenever any
// path does (when its own flight costs too much, every segment is flown at the
// power-minimising speed towards its goal instead, the least energy of N_m waypoints):
//   "straight"  eq. (60): towards the midpoint of the estimate and the user (the default)
//   "user"      towards the user, then back and forth near it
//   "estimate"  towards the target estimate, then back and forth near it
//   "loop"      towards the estimate, then round a circle of radius H about it at the
//               power-minimising speed (hovering points spread in angle: a well-posed FIM)
// The one list of family names (design.starts' choices are built from it).
const std::vector<std::string>& start_families();
// Throws std::invalid_argument naming the valid families for an unknown one.
std::vector<Vec2> start_path(const ModelConstants& k, const StageSetup& setup,
                             const std::string& family);

// The start path of a design: setup.initial_waypoints when given, else the straight path,
// except that for a constrained objective whose straight path misses its floor or cap, the
// start family that misses it least (start_families() order on ties; none misses it: the
// first that meets it). SCA needs this: from a start far below a rate floor its convex
// subproblems are infeasible (the rate bound is tight only near the start) and each costs
// Ipopt's whole iteration limit (docs/METHODS.md, "Constrained designs").
std::vector<Vec2> design_start_path(const ModelConstants& k, const StageSetup& setup);

ObjectiveWeights objective_weights(const ModelConstants& k, const StageSetup& setup);
StageData stage_data(const ModelConstants& k, const StageSetup& setup);

// The stage evaluated with the exact model (P(V) without smoothing).
struct StageMetrics {
  double objective = 0.0;      // J at the design target estimate
  double crb_design_m2 = 0.0;  // CRB~ with prior, all hovering points so far, at the estimate
  double rate_avg_bps = 0.0;   // Rbar over all waypoints so far
  double energy_j = 0.0;       // this stage's energy
  double max_speed_mps = 0.0;
  // Of speed, box, energy and the rate floor or CRB cap (0 when feasible).
  double max_relative_violation = 0.0;
  bool feasible = false;  // violation <= 1e-6 relative
  // The floor or cap alone: 1 - Rbar / R_min or CRB~ / C_max - 1 (<= 0 when met), and whether
  // it is met within kFeasibilityTolerance (true for the weighted objective).
  double constraint_violation = 0.0;
  bool constraint_met = true;
};

// The size of the objective's two terms, w_crb CRB~ + w_rate Rbar (> 0 unless both weights are
// 0): the scale for solver tolerances. J itself can be 0 (reference scaling on its start path).
double objective_magnitude(const ObjectiveWeights& w, const StageMetrics& m);

StageMetrics evaluate_stage(const ModelConstants& k, const StageSetup& setup, const StageData& data,
                            const std::vector<Vec2>& waypoints);

// Relative tolerance of the exact feasibility checks.
constexpr double kFeasibilityTolerance = 1e-6;

}  // namespace isac
