// Process noise of a moving target (issue 22, MODEL.md "Moving targets"), the model's side: the
// continuous white-noise acceleration model, the whitened parameterisation of a path with it,
// and the information and posterior CRB it gives (for the design: problems/model/target_design;
// for the tracker: estimation/track_smoother; for the truth: estimation/target_truth).
//
// Per axis the state (position, velocity) starts at (p0, v) at mission time 0 and between the
// distinct times t_1 < ... < t_M (the knots) takes the increments w_j = L_j z_j, z_j ~ N(0, I),
// L_j the Cholesky factor of q [dt^3/3 dt^2/2; dt^2/2 dt] over dt = t_j - t_{j-1},
// q = accel_noise_mps2^2 (1 s). The parameters theta = (p0, v, z_1, ..., z_M) are whitened; the
// position at a time t is linear in them:
//     p(t) = p0 + v t + sum_{t_j <= t} [(l11_j + tau l21_j) z_j,pos + tau l22_j z_j,vel],
// tau = t - t_j (for t past the last knot: the prediction, the conditional mean). With a known
// velocity (prior velocity std 0) v is the prior's mean and not a parameter.
//
// The information about theta at a path is sum_k R_k^T B_k R_k (R_k the 2 rows of p(t_k), B_k
// the position FIM of hovering point k at where the target is then, eqs. 22-31) plus the z's
// identity (the model); the posterior adds the prior's precision of p0 and v.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/moving_target.hpp"

namespace isac {

// The lower Cholesky factor (l11, l21, l22) of q [dt^3/3 dt^2/2; dt^2/2 dt] per axis, q =
// accel_noise_mps2^2 (1 s): l11 = sqrt(q dt^3 / 3), l21 = sqrt(3 q dt) / 2, l22 = sqrt(q dt) / 2.
struct NoiseFactor {
  double l11 = 0.0, l21 = 0.0, l22 = 0.0;
};
NoiseFactor process_noise_factor(double accel_noise_mps2, double dt_s);

// The most distinct range times (knots) a path with process noise takes: theta has 2 or 4 + 4M
// parameters and its information is dense (each range's row reaches every earlier z), so the
// smoother's and the bound's work grows with M^3 (at 256: 1026 parameters, about 1e9 flops a
// factorisation). A mission of the default system has 15.
constexpr int kMaxNoiseKnots = 256;

// Where each parameter of theta sits, for the knots of one set of measurement times.
class NoisyTrackLayout {
 public:
  // times_s: the measurement times (any order, repeats allowed; the knots are the distinct ones
  // > 0; a time 0 measures the state at time 0 itself). Throws std::invalid_argument for a
  // negative or non-finite time, more than kMaxNoiseKnots knots, or a prior without process
  // noise. Between two knots the rows are the prediction from the earlier one (not the mean
  // given the later ranges); nothing here asks for such a time (a time of interest is made a
  // knot). size() = (2, or 4 with an estimated velocity) + 4 knots().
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

struct NoisyCrb {
  double crb_m2 = 0.0;            // the z's model only (no prior on p0 and v)
  double posterior_crb_m2 = 0.0;  // with the prior's precision of p0 and v
};

// The CRB of the position at `time_s`, trace(R(t) J^-1 R(t)^T) (R(t) as p(t)), for hovering
// points seen at the true path: true_positions[k] is where the target was at hovers[k].time_s.
// time_s is a knot of its own (with no range there), so that the process noise after the last
// range counts (the true position there is not the prediction's mean). +inf when singular.
NoisyCrb noisy_position_crb(const SceneConstants& scene, const std::vector<TimedHover>& hovers,
                            const std::vector<Vec2>& true_positions, const TargetPrior& prior,
                            double time_s);

// The information about the state (px, py, vx, vy) at `time_s` (the inverse of its posterior
// covariance, with the prior, the z's and every hovering point as in noisy_position_crb): what
// the ranges so far say about where the target is and how fast it goes then, 1/m^2, 1/(m m/s),
// 1/(m/s)^2. The zero matrix when the information about theta is singular.
Eigen::Matrix4d noisy_state_information(const SceneConstants& scene,
                                        const std::vector<TimedHover>& hovers,
                                        const std::vector<Vec2>& positions,
                                        const TargetPrior& prior, double time_s);

}  // namespace isac
