// The paper's SCA (Section IV) for the multi-UAV stage (problems/model/multi_uav_stage_nlp.hpp):
// the convex subproblem around an iterate z of every UAV's waypoints, and the exact numbers around
// it. The paper's single-UAV subproblem written per UAV and per target (a single UAV is U = 1),
// built from the same blocks (TrajectoryBlock per UAV, one SensingBlock), plus the separation.
//
// Variables: per UAV u (prefix "uav<u>." when U > 1) its waypoints (units of U_u), "delta" and
// "xi" (1..N); with target_objective "worst" also "crb_worst" (tau, the epigraph variable in
// units of the largest CRB~ of the start paths). Parameters, all set by handle in
// subproblem_parameter_values: the blocks' (start, budget, earlier rate sum and count; target
// estimates and earlier FIMs), per UAV "user_track" (its user at each slot, m), "lin_waypoints"
// and "lin_delta" (the linearisation point), per target "crb_curvature<j>", "weights" and
// "proximal_weight".
//
//   min   w_crb [sum_j or max_j] CRB~_j,model(h) - w_rate sum_u Rbar_u,lb(S_u)
//         (+ rho |J|_ref sum_u (||S_u - S_u'||^2 / U_u^2 + ||delta_u - delta_u'||^2))
//   s.t.  per UAV: speed (40a), box (bounds), energy with PI delta (44), liftings (51a, 51b)
//         per pair a < b, slot i:
//           (||d'||^2 + 2 d'^T (d - d')) / d_min^2 >= 1,   d = s_a(i) - s_b(i), d' at z
//         "worst": CRB~_j,model / C_ref - tau <= 0 for every j (objective eta C_ref tau)
// CRB~_j,model(h) = CRB~_j(h') + grad^T (h - h') + 1/2 (h - h')^T [Hess CRB~_j(h')]_+ (h - h'),
// where h holds the hovering points of every UAV (each with its own altitude) and CRB~_j sums
// their information with the earlier stages' and the design prior (SensingBlock). Rbar_u,lb
// replaces each R_u(n) by its first-order expansion in ||s_u(n) - c_u(n)||^2 (c_u(n): the
// user's position at slot n), a global under-estimate.
//
// Why every SCA step keeps the separation: ||d||^2 is convex, so its first-order expansion at
// d' is below it everywhere; a point that meets the linearised constraint meets the exact one.
// The linearised constraint is linear in the waypoints, so the subproblem stays convex, and at
// d = d' it is the exact constraint: a separated iterate z is feasible for its own subproblem
// (with the liftings tight), and the whole segment from z to the subproblem's solution is
// separated (a half-space is convex). Together with the paper's bounds (51a, 51b, the rate
// bound) the subproblem's feasible set lies inside the exact one, which ScaSolver's contract
// (problems/nlp/sca_problem.hpp) asks.
//
// Objectives and scalings (MultiUavStage): "reference" is the paper form with other weights;
// "log" enters as its first-order model at z, w_crb C / C' - w_rate sum_u Rbar_u / sum' (the
// weights reset at every linearisation point: the same value gradient there, so the same fixed
// points, and the subproblem stays convex); "rate-floor" adds (R_lb - R_min) / B >= 0 on the
// rate models (conservative), "crb-cap" C_model / C_max - 1 <= 0 (per target for "worst"; convex,
// not conservative: the line search checks the exact cap). A fixed user is a constant of the
// graph, a moving user's positions are the parameters "user_track".
// The constructor throws std::invalid_argument naming the field for a stage that
// check_multi_uav_stage refuses or start paths whose sizes do not agree.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "isac/expr/function.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/nlp/sca_problem.hpp"

namespace isac {

struct MultiUavScaOptions {
  // rho |J|_ref (||S - S'||^2 / U^2 + ||delta - delta'||^2) in the objective (a project option
  // beyond the paper; 0: the paper's subproblem). The linearised CRB is linear in the hovering
  // points and delta enters only the energy constraint, so without it the subproblem has no
  // curvature along those directions: its minimiser sits far out on the speed/energy boundary
  // or is not unique, and Ipopt needs hundreds of iterations. The term vanishes at a fixed
  // point, so the limit points are the same.
  double proximal = 0.0;
  // The convex part of each CRB's curvature at the linearisation point in its model,
  //   CRB~(h') + grad^T (h - h') + 1/2 (h - h')^T [Hess CRB~(h')]_+ (h - h')
  // ([.]_+: eigenvalues below 0 set to 0). Without it the model is linear in the hovering
  // points and SCA crawls where the CRB is curved (27 iterations for 3% at eta = 1). A project
  // option beyond the paper (docs/METHODS.md); the model still matches the CRB's value and
  // gradient at h', so the fixed points are the same. The default of
  // DesignOptions::sca_crb_curvature too.
  bool crb_curvature = true;
};

// Lower bound of the induced-power factor delta in the subproblem, as a fraction of
// delta(Vmax) (~0.13 for the default UAV), which the constraints imply
// (multi_uav_sca_problem.cpp).
constexpr double kDeltaMinFraction = 0.99;

class MultiUavScaProblem : public ScaProblem {
 public:
  // start_paths: one path of n_waypoints per UAV (m), the SCA's initial point.
  MultiUavScaProblem(const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& start_paths,
                     MultiUavScaOptions options = {});

  // Makes this the subproblem of another stage of the same shape (multi_uav_shape_key) from
  // other start paths without rebuilding a graph: the state afterwards (initial point, every
  // parameter value, the subproblem's x_start) is what the constructor would give. Throws
  // std::invalid_argument naming the difference when the shape differs. (The options are the
  // constructor's.)
  void rebind(const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& start_paths);

  const Nlp& subproblem() const override { return nlp_; }
  std::vector<double> initial_point() const override { return initial_; }
  std::vector<double> subproblem_parameters(const std::vector<double>& z) const override {
    return subproblem_parameter_values(z).values();
  }
  double objective(const std::vector<double>& z) const override;
  // "objective", "crb_m2" (C: the sum or the worst over targets), "rate_sum_bps" (sum over
  // UAVs), "rate_avg_bps" (R: their mean),
  // "crb_m2_<j>", "rate_avg_bps_<u>", "energy_j_<u>", "min_distance_m" (1-based indices).
  std::map<std::string, double> metrics(const std::vector<double>& z) const override;
  double violation(const std::vector<double>& z) const override;

  ParameterValues subproblem_parameter_values(const std::vector<double>& z) const;

  // Every UAV's waypoints (m) from a point of the subproblem, and a point for given paths
  // (delta and xi tight, tau = the worst model value).
  std::vector<std::vector<Vec2>> waypoints(const std::vector<double>& z) const;
  std::vector<double> point_of(const std::vector<std::vector<Vec2>>& paths) const;
  // evaluate_multi_uav_stage of this stage (the exact model: J, feasibility, separation).
  MultiUavStageMetrics evaluate(const std::vector<std::vector<Vec2>>& paths) const {
    return evaluate_multi_uav_stage(stage_, paths);
  }
  // |J|_ref = eta [sum_j|max_j] CRB~_j + (1 - eta) / (U B) sum_u Rbar_u at the start paths: the
  // size of the objective's terms (the proximal weight's and the solver's objective scale).
  double objective_magnitude() const { return magnitude_; }
  const MultiUavStage& stage() const { return stage_; }

 private:
  struct Uav {
    TrajectoryBlock trajectory;
    VariableBlock delta, xi;
    ParameterBlock user_track, lin_waypoints, lin_delta;
  };
  // The per-stage state (everything but the graph), set by the constructor and by rebind.
  void bind(const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& start_paths);

  MultiUavStage stage_;
  std::string shape_;  // multi_uav_shape_key of the stage the graph was built for
  MultiUavScaOptions options_;
  Nlp nlp_;
  std::vector<Uav> uavs_;
  SensingBlock sensing_;
  VariableBlock tau_;  // "worst" only
  double crb_ref_m2_ = 1.0;
  FleetObjectiveWeights weights_form_;  // objective_weights(stage_); log: reset per point
  ParameterBlock weights_, proximal_block_, bounds_, worst_scale_;
  ParameterValues defaults_;               // every parameter's value as the graph was built
  std::vector<ParameterBlock> curvature_;  // per target (empty: no curvature terms)
  ParameterValues fixed_;  // every parameter but the linearisation point and the curvature
  std::vector<double> initial_;
  double magnitude_ = 0.0;
  // Per target, the Hessian of CRB~_j in the hovering points' linearisation parameters (units
  // of each UAV's U) as a function of all parameters; m of them. Evaluated in the const
  // subproblem_parameter_values with the Function's own work vector: one problem per thread.
  mutable std::vector<expr::Function> crb_hessians_;
  int n_hover_coordinates_ = 0;
};

}  // namespace isac
