// Tracking a target that moves with a constant velocity (issue 22, MODEL.md "Moving targets"):
// the batch estimate of its state theta = (p0, v), its position p0 at mission time 0 and its
// velocity, from every range so far, with a Gaussian prior; and the state's information and
// the posterior (Bayesian) CRB of its position at any time.
//
// The estimate (the maximum a posteriori point) minimises
//     cost(p0, v) = sum_k ((dhat_k - d_k(p0 + v t_k)) / sigma_k)^2
//                   + ||p0 - mu_p||^2 / s_p^2 + ||v - mu_v||^2 / s_v^2,
// the likelihood of estimation/mle.hpp (sigma_k at the measured range, clarification 8) at the
// target's position at each measurement's time t_k (RangeMeasurement::time_s), plus the prior's
// terms (a std of 0 drops a term: no position prior; for the velocity, 0 means the velocity is
// known, v = mu_v, and not estimated). p0 is kept inside the area; v is free (with process
// noise the smoother's predicted line, below, is not held).
//
// How (the paper's grid search and refinement, extended):
//  - A known velocity moves the problem to the still one: a range at t_k to p0 + v t_k is a range
//    from h_k - v t_k to p0. The estimate is estimate_target_fused on the moved hovering points
//    (with the position prior), so a still target (v = 0, no position prior) gets exactly the
//    estimate it always had, bit for bit.
//  - An estimated velocity: a grid of velocities over mu_v +- velocity_span_sigmas s_v, at most
//    2 max_velocity_steps + 1 per axis; for each, the position grid search of the moved problem
//    (branch and bound, mle.hpp), plus the velocity prior; the least cost of all is the grid
//    estimate. Then Levenberg-Marquardt in the 4 parameters on Newton's model (exact symbolic
//    derivatives of one measurement's residual, compiled once per thread and altitude), with
//    p0 projected into the area, from each of the refine_starts best grid points; the least
//    refined cost is the estimate (a coarse velocity grid can rank a neighbouring velocity's
//    valley first: measured, 11 of 400 runs of tests/tracking_test.cpp with one start).
//
// Information (4 x 4, order px, py, vx, vy): a hovering point at time t with offset (dx, dy)
// from the target at p0 + v t adds w g g^T, g = (dx, dy, t dx, t dy), w = gamma / d^6 + 8 / d^4
// (eqs. 22-31 with the regressor of the moving state). The posterior CRB of the position at time
// t is trace(A (J0 + F)^-1 A^T), A = [I, t I]; with a known velocity the state is p0 alone and it
// is trace((J0_pp + F_pp)^-1).
//
// Process noise (TargetPrior::accel_noise_mps2 > 0): the estimate above starts the batch
// smoother of track_smoother.hpp, which adds a random walk of the velocity between the
// measurement times; TrackEstimate then reports the path's prediction (below).
//
// Thread safety: estimate_track may run on many threads at once.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "isac/estimation/measurements.hpp"
#include "isac/estimation/mle.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

struct TrackOptions {
  MleOptions mle;                     // the position grid and the refinement's limits
  double velocity_span_sigmas = 3.0;  // the velocity grid covers mu_v +- this s_v per axis
  int max_velocity_steps = 6;         // grid velocities per side per axis, at most
  int refine_starts = 5;              // refinements from the best grid points (the least kept)
};

struct TrackEstimate {
  Vec2 position_m{};       // p0, refined, m (with process noise: of the predicted line)
  Vec2 velocity_mps{};     // v, refined (the prior's mean when the velocity is known), m/s
  Vec2 grid_position_m{};  // the grid search's p0 and v
  Vec2 grid_velocity_mps{};
  double grid_cost = 0.0;  // cost at the grid estimate, dimensionless (see the top)
  double cost = 0.0;       // cost at the refined estimate, <= grid_cost
  int iterations = 0;      // refinement steps taken, over every start
  bool converged = false;
  bool identifiable = true;
  std::string geometry_warning;  // empty when identifiable
  // With process noise (TargetPrior::accel_noise_mps2 > 0): the smoothed state at each distinct
  // measurement time (track_smoother.hpp), and position_m, velocity_mps are the line the last
  // state predicts (position_at(t) is the prediction for t past the last range; grid_* and the
  // start of the smoothing stay the constant-velocity estimate). Empty without process noise.
  std::vector<TargetState> smoothed;

  Vec2 position_at(double time_s) const;
  Vec2 grid_position_at(double time_s) const;
};

// The estimate from every UAV's ranges of one target (times in RangeMeasurement::time_s), over
// the area (p0 inside it). Throws std::invalid_argument for a negative or non-finite std.
TrackEstimate estimate_track(const SceneConstants& scene,
                             const std::vector<UavMeasurements>& by_uav, const TargetPrior& prior,
                             const AreaParams& area, const TrackOptions& options = {});

// cost(p0, v) of the top (with the prior; a known velocity's term is 0 at v = mu_v).
double track_cost(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                  const TargetPrior& prior, const Vec2& p0, const Vec2& v);

// The 4 x 4 information F of the hovering points about (p0, v) for a target moving as `target`
// (the top), no prior, in 1/m^2, 1/(m s), 1/(m/s)^2.
Eigen::Matrix4d track_information(const SceneConstants& scene,
                                  const std::vector<TimedHover>& hovers,
                                  const TargetMotion& target);
// The prior's information J0: diag(1/s_p^2, 1/s_p^2, 1/s_v^2, 1/s_v^2), 0 where a std is 0.
Eigen::Matrix4d prior_information(const TargetPrior& prior);

// trace(A J^-1 A^T) at `time_s` for the information J (J0 + F or F alone), m^2; with
// velocity_estimated false only J's position block is used (the velocity is known). +inf when
// that matrix is singular (not positive definite to round-off).
double position_crb_m2(const Eigen::Matrix4d& information, bool velocity_estimated, double time_s);

}  // namespace isac
