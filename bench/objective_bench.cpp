// Cost of the stage objective, its gradient and the Hessian of its Lagrangian, four ways.
//
//   J(u) = eta CRB~(u) - (1 - eta) Rbar(u) / B          (MODEL.md, clarification 3 "paper")
//   L(u) = sigma J(u) + sum_i lambda_i speed_i(u) + lambda_E energy(u)   (MultiUavStageNlp, one
//   UAV)
//
// u are the 2N waypoint variables in the waypoint unit U (TrajectoryBlock), the default
// scenario, target estimate (1200, 700), every mu = 5th waypoint a hovering point, on a smooth
// loop from the base past the user and back (inside the area, below Vmax at N = 80).
//
// Methods, for N = 80 and N = 400:
//  - project  MultiUavStageNlp + CompiledNlp: compiled instruction lists of expr/ (f, grad f,
//             the lower triangle of the Hessian of the Lagrangian); plus the one-time set-up
//             (building the graphs, differentiating, compiling).
//  - hand     plain C++: f, and the analytic gradient (CRB via Ta, Tb, Tc and the chain rule;
//             separable rate term). No Hessian.
//  - eigen    Eigen AutoDiffScalar<VectorXd> (dense forward mode) on a templated plain-C++
//             objective; the Hessian by nested AutoDiffScalar (forward over forward, dense),
//             benchmarked at N = 80 only: one evaluation at N = 400 takes about 20 s
//             (measure it with --profile=hess/eigen/400, see below).
//  - adolc    ADOL-C (when built with ISAC_HAVE_ADOLC): the same templated objective and
//             Lagrangian taped once with adouble (sigma and lambda as ADOL-C parameters, so new
//             multipliers need no new tape); function(), gradient(), and the sparse Hessian
//             by the two sweeps that sparse_hess(repeat = 1) makes (see AdolcSparseHessian:
//             Debian's libadolc is built without ColPack, so sparse_hess() itself aborts).
//
// Before any timing, every method is checked against the project's compiled functions:
// f and gradient to 1e-8 relative (the hand-written gradient must match or the program aborts),
// Hessians entry by entry to 1e-8 relative to the largest entry.
//
// Benchmark names are  <quantity>/<method>/<N>  with quantity f, grad, hess or setup*; the
// script scripts/bench.sh turns one run's JSON into the table of ratios (docs/PERFORMANCE.md).
// --profile=<name> [--profile_iterations=K] runs one kernel K times and nothing else (for
// callgrind, or as a one-shot timer); it skips the checks and ADOL-C unless the name needs it.
#include <benchmark/benchmark.h>

#include "derivative_bench_common.hpp"

#include <Eigen/Core>  // before AutoDiff, which relies on it
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <memory>
#include <string>
#include <unsupported/Eigen/AutoDiff>
#include <utility>
#include <vector>

#include "isac/expr/derivatives.hpp"
#include "isac/expr/function.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/nlp/nlp.hpp"
#include "isac/problems/scenario/scenario.hpp"

#ifdef ISAC_HAVE_ADOLC
#include <adolc/adolc.h>
#include <adolc/adolc_sparse.h>
#endif

namespace {

using isac::Vec2;

// ---- The problem as plain numbers --------------------------------------------------------

// Everything the plain-C++ objective needs; parameter values are read by handle from the
// project's compiled stage, so every method sees the same numbers.
struct PlainStage {
  int n = 0;  // waypoints
  int mu = 5;
  double length = 0.0;  // L: variables are positions / L
  double h2 = 0.0, bandwidth = 0.0, snr = 0.0, gamma = 0.0;
  double tf = 0.0, th = 0.0, vmax = 0.0;
  double cx = 0.0, cy = 0.0;  // user
  // Stage parameters (the blocks', by handle).
  double sx = 0.0, sy = 0.0, tx = 0.0, ty = 0.0, fa = 0.0, fb = 0.0, fc = 0.0;
  double rate_sum = 0.0, inv_count = 0.0, w_crb = 0.0, w_rate = 0.0, energy_budget = 0.0;
  isac::PropulsionParams power;
  double smoothing = 0.0;
  int n_hover = 0;
  double hover_power = 0.0;
};

// J(u) for any scalar type T (double, Eigen AutoDiffScalar, ADOL-C adouble).
template <class T>
T objective_t(const PlainStage& d, const T* u) {
  using std::log;
  T a = T(d.fa), b = T(d.fb), c = T(d.fc), rate = T(d.rate_sum);
  for (int i = 0; i < d.n; ++i) {
    const T x = d.length * u[2 * i];
    const T y = d.length * u[2 * i + 1];
    const T ex = x - d.cx, ey = y - d.cy;
    // R = B log2(1 + snr / (H^2 + ||s - c||^2))
    rate += (d.bandwidth / M_LN2) * log(1.0 + d.snr / (d.h2 + ex * ex + ey * ey));
    if ((i + 1) % d.mu == 0) {
      const T dx = x - d.tx, dy = y - d.ty;
      const T d2 = d.h2 + dx * dx + dy * dy;
      const T d4 = d2 * d2;
      const T w = d.gamma / (d4 * d2) + 8.0 / d4;
      a += w * (dx * dx);
      b += w * (dy * dy);
      c += w * (dx * dy);
    }
  }
  const T crb = (a + b) / (a * b - c * c);
  return d.w_crb * crb - d.w_rate * (rate * d.inv_count);
}

// ||s(i) - s(i-1)||^2 / (Tf Vmax)^2 and the scaled stage energy, as in MultiUavStageNlp
// (TrajectoryBlock).
template <class T>
T speed_constraint_t(const PlainStage& d, const T* u, int i) {
  const T px = i == 0 ? T(d.sx) : T(d.length * u[2 * i - 2]);
  const T py = i == 0 ? T(d.sy) : T(d.length * u[2 * i - 1]);
  const T dx = d.length * u[2 * i] - px;
  const T dy = d.length * u[2 * i + 1] - py;
  return (dx * dx + dy * dy) / (d.tf * d.tf) / (d.vmax * d.vmax);
}

// P(V) of eq. (29) in v2 = V^2 with the smoothed V^3 = (v2 + e^2)^(3/2) - e^3 of
// isac::propulsion_power_from_speed_sq, written with sqrt (nested AutoDiffScalar has no pow).
template <class T>
T power_t(const PlainStage& d, const T& v2) {
  using std::sqrt;
  const isac::PropulsionParams& p = d.power;
  const T x = v2 / (2.0 * p.v0 * p.v0);
  const T profile = p.p0 * (1.0 + 3.0 * v2 / (p.utip * p.utip));
  const T induced = p.pi / sqrt(sqrt(1.0 + x * x) + x);
  const double e2 = d.smoothing * d.smoothing;
  const T r = v2 + e2;
  const T cube = r * sqrt(r) - e2 * d.smoothing;
  return profile + induced + 0.5 * p.d0 * p.rho * p.s * p.a * cube;
}

template <class T>
T energy_constraint_t(const PlainStage& d, const T* u) {
  T sum = T(0.0);
  for (int i = 0; i < d.n; ++i) {
    const T v2 = speed_constraint_t(d, u, i) * (d.vmax * d.vmax);
    sum += power_t(d, v2);
  }
  const T e = d.tf * sum + d.th * d.n_hover * d.hover_power;
  return (e - d.energy_budget) / isac::kEnergyScaleJ;
}

// sigma J + sum_i lambda_i speed_i + lambda_n energy; M the multipliers' type.
template <class T, class M>
T lagrangian_t(const PlainStage& d, const T* u, const M& sigma, const M* lambda) {
  T l = sigma * objective_t(d, u);
  for (int i = 0; i < d.n; ++i) l += lambda[i] * speed_constraint_t(d, u, i);
  l += lambda[d.n] * energy_constraint_t(d, u);
  return l;
}

// The hand-written analytic gradient; returns J. T = double in use, T = Counted to count flops.
//   CRB = S / D, S = A + B, D = A B - C^2:
//     dCRB/dA = (D - S B) / D^2,  dCRB/dB = (D - S A) / D^2,  dCRB/dC = 2 S C / D^2
//   w(d2) = gamma / d2^3 + 8 / d2^2,  w' = -3 gamma / d2^4 - 16 / d2^3,  d2 = H^2 + dx^2 + dy^2
//   q = phiA dx^2 + phiB dy^2 + phiC dx dy:
//     dCRB/dx = 2 dx w' q + w (2 phiA dx + phiC dy),  dCRB/dy = 2 dy w' q + w (2 phiB dy + phiC dx)
//   R = B log2(1 + g / (H^2 + z)), z = ||s - c||^2:  dR/dz = -B g / (ln2 (H^2 + z) (H^2 + z + g))
template <class T>
T hand_gradient_t(const PlainStage& d, const T* u, T* grad) {
  using std::log;
  T a = T(d.fa), b = T(d.fb), c = T(d.fc), rate = T(d.rate_sum);
  const double rate_coeff = d.w_rate * d.inv_count;
  for (int i = 0; i < d.n; ++i) {
    const T x = d.length * u[2 * i];
    const T y = d.length * u[2 * i + 1];
    const T ex = x - d.cx, ey = y - d.cy;
    const T q = d.h2 + ex * ex + ey * ey;
    const T qg = q + d.snr;
    rate += (d.bandwidth / M_LN2) * log(qg / q);
    // d(-w_rate inv_count R)/dz = w_rate inv_count B g / (ln2 q (q + g)); dz/dx = 2 ex; times L
    const T dz = (2.0 * d.length * rate_coeff * d.bandwidth * d.snr / M_LN2) / (q * qg);
    grad[2 * i] = dz * ex;
    grad[2 * i + 1] = dz * ey;
    if ((i + 1) % d.mu == 0) {
      const T dx = x - d.tx, dy = y - d.ty;
      const T d2 = d.h2 + dx * dx + dy * dy;
      const T inv2 = 1.0 / d2;
      const T inv4 = inv2 * inv2;
      const T w = (d.gamma * inv2 + 8.0) * inv4;
      a += w * (dx * dx);
      b += w * (dy * dy);
      c += w * (dx * dy);
    }
  }
  const T s = a + b;
  const T det = a * b - c * c;
  const T inv_det = 1.0 / det;
  const T crb = s * inv_det;
  // phi_* already carry w_crb and the factor L of dx/du.
  const T scale = (d.w_crb * d.length) * inv_det * inv_det;
  const T phi_a = (det - s * b) * scale;
  const T phi_b = (det - s * a) * scale;
  const T phi_c = (2.0 * s) * c * scale;
  for (int i = d.mu - 1; i < d.n; i += d.mu) {
    const T dx = d.length * u[2 * i] - d.tx, dy = d.length * u[2 * i + 1] - d.ty;
    const T d2 = d.h2 + dx * dx + dy * dy;
    const T inv2 = 1.0 / d2;
    const T inv4 = inv2 * inv2;
    const T w = (d.gamma * inv2 + 8.0) * inv4;
    const T dw = -(3.0 * d.gamma * inv2 + 16.0) * (inv4 * inv2);
    const T q = phi_a * (dx * dx) + phi_b * (dy * dy) + phi_c * (dx * dy);
    const T dwq2 = 2.0 * dw * q;
    grad[2 * i] += dwq2 * dx + w * (2.0 * phi_a * dx + phi_c * dy);
    grad[2 * i + 1] += dwq2 * dy + w * (2.0 * phi_b * dy + phi_c * dx);
  }
  return d.w_crb * crb - d.w_rate * (rate * d.inv_count);
}

double hand_objective(const PlainStage& d, const double* u) { return objective_t(d, u); }

// A double that counts its arithmetic operations (log counts as one), to compare instruction
// counts of the compiled functions with the flops a hand-written version needs.
struct Counted {
  double v = 0.0;
  static inline long ops = 0;
  Counted() = default;
  Counted(double x) : v(x) {}  // NOLINT: conversions as for double
};
inline Counted operator+(Counted a, Counted b) { return ++Counted::ops, Counted(a.v + b.v); }
inline Counted operator-(Counted a, Counted b) { return ++Counted::ops, Counted(a.v - b.v); }
inline Counted operator*(Counted a, Counted b) { return ++Counted::ops, Counted(a.v * b.v); }
inline Counted operator/(Counted a, Counted b) { return ++Counted::ops, Counted(a.v / b.v); }
inline Counted operator-(Counted a) { return ++Counted::ops, Counted(-a.v); }
inline Counted& operator+=(Counted& a, Counted b) { return a = a + b; }
inline Counted log(Counted a) { return ++Counted::ops, Counted(std::log(a.v)); }

// ---- One benchmark case ------------------------------------------------------------------

using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
using ADVector = Eigen::Matrix<AD, Eigen::Dynamic, 1>;
using AD2 = Eigen::AutoDiffScalar<ADVector>;

using isac_bench::loop_path;

// Stage 1 of the default scenario (one UAV) with N = the path's length, the estimate at the
// guess and paper scaling.
isac::MultiUavStage stage_of(const isac::ModelConstants& k, const isac::Scenario& sc,
                             const std::vector<Vec2>& path) {
  isac::Scenario s = sc;
  s.design.n_stage = static_cast<int>(path.size());
  s.design.scaling = isac::ObjectiveScaling::paper;
  isac::MultiUavStage stage = isac::first_fleet_stage(s);
  stage.target_estimates = {{1200.0, 700.0}};
  const int n_hover = static_cast<int>(isac::hover_indices(stage.n_waypoints, k.mu).size());
  // Budget 10% above what the loop needs: the energy constraint is realistic but inactive.
  stage.energy_budgets_j = {1.1 * isac::path_energy_j(k, sc.uav.base, path, n_hover)};
  stage.initial_paths = {path};
  return stage;
}

struct Case {
  int n = 0;
  isac::ModelConstants k;
  isac::MultiUavStage stage;
  std::vector<Vec2> path;
  std::unique_ptr<isac::MultiUavStageNlp> problem;
  std::unique_ptr<isac::CompiledNlp> compiled;
  std::unique_ptr<isac::CompiledNlp> jit;  // the same functions as generated, compiled C
  double jit_compile_s = 0.0;
  PlainStage plain;
  std::vector<double> x, lambda;
  double sigma = 1.0;
  std::vector<double> grad, hess;
  double max_speed_mps = 0.0;
#ifdef ISAC_HAVE_ADOLC
  short tag_f = 0, tag_l = 0;
  std::unique_ptr<struct AdolcSparseHessian> adolc_hess;
#endif
};

PlainStage plain_stage(const Case& c) {
  const isac::ModelConstants& k = c.k;
  PlainStage d;
  d.n = c.n;
  d.mu = k.mu;
  const isac::TrajectoryBlock& t = c.problem->trajectories()[0];
  d.length = t.length_scale_m();
  d.h2 = k.altitude_sq;
  d.bandwidth = k.bandwidth_hz;
  d.snr = k.comm_snr_at_1m;
  d.gamma = k.gamma;
  d.tf = k.flight_s;
  d.th = k.hover_s;
  d.vmax = k.vmax_mps;
  d.cx = k.user[0];
  d.cy = k.user[1];
  // The stage's parameters, read by handle.
  const isac::ParameterValues p = c.compiled->parameter_values();
  const auto start = p.get(t.start_block());
  const auto target = p.get(c.problem->sensing().target_block(0));
  const auto fim = p.get(c.problem->sensing().earlier_fim_block(0));
  const auto weights = p.get(c.problem->weights_block());
  d.sx = start[0], d.sy = start[1], d.tx = target[0], d.ty = target[1];
  d.fa = fim[0], d.fb = fim[1], d.fc = fim[2];
  d.rate_sum = p.get(t.earlier_rate_sum_block())[0];
  d.inv_count = p.get(t.inverse_waypoint_count_block())[0];
  d.w_crb = weights[0], d.w_rate = weights[1];
  d.energy_budget = p.get(t.energy_budget_block())[0];
  d.power = k.power;
  d.smoothing = k.cubic_smoothing_mps;
  d.n_hover = static_cast<int>(isac::hover_indices(c.n, k.mu).size());
  d.hover_power = k.hover_power_w();
  return d;
}

void die(const std::string& what) {
  std::fprintf(stderr, "objective_bench: check failed: %s\n", what.c_str());
  std::abort();
}

// max_i |a_i - b_i| / max_i |b_i|
double relative_error(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  return diff / scale;
}

void eigen_gradient(const PlainStage& d, const std::vector<double>& x, std::vector<AD>& u,
                    double* grad) {
  const int n = static_cast<int>(x.size());
  for (int j = 0; j < n; ++j) u[j] = AD(x[j], n, j);
  const AD f = objective_t(d, u.data());
  Eigen::Map<Eigen::VectorXd>(grad, n) = f.derivatives();
}

// Dense Hessian (n x n, column major) of the Lagrangian by forward over forward AutoDiff.
void eigen_hessian(const PlainStage& d, const std::vector<double>& x, double sigma,
                   const std::vector<double>& lambda, std::vector<AD2>& u, double* h) {
  const int n = static_cast<int>(x.size());
  for (int j = 0; j < n; ++j) {
    u[j].value() = AD(x[j], n, j);
    u[j].derivatives() = ADVector::Unit(n, j);
    for (int i = 0; i < n; ++i) u[j].derivatives()(i).derivatives() = Eigen::VectorXd::Zero(n);
  }
  const AD2 l = lagrangian_t(d, u.data(), sigma, lambda.data());
  for (int j = 0; j < n; ++j) {
    Eigen::Map<Eigen::VectorXd>(h + static_cast<std::ptrdiff_t>(j) * n, n) =
        l.derivatives()(j).derivatives();
  }
}

// Compares a dense symmetric Hessian (column major) with the project's lower triangle.
void check_dense_hessian(const Case& c, const std::vector<double>& dense, const char* who) {
  const int n = 2 * c.n;
  std::vector<double> full(static_cast<std::size_t>(n) * n, 0.0);
  const auto& rows = c.compiled->hessian_rows();
  const auto& cols = c.compiled->hessian_cols();
  for (std::size_t e = 0; e < rows.size(); ++e) {
    full[static_cast<std::size_t>(rows[e]) * n + cols[e]] = c.hess[e];
    full[static_cast<std::size_t>(cols[e]) * n + rows[e]] = c.hess[e];
  }
  const double err = relative_error(dense, full);
  std::fprintf(stderr, "  N=%d %s Hessian vs project: %.2e relative\n", c.n, who, err);
  if (!(err <= 1e-8)) die(std::string(who) + " Hessian differs from the project's");
}

#ifdef ISAC_HAVE_ADOLC
void adolc_tape(Case& c) {
  const int nv = 2 * c.n;
  c.tag_f = static_cast<short>(10 * c.n + 1);
  c.tag_l = static_cast<short>(10 * c.n + 2);
  double out = 0.0;
  {
    trace_on(c.tag_f);
    std::vector<adouble> u(static_cast<std::size_t>(nv));
    for (int j = 0; j < nv; ++j) u[j] <<= c.x[j];
    adouble f = objective_t(c.plain, u.data());
    f >>= out;
    trace_off();
  }
  {
    trace_on(c.tag_l);
    std::vector<adouble> u(static_cast<std::size_t>(nv));
    for (int j = 0; j < nv; ++j) u[j] <<= c.x[j];
    // Multipliers as ADOL-C parameters: set_param_vec changes them without re-taping.
    adouble sigma;
    sigma = mkparam(c.sigma);
    std::vector<adouble> lambda(c.lambda.size());
    for (std::size_t i = 0; i < c.lambda.size(); ++i) lambda[i] = mkparam(c.lambda[i]);
    adouble l = lagrangian_t(c.plain, u.data(), sigma, lambda.data());
    l >>= out;
    trace_off();
  }
}

// ADOL-C's sparse Hessian, as sparse_hess() computes it, without ColPack.
//
// Debian's libadolc 2.7.2 is configured without ColPack: sparse_hess() stops with "can only be
// used if linked with ColPack". Its repeat = 1 path is two ADOL-C calls and a recovery:
//   hov_wk_forward(tag, 1, n, 1, 2, p, x, Seed, &y, Y);  hos_ov_reverse(tag, 1, n, 1, p, U, Z);
//   H[i][j] = (H Seed)[i][colour j]
// which this class makes with the same calls. The pattern is ADOL-C's own hess_pat(); the seed
// comes from a greedy star colouring (Gebremedhin, Manne and Pothen 2005, Alg. 4.1, largest
// degree first) in place of ColPack's, with direct recovery. The dense block of the hovering
// points' coordinates (2K mutually coupled variables) bounds any colouring below by 2K, and the
// colouring here reaches 2K plus a few (printed at start-up), so ColPack could not need
// markedly fewer sweeps. Recovery reads Z directly (sparse_hess first copies it into Hcomp).
struct AdolcSparseHessian {
  short tag = 0;
  int n = 0;
  int colours = 0;
  double pattern_cpu_s = 0.0, colouring_cpu_s = 0.0;  // hess_pat and the colouring, CPU s
  std::vector<int> rows, cols;             // lower triangle, row >= col, sorted like the project's
  std::vector<int> from_row, from_colour;  // entry e = (H Seed)[from_row[e]][from_colour[e]]
  std::vector<double> values;
  double*** seed = nullptr;    // n x p x 1
  double*** taylor = nullptr;  // 1 x p x 1
  double*** z = nullptr;       // p x n x 2
  double** u = nullptr;        // 1 x 2

  AdolcSparseHessian(short tape, int n_vars, const double* x) : tag(tape), n(n_vars) {
    std::vector<unsigned int*> hp(static_cast<std::size_t>(n), nullptr);
    const std::clock_t t0 = std::clock();
    hess_pat(tag, n, x, hp.data(), 0);
    pattern_cpu_s = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
    const std::clock_t t1 = std::clock();
    std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      for (unsigned int k = 1; k <= hp[i][0]; ++k) {
        const int j = static_cast<int>(hp[i][k]);
        if (j != i) adj[i].push_back(j);
        if (j <= i) rows.push_back(i), cols.push_back(j);
      }
      std::free(hp[i]);
    }
    sort_entries();
    std::vector<int> colour = star_colouring(adj);
    colours = 1 + *std::max_element(colour.begin(), colour.end());
    colouring_cpu_s = static_cast<double>(std::clock() - t1) / CLOCKS_PER_SEC;
    // Direct recovery: (i, j) from row i if j is the only column of its colour there
    // (the diagonal counts), else from row j, where a star colouring makes i unique.
    std::vector<int> count(static_cast<std::size_t>(n) * colours, 0);
    for (int i = 0; i < n; ++i) {
      for (int j : adj[i]) ++count[static_cast<std::size_t>(i) * colours + colour[j]];
      ++count[static_cast<std::size_t>(i) * colours + colour[i]];
    }
    for (std::size_t e = 0; e < rows.size(); ++e) {
      const int i = rows[e], j = cols[e];
      if (count[static_cast<std::size_t>(i) * colours + colour[j]] == 1) {
        from_row.push_back(i), from_colour.push_back(colour[j]);
      } else if (count[static_cast<std::size_t>(j) * colours + colour[i]] == 1) {
        from_row.push_back(j), from_colour.push_back(colour[i]);
      } else {
        die("star colouring does not allow direct recovery");
      }
    }
    values.resize(rows.size());
    seed = myalloc3(n, colours, 1);
    for (int i = 0; i < n; ++i) {
      for (int l = 0; l < colours; ++l) seed[i][l][0] = colour[i] == l ? 1.0 : 0.0;
    }
    taylor = myalloc3(1, colours, 1);
    z = myalloc3(colours, n, 2);
    u = myalloc2(1, 2);
    u[0][0] = 1.0;
    u[0][1] = 0.0;
  }
  AdolcSparseHessian(const AdolcSparseHessian&) = delete;
  AdolcSparseHessian& operator=(const AdolcSparseHessian&) = delete;
  ~AdolcSparseHessian() { myfree3(seed), myfree3(taylor), myfree3(z), myfree2(u); }

  void eval(const double* x) {
    double y = 0.0;
    hov_wk_forward(tag, 1, n, 1, 2, colours, x, seed, &y, taylor);
    hos_ov_reverse(tag, 1, n, 1, colours, u, z);
    for (std::size_t e = 0; e < values.size(); ++e) values[e] = z[from_colour[e]][from_row[e]][1];
  }

 private:
  void sort_entries() {
    std::vector<std::pair<int, int>> rc;
    for (std::size_t e = 0; e < rows.size(); ++e) rc.emplace_back(rows[e], cols[e]);
    std::sort(rc.begin(), rc.end());
    for (std::size_t e = 0; e < rc.size(); ++e) rows[e] = rc[e].first, cols[e] = rc[e].second;
  }

  // No path on four vertices in two colours (so every entry is recoverable directly).
  static std::vector<int> star_colouring(const std::vector<std::vector<int>>& adj) {
    const int n = static_cast<int>(adj.size());
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return adj[a].size() > adj[b].size(); });
    std::vector<int> colour(static_cast<std::size_t>(n), -1);
    // neighbours[x * n + c]: how many neighbours of x have colour c.
    std::vector<int> neighbours(static_cast<std::size_t>(n) * n, 0);
    std::vector<int> forbidden(static_cast<std::size_t>(n), -1);
    for (int v : order) {
      for (int w : adj[v]) {
        if (colour[w] >= 0) forbidden[colour[w]] = v;
        for (int x : adj[w]) {
          if (x == v || colour[x] < 0) continue;
          if (colour[w] < 0) {
            forbidden[colour[x]] = v;
          } else if (neighbours[static_cast<std::size_t>(x) * n + colour[w]] >= 2) {
            forbidden[colour[x]] = v;  // x has a neighbour y != w coloured like w
          }
        }
      }
      int c = 0;
      while (forbidden[c] == v) ++c;
      colour[v] = c;
      for (int w : adj[v]) ++neighbours[static_cast<std::size_t>(w) * n + c];
    }
    return colour;
  }
};

void adolc_hessian_setup(Case& c) {
  c.adolc_hess = std::make_unique<AdolcSparseHessian>(c.tag_l, 2 * c.n, c.x.data());
}
#endif

Case make_case(int n, bool with_adolc) {
  Case c;
  c.n = n;
  const isac::Scenario sc = isac::default_scenario();
  c.k = isac::ModelConstants::from(sc);
  c.path = loop_path(n);
  c.stage = stage_of(c.k, sc, c.path);
  c.problem =
      std::make_unique<isac::MultiUavStageNlp>(c.stage, std::vector<std::vector<Vec2>>{c.path});
  c.compiled = std::make_unique<isac::CompiledNlp>(c.problem->nlp());
  {
    const auto t0 = std::chrono::steady_clock::now();
    c.jit = std::make_unique<isac::CompiledNlp>(c.problem->nlp(),
                                                isac::CompileOptions{.hessian = true, .jit = true});
    c.jit_compile_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  c.plain = plain_stage(c);
  c.x = c.problem->variables({c.path});
  const int m = c.compiled->m();
  if (m != n + 1) die("expected N speed constraints and one energy constraint");
  // Positive multipliers of the order Ipopt produces near an optimum.
  for (int i = 0; i < m; ++i) c.lambda.push_back(0.01 * (1 + i % 7));
  c.lambda.back() = 0.3;
  c.grad.resize(c.x.size());
  c.hess.resize(static_cast<std::size_t>(c.compiled->hessian_nnz()));
  c.compiled->objective_gradient(c.x.data(), c.grad.data());
  c.compiled->hessian_values(c.x.data(), c.sigma, c.lambda.data(), c.hess.data());
  Vec2 prev = c.stage.starts[0];
  for (const Vec2& s : c.path) {
    c.max_speed_mps =
        std::max(c.max_speed_mps, std::hypot(s[0] - prev[0], s[1] - prev[1]) / c.k.flight_s);
    prev = s;
  }
#ifdef ISAC_HAVE_ADOLC
  if (with_adolc) {
    adolc_tape(c);
    adolc_hessian_setup(c);
  }
#else
  (void)with_adolc;
#endif
  return c;
}

// Every method against the project, before any timing.
void check_case(Case& c) {
  const int nv = 2 * c.n;
  const double f_project = c.compiled->objective(c.x.data());
  const double f_hand = hand_objective(c.plain, c.x.data());
  std::vector<double> g_hand(c.x.size());
  const double f_hand2 = hand_gradient_t(c.plain, c.x.data(), g_hand.data());
  const double ef = std::abs(f_hand - f_project) / std::abs(f_project);
  const double ef2 = std::abs(f_hand2 - f_project) / std::abs(f_project);
  const double eg = relative_error(g_hand, c.grad);
  std::fprintf(stderr,
               "  N=%d f=%.12g  hand f vs project: %.2e, hand gradient vs project: %.2e relative "
               "(max speed %.1f m/s)\n",
               c.n, f_project, std::max(ef, ef2), eg, c.max_speed_mps);
  if (!(ef <= 1e-8 && ef2 <= 1e-8)) die("hand-written f differs from the project's");
  if (!(eg <= 1e-8)) die("hand-written gradient differs from the project's");

  std::vector<AD> u(c.x.size());
  std::vector<double> g_eigen(c.x.size());
  eigen_gradient(c.plain, c.x, u, g_eigen.data());
  const double ee = relative_error(g_eigen, c.grad);
  std::fprintf(stderr, "  N=%d Eigen AutoDiff gradient vs project: %.2e relative\n", c.n, ee);
  if (!(ee <= 1e-8)) die("Eigen AutoDiff gradient differs from the project's");
  if (c.n <= 80) {
    std::vector<AD2> u2(c.x.size());
    std::vector<double> h(static_cast<std::size_t>(nv) * nv);
    eigen_hessian(c.plain, c.x, c.sigma, c.lambda, u2, h.data());
    check_dense_hessian(c, h, "Eigen nested AutoDiff");
  }
#ifdef ISAC_HAVE_ADOLC
  double f_adolc = 0.0;
  function(c.tag_f, 1, nv, c.x.data(), &f_adolc);
  std::vector<double> g_adolc(c.x.size());
  gradient(c.tag_f, nv, c.x.data(), g_adolc.data());
  const double ea = relative_error(g_adolc, c.grad);
  std::fprintf(stderr, "  N=%d ADOL-C f vs project: %.2e, gradient: %.2e relative\n", c.n,
               std::abs(f_adolc - f_project) / std::abs(f_project), ea);
  if (!(ea <= 1e-8)) die("ADOL-C gradient differs from the project's");
  AdolcSparseHessian& ah = *c.adolc_hess;
  ah.eval(c.x.data());
  std::vector<double> h(static_cast<std::size_t>(nv) * nv, 0.0);
  for (std::size_t e = 0; e < ah.values.size(); ++e) {
    h[static_cast<std::size_t>(ah.rows[e]) * nv + ah.cols[e]] = ah.values[e];
    h[static_cast<std::size_t>(ah.cols[e]) * nv + ah.rows[e]] = ah.values[e];
  }
  const int n_hover = static_cast<int>(isac::hover_indices(c.n, c.k.mu).size());
  std::fprintf(stderr,
               "  N=%d ADOL-C hess_pat: %zu nonzeros (lower), project %d; star colouring: %d "
               "colours (lower bound 2K = %d); hess_pat %.3f s, colouring %.3f s CPU\n",
               c.n, ah.values.size(), c.compiled->hessian_nnz(), ah.colours, 2 * n_hover,
               ah.pattern_cpu_s, ah.colouring_cpu_s);
  check_dense_hessian(c, h, "ADOL-C");
#endif
}

// Structure of the compiled functions and op counts of the hand-written code, printed once.
void report_structure(const Case& c) {
  auto describe = [](const isac::expr::Function& fn) {
    long arith = 0, loads = 0, constants = 0;
    for (const auto& ins : fn.instructions()) {
      if (ins.op == isac::expr::Op::constant) {
        ++constants;
      } else if (ins.op == isac::expr::Op::variable || ins.op == isac::expr::Op::parameter) {
        ++loads;
      } else {
        ++arith;
      }
    }
    std::fprintf(stderr,
                 "    %-18s %7zu instructions (%ld operations, %ld input loads, %ld constants), "
                 "%zu work slots\n",
                 fn.name().c_str(), fn.instructions().size(), arith, loads, constants,
                 fn.work_size());
  };
  {
    // The generated code must compute what the interpreter computes.
    std::vector<double> g1(c.x.size()), g2(c.x.size()), h1(c.hess.size()), h2(c.hess.size());
    c.compiled->objective_gradient(c.x.data(), g1.data());
    c.jit->objective_gradient(c.x.data(), g2.data());
    c.compiled->hessian_values(c.x.data(), c.sigma, c.lambda.data(), h1.data());
    c.jit->hessian_values(c.x.data(), c.sigma, c.lambda.data(), h2.data());
    const double eg = relative_error(g2, g1), eh = relative_error(h2, h1);
    std::fprintf(stderr,
                 "  N=%d jit (generated C, cc -O2): gradient vs interpreter %.2e, Hessian %.2e "
                 "relative; code generation and compilation of all functions %.2f s wall\n",
                 c.n, eg, eh, c.jit_compile_s);
    if (!(eg <= 1e-12 && eh <= 1e-12)) die("generated code differs from the interpreter");
  }
  std::fprintf(stderr, "  N=%d: n=%d variables, m=%d constraints, Hessian nnz (lower) %d\n", c.n,
               2 * c.n, c.compiled->m(), c.compiled->hessian_nnz());
  describe(c.compiled->objective_function());
  describe(c.compiled->gradient_function());
  describe(c.compiled->hessian_function());
  std::vector<Counted> u(c.x.begin(), c.x.end()), g(c.x.size());
  Counted::ops = 0;
  objective_t(c.plain, u.data());
  const long f_ops = Counted::ops;
  Counted::ops = 0;
  hand_gradient_t(c.plain, u.data(), g.data());
  std::fprintf(stderr, "    hand-written       f: %ld flops, f + gradient: %ld flops\n", f_ops,
               Counted::ops);
}

// ---- Kernels: what is timed ---------------------------------------------------------------

// One timed operation. `run` is called once per benchmark iteration.
struct Kernel {
  std::string name;  // <quantity>/<method>/<N>
  std::function<void()> run;
  bool milliseconds = false;  // report unit
  int repetitions = 0;        // > 0: fixed repetitions (one-shot set-up costs)
  std::vector<std::pair<std::string, double>> counters;
};

double instruction_count(const isac::expr::Function& fn) {
  return static_cast<double>(fn.instructions().size());
}

std::vector<Kernel> kernels(Case& cs) {
  Case* c = &cs;
  std::string sn = "/";  // "/" + to_string trips a GCC 12 -Wrestrict false positive
  sn += std::to_string(c->n);
  const auto nv = static_cast<std::size_t>(2 * c->n);
  auto g = std::make_shared<std::vector<double>>(nv);
  auto h = std::make_shared<std::vector<double>>(c->hess.size());
  std::vector<Kernel> k;
  auto add = [&](std::string name, std::function<void()> run) -> Kernel& {
    k.push_back({std::move(name) + sn, std::move(run), false, 0, {}});
    return k.back();
  };

  // f
  add("f/project", [c] {
    benchmark::DoNotOptimize(c->compiled->objective(c->x.data()));
  }).counters = {{"instructions", instruction_count(c->compiled->objective_function())}};
  add("f/jit", [c] { benchmark::DoNotOptimize(c->jit->objective(c->x.data())); });
  add("f/hand", [c] {
    benchmark::DoNotOptimize(c->x.data());
    benchmark::DoNotOptimize(hand_objective(c->plain, c->x.data()));
  });
  // gradient
  add("grad/project", [c, g] {
    c->compiled->objective_gradient(c->x.data(), g->data());
    benchmark::DoNotOptimize(g->data());
    benchmark::ClobberMemory();
  }).counters = {{"instructions", instruction_count(c->compiled->gradient_function())}};
  add("grad/jit", [c, g] {
    c->jit->objective_gradient(c->x.data(), g->data());
    benchmark::DoNotOptimize(g->data());
    benchmark::ClobberMemory();
  });
  add("grad/hand", [c, g] {
    benchmark::DoNotOptimize(c->x.data());
    benchmark::DoNotOptimize(hand_gradient_t(c->plain, c->x.data(), g->data()));
    benchmark::ClobberMemory();
  });
  auto u = std::make_shared<std::vector<AD>>(nv);
  add("grad/eigen", [c, g, u] {
    eigen_gradient(c->plain, c->x, *u, g->data());
    benchmark::DoNotOptimize(g->data());
    benchmark::ClobberMemory();
  });
  // Hessian of the Lagrangian
  add("hess/project",
      [c, h] {
        c->compiled->hessian_values(c->x.data(), c->sigma, c->lambda.data(), h->data());
        benchmark::DoNotOptimize(h->data());
        benchmark::ClobberMemory();
      })
      .counters = {{"instructions", instruction_count(c->compiled->hessian_function())},
                   {"nnz", static_cast<double>(c->hess.size())}};
  add("hess/jit", [c, h] {
    c->jit->hessian_values(c->x.data(), c->sigma, c->lambda.data(), h->data());
    benchmark::DoNotOptimize(h->data());
    benchmark::ClobberMemory();
  });
  {
    // Nested AutoDiff: about 0.15 s at N = 80 and (N ratio)^3 more at N = 400; benchmarked at
    // N = 80, and available at N = 400 through --profile=hess/eigen/400 (one-shot timing).
    auto u2 = std::make_shared<std::vector<AD2>>(nv);
    auto dense = std::make_shared<std::vector<double>>(nv * nv);
    Kernel& e = add("hess/eigen", [c, u2, dense] {
      eigen_hessian(c->plain, c->x, c->sigma, c->lambda, *u2, dense->data());
      benchmark::DoNotOptimize(dense->data());
      benchmark::ClobberMemory();
    });
    e.milliseconds = true;
    if (c->n > 80) e.repetitions = -1;  // not benchmarked
  }
#ifdef ISAC_HAVE_ADOLC
  if (c->adolc_hess) {
    add("f/adolc", [c] {
      double y = 0.0;
      function(c->tag_f, 1, 2 * c->n, c->x.data(), &y);
      benchmark::DoNotOptimize(y);
    });
    add("grad/adolc", [c, g] {
      gradient(c->tag_f, 2 * c->n, c->x.data(), g->data());
      benchmark::DoNotOptimize(g->data());
      benchmark::ClobberMemory();
    });
    add("hess/adolc",
        [c] {
          c->adolc_hess->eval(c->x.data());
          benchmark::DoNotOptimize(c->adolc_hess->values.data());
          benchmark::ClobberMemory();
        })
        .counters = {{"nnz", static_cast<double>(c->adolc_hess->values.size())},
                     {"colours", static_cast<double>(c->adolc_hess->colours)}};
  }
#endif

  // One-time set-up. The project: graphs, derivatives and compiled functions, split into
  // building the stage graphs, the CompiledNlp without the Hessian, and the Hessian's two
  // halves (symbolic differentiation, compilation).
  const int reps_heavy = c->n > 80 ? 3 : 0;
  Kernel* s = &add("setup/project", [c] {
    isac::MultiUavStageNlp p(c->stage, {c->path});
    isac::CompiledNlp compiled(p.nlp());
    benchmark::DoNotOptimize(&compiled);
  });
  s->milliseconds = true, s->repetitions = reps_heavy;
  s = &add("setup_build/project", [c] {
    isac::MultiUavStageNlp p(c->stage, {c->path});
    benchmark::DoNotOptimize(&p);
  });
  s->milliseconds = true;
  s = &add("setup_nohess/project", [c] {
    isac::CompileOptions options;
    options.hessian = false;
    isac::CompiledNlp compiled(c->problem->nlp(), options);
    benchmark::DoNotOptimize(&compiled);
  });
  s->milliseconds = true;
  s = &add("setup_hess_diff/project", [c] {
    const isac::Nlp& nlp = c->problem->nlp();
    const auto sigma = isac::expr::Expr::parameter("sigma");
    const auto lambda = isac::expr::parameters("lambda", nlp.n_constraints());
    const isac::expr::SparseExpr hs = isac::expr::hessian_lagrangian(
        nlp.objective(), nlp.constraints(), nlp.variables(), sigma, lambda);
    benchmark::DoNotOptimize(&hs);
  });
  s->milliseconds = true, s->repetitions = reps_heavy;
  {
    const isac::Nlp& nlp = c->problem->nlp();
    const auto sigma = isac::expr::Expr::parameter("sigma");
    const auto lambda = isac::expr::parameters("lambda", nlp.n_constraints());
    auto hs = std::make_shared<isac::expr::SparseExpr>(isac::expr::hessian_lagrangian(
        nlp.objective(), nlp.constraints(), nlp.variables(), sigma, lambda));
    s = &add("setup_hess_compile/project", [c, hs, sigma, lambda] {
      const isac::Nlp& nl = c->problem->nlp();
      isac::expr::Function fn(
          "hess",
          {{"x", nl.variables()}, {"p", nl.parameters()}, {"sigma", {sigma}}, {"lambda", lambda}},
          {isac::expr::FunctionOutput::sparse_matrix("h", *hs)});
      benchmark::DoNotOptimize(&fn);
    });
    s->milliseconds = true, s->repetitions = reps_heavy;
  }
#ifdef ISAC_HAVE_ADOLC
  if (c->adolc_hess) {
    // ADOL-C's set-up: taping f and the Lagrangian, the Hessian pattern (hess_pat: about 15 s
    // at N = 400, so timed once there), the colouring and the seed matrix.
    s = &add("setup/adolc", [c] {
      adolc_tape(*c);
      adolc_hessian_setup(*c);
      benchmark::DoNotOptimize(c->adolc_hess.get());
    });
    s->milliseconds = true, s->repetitions = c->n > 80 ? 1 : 0;
    s = &add("setup_tape/adolc", [c] {
      adolc_tape(*c);
      benchmark::DoNotOptimize(c->tag_l);
    });
    s->milliseconds = true;
  }
#endif
  return k;
}

// ---- Profiling mode ------------------------------------------------------------------------

// For callgrind / cachegrind: run one kernel `iterations` times with nothing else timed, e.g.
//   valgrind --tool=callgrind --branch-sim=yes --toggle-collect='*profile_loop*'
//            objective_bench --profile=grad/project/80 --profile_iterations=100
// Also a one-shot timer for kernels too slow to benchmark (hess/eigen/400).
__attribute__((noinline)) void profile_loop(const Kernel& k, long iterations) {
  for (long i = 0; i < iterations; ++i) k.run();
}

int run_profile(const std::string& name, long iterations) {
  const auto slash = name.rfind('/');
  const int n = slash == std::string::npos ? 0 : std::atoi(name.c_str() + slash + 1);
  if (n <= 0) {
    std::fprintf(stderr, "objective_bench: --profile=<quantity>/<method>/<N>, got '%s'\n",
                 name.c_str());
    return 2;
  }
  const bool adolc = name.find("adolc") != std::string::npos;
  Case c = make_case(n, adolc);
  for (const Kernel& k : kernels(c)) {
    if (k.name != name) continue;
    const std::clock_t t0 = std::clock();
    profile_loop(k, iterations);
    const double s = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
    std::printf("%s: %ld iterations, %.6g s CPU per iteration\n", name.c_str(), iterations,
                s / static_cast<double>(std::max(iterations, 1L)));
    return 0;
  }
  std::fprintf(stderr, "objective_bench: no kernel '%s'\n", name.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  isac_bench::ProfileFlags flags(argc, argv);
  if (!flags.profile.empty()) return run_profile(flags.profile, flags.iterations);
  int rest_argc = static_cast<int>(flags.rest.size());
  benchmark::Initialize(&rest_argc, flags.rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, flags.rest.data())) return 1;

  static std::vector<std::unique_ptr<Case>> cases;
  static std::vector<Kernel> all;
  std::fprintf(stderr, "objective_bench: set-up and checks against the project's functions\n");
  for (int n : {80, 400}) {
    const auto t0 = std::chrono::steady_clock::now();
    cases.push_back(std::make_unique<Case>(make_case(n, true)));
    const auto t1 = std::chrono::steady_clock::now();
    std::fprintf(stderr, "  N=%d case built in %.3f s wall (includes ADOL-C taping and hess_pat)\n",
                 n, std::chrono::duration<double>(t1 - t0).count());
    check_case(*cases.back());
    report_structure(*cases.back());
    for (Kernel& k : kernels(*cases.back())) all.push_back(std::move(k));
  }
  for (const Kernel& k : all) {
    if (k.repetitions < 0) continue;
    const Kernel* kp = &k;
    auto* b = benchmark::RegisterBenchmark(k.name.c_str(), [kp](benchmark::State& st) {
      for (auto _ : st) kp->run();
      for (const auto& [key, value] : kp->counters) st.counters[key] = value;
    });
    if (k.milliseconds) b->Unit(benchmark::kMillisecond);
    if (k.repetitions > 0) b->Iterations(1)->Repetitions(k.repetitions);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
