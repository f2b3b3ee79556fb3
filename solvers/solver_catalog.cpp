#include "isac/solvers/solver_catalog.hpp"

namespace isac {

const std::vector<SolverEntry>& solver_catalog() {
  static const std::vector<SolverEntry> catalog = {
      {"ipopt",
       "Ipopt 3.11 interior point, exact Hessian of the Lagrangian, the project's pivoting LDL^T "
       "(MUMPS for large systems and on a retry)"},
      {"ipopt-lbfgs", "Ipopt 3.11 interior point, limited-memory BFGS Hessian (no Hessian built)"},
      {"nlopt-slsqp", "NLopt SLSQP: sequential quadratic programming, BFGS, equalities"},
      // The cost notes: measured, these two ran past 10 minutes on a 10-waypoint stage, where
      // Ipopt takes under a second; users see it before they choose them.
      {"nlopt-mma",
       "NLopt MMA: method of moving asymptotes, inequalities only; slow: minutes per stage "
       "design, ends at the time limit of a solve (--time-limit, default 300 s)"},
      {"nlopt-ccsaq",
       "NLopt CCSAQ: conservative convex separable quadratic, inequalities only; slow: minutes "
       "per stage design, ends at the time limit of a solve (--time-limit, default 300 s)"},
      {"nlopt-auglag", "NLopt AUGLAG: augmented Lagrangian around L-BFGS, equalities"},
  };
  return catalog;
}

}  // namespace isac
