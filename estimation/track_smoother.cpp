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

// The Gauss-Newton model: cost, the gradient of cost / 2 and J^T J + the prior's precision.
struct Model {
  double cost = 0.0;
  Eigen::VectorXd g;
  Eigen::MatrixXd h;
};

Model model_at(const std::vector<WeighedRange>& ranges, const NoisyTrackLayout& layout,
               const Eigen::VectorXd& theta, const Eigen::VectorXd& mean,
               const Eigen::VectorXd& precision, bool with_derivatives) {
  Model m;
  const int n = layout.size();
  if (with_derivatives) {
    m.g = Eigen::VectorXd::Zero(n);
    m.h = Eigen::MatrixXd::Zero(n, n);
  }
  for (const WeighedRange& r : ranges) {
    const Vec2 p = layout.position(theta, r.time_s);
    const double dx = p[0] - r.hover_point[0], dy = p[1] - r.hover_point[1];
    const double d = std::sqrt(r.altitude_sq_m2 + dx * dx + dy * dy);
    const double res = (r.range_m - d) * r.inv_sigma;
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

// ---- the smoother -------------------------------------------------------------------------------

double smoothed_cost(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                     const NoisyTrackLayout& layout, const Eigen::VectorXd& theta) {
  return model_at(weighed_ranges(scene, by_uav, "smooth_track"), layout, theta, layout.prior_mean(),
                  layout.prior_precision(true), false)
      .cost;
}

SmoothedTrack smooth_track(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                           const TargetPrior& prior, const TargetMotion& start,
                           const MleOptions& o) {
  const NoisyTrackLayout layout(times_of(by_uav), prior);
  const std::vector<WeighedRange> ranges = weighed_ranges(scene, by_uav, "smooth_track");
  const Eigen::VectorXd mean = layout.prior_mean();
  const Eigen::VectorXd precision = layout.prior_precision(true);
  Eigen::VectorXd theta = layout.start_at(start);
  Model cur = model_at(ranges, layout, theta, mean, precision, true);
  SmoothedTrack out;
  out.start_cost = cur.cost;
  const std::vector<double>& knots = layout.knot_times();
  const double t_last = knots.empty() ? 0.0 : knots.back();
  double lambda = 0.0;
  bool solved = false;  // the last damped system was positive definite and its step finite
  while (out.iterations < o.max_iterations && lambda < kMaxDamping) {
    Eigen::MatrixXd a = cur.h;
    a.diagonal() += lambda * (cur.h.diagonal().array() + 1e-12 * cur.h.diagonal().sum()).matrix();
    const Eigen::LLT<Eigen::MatrixXd> llt(a);
    const Eigen::VectorXd s = llt.info() == Eigen::Success ? llt.solve(-cur.g) : Eigen::VectorXd();
    solved = s.size() > 0 && s.allFinite();
    if (!solved) {
      lambda = std::max(10.0 * lambda, 1e-6);
      continue;
    }
    ++out.iterations;
    // Converged when no state on the path (time 0 or a knot) moves by the tolerance, nor the
    // prediction over the ranges' span (the last velocity times t_last: the track the design and
    // the reports read).
    double moved = t_last * std::hypot(layout.velocity_row(t_last, 0).dot(s),
                                       layout.velocity_row(t_last, 1).dot(s));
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
  // Damping exhausted after solvable steps: no descent left at round-off (a minimum); after
  // systems that could not be solved: not converged.
  if (lambda >= kMaxDamping) out.converged = solved;
  out.cost = cur.cost;
  out.theta = theta;
  for (const double t : knots)
    out.states.push_back({t, layout.position(theta, t), layout.velocity(theta, t)});
  const Vec2 p = layout.position(theta, t_last), v = layout.velocity(theta, t_last);
  out.predicted = {{p[0] - v[0] * t_last, p[1] - v[1] * t_last}, v};
  return out;
}

}  // namespace isac
