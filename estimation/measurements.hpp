// Simulated range measurements of the target, eqs. (17)-(19).
//
// Contract
//  - The UAV hovers at h_k (altitude H) and measures the slant range to the ground target t:
//      d_k = sqrt(H^2 + ||h_k - t||^2),  dhat_k = d_k + w_k,  w_k ~ N(0, sigma_k^2),
//      sigma_k^2 = range_noise_coeff * d_k^4  (eq. 19; ModelConstants::range_noise_coeff).
//    Noise draws are independent across hovering points.
//  - Random numbers: the generator is std::mt19937_64 (fully specified by the C++ standard) and
//    the noise is drawn with std::normal_distribution<double>, one fresh distribution object
//    per call, one draw per hovering point in the given order. The standard leaves the
//    algorithm of normal_distribution to the implementation, so the same seed gives the same
//    numbers with every build on libstdc++ (GCC's library, used by this project) but may give
//    other numbers with libc++ or MSVC. Statistics do not depend on this; golden values do.
//  - A moving target (MODEL.md "Moving targets") is where its TargetMotion puts it at the
//    measurement's time: a range taken at mission time t measures the distance to
//    position + velocity t. A still target (velocity 0) is at its position at every time, with
//    the same arithmetic as before motion existed (position + 0 t is the position exactly).
//  - Units: m, s.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/moving_target.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {

// One range measurement taken while hovering.
struct RangeMeasurement {
  Vec2 hover_point{};  // h_k, the UAV's ground position while hovering, m
  double range_m = 0;  // dhat_k, the measured slant range, m
  // The standard deviation the noise was drawn with, sqrt(coeff) d_k^2 at the true range
  // (simulation truth, for diagnostics). The estimator does not read it: a receiver does not
  // know d_k, so estimate_target weighs by eq. (19) at the measured range instead.
  double sigma_m = 0;
  // When it was taken: the mission time of the hover, s (the tracker's t_k; 0 when unknown, which
  // only a still target allows).
  double time_s = 0;
};

// d_k = sqrt(H^2 + (hx - tx)^2 + (hy - ty)^2), eq. (17). Templated so that the estimator's
// grid (double) and its symbolic residuals (expr::Expr) use this one formula.
template <class T>
T slant_range(const ModelConstants& k, const T& hx, const T& hy, const T& tx, const T& ty) {
  using std::sqrt;
  const T dx = hx - tx;
  const T dy = hy - ty;
  return sqrt(k.altitude_sq + dx * dx + dy * dy);
}

// sigma = sqrt(coeff) d^2, the range-noise standard deviation at range d, eq. (19), m.
double range_noise_sigma_m(double range_noise_coeff, double range_m);
double range_noise_sigma_m(const ModelConstants& k, double range_m);

// One noisy range per hovering point, in the order given (see the contract above); hovering
// point i is visited at hover_times_s[i] (the same length), when the target is at
// target.at(hover_times_s[i]).
std::vector<RangeMeasurement> measure_ranges(const ModelConstants& k,
                                             const std::vector<Vec2>& hover_points,
                                             const std::vector<double>& hover_times_s,
                                             const TargetMotion& target, std::mt19937_64& rng);
// The same at the target's true position at each point's time (target_positions, one per
// point): a target whose path is drawn elsewhere (target_truth.hpp, process noise).
std::vector<RangeMeasurement> measure_ranges(const ModelConstants& k,
                                             const std::vector<Vec2>& hover_points,
                                             const std::vector<double>& hover_times_s,
                                             const std::vector<Vec2>& target_positions,
                                             std::mt19937_64& rng);
// A still target, times unknown (0).
std::vector<RangeMeasurement> measure_ranges(const ModelConstants& k,
                                             const std::vector<Vec2>& hover_points,
                                             const Vec2& true_target, std::mt19937_64& rng);

}  // namespace isac
