// Maximum-likelihood estimate of the target position from range measurements, eqs. (56)-(59).
//
// The likelihood (eq. 57) is Gaussian in the range errors, with variance sigma_k^2 =
// coeff d_k^4 (eq. 19). The paper's sigma_k depends on the unknown position through d_k; the
// project's rule (MODEL.md clarification 8, "weighted range residuals") takes the variance as
// known, evaluated at the measured range, sigma_k^2 = coeff dhat_k^4. The estimate is then
// the weighted least-squares point
//     u_hat = argmin_{u in [0,Lx]x[0,Ly]} cost(u),  cost(u) = sum_k r_k(u)^2,
//     r_k(u) = (dhat_k - d_k(u)) / sigma_k,  d_k(u) = sqrt(H^2 + ||h_k - u||^2),
// and cost = 2 (negative log-likelihood) + const. The weights differ from the paper's by a
// relative O(sigma_k / d_k) (about 1e-4 in the default scenario), and the information that
// the variance itself carries about u (the 8 / d_k^4 term of the FIM) is dropped: it is
// about 1e-6 of the total there. The refined estimate attains the CRB (tests/mle_test.cpp).
//
// Two stages, both reported (clarification 8):
//  1. Grid search over the whole area at `grid_step_m`, as in the paper. Grid points are
//     x_i = min(i step, Lx), i = 0..ceil(Lx/step) (the far edge is always a grid point), and
//     the same in y. The result is the grid point of least cost, ties to the smallest (i, j).
//     Speed: a full 5 m grid over 1500 m x 1500 m is 90601 points, 4.5 M range evaluations
//     for 50 measurements (about 8 ms). The search is therefore branch and bound: the grid is
//     cut into blocks of block_points x block_points points, each block gets a lower bound of
//     the cost (from the nearest and farthest slant range of its rectangle), and blocks are
//     scanned in order of their bounds until a bound exceeds the best cost found. This finds
//     the same point as the exhaustive scan (exhaustive_grid = true; the test checks it) in
//     well under a millisecond for typical geometries.
//  2. Levenberg-Marquardt from the grid point, on Newton's model of the cost (the exact
//     Hessian: Gauss-Newton alone crawls in the curved valleys of poor geometries), kept
//     inside the area by projected Newton steps (a coordinate at a bound that the descent
//     direction would leave is held there). The residual r_k, its row of the K x 2 Jacobian
//     and its Hessian are exact symbolic derivatives (expr/) of one measurement's residual,
//     compiled once per thread and altitude with (h_k, dhat_k, 1/sigma_k) as parameters and
//     replayed for every measurement.
//
// Identifiability: with fewer than 3 hovering points, or all hovering points on one line, the
// ranges cannot tell the target from its mirror image across that line (or from any point of
// a circle). The estimate is still the best point found, but `identifiable` is false and
// `geometry_warning` says why.
//
// Thread safety: estimate_target may run on many threads at once (the compiled residual
// functions are per thread).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "isac/estimation/measurements.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

struct MleOptions {
  double grid_step_m = 5.0;      // resolution of the grid search, m (the paper's grid)
  int max_iterations = 50;       // Levenberg-Marquardt trial steps at most
  double tolerance_m = 1e-9;     // converged when a step moves the estimate less than this, m
  int block_points = 8;          // grid search: block side in grid points (branch and bound)
  bool exhaustive_grid = false;  // scan every grid point instead (same result, slower)
  // The grid search counts only points costing less than this (a caller's incumbent: blocks whose
  // bound reaches it are not scanned). When no point does, the result's grid_cost is +inf, its
  // estimates are the area's centre and nothing is refined.
  double grid_cutoff = std::numeric_limits<double>::infinity();
};

struct MleResult {
  Vec2 grid_estimate{};  // best grid point, m
  Vec2 estimate{};       // refined by Levenberg-Marquardt, m
  double grid_cost = 0;  // cost(grid_estimate), dimensionless (see above)
  double cost = 0;       // cost(estimate) <= grid_cost
  int iterations = 0;    // Levenberg-Marquardt trial steps taken
  bool converged = false;
  bool identifiable = true;
  std::string geometry_warning;  // empty when identifiable
};

// The estimate from `measurements` over the area [0, lx] x [0, ly].
MleResult estimate_target(const ModelConstants& k,
                          const std::vector<RangeMeasurement>& measurements, const AreaParams& area,
                          const MleOptions& options = {});
// The same over the area held in k (k.lx, k.ly).
MleResult estimate_target(const ModelConstants& k,
                          const std::vector<RangeMeasurement>& measurements,
                          const MleOptions& options = {});

// ---- Fused estimation (issue 10: several UAVs) ---------------------------------------------
// One target's ranges as measured by one UAV, with that UAV's squared altitude H_u^2
// (UavConstants::altitude_sq): its ranges are d_k = sqrt(H_u^2 + ||h_k - t||^2) and its noise
// sigma_k^2 = coeff d_k^4 (eq. 19, the scene's coeff, this UAV's geometry).
struct UavMeasurements {
  double altitude_sq_m2 = 0.0;
  std::vector<RangeMeasurement> ranges;
};

// One range as every estimator weighs it (this one, tracking.hpp's and track_smoother.hpp's):
// with its UAV's H^2, its time, and 1 / sigma at the measured range (eq. 19 at dhat: a receiver
// does not know the true range).
struct WeighedRange {
  Vec2 hover_point{};
  double altitude_sq_m2 = 0.0;
  double range_m = 0.0;
  double inv_sigma = 0.0;  // 1 / (sqrt(coeff) dhat^2), 1/m
  double time_s = 0.0;
};

// Every UAV's ranges in order, weighed. Throws std::invalid_argument naming `who` and the UAV
// (an altitude_sq_m2 not positive and finite) or the measurement (numbered over all UAVs; a range
// not positive).
std::vector<WeighedRange> weighed_ranges(const SceneConstants& scene,
                                         const std::vector<UavMeasurements>& by_uav,
                                         const std::string& who);

// The fused MLE of one target: the cost above summed over every UAV's measurements, each
// with its own altitude and weight, minimised by the same grid search and refinement over the
// area (default: the scene's). The identifiability test looks at all hovering points together
// (UAVs at other altitudes do not break the mirror symmetry across a common line). With one
// UAV the estimate is estimate_target's with that UAV's constants, bit for bit (the same
// arithmetic per measurement, in the same order: UAVs in the order given).
//
// With a PositionPrior of std_m > 0 the estimate is the maximum a posteriori point: the cost
// gains ||u - mean_m||^2 / std_m^2 (the grid's bounds and the refinement's model include it;
// it is the tracker's position prior, estimation/tracking.hpp). std_m = 0: no prior, and the
// estimate is the likelihood's bit for bit.
struct PositionPrior {
  Vec2 mean_m{};
  double std_m = 0.0;  // per axis, m; 0: none
};
MleResult estimate_target_fused(const SceneConstants& scene,
                                const std::vector<UavMeasurements>& by_uav, const AreaParams& area,
                                const MleOptions& options = {}, const PositionPrior& prior = {});
MleResult estimate_target_fused(const SceneConstants& scene,
                                const std::vector<UavMeasurements>& by_uav,
                                const MleOptions& options = {});
double fused_mle_cost(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                      const Vec2& u, const PositionPrior& prior = {});

// cost(u) = sum_k ((dhat_k - d_k(u)) / sigma_k)^2 with sigma_k at the measured range.
double mle_cost(const ModelConstants& k, const std::vector<RangeMeasurement>& measurements,
                const Vec2& u);

// Empty when the hovering points locate a target; otherwise why they cannot. "On one line"
// means the RMS spread across the best-fit line is below 1e-6 of the spread along it.
std::string geometry_warning(const std::vector<Vec2>& hover_points);

}  // namespace isac
