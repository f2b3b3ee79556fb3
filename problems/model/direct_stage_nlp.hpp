// The exact P2(m) (eq. 40) as one NLP: exact CRB~, rate and energy, speed and box limits.
//
//   min_S   w_crb CRB~(S) - w_rate Rbar(S)
//   s.t.    ||s(i) - s(i-1)||^2 / (Vmax Tf)^2 <= 1        i = 1..N   (40a)
//           0 <= s(i) <= (Lx, Ly)                                    (40b), as bounds
//           (E(S) - E_m) / E_scale <= 0                              (40c)
//           (Rbar(S) - R_min) / B >= 0     objective "rate-floor" (weights: CRB~ only)
//           CRB~(S) / C_max - 1 <= 0       objective "crb-cap" (weights: Rbar only)
// With scaling "log" the objective is w_crb ln CRB~ - w_rate ln Rbar (stage.hpp).
// E(S) uses P(V) in the squared speed with the smoothed V^3 of clarification 5 (an upper bound
// of the exact energy, so a point feasible here is feasible under the exact model).
#pragma once

#include <vector>

#include "isac/problems/model/stage_symbols.hpp"
#include "isac/problems/nlp/nlp.hpp"

namespace isac {

class DirectStageNlp {
 public:
  // The Nlp starts at `start_path` (m); its parameters are those of `setup`.
  DirectStageNlp(const ModelConstants& k, const StageSetup& setup,
                 const std::vector<Vec2>& start_path);

  const Nlp& nlp() const { return nlp_; }
  const StageSymbols& symbols() const { return symbols_; }
  std::vector<Vec2> waypoints(const std::vector<double>& x) const { return symbols_.waypoints(x); }
  std::vector<double> variables(const std::vector<Vec2>& waypoints) const;
  // The parameter values of another stage of the same length and objective (by handle), for
  // reusing one compiled problem: CompiledNlp::set_parameters(parameters(setup)).
  ParameterValues parameters(const StageSetup& setup) const;

 private:
  ModelConstants k_;
  Nlp nlp_;
  StageSymbols symbols_;
};

}  // namespace isac
