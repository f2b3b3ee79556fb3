// Tracking a target with process noise (issue 22 item 2, MODEL.md "Moving targets"): the batch
// smoother of its path from every range so far, and the posterior CRB of its position.
//
// The model (estimation/target_truth.hpp): per axis the state (position, velocity) starts at
// (p0, v) at mission time 0 and between the distinct measurement times t_1 < ... < t_M (the
// knots) takes the increments w_j = L_j z_j, z_j ~ N(0, I), L_j the Cholesky factor of the
// white-noise acceleration's covariance over t_j - t_{j-1} (process_noise_factor). The
// parameters theta = (p0, v, z_1, ..., z_M) are whitened; the position at a time t is linear in
// them:
//     p(t) = p0 + v t + sum_{t_j <= t} [(l11_j + tau l21_j) z_j,pos + tau l22_j z_j,vel],
// tau = t - t_j (for t past the last knot: the prediction, the conditional mean). With a known
// velocity (prior velocity std 0) v is the prior's mean and not a parameter.
//
// The estimate is the maximum a posteriori theta: it minimises
//     sum_k ((dhat_k - d_k(p(t_k))) / sigma_k)^2 + ||p0 - mu_p||^2 / s_p^2
//     + ||v - mu_v||^2 / s_v^2 + sum_j ||z_j||^2,
// tracking.hpp's cost plus the process noise's term (sigma_k at the measured range). It is found
// by Gauss-Newton with Levenberg-Marquardt damping from the constant-velocity estimate
// (tracking.hpp, z = 0), dense in the 4 + 4M parameters (M is a few tens). p0 is not held in
// the area: with process noise the path, not p0, is what the ranges fix.
//
// The information about theta at a true path is sum_k R_k^T B_k R_k (R_k the 2 rows of p(t_k),
// B_k the position FIM of hovering point k at the true position then, eqs. 22-31) plus the
// z's identity (the model); the posterior adds the prior's precision of p0 and v. The CRB of the
// position at t is trace(R(t) J^-1 R(t)^T) (R(t) as p(t)), with t a knot of its own, so that
// the process noise after the last range counts (the true position there is not the
// prediction's mean).
//
// Thread safety: every function may run on many threads at once.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "isac/estimation/mle.hpp"
#include "isac/estimation/target_truth.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/moving_target.hpp"

namespace isac {

// Where each parameter of theta sits, for the knots of one set of measurement times.
class NoisyTrackLayout {
 public:
  // times_s: the measurement times (any order, repeats allowed; the knots are the distinct ones
  // > 0; a time 0 measures the state at time 0 itself). Throws std::invalid_argument for a
  // negative or non-finite time or a prior without process noise.
  NoisyTrackLayout(std::vector<double> times_s, const TargetPrior& prior);

  int size() const { return size_; }
  int knots() const { return static_cast<int>(knot_times_.size()); }
  const std::vector<double>& knot_times() const { return knot_times_; }
  bool velocity_estimated() const { return v_ >= 0; }

  int p0(int axis) const { return axis; }
  int v(int axis) const { return v_ + axis; }       // only when velocity_estimated()
  int z(int knot, int axis, int component) const {  // component 0: position, 1: velocity
    return z_ + 4 * knot + 2 * axis + component;
  }

  // The row of d p_axis(t) / d theta (size()), and p_axis(t) = row theta + known_velocity t.
  Eigen::RowVectorXd position_row(double time_s, int axis) const;
  Eigen::RowVectorXd velocity_row(double time_s, int axis) const;
  Vec2 position(const Eigen::VectorXd& theta, double time_s) const;
  Vec2 velocity(const Eigen::VectorXd& theta, double time_s) const;

  // The prior's mean and precision (diagonal) of theta; precision 0 where it has no prior.
  Eigen::VectorXd prior_mean() const;
  Eigen::VectorXd prior_precision(bool with_state_prior) const;
  // theta with p0 and v of `track` and z = 0.
  Eigen::VectorXd start_at(const TargetMotion& track) const;

 private:
  TargetPrior prior_;
  std::vector<double> knot_times_;
  std::vector<NoiseFactor> factors_;
  int v_ = -1, z_ = 2, size_ = 2;
};

struct SmoothedTrack {
  Eigen::VectorXd theta;            // the estimate, in the layout of the measurement times
  std::vector<TargetState> states;  // at each knot, the smoothed state
  // The line the state at the last knot predicts: position_m at time 0 extrapolated back, so
  // that predicted.at(t) is the prediction for every t past the last knot (the track the design
  // and the mission's reports read).
  TargetMotion predicted;
  double cost = 0.0;  // at the estimate, dimensionless (see the top)
  double start_cost = 0.0;
  int iterations = 0;
  bool converged = false;
};

// The MAP path from every UAV's ranges (times in RangeMeasurement::time_s) under the prior's
// process noise, from the constant-velocity track `start`. Throws std::invalid_argument for a
// prior without process noise or a non-positive range or altitude.
SmoothedTrack smooth_track(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                           const TargetPrior& prior, const TargetMotion& start,
                           const MleOptions& options = {});

// The cost of the top at theta (the smoother's; tests compare it with their own).
double smoothed_cost(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                     const NoisyTrackLayout& layout, const Eigen::VectorXd& theta);

struct NoisyCrb {
  double crb_m2 = 0.0;            // the z's model only (no prior on p0 and v)
  double posterior_crb_m2 = 0.0;  // with the prior's precision of p0 and v
};

// The CRB of the position at `time_s` (see the top) for hovering points seen at the true path:
// true_positions[k] is where the target was at hovers[k].time_s. +inf when singular.
NoisyCrb noisy_position_crb(const SceneConstants& scene, const std::vector<TimedHover>& hovers,
                            const std::vector<Vec2>& true_positions, const TargetPrior& prior,
                            double time_s);

}  // namespace isac
