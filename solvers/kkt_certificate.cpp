#include "isac/solvers/kkt_certificate.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <SuiteSparseQR.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

// LAPACK (a dependency of SuiteSparse): the eigenvalues of a symmetric matrix.
extern "C" void dsyev_(const char* jobz, const char* uplo, const int* n, double* a, const int* lda,
                       double* w, double* work, const int* lwork, int* info);

namespace isac {
namespace {

using Long = SuiteSparse_long;

// One CHOLMOD workspace per certificate (SPQR's "long" interface).
class Cholmod {
 public:
  Cholmod() { cholmod_l_start(&cc_); }
  ~Cholmod() { cholmod_l_finish(&cc_); }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
  cholmod_common* get() { return &cc_; }

 private:
  cholmod_common cc_;
};

struct SparseDeleter {
  cholmod_common* cc;
  void operator()(cholmod_sparse* a) const { cholmod_l_free_sparse(&a, cc); }
};
struct DenseDeleter {
  cholmod_common* cc;
  void operator()(cholmod_dense* a) const { cholmod_l_free_dense(&a, cc); }
};
using SparsePtr = std::unique_ptr<cholmod_sparse, SparseDeleter>;
using DensePtr = std::unique_ptr<cholmod_dense, DenseDeleter>;

struct Entry {
  Long row, col;
  double value;
};

SparsePtr sparse_of(Long rows, Long cols, const std::vector<Entry>& entries, cholmod_common* cc) {
  cholmod_triplet* t = cholmod_l_allocate_triplet(rows, cols, std::max<Long>(1, entries.size()), 0,
                                                  CHOLMOD_REAL, cc);
  if (!t) throw std::runtime_error("certificate: CHOLMOD out of memory");
  auto* ti = static_cast<Long*>(t->i);
  auto* tj = static_cast<Long*>(t->j);
  auto* tx = static_cast<double*>(t->x);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    ti[k] = entries[k].row;
    tj[k] = entries[k].col;
    tx[k] = entries[k].value;
  }
  t->nnz = entries.size();
  cholmod_sparse* a = cholmod_l_triplet_to_sparse(t, t->nnz, cc);
  cholmod_l_free_triplet(&t, cc);
  if (!a) throw std::runtime_error("certificate: CHOLMOD out of memory");
  return SparsePtr(a, SparseDeleter{cc});
}

DensePtr dense_of(Long rows, Long cols, cholmod_common* cc) {
  cholmod_dense* d = cholmod_l_zeros(rows, cols, CHOLMOD_REAL, cc);
  if (!d) throw std::runtime_error("certificate: CHOLMOD out of memory");
  return DensePtr(d, DenseDeleter{cc});
}

double inf_norm(const std::vector<double>& v) {
  double m = 0.0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}

// An active row of the Jacobian: a constraint (index >= 0) or a bound (variable `var`).
struct ActiveRow {
  int constraint = -1;  // or -1 for a bound
  int var = -1;
  int side = 0;  // -1 lower, +1 upper, 0 both (equality)
};

}  // namespace

Certificate certify(const CompiledNlp& nlp, const SolveResult& result,
                    const CertificateOptions& options) {
  if (result.has_multipliers()) {
    return certify(nlp, result.x, result.lambda, result.z_lower, result.z_upper, options);
  }
  return certify(nlp, result.x, {}, {}, {}, options);
}

namespace {

Certificate certify_at(const CompiledNlp& compiled, const std::vector<double>& x,
                       const std::vector<double>& lambda_in, const std::vector<double>& z_lower_in,
                       const std::vector<double>& z_upper_in, const CertificateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = compiled.n(), m = compiled.m();
  const Nlp& p = compiled.nlp();
  const bool estimate = lambda_in.empty() && z_lower_in.empty() && z_upper_in.empty();
  if (static_cast<int>(x.size()) != n ||
      (!estimate &&
       (static_cast<int>(lambda_in.size()) != m || static_cast<int>(z_lower_in.size()) != n ||
        static_cast<int>(z_upper_in.size()) != n))) {
    throw std::invalid_argument(fmt::format(
        "certificate of Nlp '{}': x has {} entries, lambda {}, z_lower {}, z_upper {}; needs "
        "{}, {} (or none), {}, {}",
        p.name(), x.size(), lambda_in.size(), z_lower_in.size(), z_upper_in.size(), n, m, n, n));
  }
  // The Hessian of the Lagrangian is needed whatever the solver used.
  std::optional<CompiledNlp> own;
  if (!compiled.has_hessian()) {
    own.emplace(p, CompileOptions{.hessian = true});
    own->set_parameters(compiled.parameters());
  }
  const CompiledNlp& nlp = own ? *own : compiled;

  std::vector<double> grad(static_cast<std::size_t>(n)), g(static_cast<std::size_t>(m)),
      jac(static_cast<std::size_t>(nlp.jacobian_nnz()));
  nlp.objective_gradient(x.data(), grad.data());
  const double scale = o.objective_scale;
  for (double& v : grad) v *= scale;
  nlp.constraints(x.data(), g.data());
  nlp.jacobian_values(x.data(), jac.data());
  const std::vector<int>& jr = nlp.jacobian_rows();
  const std::vector<int>& jc = nlp.jacobian_cols();

  Certificate c;
  c.multipliers_estimated = estimate;
  const double s = std::max(1.0, inf_norm(grad));
  const auto near = [&](double value, double bound) {
    return std::isfinite(bound) &&
           std::abs(value - bound) <= o.active_tolerance * (1.0 + std::abs(bound));
  };

  // Active set and primal feasibility.
  std::vector<ActiveRow> active;
  std::vector<bool> fixed(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    const double l = p.x_lower()[i], u = p.x_upper()[i];
    c.primal_feasibility = std::max(
        {c.primal_feasibility, (l - x[i]) / (1.0 + std::abs(l)), (x[i] - u) / (1.0 + std::abs(u))});
    const bool at_l = near(x[i], l) || x[i] < l, at_u = near(x[i], u) || x[i] > u;
    if (at_l || at_u) {
      active.push_back({-1, i, at_l && at_u ? 0 : (at_l ? -1 : 1)});
      fixed[static_cast<std::size_t>(i)] = true;
    }
  }
  std::vector<int> active_constraints;
  for (int i = 0; i < m; ++i) {
    const double l = p.g_lower()[i], u = p.g_upper()[i];
    c.primal_feasibility =
        std::max({c.primal_feasibility, std::isfinite(l) ? (l - g[i]) / (1.0 + std::abs(l)) : 0.0,
                  std::isfinite(u) ? (g[i] - u) / (1.0 + std::abs(u)) : 0.0});
    const bool at_l = near(g[i], l) || g[i] < l, at_u = near(g[i], u) || g[i] > u;
    if (at_l || at_u) {
      active.push_back({i, -1, at_l && at_u ? 0 : (at_l ? -1 : 1)});
      active_constraints.push_back(i);
    }
  }
  c.primal_feasibility = std::max(0.0, c.primal_feasibility);
  c.active_constraints = static_cast<int>(active.size());

  Cholmod cholmod;
  cholmod_common* cc = cholmod.get();

  // Multipliers: the given ones, or least squares over the active rows.
  std::vector<double> lambda(lambda_in), nu(static_cast<std::size_t>(n), 0.0);  // nu = z_U - z_L
  std::vector<int> row_of_constraint(static_cast<std::size_t>(m), -1);
  for (std::size_t k = 0; k < active.size(); ++k) {
    if (active[k].constraint >= 0)
      row_of_constraint[static_cast<std::size_t>(active[k].constraint)] = static_cast<int>(k);
  }
  if (estimate) {
    lambda.assign(static_cast<std::size_t>(m), 0.0);
    if (!active.empty()) {
      // A^T (n x k): column k is the gradient of active row k.
      std::vector<Entry> entries;
      for (std::size_t k = 0; k < active.size(); ++k) {
        if (active[k].constraint < 0) entries.push_back({active[k].var, static_cast<Long>(k), 1.0});
      }
      for (std::size_t e = 0; e < jac.size(); ++e) {
        const int k = row_of_constraint[static_cast<std::size_t>(jr[e])];
        if (k >= 0) entries.push_back({jc[e], k, jac[e]});
      }
      const SparsePtr at = sparse_of(n, static_cast<Long>(active.size()), entries, cc);
      const DensePtr b = dense_of(n, 1, cc);
      for (int i = 0; i < n; ++i)
        static_cast<double*>(b->x)[i] = -grad[static_cast<std::size_t>(i)];
      DensePtr mu(
          SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, at.get(), b.get(), cc),
          DenseDeleter{cc});
      if (!mu) throw std::runtime_error("certificate: SuiteSparseQR failed");
      const auto* v = static_cast<const double*>(mu->x);
      for (std::size_t k = 0; k < active.size(); ++k) {
        if (active[k].constraint >= 0) {
          lambda[static_cast<std::size_t>(active[k].constraint)] = v[k];
        } else {
          nu[static_cast<std::size_t>(active[k].var)] = v[k];
        }
      }
    }
  } else {
    for (int i = 0; i < n; ++i)
      nu[static_cast<std::size_t>(i)] = scale * (z_upper_in[i] - z_lower_in[i]);
    for (double& l : lambda) l *= scale;
  }

  // Stationarity.
  std::vector<double> r(grad);
  for (std::size_t e = 0; e < jac.size(); ++e)
    r[static_cast<std::size_t>(jc[e])] += jac[e] * lambda[static_cast<std::size_t>(jr[e])];
  for (int i = 0; i < n; ++i) r[static_cast<std::size_t>(i)] += nu[static_cast<std::size_t>(i)];
  c.stationarity = inf_norm(r) / s;

  // Complementarity and dual feasibility: each multiplier against the side it pushes on
  // (negative: the lower bound, positive: the upper).
  const auto check = [&](double mult, double value, double l, double u, int side_active,
                         bool is_active) {
    const double pushes = mult < 0.0 ? l : u;
    if (mult != 0.0) {
      if (std::isfinite(pushes)) {
        c.complementarity =
            std::max(c.complementarity, std::abs(mult) * std::abs(value - pushes) / s);
      } else {
        c.dual_feasibility = std::max(c.dual_feasibility, std::abs(mult) / s);  // no such side
      }
    }
    // Estimated multipliers: a wrong sign against the active side.
    if (is_active && side_active != 0 && mult * side_active < 0.0) {
      c.dual_feasibility = std::max(c.dual_feasibility, std::abs(mult) / s);
    }
    if (is_active && std::abs(mult) <= o.kkt_tolerance) ++c.weakly_active;
  };
  for (int i = 0; i < m; ++i) {
    const int k = row_of_constraint[static_cast<std::size_t>(i)];
    const bool is_active = k >= 0;
    const bool equality = p.g_lower()[i] == p.g_upper()[i];
    check(lambda[static_cast<std::size_t>(i)], g[static_cast<std::size_t>(i)], p.g_lower()[i],
          p.g_upper()[i], is_active && !equality ? active[static_cast<std::size_t>(k)].side : 0,
          is_active && !equality);
  }
  if (!estimate) {
    for (int i = 0; i < n; ++i) {
      c.dual_feasibility =
          std::max({c.dual_feasibility, -scale * z_lower_in[i] / s, -scale * z_upper_in[i] / s});
    }
  }
  for (const ActiveRow& a : active) {
    if (a.constraint >= 0) continue;
    const int i = a.var;
    check(nu[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(i)], p.x_lower()[i],
          p.x_upper()[i], a.side, true);
  }
  for (int i = 0; i < n; ++i) {  // given bound multipliers at inactive bounds
    if (fixed[static_cast<std::size_t>(i)] || estimate) continue;
    check(nu[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(i)], p.x_lower()[i],
          p.x_upper()[i], 0, false);
  }
  const bool kkt = c.stationarity <= o.kkt_tolerance && c.primal_feasibility <= o.kkt_tolerance &&
                   c.complementarity <= o.kkt_tolerance && c.dual_feasibility <= o.kkt_tolerance;

  // Second order: Z^T H Z on the free variables.
  std::vector<int> free_index(static_cast<std::size_t>(n), -1);
  int nf = 0;
  for (int i = 0; i < n; ++i) {
    if (!fixed[static_cast<std::size_t>(i)]) free_index[static_cast<std::size_t>(i)] = nf++;
  }
  Eigen::MatrixXd z;
  if (nf > 0) {
    std::vector<Entry> entries;  // A_free^T: nf x (active constraints)
    int kc = 0;
    std::vector<int> col_of(static_cast<std::size_t>(m), -1);
    for (const int i : active_constraints) col_of[static_cast<std::size_t>(i)] = kc++;
    for (std::size_t e = 0; e < jac.size(); ++e) {
      const int col = col_of[static_cast<std::size_t>(jr[e])],
                fi = free_index[static_cast<std::size_t>(jc[e])];
      if (col >= 0 && fi >= 0 && jac[e] != 0.0) entries.push_back({fi, col, jac[e]});
    }
    if (entries.empty()) {
      z = Eigen::MatrixXd::Identity(nf, nf);
    } else {
      const SparsePtr at = sparse_of(nf, kc, entries, cc);
      SuiteSparseQR_factorization<double>* qr =
          SuiteSparseQR_factorize<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, at.get(), cc);
      if (!qr) throw std::runtime_error("certificate: SuiteSparseQR factorisation failed");
      const Long rank = qr->rank;
      const Long dim = nf - rank;
      // Independent active constraints (rank = kc): Q's last nf - kc columns span the null
      // space. Dependent ones: SPQR reorders R's rows, so take all of Q and keep the columns
      // that A_free annihilates (Q is orthogonal: `rank` of them span range(A_free^T)).
      const Long wanted = rank == kc ? dim : nf;
      Eigen::MatrixXd q_cols;
      if (wanted > 0) {
        const DensePtr e = dense_of(nf, wanted, cc);
        auto* ex = static_cast<double*>(e->x);
        for (Long j = 0; j < wanted; ++j) ex[(nf - wanted + j) + j * nf] = 1.0;
        DensePtr q(SuiteSparseQR_qmult<double>(SPQR_QX, qr, e.get(), cc), DenseDeleter{cc});
        if (!q) {
          SuiteSparseQR_free(&qr, cc);
          throw std::runtime_error("certificate: SuiteSparseQR_qmult failed");
        }
        q_cols = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(q->x), nf, wanted);
      }
      SuiteSparseQR_free(&qr, cc);
      if (rank == kc) {
        z = q_cols;
      } else {
        Eigen::MatrixXd a = Eigen::MatrixXd::Zero(kc, nf);
        for (const Entry& en : entries) a(en.col, en.row) = en.value;
        const Eigen::MatrixXd aq = a * q_cols;
        std::vector<Eigen::Index> keep;
        const double size = std::max(1.0, a.cwiseAbs().maxCoeff());
        for (Eigen::Index j = 0; j < aq.cols(); ++j) {
          if (aq.col(j).cwiseAbs().maxCoeff() <= 1e-10 * size) keep.push_back(j);
        }
        z.resize(nf, static_cast<Eigen::Index>(keep.size()));
        for (std::size_t j = 0; j < keep.size(); ++j)
          z.col(static_cast<Eigen::Index>(j)) = q_cols.col(keep[j]);
      }
    }
  }
  c.null_space_dimension = static_cast<int>(z.cols());
  double curvature_scale = 1.0;
  if (z.cols() == 0) {
    c.min_reduced_eigenvalue = std::numeric_limits<double>::infinity();
  } else {
    std::vector<double> hv(static_cast<std::size_t>(nlp.hessian_nnz()));
    nlp.hessian_values(x.data(), scale, lambda.data(), hv.data());
    const std::vector<int>& hr = nlp.hessian_rows();
    const std::vector<int>& hc = nlp.hessian_cols();
    // H Z over the free rows and columns, from the lower triangle.
    Eigen::MatrixXd hz = Eigen::MatrixXd::Zero(nf, z.cols());
    for (std::size_t e = 0; e < hv.size(); ++e) {
      const int a = free_index[static_cast<std::size_t>(hr[e])],
                b = free_index[static_cast<std::size_t>(hc[e])];
      if (a < 0 || b < 0) continue;
      hz.row(a) += hv[e] * z.row(b);
      if (a != b) hz.row(b) += hv[e] * z.row(a);
    }
    const Eigen::MatrixXd reduced = z.transpose() * hz;
    // Its eigenvalues by LAPACK's dsyev from the lower triangle (as Eigen's SelfAdjointEigenSolver
    // read it), in ascending order: Eigen's solver took half of this file's compile time.
    Eigen::MatrixXd lower = reduced;  // dsyev overwrites its matrix
    const int dim = static_cast<int>(lower.rows()), lwork = std::max(1, 3 * dim);
    std::vector<double> eigenvalues(static_cast<std::size_t>(dim)),
        work(static_cast<std::size_t>(lwork));
    int info = 0;
    dsyev_("N", "L", &dim, lower.data(), &dim, eigenvalues.data(), work.data(), &lwork, &info);
    if (info != 0)
      throw std::runtime_error(fmt::format("certificate: LAPACK dsyev failed (info {})", info));
    c.min_reduced_eigenvalue = eigenvalues.front();
    curvature_scale = std::max(1.0, reduced.cwiseAbs().maxCoeff());
  }
  const bool curved = c.min_reduced_eigenvalue > o.curvature_tolerance * curvature_scale;
  c.verdict = !kkt ? "not-kkt" : (curved ? "strict-local-minimum" : "first-order-point");
  c.active_tolerance = o.active_tolerance;
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

}  // namespace

Certificate certify(const CompiledNlp& compiled, const std::vector<double>& x,
                    const std::vector<double>& lambda, const std::vector<double>& z_lower,
                    const std::vector<double>& z_upper, const CertificateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  Certificate c = certify_at(compiled, x, lambda, z_lower, z_upper, o);
  const bool estimated = lambda.empty() && z_lower.empty() && z_upper.empty();
  // Without the solver's multipliers the active set is a guess: an interior-point solution
  // keeps slacks of about mu / multiplier (1e-5 for a multiplier of 1e-4 at mu = 1e-9), so a
  // constraint that bears a small multiplier can sit outside the tightest tolerance. Widen it
  // (x10 up to 1000 times) until the point certifies; the tolerance used is reported.
  CertificateOptions wider = o;
  for (int k = 0; estimated && c.verdict == "not-kkt" && k < 3; ++k) {
    wider.active_tolerance *= 10.0;
    Certificate w = certify_at(compiled, x, lambda, z_lower, z_upper, wider);
    if (w.verdict != "not-kkt") c = w;
  }
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

std::string describe(const Certificate& c) {
  return fmt::format(
      "{}: stationarity {:.2g}, primal feasibility {:.2g}, complementarity {:.2g}, dual "
      "feasibility {:.2g} ({} multipliers); {} active ({} weakly), reduced Hessian of dimension "
      "{}, smallest eigenvalue {:.6g}",
      c.verdict, c.stationarity, c.primal_feasibility, c.complementarity, c.dual_feasibility,
      c.multipliers_estimated ? "least-squares" : "the solver's", c.active_constraints,
      c.weakly_active, c.null_space_dimension, c.min_reduced_eigenvalue);
}

}  // namespace isac
