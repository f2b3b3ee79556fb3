#include "isac/estimation/tracking.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "isac/estimation/track_smoother.hpp"
#include "isac/expr/derivatives.hpp"
#include "isac/expr/expr.hpp"
#include "isac/expr/function.hpp"

namespace isac {
namespace {

void check_std(const char* name, double std) {
  if (!(std >= 0.0) || !std::isfinite(std)) {
    throw std::invalid_argument(std::string("estimate_track: ") + name + " = " +
                                std::to_string(std) + "; it must be finite and >= 0 (0: none)");
  }
}

// The ranges as seen from a target standing at p0: each hovering point moved by -v t_k.
std::vector<UavMeasurements> moved_by(const std::vector<UavMeasurements>& by_uav, const Vec2& v) {
  std::vector<UavMeasurements> out = by_uav;
  for (UavMeasurements& u : out) {
    for (RangeMeasurement& m : u.ranges) {
      m.hover_point = {m.hover_point[0] - v[0] * m.time_s, m.hover_point[1] - v[1] * m.time_s};
    }
  }
  return out;
}

double velocity_prior_cost(const TargetPrior& prior, const Vec2& v) {
  if (!prior.estimates_velocity()) return 0.0;
  const double ex = v[0] - prior.velocity_mps[0], ey = v[1] - prior.velocity_mps[1];
  return (ex * ex + ey * ey) / (prior.velocity_std_mps * prior.velocity_std_mps);
}

PositionPrior position_prior(const TargetPrior& prior) {
  return {prior.position_m, prior.position_std_m};
}

// ---- Levenberg-Marquardt in (px, py, vx, vy) ---------------------------------------------------

// One measurement's residual r = (dhat - d(p0 + v t)) / sigma, its gradient (a row of the K x 4
// Jacobian) and the lower triangle of the Hessian of r^2 / 2, row by row (10 entries), compiled
// once per altitude and thread (as mle.cpp's residual: a Function's work vector is per thread).
const expr::Function& track_residual(double altitude_sq) {
  thread_local std::map<double, expr::Function> cache;
  if (auto it = cache.find(altitude_sq); it != cache.end()) return it->second;
  ModelConstants k;
  k.altitude_sq = altitude_sq;
  using expr::Expr;
  const std::vector<Expr> x = {Expr::variable("px"), Expr::variable("py"), Expr::variable("vx"),
                               Expr::variable("vy")};
  const std::vector<Expr> p = expr::parameters("p", 5);  // hx, hy, dhat, 1/sigma, t
  const Expr r = (p[2] - slant_range(k, p[0], p[1], x[0] + x[2] * p[4], x[1] + x[3] * p[4])) * p[3];
  const expr::SparseExpr jac = expr::jacobian({r}, x);
  std::vector<Expr> row(4, Expr(0.0));
  for (std::size_t e = 0; e < jac.nnz(); ++e) row[jac.cols[e]] = jac.values[e];
  const expr::SparseExpr hess = expr::hessian(0.5 * square(r), x);
  std::vector<Expr> lower(10, Expr(0.0));
  for (std::size_t e = 0; e < hess.nnz(); ++e) {
    const int i = hess.rows[e], j = hess.cols[e];  // i >= j
    lower[i * (i + 1) / 2 + j] = hess.values[e];
  }
  expr::Function f("track_residual", {{"x", x}, {"p", p}},
                   {expr::FunctionOutput::scalar("r", r), expr::FunctionOutput::dense("jac", row),
                    expr::FunctionOutput::dense("hess", lower)});
  return cache.emplace(altitude_sq, std::move(f)).first->second;
}

using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

struct Measured {
  std::array<double, 5> p;  // hx, hy, dhat, 1/sigma, t
  const expr::Function* f;
};

std::vector<Measured> measured(const SceneConstants& scene,
                               const std::vector<UavMeasurements>& by_uav) {
  std::vector<Measured> out;
  for (const WeighedRange& r : weighed_ranges(scene, by_uav, "estimate_track")) {
    out.push_back({{r.hover_point[0], r.hover_point[1], r.range_m, r.inv_sigma, r.time_s},
                   &track_residual(r.altitude_sq_m2)});
  }
  return out;
}

// cost, the gradient and Hessian of cost / 2, and diag(J^T J) (the damping's scale).
struct Model4 {
  double cost = 0.0;
  Vec4 g = Vec4::Zero(), scale = Vec4::Zero();
  Mat4 h = Mat4::Zero();
};

Model4 model_at(const std::vector<Measured>& ms, const TargetPrior& prior, const Vec4& x) {
  Model4 m;
  double r = 0.0, row[4], lower[10];
  for (const Measured& me : ms) {
    const double* in[] = {x.data(), me.p.data()};
    double* out[] = {&r, row, lower};
    me.f->eval(in, out);
    m.cost += r * r;
    for (int i = 0; i < 4; ++i) {
      m.g[i] += row[i] * r;
      m.scale[i] += row[i] * row[i];
      for (int j = 0; j <= i; ++j) {
        m.h(i, j) += lower[i * (i + 1) / 2 + j];
        if (j != i) m.h(j, i) = m.h(i, j);
      }
    }
  }
  // The prior: linear residuals (x_i - mean_i) / std_i.
  auto add_prior = [&](int i, double mean, double std) {
    const double w = 1.0 / (std * std), e = x[i] - mean;
    m.cost += w * e * e;
    m.g[i] += w * e;
    m.h(i, i) += w;
    m.scale[i] += w;
  };
  if (prior.position_std_m > 0.0) {
    add_prior(0, prior.position_m[0], prior.position_std_m);
    add_prior(1, prior.position_m[1], prior.position_std_m);
  }
  add_prior(2, prior.velocity_mps[0], prior.velocity_std_mps);
  add_prior(3, prior.velocity_mps[1], prior.velocity_std_mps);
  const double floor = 1e-12 * m.scale.sum();  // keeps the damping regular (mle.cpp's rule)
  m.scale.array() += floor;
  return m;
}

constexpr double kMaxDamping = 1e16;

// Projected damped Newton: p0 coordinates at an area bound that the descent would leave are
// held (no step); the others solve (H + lambda D) s = -g. false when that is not positive
// definite.
bool damped_step(const Model4& m, const Vec4& x, const AreaParams& area, double lambda, Vec4& s) {
  std::array<bool, 4> held{};
  held[0] = (x[0] <= 0.0 && m.g[0] > 0.0) || (x[0] >= area.lx_m && m.g[0] < 0.0);
  held[1] = (x[1] <= 0.0 && m.g[1] > 0.0) || (x[1] >= area.ly_m && m.g[1] < 0.0);
  Mat4 a = m.h;
  a.diagonal() += lambda * m.scale;
  Vec4 rhs = -m.g;
  for (int i = 0; i < 4; ++i) {
    if (!held[i]) continue;
    a.row(i).setZero();
    a.col(i).setZero();
    a(i, i) = 1.0;
    rhs[i] = 0.0;
  }
  const Eigen::LLT<Mat4> llt(a);
  if (llt.info() != Eigen::Success) return false;
  s = llt.solve(rhs);
  return s.allFinite();
}

void refine(const std::vector<Measured>& ms, const TargetPrior& prior, const AreaParams& area,
            const MleOptions& o, TrackEstimate& est) {
  Vec4 x(est.position_m[0], est.position_m[1], est.velocity_mps[0], est.velocity_mps[1]);
  Model4 cur = model_at(ms, prior, x);
  double lambda = 0.0;
  // Converged when the track moves less than the tolerance over the measurements' span (a
  // velocity step moves it by v t).
  double t_max = 0.0;
  for (const Measured& me : ms) t_max = std::max(t_max, std::abs(me.p[4]));
  while (est.iterations < o.max_iterations && lambda < kMaxDamping) {
    Vec4 s;
    if (!damped_step(cur, x, area, lambda, s)) {
      lambda = std::max(10.0 * lambda, 1e-6);
      continue;
    }
    ++est.iterations;
    Vec4 next = x + s;
    next[0] = std::clamp(next[0], 0.0, area.lx_m);
    next[1] = std::clamp(next[1], 0.0, area.ly_m);
    const double moved = std::hypot(next[0] - x[0], next[1] - x[1]) +
                         t_max * std::hypot(next[2] - x[2], next[3] - x[3]);
    if (moved < o.tolerance_m) {
      est.converged = true;
      break;
    }
    const Model4 trial = model_at(ms, prior, next);
    if (trial.cost < cur.cost) {
      x = next;
      cur = trial;
      lambda *= 0.1;
    } else {
      lambda = std::max(10.0 * lambda, 1e-6);
    }
  }
  if (lambda >= kMaxDamping) est.converged = true;
  est.position_m = {x[0], x[1]};
  est.velocity_mps = {x[2], x[3]};
  est.cost = cur.cost;
}

std::vector<Vec2> moved_hover_points(const std::vector<UavMeasurements>& by_uav, const Vec2& v) {
  std::vector<Vec2> pts;
  for (const UavMeasurements& u : moved_by(by_uav, v))
    for (const RangeMeasurement& m : u.ranges) pts.push_back(m.hover_point);
  return pts;
}

}  // namespace

Vec2 TrackEstimate::position_at(double t) const {
  return {position_m[0] + velocity_mps[0] * t, position_m[1] + velocity_mps[1] * t};
}

Vec2 TrackEstimate::grid_position_at(double t) const {
  return {grid_position_m[0] + grid_velocity_mps[0] * t,
          grid_position_m[1] + grid_velocity_mps[1] * t};
}

namespace {

// The estimate under the constant-velocity model (the top of tracking.hpp).
TrackEstimate constant_velocity_estimate(const SceneConstants& scene,
                                         const std::vector<UavMeasurements>& by_uav,
                                         const TargetPrior& prior, const AreaParams& area,
                                         const TrackOptions& o) {
  TrackEstimate est;
  if (!prior.estimates_velocity()) {
    // The known velocity: the still problem on moved hovering points (bit for bit at v = 0).
    const MleResult r = estimate_target_fused(scene, moved_by(by_uav, prior.velocity_mps), area,
                                              o.mle, position_prior(prior));
    est.position_m = r.estimate;
    est.grid_position_m = r.grid_estimate;
    est.velocity_mps = est.grid_velocity_mps = prior.velocity_mps;
    est.grid_cost = r.grid_cost;
    est.cost = r.cost;
    est.iterations = r.iterations;
    est.converged = r.converged;
    est.identifiable = r.identifiable;
    est.geometry_warning = r.geometry_warning;
    return est;
  }
  // The velocity grid: mu_v + i step per axis, |i| <= n, covering +- span s_v.
  const double half = o.velocity_span_sigmas * prior.velocity_std_mps;
  const int n = std::max(0, o.max_velocity_steps);
  const double step = n > 0 ? half / n : 0.0;
  MleOptions grid_only = o.mle;
  grid_only.max_iterations = 0;
  struct Candidate {
    double cost;
    Vec2 p0, v;
  };
  // Only the refine_starts best candidates matter: a velocity's position search is cut off at
  // the cost that the current refine_starts-th best would need (loosened by 1e-9 of it, so that
  // round-off in cost - prior never drops a candidate; extra candidates are harmless). The kept
  // candidates, in scan order, and so their ranking, are those of the full scan.
  const std::size_t keep = static_cast<std::size_t>(std::max(o.refine_starts, 1));
  std::vector<Candidate> grid;
  std::vector<double> best_costs;  // the `keep` least totals so far, ascending
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      const Vec2 v{prior.velocity_mps[0] + i * step, prior.velocity_mps[1] + j * step};
      const double v_cost = velocity_prior_cost(prior, v);
      grid_only.grid_cutoff = std::numeric_limits<double>::infinity();
      if (best_costs.size() == keep) {
        const double t = best_costs.back();
        if (v_cost > t * (1.0 + 1e-9)) continue;  // cannot rank among the best
        grid_only.grid_cutoff = t - v_cost + 1e-9 * t;
      }
      const MleResult r =
          estimate_target_fused(scene, moved_by(by_uav, v), area, grid_only, position_prior(prior));
      if (!std::isfinite(r.grid_cost)) continue;  // nothing below the cutoff
      const double total = r.grid_cost + v_cost;
      grid.push_back({total, r.grid_estimate, v});
      best_costs.insert(std::upper_bound(best_costs.begin(), best_costs.end(), total), total);
      if (best_costs.size() > keep) best_costs.pop_back();
    }
  }
  // The least costs first (ties: the scan's order); the best is the grid estimate.
  std::stable_sort(grid.begin(), grid.end(),
                   [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
  est.grid_cost = grid[0].cost;
  est.grid_position_m = grid[0].p0;
  est.grid_velocity_mps = grid[0].v;
  est.position_m = est.grid_position_m;
  est.velocity_mps = est.grid_velocity_mps;
  est.cost = est.grid_cost;
  const std::vector<Measured> ms = measured(scene, by_uav);
  if (!ms.empty()) {
    // A coarse velocity grid can rank a neighbouring velocity's valley first (its p0 makes up
    // for the velocity along the measurements' mean time): refine from the best few grid points
    // and keep the least refined cost.
    const int starts = std::min(std::max(o.refine_starts, 1), static_cast<int>(grid.size()));
    TrackEstimate best;
    for (int c = 0; c < starts; ++c) {
      TrackEstimate trial = est;
      trial.position_m = grid[c].p0;
      trial.velocity_mps = grid[c].v;
      trial.iterations = 0;
      refine(ms, prior, area, o.mle, trial);
      if (c == 0 || trial.cost < best.cost) {
        const int iterations = c == 0 ? 0 : best.iterations;
        best = trial;
        best.iterations += iterations;
      } else {
        best.iterations += trial.iterations;
      }
    }
    est = best;
  }
  est.geometry_warning = geometry_warning(moved_hover_points(by_uav, est.velocity_mps));
  est.identifiable = est.geometry_warning.empty();
  return est;
}

}  // namespace

TrackEstimate estimate_track(const SceneConstants& scene,
                             const std::vector<UavMeasurements>& by_uav, const TargetPrior& prior,
                             const AreaParams& area, const TrackOptions& o) {
  check_std("prior position_std_m", prior.position_std_m);
  check_std("prior velocity_std_mps", prior.velocity_std_mps);
  check_std("accel_noise_mps2", prior.accel_noise_mps2);
  TrackEstimate est = constant_velocity_estimate(scene, by_uav, prior, area, o);
  std::size_t ranges = 0;
  for (const UavMeasurements& u : by_uav) ranges += u.ranges.size();
  if (!prior.has_process_noise() || ranges == 0) return est;
  // The path under process noise, from the constant-velocity estimate (track_smoother.hpp).
  const SmoothedTrack path =
      smooth_track(scene, by_uav, prior, {est.position_m, est.velocity_mps}, o.mle);
  est.position_m = path.predicted.position;
  est.velocity_mps = path.predicted.velocity_mps;
  est.cost = path.cost;
  est.iterations += path.iterations;
  est.converged = est.converged && path.converged;
  est.smoothed = path.states;
  return est;
}

double track_cost(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                  const TargetPrior& prior, const Vec2& p0, const Vec2& v) {
  const Vec2 moving = prior.estimates_velocity() ? v : prior.velocity_mps;
  return fused_mle_cost(scene, moved_by(by_uav, moving), p0, position_prior(prior)) +
         velocity_prior_cost(prior, moving);
}

Eigen::Matrix4d track_information(const SceneConstants& scene,
                                  const std::vector<TimedHover>& hovers,
                                  const TargetMotion& target) {
  Mat4 f = Mat4::Zero();
  for (const TimedHover& h : hovers) {
    UavConstants u;
    u.altitude_sq = h.altitude_sq_m2;
    const Vec2 at = target.at(h.time_s);
    const Fim<double> one = fim_of_hover_point(scene, u, h.point[0], h.point[1], at[0], at[1]);
    Eigen::Matrix2d b;
    b << one.a, one.c, one.c, one.b;
    const double t = h.time_s;
    f.topLeftCorner<2, 2>() += b;
    f.topRightCorner<2, 2>() += t * b;
    f.bottomLeftCorner<2, 2>() += t * b;
    f.bottomRightCorner<2, 2>() += t * t * b;
  }
  return f;
}

Eigen::Matrix4d prior_information(const TargetPrior& prior) {
  Mat4 j = Mat4::Zero();
  if (prior.position_std_m > 0.0) {
    j(0, 0) = j(1, 1) = 1.0 / (prior.position_std_m * prior.position_std_m);
  }
  if (prior.velocity_std_mps > 0.0) {
    j(2, 2) = j(3, 3) = 1.0 / (prior.velocity_std_mps * prior.velocity_std_mps);
  }
  return j;
}

double position_crb_m2(const Eigen::Matrix4d& information, bool velocity_estimated, double time_s) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (!velocity_estimated) {
    // reported_crb's test and formula (isac_model.hpp) on the position block.
    Fim<double> f;
    f.a = information(0, 0), f.b = information(1, 1), f.c = information(0, 1);
    f.det = f.a * f.b - f.c * f.c;
    return reported_crb(f);
  }
  // Singular to round-off when a pivot of the pivoted LDL^T falls 1e-14 below the largest.
  const Eigen::LDLT<Mat4> ldlt(information);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return inf;
  const Eigen::Vector4d d = ldlt.vectorD();
  if (!(d.minCoeff() > 1e-14 * d.maxCoeff())) return inf;
  Eigen::Matrix<double, 4, 2> a_t = Eigen::Matrix<double, 4, 2>::Zero();
  a_t(0, 0) = a_t(1, 1) = 1.0;
  a_t(2, 0) = a_t(3, 1) = time_s;
  const Eigen::Matrix<double, 4, 2> x = ldlt.solve(a_t);
  const double crb = (a_t.transpose() * x).trace();
  return crb > 0.0 && std::isfinite(crb) ? crb : inf;
}

}  // namespace isac
