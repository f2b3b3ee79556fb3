#include "isac/problems/model/sca_stage_problem.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <span>
#include <stdexcept>
#include <string>

#include "isac/expr/derivatives.hpp"
#include "isac/problems/model/direct_stage_nlp.hpp"

namespace isac {

using expr::Expr;

namespace {

// First-order expansion of R in z = ||s - c||^2 at z' (clarification 4):
//   R(z) >= R(z') + dR/dz(z') (z - z'),  dR/dz = -B g / ((H^2 + z)(H^2 + z + g) ln 2),
// a global under-estimate because B log2(1 + g / (H^2 + z)) is convex in z.
Expr rate_lower_bound(const ModelConstants& k, const Expr& x, const Expr& y, const Expr& x_lin,
                      const Expr& y_lin) {
  const auto dist_sq = [&](const Expr& a, const Expr& b) {
    return (a - k.user[0]) * (a - k.user[0]) + (b - k.user[1]) * (b - k.user[1]);
  };
  const Expr z = dist_sq(x, y);
  const Expr z_lin = dist_sq(x_lin, y_lin);
  const Expr r_lin = rate_bps(k, x_lin, y_lin);
  const Expr d = k.altitude_sq + z_lin;
  const Expr slope = -(k.bandwidth_hz * k.comm_snr_at_1m / M_LN2) / (d * (d + k.comm_snr_at_1m));
  return r_lin + slope * (z - z_lin);
}

// delta's start at a path: delta(V) of each leg, at least delta_min (xi starts at its square).
std::vector<double> start_deltas(const ModelConstants& k, const Vec2& start,
                                 const std::vector<Vec2>& path, double delta_min) {
  std::vector<double> d0(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Vec2 prev = i == 0 ? start : path[i - 1];
    const double vx = (path[i][0] - prev[0]) / k.flight_s;
    const double vy = (path[i][1] - prev[1]) / k.flight_s;
    d0[i] = std::max(induced_factor(k.power, vx * vx + vy * vy), delta_min);
  }
  return d0;
}

}  // namespace

ScaStageProblem::ScaStageProblem(const ModelConstants& k, const StageSetup& setup,
                                 ScaStageOptions options)
    : k_(k),
      options_(options),
      setup_(setup),
      data_(stage_data(k, setup)),
      nlp_("sca_P2'''"),
      symbols_(nlp_, k, design_start_path(k, setup)) {
  const StageSymbols& s = symbols_;
  const int n = s.n();
  const double length = s.length_scale_m();
  const std::vector<Vec2> start_path = s.waypoints(nlp_.x_start());

  // delta >= delta(Vmax): implied by (51a), (51b) and the speed limit (they give
  // delta^4 + delta^2 V^2 / v0^2 >= 1, so delta >= delta(V) >= delta(Vmax)), so the bound
  // removes no feasible point; it keeps the curvature 6 / delta^4 of (51a) bounded, which a
  // bound near 0 did not (1e-3 allowed 6e12: Ipopt then regularised the Hessian by up to 1e2
  // and crawled, hundreds of iterations per subproblem).
  const double delta_min = kDeltaMinFraction * induced_factor(k.power, k.vmax_mps * k.vmax_mps);
  delta_min_ = delta_min;
  const std::vector<double> d0 = start_deltas(k, setup.start, start_path, delta_min);
  std::vector<VariableSpec> delta_specs, xi_specs;
  for (int i = 0; i < n; ++i) {
    delta_specs.push_back({"delta" + std::to_string(i + 1), delta_min, kInfinity, d0[i]});
    xi_specs.push_back({"xi" + std::to_string(i + 1), 0.0, kInfinity, d0[i] * d0[i]});
  }
  delta_ = nlp_.add_variables("delta", delta_specs);
  xi_ = nlp_.add_variables("xi", xi_specs);
  const std::vector<Expr> delta = nlp_.expr(delta_), xi = nlp_.expr(xi_);
  // The linearisation point: waypoints (units of U, interleaved as the variables) and delta.
  std::vector<std::string> lin_names;
  for (int i = 0; i < n; ++i) {
    lin_names.push_back("lin_x" + std::to_string(i + 1));
    lin_names.push_back("lin_y" + std::to_string(i + 1));
  }
  lin_waypoints_ =
      nlp_.add_parameters("lin_waypoints", lin_names, std::vector<double>(lin_names.size(), 0.0));
  std::vector<Expr> ux_lin, uy_lin, px, py;  // u: units of U, p = U u: m
  const std::vector<Expr> lin = nlp_.expr(lin_waypoints_);
  for (int i = 0; i < n; ++i) {
    ux_lin.push_back(lin[2 * i]);
    uy_lin.push_back(lin[2 * i + 1]);
    px.push_back(length * ux_lin.back());
    py.push_back(length * uy_lin.back());
  }
  lin_delta_ = nlp_.add_parameters("lin_delta", n);
  const std::vector<Expr> pdelta = nlp_.expr(lin_delta_);

  // Objective: CRB~ linearised in the hovering points (eq. 53), rate by its lower bound.
  std::vector<Expr> hx, hy, hx_lin, hy_lin;
  std::vector<Expr> lin_symbols;  // the hovering points' linearisation parameters, units of U
  for (int i : hover_indices(n, k.mu)) {
    hx.push_back(s.x(i)), hy.push_back(s.y(i));
    hx_lin.push_back(px[i]), hy_lin.push_back(py[i]);
    lin_symbols.push_back(ux_lin[i]), lin_symbols.push_back(uy_lin[i]);
  }
  const Expr crb_lin = s.crb_of(hx_lin, hy_lin);
  const std::vector<Expr> grad = expr::gradient(crb_lin, lin_symbols);
  std::vector<Expr> crb_terms{crb_lin};
  for (std::size_t j = 0; j < hx.size(); ++j) {
    crb_terms.push_back(grad[2 * j] * (hx[j] - hx_lin[j]) / length);
    crb_terms.push_back(grad[2 * j + 1] * (hy[j] - hy_lin[j]) / length);
  }
  expr::SparseExpr crb_hessian_expr;  // compiled below, once every parameter exists
  if (options.crb_curvature && !lin_symbols.empty()) {
    // 1/2 d^T B d with d = (h - h') / U, as sum_{i >= j} c_ij d_i d_j (c_ii = B_ii / 2,
    // c_ij = B_ij): B is filled in by subproblem_parameters.
    const int m = static_cast<int>(lin_symbols.size());
    n_hover_coordinates_ = m;
    std::vector<Expr> d;
    for (std::size_t j = 0; j < hx.size(); ++j) {
      d.push_back((hx[j] - hx_lin[j]) / length);
      d.push_back((hy[j] - hy_lin[j]) / length);
    }
    std::vector<std::string> names;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j <= i; ++j) {
        names.push_back("crb_curvature_" + std::to_string(i + 1) + "_" + std::to_string(j + 1));
      }
    }
    curvature_ =
        nlp_.add_parameters("crb_curvature", names, std::vector<double>(names.size(), 0.0));
    const std::vector<Expr> c = nlp_.expr(curvature_);
    std::size_t next = 0;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j <= i; ++j) crb_terms.push_back(c[next++] * d[i] * d[j]);
    }
    crb_hessian_expr = expr::hessian(crb_lin, lin_symbols);
  }
  std::vector<Expr> rate_lb;
  rate_lb.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) rate_lb.push_back(rate_lower_bound(k, s.x(i), s.y(i), px[i], py[i]));
  const Expr crb_model = expr::sum(crb_terms);
  const Expr rate_model = s.rate_avg_of(rate_lb);
  // The log objective enters as its first-order model, w_crb CRB~ / CRB~' - w_rate Rbar /
  // Rbar' (weights set per linearisation point in subproblem_parameters): the same value
  // gradient at the point, so the same fixed points, and the subproblem stays convex.
  Expr objective = s.objective(crb_model, rate_model);
  if (options.proximal > 0.0) {
    proximal_block_ = nlp_.add_parameters("proximal_weight", 1);
    const Expr weight = nlp_.expr(proximal_block_)[0];
    has_proximal_ = true;
    std::vector<Expr> squares;
    for (int i = 0; i < n; ++i) {
      squares.push_back(expr::square((s.x(i) - px[i]) / length));
      squares.push_back(expr::square((s.y(i) - py[i]) / length));
      squares.push_back(expr::square(delta[i] - pdelta[i]));
    }
    objective = objective + weight * expr::sum(squares);
  }
  nlp_.minimize(objective);

  if (n_hover_coordinates_ > 0) {
    // Of every parameter (the curvature coefficients' values do not matter: the CRB's Hessian
    // does not depend on them).
    crb_hessian_ =
        expr::Function("crb_hessian", {{"p", nlp_.parameters()}},
                       {expr::FunctionOutput::sparse_matrix("hessian", crb_hessian_expr)});
  }

  const double v0_sq = k.power.v0 * k.power.v0;
  s.trajectory().add_speed_limits(nlp_);
  s.trajectory().add_energy_limit(nlp_, &delta);
  for (int i = 0; i < n; ++i) {
    const Expr vx = (s.x(i) - (i == 0 ? s.start_x() : s.x(i - 1))) / k.flight_s;
    const Expr vy = (s.y(i) - (i == 0 ? s.start_y() : s.y(i - 1))) / k.flight_s;
    const Expr lvx = (px[i] - (i == 0 ? s.start_x() : px[i - 1])) / k.flight_s;
    const Expr lvy = (py[i] - (i == 0 ? s.start_y() : py[i - 1])) / k.flight_s;
    const Expr lin = (lvx * lvx + lvy * lvy + 2.0 * (lvx * (vx - lvx) + lvy * (vy - lvy))) / v0_sq;
    nlp_.add_constraint(lin - 1.0 / (delta[i] * delta[i]) + xi[i], 0.0, kInfinity,
                        "lifting_51a_" + std::to_string(i + 1));
  }
  // The floor on the rate's lower bound is conservative (a point that meets it meets the exact
  // floor); the cap on the CRB~ model is convex but not conservative (the CRB is not convex),
  // so the line search checks the exact cap (ScaSolver accepts only exactly feasible points).
  if (setup.objective == "rate-floor") {
    nlp_.add_constraint(s.rate_floor_margin(rate_model), 0.0, kInfinity, "rate_floor");
  } else if (setup.objective == "crb-cap") {
    nlp_.add_constraint(s.crb_cap_excess(crb_model), -kInfinity, 0.0, "crb_cap");
  }
  for (int i = 0; i < n; ++i) {
    nlp_.add_constraint(pdelta[i] * pdelta[i] + 2.0 * pdelta[i] * (delta[i] - pdelta[i]) - xi[i],
                        0.0, kInfinity, "lifting_51b_" + std::to_string(i + 1));
  }
  defaults_ = nlp_.parameter_values();
  bind(k, setup);
}

void ScaStageProblem::rebind(const ModelConstants& k, const StageSetup& setup) {
  if (setup.n_waypoints != symbols_.n() || setup.objective != setup_.objective) {
    throw std::invalid_argument(
        "ScaStageProblem::rebind: built for " + std::to_string(symbols_.n()) + " waypoints, " +
        setup_.objective + " objective; got " + std::to_string(setup.n_waypoints) + " waypoints, " +
        setup.objective + " objective (a new problem is needed)");
  }
  bind(k, setup);
}

void ScaStageProblem::bind(const ModelConstants& k, const StageSetup& setup) {
  k_ = k;
  setup_ = setup;
  data_ = stage_data(k, setup);
  // The start as the constructor's variable specs give it: the start path in units of U (and
  // back to m for delta's start, as the constructor reads it from x_start), delta and xi tight.
  std::vector<double> x = nlp_.x_start();
  symbols_.store(design_start_path(k, setup), x);
  const std::vector<Vec2> path = symbols_.waypoints(x);
  const std::vector<double> d0 = start_deltas(k, setup.start, path, delta_min_);
  const std::span<double> delta = delta_.of(x), xi = xi_.of(x);
  for (std::size_t i = 0; i < d0.size(); ++i) {
    delta[i] = d0[i];
    xi[i] = d0[i] * d0[i];
  }
  nlp_.x_start() = x;
  initial_ = std::move(x);
  stage_parameters_ = defaults_;
  symbols_.set_parameters(stage_parameters_, setup, data_);
  if (has_proximal_) {
    const StageMetrics m0 = evaluate_stage(k, setup, data_, path);
    proximal_weight_ = options_.proximal * objective_magnitude(data_.weights, m0);
    stage_parameters_.set(proximal_block_, {proximal_weight_});
  }
  nlp_.set_parameter_values(subproblem_parameter_values(initial_));
}

std::vector<double> ScaStageProblem::subproblem_parameters(const std::vector<double>& z) const {
  return subproblem_parameter_values(z).values();
}

ParameterValues ScaStageProblem::subproblem_parameter_values(const std::vector<double>& z) const {
  ParameterValues p = stage_parameters_;
  if (data_.weights.logarithmic) {
    const StageMetrics m = evaluate_stage(k_, setup_, data_, waypoints(z));
    symbols_.set_weights(p, data_.weights.crb / m.crb_design_m2,
                         data_.weights.rate / m.rate_avg_bps);
  }
  p.set(lin_waypoints_, symbols_.trajectory().waypoint_block().of(z));
  p.set(lin_delta_, delta_.of(z));
  if (n_hover_coordinates_ > 0) {
    // The linearisation point fixes the CRB's Hessian; the curvature coefficients (zero while
    // it is evaluated: it does not depend on them) follow from it.
    const int m = n_hover_coordinates_;
    std::vector<double> values(static_cast<std::size_t>(crb_hessian_.output_size(0)));
    const double* in[] = {p.values().data()};
    double* out[] = {values.data()};
    crb_hessian_.eval(in, out);
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(m, m);
    for (std::size_t e = 0; e < values.size(); ++e) {
      const int r = crb_hessian_.output_rows(0)[e], c = crb_hessian_.output_cols(0)[e];
      h(r, c) = h(c, r) = values[e];
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(h);
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(m, m);
    if (eig.info() == Eigen::Success && h.allFinite()) {
      const Eigen::VectorXd lambda = eig.eigenvalues().cwiseMax(0.0);
      b = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
    }
    std::vector<double> c;
    c.reserve(static_cast<std::size_t>(m * (m + 1) / 2));
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j <= i; ++j) c.push_back(i == j ? 0.5 * b(i, i) : b(i, j));
    }
    p.set(curvature_, c);
  }
  return p;
}

std::vector<Vec2> ScaStageProblem::waypoints(const std::vector<double>& z) const {
  return symbols_.waypoints(z);
}

std::vector<double> ScaStageProblem::point_of(const std::vector<Vec2>& waypoints) const {
  const int n = symbols_.n();
  std::vector<double> z(static_cast<std::size_t>(nlp_.n_variables()));
  symbols_.store(waypoints, z);
  const std::span<double> delta = delta_.of(z), xi = xi_.of(z);
  for (int i = 0; i < n; ++i) {
    const Vec2 prev = i == 0 ? setup_.start : waypoints[i - 1];
    const double vx = (waypoints[i][0] - prev[0]) / k_.flight_s;
    const double vy = (waypoints[i][1] - prev[1]) / k_.flight_s;
    const double d = induced_factor(k_.power, vx * vx + vy * vy);
    delta[i] = d;
    xi[i] = d * d;
  }
  return z;
}

double ScaStageProblem::objective(const std::vector<double>& z) const {
  return evaluate_stage(k_, setup_, data_, waypoints(z)).objective;
}

std::map<std::string, double> ScaStageProblem::metrics(const std::vector<double>& z) const {
  const StageMetrics m = evaluate_stage(k_, setup_, data_, waypoints(z));
  return {{"crb_m2", m.crb_design_m2}, {"rate_avg_bps", m.rate_avg_bps}, {"energy_j", m.energy_j}};
}

double ScaStageProblem::violation(const std::vector<double>& z) const {
  return evaluate_stage(k_, setup_, data_, waypoints(z)).max_relative_violation;
}

}  // namespace isac
