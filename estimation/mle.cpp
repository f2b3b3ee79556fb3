#include "isac/estimation/mle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "isac/expr/derivatives.hpp"
#include "isac/expr/expr.hpp"
#include "isac/expr/function.hpp"

namespace isac {
namespace {

// The measurements as the residual Function's parameters, four per measurement:
// [hx, hy, dhat, 1/sigma] with sigma at the measured range (clarification 8), and the squared
// altitude H^2 of the UAV that took each one (one value for a single UAV; the fused estimate
// mixes UAVs). The arithmetic per measurement is the single-UAV one whatever the mix, so a
// fused estimate from one UAV is estimate_target's, bit for bit.
struct Weighted {
  int n = 0;
  std::vector<double> p;
  std::vector<double> h2;  // H^2 per measurement, m^2
  // A Gaussian prior on the position (PositionPrior): cost += prior_weight ||u - prior_mean||^2;
  // weight 0: none (then no term is added at all, so the cost is the likelihood's bit for bit).
  Vec2 prior_mean{};
  double prior_weight = 0.0;  // 1 / std^2, 1/m^2
  const double* of(int i) const { return &p[4 * i]; }
  double hx(int i) const { return p[4 * i]; }
  double hy(int i) const { return p[4 * i + 1]; }
  double range(int i) const { return p[4 * i + 2]; }
  double inv_sigma(int i) const { return p[4 * i + 3]; }
  double altitude_sq(int i) const { return h2[i]; }
};

// d_k(t) for measurement i: slant_range with that measurement's altitude (the same formula).
double slant_range_of(const Weighted& w, int i, double tx, double ty) {
  const double dx = w.hx(i) - tx;
  const double dy = w.hy(i) - ty;
  return std::sqrt(w.altitude_sq(i) + dx * dx + dy * dy);
}

WeighedRange weighed(double range_noise_coeff, double altitude_sq, const RangeMeasurement& m,
                     const std::string& who, int index) {
  if (!(m.range_m > 0.0)) {
    throw std::invalid_argument(who + ": measurement " + std::to_string(index) + " has range " +
                                std::to_string(m.range_m) +
                                " m; ranges must be positive (they weigh the residuals)");
  }
  return {m.hover_point, altitude_sq, m.range_m,
          1.0 / range_noise_sigma_m(range_noise_coeff, m.range_m), m.time_s};
}

void add(const WeighedRange& r, Weighted& w) {
  w.p.insert(w.p.end(), {r.hover_point[0], r.hover_point[1], r.range_m, r.inv_sigma});
  w.h2.push_back(r.altitude_sq_m2);
  ++w.n;
}

Weighted weigh(const ModelConstants& k, const std::vector<RangeMeasurement>& ms) {
  Weighted w;
  const std::string who = "estimate_target";  // named once, not per measurement
  for (std::size_t j = 0; j < ms.size(); ++j)
    add(weighed(k.range_noise_coeff, k.altitude_sq, ms[j], who, static_cast<int>(j)), w);
  return w;
}

void set_prior(const PositionPrior& prior, Weighted& w) {
  if (!(prior.std_m >= 0.0) || !std::isfinite(prior.std_m)) {
    throw std::invalid_argument(
        "estimate_target_fused: prior std_m = " + std::to_string(prior.std_m) +
        " m; it must be finite and >= 0 (0: no prior)");
  }
  if (prior.std_m > 0.0) {
    w.prior_mean = prior.mean_m;
    w.prior_weight = 1.0 / (prior.std_m * prior.std_m);
  }
}

Weighted weigh(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav) {
  Weighted w;
  for (const WeighedRange& r : weighed_ranges(scene, by_uav, "estimate_target_fused")) add(r, w);
  return w;
}

double cost_at(const Weighted& w, double tx, double ty) {
  double c = 0.0;
  for (int i = 0; i < w.n; ++i) {
    const double r = (w.range(i) - slant_range_of(w, i, tx, ty)) * w.inv_sigma(i);
    c += r * r;
  }
  if (w.prior_weight > 0.0) {
    const double ex = tx - w.prior_mean[0], ey = ty - w.prior_mean[1];
    c += w.prior_weight * (ex * ex + ey * ey);
  }
  return c;
}

// ---- Grid search ------------------------------------------------------------------------------

struct Axis {
  double step = 0, length = 0;
  int n = 0;
  double at(int i) const { return std::min(i * step, length); }
};

Axis make_axis(double length, double step) {
  if (!(step > 0.0)) {
    throw std::invalid_argument("estimate_target: grid_step_m = " + std::to_string(step) +
                                " must be positive");
  }
  return {step, length, static_cast<int>(std::ceil(length / step - 1e-9)) + 1};
}

struct GridPoint {
  int i = 0, j = 0;
  double cost = std::numeric_limits<double>::infinity();
};

struct Grid {
  const Weighted& w;
  Axis x, y;
  double cost(int i, int j) const { return cost_at(w, x.at(i), y.at(j)); }
};

// Ties keep the first point of the exhaustive scan (i, then j), so pruning cannot change them.
bool better(const GridPoint& p, const GridPoint& q) {
  return p.cost < q.cost || (p.cost == q.cost && std::pair(p.i, p.j) < std::pair(q.i, q.j));
}

struct Block {
  int i0, i1, j0, j1;  // grid index ranges, inclusive
  double bound;        // <= cost of every grid point of the block
};

// A lower bound of the cost over the rectangle of block b: each d_k(u) lies between the
// slant ranges to the rectangle's nearest and farthest points, so a residual is at least the
// gap from dhat_k to that interval. The gap is shrunk by 1e-10 dhat_k so that round-off
// never lifts the bound above a computed cost.
double block_bound(const Grid& g, const Block& b) {
  const double x0 = g.x.at(b.i0), x1 = g.x.at(b.i1), y0 = g.y.at(b.j0), y1 = g.y.at(b.j1);
  double bound = 0.0;
  for (int m = 0; m < g.w.n; ++m) {
    const double hx = g.w.hx(m), hy = g.w.hy(m), dhat = g.w.range(m);
    const double near_x = std::clamp(hx, x0, x1), near_y = std::clamp(hy, y0, y1);
    const double far_x = hx - x0 > x1 - hx ? x0 : x1, far_y = hy - y0 > y1 - hy ? y0 : y1;
    const double d_min = slant_range_of(g.w, m, near_x, near_y);
    const double d_max = slant_range_of(g.w, m, far_x, far_y);
    const double gap = std::max({d_min - dhat, dhat - d_max, 0.0}) - 1e-10 * dhat;
    if (gap > 0.0) bound += gap * gap * g.w.inv_sigma(m) * g.w.inv_sigma(m);
  }
  if (g.w.prior_weight > 0.0) {  // the prior at the rectangle's point nearest its mean
    const double ex = std::max({x0 - g.w.prior_mean[0], g.w.prior_mean[0] - x1, 0.0});
    const double ey = std::max({y0 - g.w.prior_mean[1], g.w.prior_mean[1] - y1, 0.0});
    bound += (1.0 - 1e-10) * g.w.prior_weight * (ex * ex + ey * ey);
  }
  return bound;
}

// The blocks of size x size points inside [i0, i1] x [j0, j1] whose bound does not exceed
// `cutoff`, appended to `out`.
void add_blocks(const Grid& g, int size, int i0, int i1, int j0, int j1, double cutoff,
                std::vector<Block>& out) {
  for (int i = i0; i <= i1; i += size) {
    for (int j = j0; j <= j1; j += size) {
      Block b{i, std::min(i + size - 1, i1), j, std::min(j + size - 1, j1), 0.0};
      b.bound = block_bound(g, b);
      if (b.bound <= cutoff) out.push_back(b);
    }
  }
}

// The grid cut into blocks of size x size points, lowest bound first, without those whose bound
// exceeds `cutoff` (they cannot hold a point below it). With a finite cutoff, blocks of
// 4 size x 4 size points are bounded first and only those that may hold such a point are cut
// finer: a caller's incumbent then spares most bounds. The scan's result does not depend on the
// blocks' order (grid_search: ties go to the least (i, j) whatever the order).
std::vector<Block> blocks_by_bound(const Grid& g, int size, double cutoff) {
  std::vector<Block> blocks;
  if (std::isfinite(cutoff)) {
    std::vector<Block> coarse;
    add_blocks(g, 4 * size, 0, g.x.n - 1, 0, g.y.n - 1, cutoff, coarse);
    for (const Block& c : coarse) add_blocks(g, size, c.i0, c.i1, c.j0, c.j1, cutoff, blocks);
  } else {
    add_blocks(g, size, 0, g.x.n - 1, 0, g.y.n - 1, cutoff, blocks);
  }
  std::sort(blocks.begin(), blocks.end(),
            [](const Block& a, const Block& b) { return a.bound < b.bound; });
  return blocks;
}

// Branch and bound over blocks of the full grid: blocks are scanned in order of their lower
// bound, and the scan stops at the first block whose bound exceeds the best cost found. The
// result is the exhaustive grid minimum, found at a fraction of its cost.
GridPoint grid_search(const Grid& g, const MleOptions& o) {
  const std::vector<Block> blocks =
      o.exhaustive_grid ? std::vector<Block>{{0, g.x.n - 1, 0, g.y.n - 1, 0.0}}
                        : blocks_by_bound(g, std::max(o.block_points, 1), o.grid_cutoff);
  GridPoint best;
  best.cost = o.grid_cutoff;  // only a point below it counts (better() is strict)
  for (const Block& b : blocks) {
    if (b.bound > best.cost) break;
    for (int i = b.i0; i <= b.i1; ++i) {
      for (int j = b.j0; j <= b.j1; ++j) {
        const GridPoint p{i, j, g.cost(i, j)};
        if (better(p, best)) best = p;
      }
    }
  }
  return best;
}

// ---- Levenberg-Marquardt ----------------------------------------------------------------------

// One measurement's residual r(t; p) = (dhat - d(t)) / sigma, its gradient [dr/dtx, dr/dty]
// (a row of the K x 2 Jacobian) and the lower triangle [h_xx, h_yx, h_yy] of the Hessian of
// r^2 / 2. Gauss-Newton (J^T J alone) crawls along the curved valleys of poor geometries
// with non-zero residuals (hundreds of steps with 3 nearly collinear points); the exact
// Hessian restores Newton's quadratic convergence there. One Function serves every
// measurement count: it is compiled once per altitude and thread (a Function's work vector
// must not be shared between threads) and replayed K times per evaluation.
const expr::Function& residual_function(double altitude_sq) {
  thread_local std::map<double, expr::Function> cache;
  if (auto it = cache.find(altitude_sq); it != cache.end()) return it->second;
  ModelConstants k;
  k.altitude_sq = altitude_sq;  // the only constant slant_range reads
  using expr::Expr;
  const std::vector<Expr> t = {Expr::variable("tx"), Expr::variable("ty")};
  const std::vector<Expr> p = expr::parameters("p", 4);  // hx, hy, dhat, 1/sigma
  const Expr r = (p[2] - slant_range(k, p[0], p[1], t[0], t[1])) * p[3];
  const expr::SparseExpr jac = expr::jacobian({r}, t);
  std::vector<Expr> row(2, Expr(0.0));
  for (std::size_t e = 0; e < jac.nnz(); ++e) row[jac.cols[e]] = jac.values[e];
  const expr::SparseExpr hess = expr::hessian(0.5 * square(r), t);
  std::vector<Expr> lower(3, Expr(0.0));
  for (std::size_t e = 0; e < hess.nnz(); ++e) lower[hess.rows[e] + hess.cols[e]] = hess.values[e];
  expr::Function f("mle_residual", {{"t", t}, {"p", p}},
                   {expr::FunctionOutput::scalar("r", r), expr::FunctionOutput::dense("jac", row),
                    expr::FunctionOutput::dense("hess", lower)});
  return cache.emplace(altitude_sq, std::move(f)).first->second;
}

// Residuals, the dense row-major K x 2 Jacobian and the Hessian of cost / 2 at one point.
struct Evaluation {
  std::vector<double> r, jac;
  double hess[3] = {0, 0, 0};  // h_xx, h_yx, h_yy
  double cost = 0;
};

// The residual Function of each measurement (one per altitude, shared by its measurements).
std::vector<const expr::Function*> residual_functions(const Weighted& w) {
  std::vector<const expr::Function*> fs(w.n, nullptr);
  for (int i = 0; i < w.n; ++i) {
    fs[i] = i > 0 && w.altitude_sq(i) == w.altitude_sq(i - 1)
                ? fs[i - 1]
                : &residual_function(w.altitude_sq(i));
  }
  return fs;
}

void evaluate(const std::vector<const expr::Function*>& f, const Weighted& w, const Vec2& u,
              Evaluation& e) {
  e.r.resize(w.n);
  e.jac.resize(2 * w.n);
  e.hess[0] = e.hess[1] = e.hess[2] = e.cost = 0.0;
  double h[3];
  for (int i = 0; i < w.n; ++i) {
    const double* in[] = {u.data(), w.of(i)};
    double* out[] = {&e.r[i], &e.jac[2 * i], h};
    f[i]->eval(in, out);
    e.hess[0] += h[0], e.hess[1] += h[1], e.hess[2] += h[2];
    e.cost += e.r[i] * e.r[i];
  }
  if (w.prior_weight > 0.0) {  // two linear residuals sqrt(weight) (u - mean)
    const double s = std::sqrt(w.prior_weight);
    e.r.insert(e.r.end(), {s * (u[0] - w.prior_mean[0]), s * (u[1] - w.prior_mean[1])});
    e.jac.insert(e.jac.end(), {s, 0.0, 0.0, s});
    e.hess[0] += w.prior_weight, e.hess[2] += w.prior_weight;
    e.cost += e.r[w.n] * e.r[w.n] + e.r[w.n + 1] * e.r[w.n + 1];
  }
}

// The gradient J^T r of (1/2) cost and the scale diag(J^T J) of the damping.
struct Model {
  double gx = 0, gy = 0, dx = 0, dy = 0;
};

Model local_model(const Evaluation& e) {
  Model m;
  for (std::size_t i = 0; i < e.r.size(); ++i) {
    const double jx = e.jac[2 * i], jy = e.jac[2 * i + 1];
    m.gx += jx * e.r[i], m.gy += jy * e.r[i];
    m.dx += jx * jx, m.dy += jy * jy;
  }
  // A floor keeps the damping regular when the geometry leaves a direction unseen.
  const double floor = 1e-12 * (m.dx + m.dy);
  m.dx += floor, m.dy += floor;
  return m;
}

// Coordinates held at a bound of the area because the descent direction points out of it
// (projected Newton: those coordinates take no step, the others a reduced Newton step).
std::array<bool, 2> active_bounds(const Vec2& u, const Model& m, const AreaParams& area) {
  auto held = [](double v, double hi, double g) {
    return (v <= 0.0 && g > 0) || (v >= hi && g < 0);
  };
  return {held(u[0], area.lx_m, m.gx), held(u[1], area.ly_m, m.gy)};
}

// Solves (H + lambda D) s = -g on the free coordinates; false when that matrix is not
// positive definite (then lambda must grow).
bool damped_step(const Evaluation& e, const Model& m, std::array<bool, 2> held, double lambda,
                 Vec2& s) {
  const double a = e.hess[0] + lambda * m.dx, b = e.hess[2] + lambda * m.dy, c = e.hess[1];
  s = {0.0, 0.0};
  if (held[0] && held[1]) return true;
  if (held[0] || held[1]) {
    const double h = held[0] ? b : a;
    if (!(h > 0.0)) return false;
    s[held[0] ? 1 : 0] = -(held[0] ? m.gy : m.gx) / h;
    return true;
  }
  const double det = a * b - c * c;
  if (!(a > 0.0 && det > 0.0)) return false;
  s = {-(b * m.gx - c * m.gy) / det, -(a * m.gy - c * m.gx) / det};
  return true;
}

Vec2 project(const Vec2& u, const AreaParams& area) {
  return {std::clamp(u[0], 0.0, area.lx_m), std::clamp(u[1], 0.0, area.ly_m)};
}

constexpr double kMaxDamping = 1e16;  // beyond this a step is far below any tolerance

void refine(const Weighted& w, const AreaParams& area, const MleOptions& o, MleResult& res) {
  const std::vector<const expr::Function*> f = residual_functions(w);
  Evaluation cur, trial;
  evaluate(f, w, res.estimate, cur);
  Model model = local_model(cur);
  double lambda = 0.0;  // a pure Newton step first
  while (res.iterations < o.max_iterations && lambda < kMaxDamping) {
    Vec2 s;
    if (!damped_step(cur, model, active_bounds(res.estimate, model, area), lambda, s)) {
      lambda = std::max(10.0 * lambda, 1e-6);  // not a descent model yet: more damping
      continue;
    }
    ++res.iterations;
    const Vec2 next = project({res.estimate[0] + s[0], res.estimate[1] + s[1]}, area);
    if (std::hypot(next[0] - res.estimate[0], next[1] - res.estimate[1]) < o.tolerance_m) {
      res.converged = true;
      break;
    }
    evaluate(f, w, next, trial);
    if (trial.cost < cur.cost) {
      res.estimate = next;
      std::swap(cur, trial);
      model = local_model(cur);
      lambda *= 0.1;
    } else {
      lambda = std::max(10.0 * lambda, 1e-6);  // shorter, more gradient-like steps
    }
  }
  // Even the most damped step could not lower the cost: a minimum to round-off.
  if (lambda >= kMaxDamping) res.converged = true;
  res.cost = cur.cost;
}

}  // namespace

std::vector<WeighedRange> weighed_ranges(const SceneConstants& scene,
                                         const std::vector<UavMeasurements>& by_uav,
                                         const std::string& who) {
  std::vector<WeighedRange> out;
  for (std::size_t u = 0; u < by_uav.size(); ++u) {
    const double h2 = by_uav[u].altitude_sq_m2;
    if (!(h2 > 0.0) || !std::isfinite(h2)) {
      throw std::invalid_argument(who + ": UAV " + std::to_string(u) + " has altitude_sq_m2 = " +
                                  std::to_string(h2) + "; it must be positive and finite");
    }
    for (const RangeMeasurement& m : by_uav[u].ranges)
      out.push_back(weighed(scene.range_noise_coeff, h2, m, who, static_cast<int>(out.size())));
  }
  return out;
}

double mle_cost(const ModelConstants& k, const std::vector<RangeMeasurement>& measurements,
                const Vec2& u) {
  return cost_at(weigh(k, measurements), u[0], u[1]);
}

std::string geometry_warning(const std::vector<Vec2>& pts) {
  const std::size_t n = pts.size();
  if (n < 3) {
    return "only " + std::to_string(n) +
           " hovering point(s): locating the target needs at least 3 not on one line; the "
           "estimate is one of several points that fit the ranges equally well";
  }
  double mx = 0, my = 0;
  for (const Vec2& p : pts) mx += p[0] / n, my += p[1] / n;
  double sxx = 0, syy = 0, sxy = 0;
  for (const Vec2& p : pts) {
    sxx += (p[0] - mx) * (p[0] - mx), syy += (p[1] - my) * (p[1] - my);
    sxy += (p[0] - mx) * (p[1] - my);
  }
  // Eigenvalues of the scatter matrix: spread^2 along and across the best-fit line.
  const double mean = 0.5 * (sxx + syy);
  const double half_gap = std::hypot(0.5 * (sxx - syy), sxy);
  const double along = mean + half_gap, across = std::max(mean - half_gap, 0.0);
  if (across > 1e-12 * along) return {};
  return "all " + std::to_string(n) +
         " hovering points lie on one line: the ranges cannot tell the target from its mirror "
         "image across that line, so the estimate may be the mirror image; fly hovering points "
         "off the line";
}

namespace {

// Grid search and refinement of weighted measurements whose hovering points are `hover_points`.
MleResult estimate(const Weighted& w, const std::vector<Vec2>& hover_points, const AreaParams& area,
                   const MleOptions& options) {
  MleResult res;
  res.geometry_warning = geometry_warning(hover_points);
  res.identifiable = res.geometry_warning.empty();
  if (w.n == 0) {  // nothing to fit: every point is as likely; report the centre
    res.grid_estimate = res.estimate = {0.5 * area.lx_m, 0.5 * area.ly_m};
    return res;
  }
  const Grid g{w, make_axis(area.lx_m, options.grid_step_m),
               make_axis(area.ly_m, options.grid_step_m)};
  const GridPoint best = grid_search(g, options);
  if (!(best.cost < options.grid_cutoff)) {  // nothing below the caller's cutoff
    res.grid_estimate = res.estimate = {0.5 * area.lx_m, 0.5 * area.ly_m};
    res.grid_cost = res.cost = std::numeric_limits<double>::infinity();
    return res;
  }
  res.grid_estimate = res.estimate = {g.x.at(best.i), g.y.at(best.j)};
  res.grid_cost = best.cost;
  refine(w, area, options, res);
  return res;
}

}  // namespace

MleResult estimate_target(const ModelConstants& k,
                          const std::vector<RangeMeasurement>& measurements, const AreaParams& area,
                          const MleOptions& options) {
  const Weighted w = weigh(k, measurements);
  std::vector<Vec2> hover_points;
  for (const RangeMeasurement& m : measurements) hover_points.push_back(m.hover_point);
  return estimate(w, hover_points, area, options);
}

MleResult estimate_target(const ModelConstants& k,
                          const std::vector<RangeMeasurement>& measurements,
                          const MleOptions& options) {
  return estimate_target(k, measurements, AreaParams{k.lx, k.ly}, options);
}

MleResult estimate_target_fused(const SceneConstants& scene,
                                const std::vector<UavMeasurements>& by_uav, const AreaParams& area,
                                const MleOptions& options, const PositionPrior& prior) {
  Weighted w = weigh(scene, by_uav);
  set_prior(prior, w);
  std::vector<Vec2> hover_points;
  for (const UavMeasurements& u : by_uav) {
    for (const RangeMeasurement& m : u.ranges) hover_points.push_back(m.hover_point);
  }
  return estimate(w, hover_points, area, options);
}

MleResult estimate_target_fused(const SceneConstants& scene,
                                const std::vector<UavMeasurements>& by_uav,
                                const MleOptions& options) {
  return estimate_target_fused(scene, by_uav, AreaParams{scene.lx, scene.ly}, options);
}

double fused_mle_cost(const SceneConstants& scene, const std::vector<UavMeasurements>& by_uav,
                      const Vec2& u, const PositionPrior& prior) {
  Weighted w = weigh(scene, by_uav);
  set_prior(prior, w);
  return cost_at(w, u[0], u[1]);
}

}  // namespace isac
