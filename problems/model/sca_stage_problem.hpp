// The paper's SCA for P2(m) (Section IV): the convex subproblem P2'''(m) and its numbers.
//
// Variables z: the stage's waypoints s(1..N) (StageSymbols' trajectory block, units of U), then
// the blocks "delta" (1..N) and "xi" (1..N). Parameters: the stage's (StageSymbols), the
// linearisation point ("lin_waypoints": the previous waypoints in units of U, "lin_delta":
// delta^(l-1)), the CRB model's curvature ("crb_curvature") and "proximal_weight"; all set by
// handle in subproblem_parameter_values.
//
//   min   w_crb [Phi(z') + grad Phi(z')^T (h - h')] - w_rate Rbar_lb(S)            (53, clar. 4)
//   s.t.  ||v(i)||^2 <= Vmax^2                                                      (40a)
//         box on s(i) (bounds)                                                      (40b)
//         delta >= delta_min > 0, xi >= 0 (bounds)                                  (42), (48)
//         Tf sum [P0 (1 + 3 V^2/Utip^2) + 0.5 D0 rho s A V^3 + PI delta_i]
//           + Th K P(0) <= E_m                                                      (44)
//         (||v'||^2 + 2 v'^T (v - v')) / v0^2 - 1/delta^2 + xi >= 0                 (51a)
//         delta'^2 + 2 delta' (delta - delta') - xi >= 0                            (51b)
//         (Rbar_lb(S) - R_min) / B >= 0      objective "rate-floor" (conservative)
//         CRB~_model(h) / C_max - 1 <= 0     objective "crb-cap" (convex; checked exactly)
// With scaling "log" the objective is the first-order model of eta ln CRB~ - (1 - eta) ln Rbar
// at the point: weights eta / CRB~' and (1 - eta) / Rbar', reset at every linearisation.
// h are the hovering points, primes the linearisation point. With a proximal weight rho > 0
// (ScaStageOptions, a project option beyond the paper) the objective also has
//   + rho |J|_ref (||S - S'||^2 / U^2 + ||delta - delta'||^2)
// |J|_ref = w_crb CRB~ + w_rate Rbar at the stage's start path (the size of the objective's
// terms). The linearised CRB is linear in the hovering points and delta enters only the energy
// constraint, so without it the subproblem has no curvature along those directions: its
// minimiser sits far out on the speed/energy boundary or is not unique, and Ipopt needs hundreds
// of iterations. The term vanishes at a fixed point, so the limit points are the same. Rbar_lb
// replaces each R(n) by its first-order expansion in z_n = ||s(n) - c||^2 (a global under-estimate,
// concave in s).
#pragma once

#include <vector>

#include "isac/expr/function.hpp"
#include "isac/problems/model/stage_symbols.hpp"
#include "isac/problems/nlp/sca_problem.hpp"

namespace isac {

struct ScaStageOptions {
  double proximal = 0.0;  // rho, dimensionless (0: the paper's subproblem)
  // Add the convex part of the CRB's curvature at the linearisation point to eq. (53):
  //   CRB~(h') + grad^T (h - h') + 1/2 (h - h')^T [Hess CRB~(h')]_+ (h - h')
  // ([.]_+: eigenvalues below 0 set to 0). Without it the model is linear in the hovering
  // points and SCA crawls where the CRB is curved (27 iterations for 3% at eta = 1). A project
  // option beyond the paper (docs/METHODS.md); the model still matches the CRB's value and
  // gradient at h', so the fixed points are the same.
  bool crb_curvature = true;  // the default of DesignOptions::sca_crb_curvature too
};

class ScaStageProblem : public ScaProblem {
 public:
  ScaStageProblem(const ModelConstants& k, const StageSetup& setup, ScaStageOptions options = {});

  // Makes this the problem of another stage of the same shape without rebuilding a graph: the
  // state afterwards (initial point, every parameter value, the subproblem's x_start) is what
  // ScaStageProblem(k, setup, options) would have, and the subproblem's graphs are the ones it
  // would build, provided k builds the same graph as the constants this was built with (the
  // compiled-problem cache keys by model_key(k); base and energy_j may differ). Throws
  // std::invalid_argument when the stage length or the objective's form differs.
  void rebind(const ModelConstants& k, const StageSetup& setup);

  const Nlp& subproblem() const override { return nlp_; }
  std::vector<double> initial_point() const override { return initial_; }
  std::vector<double> subproblem_parameters(const std::vector<double>& z) const override;
  double objective(const std::vector<double>& z) const override;
  std::map<std::string, double> metrics(const std::vector<double>& z) const override;
  double violation(const std::vector<double>& z) const override;

  // The same as subproblem_parameters, by handle.
  ParameterValues subproblem_parameter_values(const std::vector<double>& z) const;

  std::vector<Vec2> waypoints(const std::vector<double>& z) const;
  // A point of the subproblem for a given path: delta and xi tight (delta = delta(V)).
  std::vector<double> point_of(const std::vector<Vec2>& waypoints) const;
  const StageSetup& setup() const { return setup_; }
  const StageData& data() const { return data_; }

 private:
  // The per-stage state (everything but the graph), set by the constructor and by rebind.
  void bind(const ModelConstants& k, const StageSetup& setup);

  ModelConstants k_;
  ScaStageOptions options_;
  StageSetup setup_;
  StageData data_;
  Nlp nlp_;
  StageSymbols symbols_;
  VariableBlock delta_, xi_;
  ParameterBlock lin_waypoints_, lin_delta_, curvature_, proximal_block_;
  // Every parameter but the linearisation point and the curvature: the stage's and rho |J|_ref.
  ParameterValues stage_parameters_;
  ParameterValues defaults_;  // every parameter's value as the graph was built
  double delta_min_ = 0.0;
  std::vector<double> initial_;
  double proximal_weight_ = 0.0;  // rho |J|_ref
  bool has_proximal_ = false;
  // crb_curvature: the CRB's Hessian in the hovering points (units of U) as a function of the
  // subproblem's parameters, and the number of hovering-point coordinates (0: no curvature
  // term). Evaluated in the const subproblem_parameters (Function::eval uses its own work
  // vector): a ScaStageProblem must not be used from two threads at once (each design makes
  // its own).
  mutable expr::Function crb_hessian_;
  int n_hover_coordinates_ = 0;
};

// Lower bound of the induced-power factor delta in the subproblem, as a fraction of
// delta(Vmax) (~0.13 for the default UAV), which the constraints imply (sca_stage_problem.cpp).
constexpr double kDeltaMinFraction = 0.99;

}  // namespace isac
