// Tracking a target with process noise (issue 22 item 2, MODEL.md "Moving targets"): the batch
// smoother of its path from every range so far. The model, its whitened parameters theta =
// (p0, v, z_1, ..., z_M) over the knots (the distinct range times) and the posterior CRB are
// problems/model/process_noise.hpp.
//
// The estimate is the maximum a posteriori theta: it minimises
//     sum_k ((dhat_k - d_k(p(t_k))) / sigma_k)^2 + ||p0 - mu_p||^2 / s_p^2
//     + ||v - mu_v||^2 / s_v^2 + sum_j ||z_j||^2,
// tracking.hpp's cost plus the process noise's term (sigma_k at the measured range). It is found
// by Gauss-Newton with Levenberg-Marquardt damping from the constant-velocity estimate
// (tracking.hpp, z = 0), dense in the 4 + 4M parameters (M is a few tens). p0 is not held in
// the area: with process noise the path, not p0, is what the ranges fix.
//
// Thread safety: every function may run on many threads at once.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "isac/estimation/mle.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/model/process_noise.hpp"

namespace isac {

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

}  // namespace isac
