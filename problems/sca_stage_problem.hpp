// The paper's SCA for P2(m) (Section IV): the convex subproblem P2'''(m) and its numbers.
//
// Variables z = [s(1..N) in units of L, interleaved x, y | delta(1..N) | xi(1..N)].
// Parameters: the stage's (StageSymbols) followed by the linearisation point: the previous
// waypoints (units of L) and delta^(l-1).
//
//   min   w_crb [Phi(z') + grad Phi(z')^T (h - h')] - w_rate Rbar_lb(S)            (53, clar. 4)
//   s.t.  ||v(i)||^2 <= Vmax^2                                                      (40a)
//         box on s(i) (bounds)                                                      (40b)
//         delta >= delta_min > 0, xi >= 0 (bounds)                                  (42), (48)
//         Tf sum [P0 (1 + 3 V^2/Utip^2) + 0.5 D0 rho s A V^3 + PI delta_i]
//           + Th K P(0) <= E_m                                                      (44)
//         (||v'||^2 + 2 v'^T (v - v')) / v0^2 - 1/delta^2 + xi >= 0                 (51a)
//         delta'^2 + 2 delta' (delta - delta') - xi >= 0                            (51b)
// h are the hovering points, primes the linearisation point. Rbar_lb replaces each R(n) by its
// first-order expansion in z_n = ||s(n) - c||^2 (a global under-estimate, concave in s).
#pragma once

#include <vector>

#include "problems/sca_problem.hpp"
#include "problems/stage_symbols.hpp"

namespace isac {

class ScaStageProblem : public ScaProblem {
 public:
  ScaStageProblem(const ModelConstants& k, const StageSetup& setup);

  const Nlp& subproblem() const override { return nlp_; }
  std::vector<double> initial_point() const override { return initial_; }
  std::vector<double> subproblem_parameters(const std::vector<double>& z) const override;
  double objective(const std::vector<double>& z) const override;
  std::map<std::string, double> metrics(const std::vector<double>& z) const override;
  double violation(const std::vector<double>& z) const override;

  std::vector<Vec2> waypoints(const std::vector<double>& z) const;
  // A point of the subproblem for a given path: delta and xi tight (delta = delta(V)).
  std::vector<double> point_of(const std::vector<Vec2>& waypoints) const;
  const StageSetup& setup() const { return setup_; }
  const StageData& data() const { return data_; }

 private:
  ModelConstants k_;
  StageSetup setup_;
  StageData data_;
  Nlp nlp_;
  StageSymbols symbols_;
  std::vector<double> stage_parameters_;
  std::vector<double> initial_;
};

// Lower bound of the induced-power factor delta in the subproblem (delta(Vmax) is ~0.13 for
// the default UAV; the bound only keeps 1/delta^2 finite).
constexpr double kDeltaMin = 1e-3;

}  // namespace isac
