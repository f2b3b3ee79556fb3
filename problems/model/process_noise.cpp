#include "isac/problems/model/process_noise.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace isac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Positive definite and not singular to round-off: every pivot of the pivoted LDL^T above 1e-14
// of the largest (tracking.cpp position_crb_m2's test).
bool regular(const Eigen::LDLT<Eigen::MatrixXd>& ldlt) {
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  const Eigen::VectorXd d = ldlt.vectorD();
  return d.minCoeff() > 1e-14 * d.maxCoeff();
}

}  // namespace

NoiseFactor process_noise_factor(double accel_noise_mps2, double dt_s) {
  const double q = accel_noise_mps2 * accel_noise_mps2;  // m^2/s^3 (over 1 s)
  return {std::sqrt(q * dt_s * dt_s * dt_s / 3.0), 0.5 * std::sqrt(3.0 * q * dt_s),
          0.5 * std::sqrt(q * dt_s)};
}

NoisyTrackLayout::NoisyTrackLayout(std::vector<double> times_s, const TargetPrior& prior)
    : prior_(prior) {
  if (!prior.has_process_noise())
    throw std::invalid_argument(
        "NoisyTrackLayout: the prior has no process noise "
        "(accel_noise_mps2 = 0): the constant-velocity tracker applies");
  for (const double t : times_s)
    if (!std::isfinite(t) || t < 0.0)
      throw std::invalid_argument("NoisyTrackLayout: measurement time " + std::to_string(t) +
                                  " s; times are finite and >= 0");
  std::sort(times_s.begin(), times_s.end());
  times_s.erase(std::unique(times_s.begin(), times_s.end()), times_s.end());
  double last = 0.0;
  for (const double t : times_s) {
    if (t == 0.0) continue;  // the state at time 0 is (p0, v) itself
    knot_times_.push_back(t);
    factors_.push_back(process_noise_factor(prior.accel_noise_mps2, t - last));
    last = t;
  }
  if (knots() > kMaxNoiseKnots)
    throw std::invalid_argument(
        "process noise: " + std::to_string(knots()) + " distinct range times, more than " +
        std::to_string(kMaxNoiseKnots) +
        " (kMaxNoiseKnots): the dense smoother and bound grow with the cube of their number; use "
        "fewer hovering points (uav.mu, the energy) or target[K].accel_noise_mps2 = 0");
  if (prior.estimates_velocity()) v_ = 2, z_ = 4;
  size_ = z_ + 4 * knots();
}

Eigen::RowVectorXd NoisyTrackLayout::position_row(double t, int axis) const {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(size_);
  row[p0(axis)] = 1.0;
  if (velocity_estimated()) row[v(axis)] = t;
  for (int j = 0; j < knots() && knot_times_[j] <= t; ++j) {
    const double tau = t - knot_times_[j];
    const NoiseFactor& l = factors_[j];
    row[z(j, axis, 0)] = l.l11 + tau * l.l21;
    row[z(j, axis, 1)] = tau * l.l22;
  }
  return row;
}

Eigen::RowVectorXd NoisyTrackLayout::velocity_row(double t, int axis) const {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(size_);
  if (velocity_estimated()) row[v(axis)] = 1.0;
  for (int j = 0; j < knots() && knot_times_[j] <= t; ++j) {
    row[z(j, axis, 0)] = factors_[j].l21;
    row[z(j, axis, 1)] = factors_[j].l22;
  }
  return row;
}

Vec2 NoisyTrackLayout::position(const Eigen::VectorXd& theta, double t) const {
  Vec2 p{};
  for (int a = 0; a < 2; ++a) {
    p[a] = position_row(t, a).dot(theta);
    if (!velocity_estimated()) p[a] += prior_.velocity_mps[a] * t;
  }
  return p;
}

Vec2 NoisyTrackLayout::velocity(const Eigen::VectorXd& theta, double t) const {
  Vec2 v{};
  for (int a = 0; a < 2; ++a) {
    v[a] = velocity_row(t, a).dot(theta);
    if (!velocity_estimated()) v[a] += prior_.velocity_mps[a];
  }
  return v;
}

Eigen::VectorXd NoisyTrackLayout::prior_mean() const {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(size_);
  for (int a = 0; a < 2; ++a) {
    mean[p0(a)] = prior_.position_m[a];
    if (velocity_estimated()) mean[v(a)] = prior_.velocity_mps[a];
  }
  return mean;
}

Eigen::VectorXd NoisyTrackLayout::prior_precision(bool with_state_prior) const {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(size_);  // the z's: N(0, I)
  for (int a = 0; a < 2; ++a) {
    const double sp = prior_.position_std_m;
    w[p0(a)] = with_state_prior && sp > 0.0 ? 1.0 / (sp * sp) : 0.0;
    if (velocity_estimated()) {
      const double sv = prior_.velocity_std_mps;
      w[v(a)] = with_state_prior ? 1.0 / (sv * sv) : 0.0;
    }
  }
  return w;
}

Eigen::VectorXd NoisyTrackLayout::start_at(const TargetMotion& track) const {
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(size_);
  for (int a = 0; a < 2; ++a) {
    theta[p0(a)] = track.position[a];
    if (velocity_estimated()) theta[v(a)] = track.velocity_mps[a];
  }
  return theta;
}

// ---- the bound
// ------------------------------------------------------------------------------------

namespace {

// sum_k R_k^T B_k R_k over the hovering points (the top), in `layout`.
Eigen::MatrixXd hover_information(const SceneConstants& scene, const NoisyTrackLayout& layout,
                                  const std::vector<TimedHover>& hovers,
                                  const std::vector<Vec2>& positions) {
  if (positions.size() != hovers.size())
    throw std::invalid_argument("process noise information: " + std::to_string(hovers.size()) +
                                " hovering points but " + std::to_string(positions.size()) +
                                " target positions; give one per point");
  const int n = layout.size();
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < hovers.size(); ++k) {
    UavConstants u;
    u.altitude_sq = hovers[k].altitude_sq_m2;
    const Vec2& at = positions[k];
    const Fim<double> b =
        fim_of_hover_point(scene, u, hovers[k].point[0], hovers[k].point[1], at[0], at[1]);
    Eigen::MatrixXd r(2, n);
    r.row(0) = layout.position_row(hovers[k].time_s, 0);
    r.row(1) = layout.position_row(hovers[k].time_s, 1);
    Eigen::Matrix2d bm;
    bm << b.a, b.c, b.c, b.b;
    f += r.transpose() * bm * r;
  }
  return f;
}

std::vector<double> times_with(const std::vector<TimedHover>& hovers, double time_s) {
  // time_s is a knot of its own (with no range there): then the state at it is a state of
  // theta, with the process noise since the last range, and not the prediction's mean.
  std::vector<double> times{time_s};
  for (const TimedHover& h : hovers) times.push_back(h.time_s);
  return times;
}

}  // namespace

Eigen::Matrix4d noisy_state_information(const SceneConstants& scene,
                                        const std::vector<TimedHover>& hovers,
                                        const std::vector<Vec2>& positions,
                                        const TargetPrior& prior, double time_s) {
  const NoisyTrackLayout layout(times_with(hovers, time_s), prior);
  Eigen::MatrixXd j = hover_information(scene, layout, hovers, positions);
  j.diagonal() += layout.prior_precision(true);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(j);
  if (!regular(ldlt)) return Eigen::Matrix4d::Zero();
  Eigen::MatrixXd a(4, layout.size());
  for (int axis = 0; axis < 2; ++axis) {
    a.row(axis) = layout.position_row(time_s, axis);
    a.row(2 + axis) = layout.velocity_row(time_s, axis);
  }
  const Eigen::Matrix4d covariance = a * ldlt.solve(a.transpose());
  const Eigen::LDLT<Eigen::MatrixXd> c(Eigen::MatrixXd{covariance});
  if (!regular(c)) return Eigen::Matrix4d::Zero();
  return c.solve(Eigen::Matrix4d::Identity());
}

NoisyCrb noisy_position_crb(const SceneConstants& scene, const std::vector<TimedHover>& hovers,
                            const std::vector<Vec2>& true_positions, const TargetPrior& prior,
                            double time_s) {
  const NoisyTrackLayout layout(times_with(hovers, time_s), prior);
  const int n = layout.size();
  const Eigen::MatrixXd f = hover_information(scene, layout, hovers, true_positions);
  Eigen::MatrixXd a(2, n);
  a.row(0) = layout.position_row(time_s, 0);
  a.row(1) = layout.position_row(time_s, 1);
  auto crb = [&](bool with_prior) {
    Eigen::MatrixXd j = f;
    j.diagonal() += layout.prior_precision(with_prior);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(j);
    if (!regular(ldlt)) return kInf;
    const double c = (a * ldlt.solve(a.transpose())).trace();
    return c > 0.0 && std::isfinite(c) ? c : kInf;
  };
  return {crb(false), crb(true)};
}

}  // namespace isac
