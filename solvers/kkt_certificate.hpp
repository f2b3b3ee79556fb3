// A solver-independent certificate of an NLP point: scaled first-order KKT residuals and the
// second-order sufficient condition, whatever solver produced the point.
//
//   minimise f(x)  s.t.  g_lower <= g(x) <= g_upper,  x_lower <= x <= x_upper
//   L = f + lambda^T g - z_lower^T (x - x_lower) + z_upper^T (x - x_upper)   (nlp_solver.hpp)
//
// Contract
//  - Multipliers: the solver's (SolveResult with has_multipliers()), or, when it gave none,
//    least-squares multipliers of the active constraints and bounds: mu = argmin
//    || grad f + A_active^T mu ||_2, by SuiteSparseQR (`multipliers_estimated`).
//  - Active set: a constraint or bound is active when its slack is at most active_tolerance
//    (1 + |bound|); equalities always. With estimated multipliers, a point that is not KKT at
//    that tolerance is tried again at 10, 100 and 1000 times it (an interior-point solution
//    keeps slacks of about mu / multiplier: 1e-5 for a multiplier of 1e-4, measured on the
//    N = 80 stage problem); the first that certifies is reported, with `active_tolerance`.
//  - Residuals (each scaled by s = max(1, ||grad f||_inf), except primal feasibility):
//      stationarity       ||grad f + J^T lambda - z_lower + z_upper||_inf / s
//      primal_feasibility max_i violation_i / (1 + |bound_i|)   (constraints and bounds)
//      complementarity    max |multiplier| * slack to the side it pushes against, / s
//      dual_feasibility   max wrong-signed multiplier (lambda < 0 at a constraint with no
//                         finite lower bound, > 0 with no finite upper, z < 0; for estimated
//                         multipliers: against the active side), / s
//    The point is KKT when all four are at most kkt_tolerance.
//  - Second order: the Hessian of the Lagrangian (sigma = 1, the multipliers above) reduced to
//    the null space of the active constraints' Jacobian, active bounds included (those
//    variables are fixed, so their rows and columns drop out); the null-space basis Z is
//    Q(:, r+1:) of the rank-revealing sparse QR of A_free^T (SuiteSparseQR), and the smallest
//    eigenvalue of Z^T H Z (dense, LAPACK dsyev) is `min_reduced_eigenvalue` (+inf when the null
//    space is {0}: a vertex). Why SPQR and not the inertia of [H A^T; A 0]: CHOLMOD's LDL^T
//    does not pivot, so on that indefinite matrix with its zero block it can break down or
//    miscount; SPQR's QR is rank-revealing (dependent active constraints, common at degenerate
//    points, are handled) and gives the eigenvalue itself, a number to report. Its cost is
//    the dense n_free x (n_free - r) basis: fine at N = 400 (a few thousand variables); past
//    that a pivoted symmetric-indefinite factorisation (MUMPS, MA57) would be the route.
//    This is the sufficient condition on the subspace of all active constraints; at a
//    degenerate point (an active constraint with zero multiplier) the critical cone is larger
//    and "strict" can be optimistic: `weakly_active` counts such constraints.
//  - Verdicts: "strict-local-minimum" (KKT, min eigenvalue > curvature_tolerance
//    max(1, ||Z^T H Z||_max)), "first-order-point" (KKT otherwise: a saddle, a maximum or a
//    degenerate minimum), "not-kkt".
//  - The CompiledNlp's current parameters are used; when it has no Hessian, the certificate
//    compiles its own copy with one. Throws std::invalid_argument for sizes that do not match.
#pragma once

#include <string>
#include <vector>

#include "isac/problems/nlp/nlp.hpp"
#include "isac/solvers/nlp_solver.hpp"

namespace isac {

struct CertificateOptions {
  // The residuals are those of the problem with f multiplied by this (given multipliers are
  // scaled with it): pass the scale the solver worked with (SolveHints::objective_scale) so
  // that the tolerances mean the same for a CRB of 1e-3 m^2 as for a rate of 10.
  double objective_scale = 1.0;
  double kkt_tolerance = 1e-6;
  double active_tolerance = 1e-6;
  double curvature_tolerance = 1e-8;
};

struct Certificate {
  std::string verdict;  // strict-local-minimum | first-order-point | not-kkt
  double stationarity = 0.0;
  double primal_feasibility = 0.0;
  double complementarity = 0.0;
  double dual_feasibility = 0.0;
  bool multipliers_estimated = false;
  int active_constraints = 0;  // constraints and bounds
  int weakly_active = 0;       // active with |multiplier| <= kkt_tolerance
  int null_space_dimension = 0;
  double active_tolerance = 0.0;        // the one the verdict was reached with
  double min_reduced_eigenvalue = 0.0;  // +inf for a null space of dimension 0
  double wall_s = 0.0;
};

// The certificate of `result.x` with the result's multipliers (estimated when it has none).
Certificate certify(const CompiledNlp& nlp, const SolveResult& result,
                    const CertificateOptions& options = {});
// The certificate of x with the given multipliers (all empty: estimated).
Certificate certify(const CompiledNlp& nlp, const std::vector<double>& x,
                    const std::vector<double>& lambda, const std::vector<double>& z_lower,
                    const std::vector<double>& z_upper, const CertificateOptions& options = {});

// One line: verdict and the numbers.
std::string describe(const Certificate& c);

}  // namespace isac
