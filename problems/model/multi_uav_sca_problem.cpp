#include "isac/problems/model/multi_uav_sca_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

#include "isac/expr/derivatives.hpp"

namespace isac {

using expr::Expr;

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("multi-UAV SCA stage: " + what);
}

void check_paths(const MultiUavStage& s, const std::vector<std::vector<Vec2>>& paths) {
  if (paths.size() != s.uavs.size()) {
    fail(std::to_string(paths.size()) + " start paths for " + std::to_string(s.uavs.size()) +
         " UAVs: expected one per UAV");
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (static_cast<int>(paths[i].size()) != s.n_waypoints) {
      fail("start path of uav[" + std::to_string(i) + "] has " + std::to_string(paths[i].size()) +
           " waypoints, expected n_waypoints = " + std::to_string(s.n_waypoints));
    }
  }
}

// B log2(1 + g / (H^2 + ||s - c||^2)) at the point (x, y) for a user at (cx, cy): rate_bps
// with the user's position an expression (a moving user's position is a parameter).
template <class T, class C>
T rate_to(const SceneConstants& k, const UavConstants& u, const T& x, const T& y, const C& cx,
          const C& cy) {
  using std::log2;
  const T dist_sq = (x - cx) * (x - cx) + (y - cy) * (y - cy);
  return k.bandwidth_hz * log2(1.0 + k.comm_snr_at_1m / (u.altitude_sq + dist_sq));
}

// The rate's first-order expansion in z = ||s - c||^2 at the linearisation point (clarification
// 4; the paper's rate lower bound with the user at (cx, cy)): a global under-estimate.
Expr rate_lower_bound(const SceneConstants& k, const UavConstants& u, const Expr& x, const Expr& y,
                      const Expr& x_lin, const Expr& y_lin, const Expr& cx, const Expr& cy) {
  const Expr z = (x - cx) * (x - cx) + (y - cy) * (y - cy);
  const Expr z_lin = (x_lin - cx) * (x_lin - cx) + (y_lin - cy) * (y_lin - cy);
  const Expr r_lin = rate_to(k, u, x_lin, y_lin, cx, cy);
  const Expr d = u.altitude_sq + z_lin;
  const Expr slope = -(k.bandwidth_hz * k.comm_snr_at_1m / M_LN2) / (d * (d + k.comm_snr_at_1m));
  return r_lin + slope * (z - z_lin);
}

double delta_min_of(const UavConstants& u) {
  return kDeltaMinFraction * induced_factor(u.power, u.vmax_mps * u.vmax_mps);
}

std::string uav_prefix(std::size_t n_uav, std::size_t u) {
  return n_uav == 1 ? "" : "uav" + std::to_string(u) + ".";  // uav0., as the scenario's uav[0]
}

}  // namespace

MultiUavScaProblem::MultiUavScaProblem(const MultiUavStage& stage,
                                       const std::vector<std::vector<Vec2>>& start_paths,
                                       MultiUavScaOptions options)
    : stage_(stage),
      shape_(multi_uav_shape_key(stage)),
      options_(options),
      nlp_("multi_uav_sca_P2'''") {
  check_multi_uav_stage(stage);
  check_paths(stage, start_paths);
  const std::size_t n_uav = stage.uavs.size();
  const int n = stage.n_waypoints;
  const int n_targets = static_cast<int>(stage.target_estimates.size());
  const SceneConstants& scene = stage.scene;

  // Per UAV: its trajectory block, then delta and xi (for one UAV the single-UAV subproblem's
  // order), and its parameters.
  for (std::size_t u = 0; u < n_uav; ++u) {
    const std::string prefix = uav_prefix(n_uav, u);
    const UavConstants& k = stage.uavs[u];
    Uav b{TrajectoryBlock::add(nlp_, scene, k, start_paths[u], prefix), {}, {}, {}, {}, {}};
    // delta >= 0.99 delta(Vmax): implied by (51a), (51b) and the speed limit (they give
    // delta^4 + delta^2 V^2 / v0^2 >= 1, so delta >= delta(V) >= delta(Vmax)), so the bound
    // removes no feasible point; it keeps the curvature 6 / delta^4 of (51a) bounded, which a
    // bound near 0 did not (1e-3 allowed 6e12: Ipopt then regularised the Hessian by up to 1e2
    // and crawled, hundreds of iterations per subproblem).
    const double delta_min = delta_min_of(k);
    std::vector<VariableSpec> delta_specs, xi_specs;
    for (int i = 0; i < n; ++i) {
      const Vec2 prev = i == 0 ? stage.starts[u] : start_paths[u][i - 1];
      const double vx = (start_paths[u][i][0] - prev[0]) / scene.flight_s;
      const double vy = (start_paths[u][i][1] - prev[1]) / scene.flight_s;
      const double d0 = std::max(induced_factor(k.power, vx * vx + vy * vy), delta_min);
      delta_specs.push_back({prefix + "delta" + std::to_string(i + 1), delta_min, kInfinity, d0});
      xi_specs.push_back({prefix + "xi" + std::to_string(i + 1), 0.0, kInfinity, d0 * d0});
    }
    b.delta = nlp_.add_variables(prefix + "delta", delta_specs);
    b.xi = nlp_.add_variables(prefix + "xi", xi_specs);
    std::vector<std::string> lin_names, track_names;
    for (int i = 0; i < n; ++i) {
      const std::string id = std::to_string(i + 1);
      lin_names.push_back(prefix + "lin_x" + id);
      lin_names.push_back(prefix + "lin_y" + id);
      track_names.push_back(prefix + "user_x" + id);
      track_names.push_back(prefix + "user_y" + id);
    }
    b.lin_waypoints = nlp_.add_parameters(prefix + "lin_waypoints", lin_names,
                                          std::vector<double>(lin_names.size(), 0.0));
    b.lin_delta = nlp_.add_parameters(prefix + "lin_delta", n);
    // A moving user's positions are parameters; a fixed user is a constant of the graph (as in
    // the exact NLP: fewer parameters, and the rate is the same expression as there).
    if (!stage.user_tracks.empty()) {
      b.user_track = nlp_.add_parameters(prefix + "user_track", track_names,
                                         std::vector<double>(track_names.size(), 0.0));
    }
    uavs_.push_back(std::move(b));
  }
  sensing_ = SensingBlock::add(nlp_, scene, n_targets, "", track_slots(stage), state_targets(stage),
                               stage.target_track_samples, stage.robust_criterion);
  weights_ = nlp_.add_parameters("weights", {"weight_crb", "weight_rate"}, {0.0, 0.0});
  const std::vector<Expr> w = nlp_.expr(weights_);

  // The linearisation point as expressions: per UAV, waypoints in units of U (u_lin) and in m.
  std::vector<std::vector<Expr>> lin_units(n_uav), lin_x(n_uav), lin_y(n_uav), units(n_uav);
  for (std::size_t u = 0; u < n_uav; ++u) {
    const double length = uavs_[u].trajectory.length_scale_m();
    lin_units[u] = nlp_.expr(uavs_[u].lin_waypoints);
    units[u] = nlp_.expr(uavs_[u].trajectory.waypoint_block());
    for (int i = 0; i < n; ++i) {
      lin_x[u].push_back(length * lin_units[u][2 * i]);
      lin_y[u].push_back(length * lin_units[u][2 * i + 1]);
    }
  }

  // CRB~_j models (eq. 53 with the convex part of the curvature), every UAV's hovering points.
  const std::vector<int> hover = hover_indices(n, scene.mu);
  std::vector<HoverPoints> hovers_lin;
  std::vector<Expr> lin_symbols, d;  // hovering coordinates at z (units of U), and h - h' there
  for (std::size_t u = 0; u < n_uav; ++u) {
    HoverPoints h{stage.uavs[u], {}, {}};
    for (int i : hover) {
      h.x.push_back(lin_x[u][i]);
      h.y.push_back(lin_y[u][i]);
      for (int c = 0; c < 2; ++c) {
        lin_symbols.push_back(lin_units[u][2 * i + c]);
        d.push_back(units[u][2 * i + c] - lin_units[u][2 * i + c]);
      }
    }
    hovers_lin.push_back(std::move(h));
  }
  const int m = static_cast<int>(lin_symbols.size());
  std::vector<Expr> crb_models;
  std::vector<expr::SparseExpr> hessian_exprs;
  for (int j = 0; j < n_targets; ++j) {
    const Expr crb_lin = sensing_.crb(j, hovers_lin);
    std::vector<Expr> terms{crb_lin};
    if (m > 0) {
      const std::vector<Expr> grad = expr::gradient(crb_lin, lin_symbols);
      for (int c = 0; c < m; ++c) terms.push_back(grad[c] * d[c]);
    }
    if (options.crb_curvature && m > 0) {
      // 1/2 d^T B d as sum_{r >= c} coef_rc d_r d_c (coef_rr = B_rr / 2, coef_rc = B_rc); B is
      // set in subproblem_parameter_values.
      std::vector<std::string> names;
      const std::string id = n_targets == 1 ? "" : std::to_string(j + 1);
      for (int r = 0; r < m; ++r) {
        for (int c = 0; c <= r; ++c) {
          names.push_back("crb_curvature" + id + "_" + std::to_string(r + 1) + "_" +
                          std::to_string(c + 1));
        }
      }
      curvature_.push_back(
          nlp_.add_parameters("crb_curvature" + id, names, std::vector<double>(names.size(), 0.0)));
      const std::vector<Expr> coef = nlp_.expr(curvature_.back());
      std::size_t next = 0;
      for (int r = 0; r < m; ++r) {
        for (int c = 0; c <= r; ++c) terms.push_back(coef[next++] * d[r] * d[c]);
      }
      hessian_exprs.push_back(expr::hessian(crb_lin, lin_symbols));
    }
    crb_models.push_back(expr::sum(terms));
  }
  if (!curvature_.empty()) n_hover_coordinates_ = m;

  // "worst": the epigraph variable tau in units of C_ref (the largest CRB~ at the start paths,
  // a parameter set by bind).
  const bool cap = stage.objective == DesignObjective::crb_cap;
  const bool worst =
      stage.target_objective == TargetObjective::worst && !cap;  // crb-cap has no sensing term
  Expr crb_term, crb_scale;
  if (worst) {
    tau_ = nlp_.add_variables("crb_worst", {{"crb_worst", 0.0, kInfinity, 1.0}});
    worst_scale_ = nlp_.add_parameters("crb_worst_scale", {"crb_worst_scale_m2"}, {1.0});
    crb_scale = nlp_.expr(worst_scale_)[0];
    crb_term = crb_scale * nlp_.expr(tau_)[0];
  } else {
    crb_term = expr::sum(crb_models);
  }

  std::vector<Expr> rate_models;
  for (std::size_t u = 0; u < n_uav; ++u) {
    const TrajectoryBlock& t = uavs_[u].trajectory;
    std::vector<Expr> user;
    if (stage.user_tracks.empty()) {
      for (int i = 0; i < n; ++i) {
        user.emplace_back(stage.uavs[u].user[0]);
        user.emplace_back(stage.uavs[u].user[1]);
      }
    } else {
      user = nlp_.expr(uavs_[u].user_track);
    }
    std::vector<Expr> lb;
    for (int i = 0; i < n; ++i) {
      lb.push_back(rate_lower_bound(scene, stage.uavs[u], t.x(i), t.y(i), lin_x[u][i], lin_y[u][i],
                                    user[2 * i], user[2 * i + 1]));
    }
    rate_models.push_back(t.rate_avg_of(lb));
  }
  Expr objective = w[0] * crb_term - w[1] * expr::sum(rate_models);
  const bool has_proximal = options.proximal > 0.0;
  if (has_proximal) {
    // rho |J|_ref (||S - S'||^2 / U^2 + ||delta - delta'||^2) over all UAVs (MultiUavScaOptions:
    // the linear CRB model and delta give the subproblem no curvature along them).
    proximal_block_ = nlp_.add_parameters("proximal_weight", 1);
    std::vector<Expr> squares;
    for (std::size_t u = 0; u < n_uav; ++u) {
      const std::vector<Expr> delta = nlp_.expr(uavs_[u].delta);
      const std::vector<Expr> pdelta = nlp_.expr(uavs_[u].lin_delta);
      for (int i = 0; i < n; ++i) {
        squares.push_back(expr::square(units[u][2 * i] - lin_units[u][2 * i]));
        squares.push_back(expr::square(units[u][2 * i + 1] - lin_units[u][2 * i + 1]));
        squares.push_back(expr::square(delta[i] - pdelta[i]));
      }
    }
    objective = objective + nlp_.expr(proximal_block_)[0] * expr::sum(squares);
  }
  nlp_.minimize(objective);

  // Constraints: per UAV speed, energy (eq. 44), (51a); then per UAV (51b); then the
  // separation; then the epigraph. With one UAV, the single-UAV subproblem's order.
  for (std::size_t u = 0; u < n_uav; ++u) {
    const TrajectoryBlock& t = uavs_[u].trajectory;
    const std::vector<Expr> delta = nlp_.expr(uavs_[u].delta), xi = nlp_.expr(uavs_[u].xi);
    const double v0_sq = stage.uavs[u].power.v0 * stage.uavs[u].power.v0;
    const double tf = scene.flight_s;
    t.add_speed_limits(nlp_);
    t.add_energy_limit(nlp_, &delta);
    for (int i = 0; i < n; ++i) {
      const Expr vx = (t.x(i) - (i == 0 ? t.start_x() : t.x(i - 1))) / tf;
      const Expr vy = (t.y(i) - (i == 0 ? t.start_y() : t.y(i - 1))) / tf;
      const Expr lvx = (lin_x[u][i] - (i == 0 ? t.start_x() : lin_x[u][i - 1])) / tf;
      const Expr lvy = (lin_y[u][i] - (i == 0 ? t.start_y() : lin_y[u][i - 1])) / tf;
      const Expr lin =
          (lvx * lvx + lvy * lvy + 2.0 * (lvx * (vx - lvx) + lvy * (vy - lvy))) / v0_sq;
      nlp_.add_constraint(lin - 1.0 / (delta[i] * delta[i]) + xi[i], 0.0, kInfinity,
                          t.prefix() + "lifting_51a_" + std::to_string(i + 1));
    }
  }
  // The floor on the rate models is conservative (Rbar_lb <= Rbar: a point that meets it meets
  // the exact floor); the cap on the CRB~ models is convex but not conservative (the CRB is not
  // convex), so ScaSolver's line search checks the exact cap. Between (51a) and (51b): with one
  // UAV the single-UAV subproblem's order.
  bounds_ = add_objective_bound(nlp_, stage, rate_mean_of(rate_models), crb_models);
  for (std::size_t u = 0; u < n_uav; ++u) {
    const std::vector<Expr> delta = nlp_.expr(uavs_[u].delta), xi = nlp_.expr(uavs_[u].xi);
    const std::vector<Expr> pdelta = nlp_.expr(uavs_[u].lin_delta);
    for (int i = 0; i < n; ++i) {
      nlp_.add_constraint(pdelta[i] * pdelta[i] + 2.0 * pdelta[i] * (delta[i] - pdelta[i]) - xi[i],
                          0.0, kInfinity,
                          uavs_[u].trajectory.prefix() + "lifting_51b_" + std::to_string(i + 1));
    }
  }
  if (stage.min_separation_m > 0.0) {
    // ||d||^2 >= d_min^2 by its first-order lower bound at d' (see the header): linear in d.
    const double d_sq = stage.min_separation_m * stage.min_separation_m;
    for (std::size_t a = 0; a < n_uav; ++a) {
      for (std::size_t b = a + 1; b < n_uav; ++b) {
        const TrajectoryBlock &ta = uavs_[a].trajectory, &tb = uavs_[b].trajectory;
        for (int i = 0; i < n; ++i) {
          const Expr dx = ta.x(i) - tb.x(i), dy = ta.y(i) - tb.y(i);
          const Expr lx = lin_x[a][i] - lin_x[b][i], ly = lin_y[a][i] - lin_y[b][i];
          const Expr bound = lx * lx + ly * ly + 2.0 * (lx * (dx - lx) + ly * (dy - ly));
          nlp_.add_constraint(bound / d_sq, 1.0, kInfinity,
                              "separation_" + std::to_string(a + 1) + "_" + std::to_string(b + 1) +
                                  "_" + std::to_string(i + 1));
        }
      }
    }
  }
  if (worst) {
    const Expr tau = nlp_.expr(tau_)[0];
    for (int j = 0; j < n_targets; ++j) {
      nlp_.add_constraint(crb_models[j] / crb_scale - tau, -kInfinity, 0.0,
                          "crb_worst_" + std::to_string(j + 1));
    }
  }

  for (const expr::SparseExpr& h : hessian_exprs) {
    // Of every parameter (the curvature coefficients' values do not enter the Hessian).
    crb_hessians_.emplace_back(
        "crb_hessian", std::vector<expr::FunctionInput>{{"p", nlp_.parameters()}},
        std::vector<expr::FunctionOutput>{expr::FunctionOutput::sparse_matrix("hessian", h)});
  }

  defaults_ = nlp_.parameter_values();
  bind(stage, start_paths);
}

void MultiUavScaProblem::rebind(const MultiUavStage& stage,
                                const std::vector<std::vector<Vec2>>& start_paths) {
  check_multi_uav_stage(stage);
  check_paths(stage, start_paths);
  const std::string shape = multi_uav_shape_key(stage);
  if (shape != shape_) {
    fail(
        "rebind: the stage's shape (U, T, N, constants, objectives, separation, tracks) differs "
        "from this subproblem's (a new problem is needed): " +
        shape + " vs " + shape_);
  }
  bind(stage, start_paths);
}

void MultiUavScaProblem::bind(const MultiUavStage& stage,
                              const std::vector<std::vector<Vec2>>& start_paths) {
  stage_ = stage;
  const std::size_t n_uav = stage.uavs.size();
  const int n_targets = static_cast<int>(stage.target_estimates.size());
  // The exact numbers at the start paths: the epigraph's scale and |J|_ref.
  const MultiUavStageMetrics m0 = evaluate(start_paths);
  const double crb_max0 = *std::max_element(m0.crb_m2.begin(), m0.crb_m2.end());
  crb_ref_m2_ = std::isfinite(crb_max0) && crb_max0 > 0.0 ? crb_max0 : 1.0;
  weights_form_ = objective_weights(stage);
  magnitude_ = isac::objective_magnitude(weights_form_, m0.sensing_m2, m0.rate_avg_bps);
  fixed_ = defaults_;
  for (std::size_t u = 0; u < n_uav; ++u) {
    const double earlier_rate =
        stage.earlier_rate_sums_bps.empty() ? 0.0 : stage.earlier_rate_sums_bps[u];
    uavs_[u].trajectory.set(fixed_, stage.starts[u], stage.energy_budgets_j[u], earlier_rate,
                            stage.earlier_waypoints);
    if (!stage.user_tracks.empty()) {
      std::vector<double> track;
      for (const Vec2& c : stage.user_tracks[u]) track.push_back(c[0]), track.push_back(c[1]);
      fixed_.set(uavs_[u].user_track, track);
    }
  }
  for (int j = 0; j < n_targets; ++j) {
    const Fim<double> earlier = stage.earlier_fims.empty() ? Fim<double>{} : stage.earlier_fims[j];
    sensing_.set(fixed_, j, stage.target_estimates[j], with_design_prior(stage.scene, earlier));
  }
  set_target_motion(sensing_, fixed_, stage);
  fixed_.set(weights_, {weights_form_.crb, weights_form_.rate});
  set_objective_bound(fixed_, bounds_, stage);
  if (tau_.size > 0) fixed_.set(worst_scale_, {crb_ref_m2_});
  if (options_.proximal > 0.0) fixed_.set(proximal_block_, {options_.proximal * magnitude_});
  initial_ = point_of(start_paths);
  nlp_.x_start() = initial_;
  nlp_.set_parameter_values(subproblem_parameter_values(initial_));
}

ParameterValues MultiUavScaProblem::subproblem_parameter_values(
    const std::vector<double>& z) const {
  ParameterValues p = fixed_;
  if (weights_form_.logarithmic) {
    // The log objective's first-order model at z: w_crb C / C' - w_rate sum_u Rbar_u / sum',
    // (d ln R = d sum / sum): its value's gradient at z, so the same fixed points, and convex.
    const MultiUavStageMetrics at = evaluate(waypoints(z));
    double rate_sum = 0.0;
    for (double r : at.rate_avg_bps) rate_sum += r;
    p.set(weights_, {weights_form_.crb / at.sensing_m2, weights_form_.rate / rate_sum});
  }
  for (const Uav& u : uavs_) {
    p.set(u.lin_waypoints, u.trajectory.waypoint_block().of(z));
    p.set(u.lin_delta, u.delta.of(z));
  }
  const int m = n_hover_coordinates_;
  for (std::size_t j = 0; j < curvature_.size(); ++j) {
    // The linearisation point fixes CRB~_j's Hessian; its convex part gives the coefficients.
    const expr::Function& f = crb_hessians_[j];
    std::vector<double> values(static_cast<std::size_t>(f.output_size(0)));
    const double* in[] = {p.values().data()};
    double* out[] = {values.data()};
    f.eval(in, out);
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(m, m);
    for (std::size_t e = 0; e < values.size(); ++e) {
      const int r = f.output_rows(0)[e], c = f.output_cols(0)[e];
      h(r, c) = h(c, r) = values[e];
    }
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(m, m);
    if (h.allFinite()) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(h);
      if (eig.info() == Eigen::Success) {
        const Eigen::VectorXd lambda = eig.eigenvalues().cwiseMax(0.0);
        b = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
      }
    }
    std::vector<double> coef;
    coef.reserve(static_cast<std::size_t>(m * (m + 1) / 2));
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c <= r; ++c) coef.push_back(r == c ? 0.5 * b(r, r) : b(r, c));
    }
    p.set(curvature_[j], coef);
  }
  return p;
}

std::vector<std::vector<Vec2>> MultiUavScaProblem::waypoints(const std::vector<double>& z) const {
  std::vector<std::vector<Vec2>> w;
  for (const Uav& u : uavs_) w.push_back(u.trajectory.waypoints(z));
  return w;
}

std::vector<double> MultiUavScaProblem::point_of(
    const std::vector<std::vector<Vec2>>& paths) const {
  if (paths.size() != uavs_.size()) {
    fail("point_of: " + std::to_string(paths.size()) + " paths for " +
         std::to_string(uavs_.size()) + " UAVs");
  }
  std::vector<double> z(static_cast<std::size_t>(nlp_.n_variables()), 0.0);
  for (std::size_t u = 0; u < uavs_.size(); ++u) {
    const UavConstants& k = stage_.uavs[u];
    uavs_[u].trajectory.store(paths[u], z);
    const std::span<double> delta = uavs_[u].delta.of(z), xi = uavs_[u].xi.of(z);
    for (int i = 0; i < stage_.n_waypoints; ++i) {
      const Vec2 prev = i == 0 ? stage_.starts[u] : paths[u][i - 1];
      const double vx = (paths[u][i][0] - prev[0]) / stage_.scene.flight_s;
      const double vy = (paths[u][i][1] - prev[1]) / stage_.scene.flight_s;
      const double d = std::max(induced_factor(k.power, vx * vx + vy * vy), delta_min_of(k));
      delta[i] = d;
      xi[i] = d * d;
    }
  }
  if (tau_.size > 0) {
    const MultiUavStageMetrics m = evaluate(paths);
    tau_.of(z)[0] = *std::max_element(m.crb_m2.begin(), m.crb_m2.end()) / crb_ref_m2_;
  }
  return z;
}

double MultiUavScaProblem::objective(const std::vector<double>& z) const {
  return evaluate(waypoints(z)).objective;
}

double MultiUavScaProblem::violation(const std::vector<double>& z) const {
  return evaluate(waypoints(z)).max_relative_violation;
}

std::map<std::string, double> MultiUavScaProblem::metrics(const std::vector<double>& z) const {
  const MultiUavStageMetrics m = evaluate(waypoints(z));
  std::map<std::string, double> out{{"objective", m.objective},
                                    {"min_distance_m", m.min_distance_m}};
  double rate = 0.0;
  for (std::size_t j = 0; j < m.crb_m2.size(); ++j) {
    out["crb_m2_" + std::to_string(j + 1)] = m.crb_m2[j];
  }
  for (std::size_t u = 0; u < m.rate_avg_bps.size(); ++u) {
    out["rate_avg_bps_" + std::to_string(u + 1)] = m.rate_avg_bps[u];
    out["energy_j_" + std::to_string(u + 1)] = m.energy_j[u];
    rate += m.rate_avg_bps[u];
  }
  out["crb_m2"] = m.sensing_m2;
  out["rate_sum_bps"] = rate;
  out["rate_avg_bps"] = m.rate_mean_bps;
  return out;
}

}  // namespace isac
