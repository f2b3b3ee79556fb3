// ScaProblem: what successive convex approximation needs from a problem.
//
// SCA (solvers/sca_solver.hpp) repeats: linearise at the current point z, solve the convex
// subproblem, then search the step omega in [0, 1] along z* - z on the true objective. The
// problem supplies the subproblem once (an Nlp whose parameters encode the linearisation
// point, so iterations never rebuild a graph) and the numbers around it.
//
// Contract
//  - Points are full variable vectors of the subproblem (size subproblem().n_variables()).
//  - `initial_point` is feasible for the original problem, except possibly for constraints
//    of the design objective (a rate floor or CRB cap that the start path misses): the solver
//    then reduces `violation` first.
//  - The subproblem's feasible set at a feasible z contains z and lies inside the original
//    feasible set (the paper's global lower bounds, eqs. 49-51), so every point on the segment
//    from z to the subproblem's solution is feasible and the SCA objective never increases. A
//    constraint whose model is not conservative (the CRB cap on the linearised CRB) is checked
//    exactly by the line search instead.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "isac/problems/nlp/nlp.hpp"

namespace isac {

class ScaProblem {
 public:
  virtual ~ScaProblem() = default;
  virtual const Nlp& subproblem() const = 0;
  virtual std::vector<double> initial_point() const = 0;
  // All parameter values of the subproblem linearised at z.
  virtual std::vector<double> subproblem_parameters(const std::vector<double>& z) const = 0;
  // The true (not approximated) objective at z.
  virtual double objective(const std::vector<double>& z) const = 0;
  // Named numbers recorded at every iteration (for the ISAC stage: CRB and rate).
  virtual std::map<std::string, double> metrics(const std::vector<double>& z) const = 0;
  // Largest relative violation of the original problem's constraints at z (0 if feasible).
  virtual double violation(const std::vector<double>& z) const = 0;
};

}  // namespace isac
