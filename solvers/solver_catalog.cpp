#include "isac/solvers/solver_catalog.hpp"

namespace isac {

const std::vector<SolverEntry>& solver_catalog() {
  static const std::vector<SolverEntry> catalog = {
      {"ipopt",
       "Ipopt 3.11 interior point, exact Hessian of the Lagrangian, the project's pivoting LDL^T "
       "(MUMPS for large systems and on a retry)"},
      {"ipopt-lbfgs", "Ipopt 3.11 interior point, limited-memory BFGS Hessian (no Hessian built)"},
      {"nlopt-slsqp", "NLopt SLSQP: sequential quadratic programming, BFGS, equalities"},
      {"nlopt-mma", "NLopt MMA: method of moving asymptotes, inequalities only"},
      {"nlopt-ccsaq", "NLopt CCSAQ: conservative convex separable quadratic, inequalities only"},
      {"nlopt-auglag", "NLopt AUGLAG: augmented Lagrangian around L-BFGS, equalities"},
  };
  return catalog;
}

}  // namespace isac
