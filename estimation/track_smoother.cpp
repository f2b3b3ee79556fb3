#include "isac/estimation/track_smoother.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

namespace isac {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxDamping = 1e16;

std::vector<double> times_of(const std::vector<UavMeasurements>& by_uav) {
  std::vector<double> t;
  for (const UavMeasurements& u : by_uav)
    for (const RangeMeasurement& m : u.ranges) t.push_back(m.time_s);
  return t;
}

// One range as the smoother weighs it: 1 / sigma at the measured range (tracking.hpp).
struct Range {
  Vec2 h;
  double altitude_sq, dhat, inv_sigma, time_s;
};

std::vector<Range> ranges_of(const SceneConstants& scene,
                             const std::vector<UavMeasurements>& by_uav) {
  std::vector<Range> out;
  for (std::size_t u = 0; u < by_uav.size(); ++u) {
    const double h2 = by_uav[u].altitude_sq_m2;
    if (!(h2 > 0.0) || !std::isfinite(h2))
      throw std::invalid_argument("smooth_track: UAV " + std::to_string(u) +
                                  " has altitude_sq_m2 = " + std::to_string(h2) +
                                  "; it must be positive and finite");
    for (const RangeMeasurement& m : by_uav[u].ranges) {
      if (!(m.range_m > 0.0))
        throw std::invalid_argument("smooth_track: a range of " + std::to_string(m.range_m) +
                                    " m; ranges must be positive (they weigh the residuals)");
      out.push_back({m.hover_point, h2, m.range_m,
                     1.0 / (std::sqrt(scene.range_noise_coeff) * m.range_m * m.range_m), m.time_s});
    }
  }
  return out;
}

// The Gauss-Newton model: cost, the gradient of cost / 2 and J^T J + the prior's precision.
struct Model {
  double cost = 0.0;
  Eigen::VectorXd g;
  Eigen::MatrixXd h;
};

Model model_at(const std::vector<Range>& ranges, const NoisyTrackLayout& layout,
               const Eigen::VectorXd& theta, const Eigen::VectorXd& mean,
               const Eigen::VectorXd& precision, bool with_derivatives) {
  Model m;
  const int n = layout.size();
  if (with_derivatives) {
    m.g = Eigen::VectorXd::Zero(n);
    m.h = Eigen::MatrixXd::Zero(n, n);
  }
  for (const Range& r : ranges) {
    const Vec2 p = layout.position(theta, r.time_s);
    const double dx = p[0] - r.h[0], dy = p[1] - r.h[1];
    const double d = std::sqrt(r.altitude_sq + dx * dx + dy * dy);
    const double res = (r.dhat - d) * r.inv_sigma;
    m.cost += res * res;
    if (!with_derivatives) continue;
    const Eigen::RowVectorXd row =
        -r.inv_sigma / d *
        (dx * layout.position_row(r.time_s, 0) + dy * layout.position_row(r.time_s, 1));
    m.g += row.transpose() * res;
    m.h.selfadjointView<Eigen::Lower>().rankUpdate(row.transpose());
  }
  const Eigen::VectorXd e = theta - mean;
  m.cost += (precision.array() * e.array().square()).sum();
  if (with_derivatives) {
    m.h = m.h.selfadjointView<Eigen::Lower>();
    m.g += precision.cwiseProduct(e);
    m.h.diagonal() += precision;
  }
  return m;
}

}  // namespace

// ---- NoisyTrackLayout -----------------------------------------------------------------------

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

// ---- the smoother -------------------------------------------------------------------------------

double smoothed_cost(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                     const NoisyTrackLayout& layout, const Eigen::VectorXd& theta) {
  return model_at(ranges_of(scene, by_uav), layout, theta, layout.prior_mean(),
                  layout.prior_precision(true), false)
      .cost;
}

SmoothedTrack smooth_track(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                           const TargetPrior& prior, const TargetMotion& start,
                           const MleOptions& o) {
  const NoisyTrackLayout layout(times_of(by_uav), prior);
  const std::vector<Range> ranges = ranges_of(scene, by_uav);
  const Eigen::VectorXd mean = layout.prior_mean();
  const Eigen::VectorXd precision = layout.prior_precision(true);
  Eigen::VectorXd theta = layout.start_at(start);
  Model cur = model_at(ranges, layout, theta, mean, precision, true);
  SmoothedTrack out;
  out.start_cost = cur.cost;
  const std::vector<double>& knots = layout.knot_times();
  const double t_last = knots.empty() ? 0.0 : knots.back();
  double lambda = 0.0;
  while (out.iterations < o.max_iterations && lambda < kMaxDamping) {
    Eigen::MatrixXd a = cur.h;
    a.diagonal() += lambda * (cur.h.diagonal().array() + 1e-12 * cur.h.diagonal().sum()).matrix();
    const Eigen::LLT<Eigen::MatrixXd> llt(a);
    const Eigen::VectorXd s = llt.info() == Eigen::Success ? llt.solve(-cur.g) : Eigen::VectorXd();
    if (s.size() == 0 || !s.allFinite()) {
      lambda = std::max(10.0 * lambda, 1e-6);
      continue;
    }
    ++out.iterations;
    // Converged when no state on the path (time 0 or a knot) moves by the tolerance.
    double moved = 0.0;
    for (int j = -1; j < layout.knots(); ++j) {
      const double t = j < 0 ? 0.0 : knots[static_cast<std::size_t>(j)];
      moved = std::max(
          moved, std::hypot(layout.position_row(t, 0).dot(s), layout.position_row(t, 1).dot(s)));
    }
    if (moved < o.tolerance_m) {
      out.converged = true;
      break;
    }
    const Eigen::VectorXd next = theta + s;
    const Model trial = model_at(ranges, layout, next, mean, precision, true);
    if (trial.cost < cur.cost) {
      theta = next;
      cur = trial;
      lambda *= 0.1;
    } else {
      lambda = std::max(10.0 * lambda, 1e-6);
    }
  }
  if (lambda >= kMaxDamping) out.converged = true;  // no descent left at round-off
  out.cost = cur.cost;
  out.theta = theta;
  for (const double t : knots)
    out.states.push_back({t, layout.position(theta, t), layout.velocity(theta, t)});
  const Vec2 p = layout.position(theta, t_last), v = layout.velocity(theta, t_last);
  out.predicted = {{p[0] - v[0] * t_last, p[1] - v[1] * t_last}, v};
  return out;
}

// ---- the bound
// ------------------------------------------------------------------------------------

NoisyCrb noisy_position_crb(const SceneConstants& scene, const std::vector<TimedHover>& hovers,
                            const std::vector<Vec2>& true_positions, const TargetPrior& prior,
                            double time_s) {
  if (true_positions.size() != hovers.size())
    throw std::invalid_argument("noisy_position_crb: " + std::to_string(hovers.size()) +
                                " hovering points but " + std::to_string(true_positions.size()) +
                                " true positions; give one per point");
  // time_s is a knot of its own (with no range there): then the position at it is a state of
  // theta, with the process noise since the last range, and not the prediction's mean.
  std::vector<double> times{time_s};
  for (const TimedHover& h : hovers) times.push_back(h.time_s);
  const NoisyTrackLayout layout(times, prior);
  const int n = layout.size();
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < hovers.size(); ++k) {
    UavConstants u;
    u.altitude_sq = hovers[k].altitude_sq_m2;
    const Vec2& at = true_positions[k];
    const Fim<double> b =
        fim_of_hover_point(scene, u, hovers[k].point[0], hovers[k].point[1], at[0], at[1]);
    Eigen::MatrixXd r(2, n);
    r.row(0) = layout.position_row(hovers[k].time_s, 0);
    r.row(1) = layout.position_row(hovers[k].time_s, 1);
    Eigen::Matrix2d bm;
    bm << b.a, b.c, b.c, b.b;
    f += r.transpose() * bm * r;
  }
  Eigen::MatrixXd a(2, n);
  a.row(0) = layout.position_row(time_s, 0);
  a.row(1) = layout.position_row(time_s, 1);
  auto crb = [&](bool with_prior) {
    Eigen::MatrixXd j = f;
    j.diagonal() += layout.prior_precision(with_prior);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(j);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return kInf;
    const Eigen::VectorXd d = ldlt.vectorD();
    if (!(d.minCoeff() > 1e-14 * d.maxCoeff())) return kInf;  // position_crb_m2's test
    const double c = (a * ldlt.solve(a.transpose())).trace();
    return c > 0.0 && std::isfinite(c) ? c : kInf;
  };
  return {crb(false), crb(true)};
}

}  // namespace isac
