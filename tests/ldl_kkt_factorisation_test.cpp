// The project's KKT factorisation (solvers/ldl_kkt) on a battery of symmetric indefinite
// matrices, called through its MA27-convention entry points the way Ipopt's MA27 interface calls
// them (MA27ID, MA27AD, MA27BD with the workspace growth on -3 / -4, MA27CD). On each matrix:
//  - a reported inertia equals the true one, counted from the eigenvalues of the dense matrix
//    (Eigen's SelfAdjointEigenSolver);
//  - a reported "singular" (INFO 3) is a matrix whose smallest |eigenvalue| is at the rounding
//    level of the matrix (<= 1e-9 of its largest);
//  (the eigenvalues are those of the symmetrically equilibrated matrix, which has the same
//  inertia by Sylvester's law);
//  - the solution's normwise backward error |b - A x| / (|A| |x| + |b|) is <= 1e-10, measured
//    here with the dense matrix, independently of the library's own residuals.
// The matrices: equality-constrained KKT systems (zero (2,2) block: zero diagonals), indefinite
// Hessians with and without a positive definite reduced Hessian, zero Hessians, near-singular
// and rank-deficient Jacobians, rows scaled by 1e-8..1e8, Ipopt's augmented system with slacks
// and barrier diagonals from 1e-10 to 1e10, and systems that need 2x2 pivots.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "isac/solvers/ldl_kkt/ldl_kkt.h"

namespace {

// One triangle of a symmetric matrix, 1-based triplets (what Ipopt passes), and its dense copy.
struct Matrix {
  int n = 0;
  std::vector<int> irn, icn;
  std::vector<double> val;
  void add(int i, int j, double v) {  // 0-based; stored in the lower triangle
    irn.push_back(std::max(i, j) + 1);
    icn.push_back(std::min(i, j) + 1);
    val.push_back(v);
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t e = 0; e < val.size(); ++e) {
      const int i = irn[e] - 1, j = icn[e] - 1;
      a(i, j) += val[e];
      if (i != j) a(j, i) += val[e];
    }
    return a;
  }
};

struct Outcome {
  int info = 0;
  int negative = -1;
  std::vector<double> x;
  isac_ldl_kkt_counters delta{};
};

isac_ldl_kkt_counters counters_now() {
  isac_ldl_kkt_counters c{};
  isac_ldl_kkt_thread_counters(&c);
  return c;
}

// As Ipopt's Ma27TSolverInterface: analysis, then the factorisation with the recommended
// workspace times 5, grown to twice the requested size while MA27BD asks for more.
Outcome factor_and_solve(const Matrix& a, const std::vector<double>& b, double u = 1e-8) {
  const isac_ldl_kkt_counters before = counters_now();
  int n = a.n, nz = static_cast<int>(a.val.size());
  int icntl[30];
  double cntl[5];
  isac_ldl_kkt_ma27id(icntl, cntl);
  std::vector<int> ikeep(3 * static_cast<std::size_t>(n)), iw1(2 * static_cast<std::size_t>(n));
  int liw = 2 * nz + 3 * n + 1;
  std::vector<int> iw(static_cast<std::size_t>(liw));
  int nsteps = 0, iflag = 0, info[20];
  double ops = 0.0;
  isac_ldl_kkt_ma27ad(&n, &nz, a.irn.data(), a.icn.data(), iw.data(), &liw, ikeep.data(),
                      iw1.data(), &nsteps, &iflag, icntl, cntl, info, &ops);
  Outcome out;
  out.info = info[0];
  if (info[0] != 0) return out;
  int la = std::max(nz, 5 * info[4]);
  liw = 5 * info[5];
  cntl[0] = u;
  int maxfrt = 0;
  for (int round = 0; round < 10; ++round) {
    std::vector<double> values(static_cast<std::size_t>(la));
    std::copy(a.val.begin(), a.val.end(), values.begin());
    iw.assign(static_cast<std::size_t>(liw), 0);
    isac_ldl_kkt_ma27bd(&n, &nz, a.irn.data(), a.icn.data(), values.data(), &la, iw.data(), &liw,
                        ikeep.data(), &nsteps, &maxfrt, iw1.data(), icntl, cntl, info);
    if (info[0] == -3) {
      liw = 2 * info[1];
      continue;
    }
    if (info[0] == -4) {
      la = 2 * info[1];
      continue;
    }
    out.info = info[0];
    if (info[0] == 0) {
      out.negative = info[14];
      out.x = b;
      std::vector<double> w(static_cast<std::size_t>(maxfrt));
      isac_ldl_kkt_ma27cd(&n, values.data(), &la, iw.data(), &liw, w.data(), &maxfrt, out.x.data(),
                          iw1.data(), &nsteps, icntl, cntl);
    }
    break;
  }
  const isac_ldl_kkt_counters after = counters_now();
  out.delta.factorisations = after.factorisations - before.factorisations;
  out.delta.sparse = after.sparse - before.sparse;
  out.delta.dense = after.dense - before.dense;
  out.delta.singular = after.singular - before.singular;
  out.delta.refused = after.refused - before.refused;
  out.delta.inaccurate_solves = after.inaccurate_solves - before.inaccurate_solves;
  return out;
}

struct Truth {
  int positive = 0, negative = 0, zero = 0;
  double smallest = 0.0, largest = 0.0;  // |eigenvalue|
};
// The inertia from the eigenvalues of D A D, D the symmetric (Ruiz) equilibration of A: the
// same inertia (Sylvester's law, D diagonal and nonsingular), and eigenvalues that a
// normwise-accurate eigensolver resolves even when A's diagonal spans 1e-10..1e10.
Truth true_inertia(Eigen::MatrixXd a) {
  for (int sweep = 0; sweep < 20; ++sweep) {
    Eigen::VectorXd d(a.rows());
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double m = a.row(i).cwiseAbs().maxCoeff();
      d[i] = m > 0.0 ? 1.0 / std::sqrt(m) : 1.0;
    }
    a = d.asDiagonal() * a * d.asDiagonal();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(a, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd l = eig.eigenvalues();
  Truth t;
  t.largest = l.cwiseAbs().maxCoeff();
  t.smallest = l.cwiseAbs().minCoeff();
  // Zero: at the rounding level of a backward-stable eigensolver, n eps |A|.
  const double tol = a.rows() * 2.2e-16 * t.largest;
  for (int i = 0; i < l.size(); ++i) {
    if (std::abs(l[i]) <= tol) {
      ++t.zero;
    } else {
      ++(l[i] < 0 ? t.negative : t.positive);
    }
  }
  return t;
}

double backward_error(const Eigen::MatrixXd& a, const std::vector<double>& x,
                      const std::vector<double>& b) {
  const Eigen::Map<const Eigen::VectorXd> xv(x.data(), static_cast<Eigen::Index>(x.size()));
  const Eigen::Map<const Eigen::VectorXd> bv(b.data(), static_cast<Eigen::Index>(b.size()));
  const double anorm = a.cwiseAbs().rowwise().sum().maxCoeff();
  return (bv - a * xv).lpNorm<Eigen::Infinity>() /
         (anorm * xv.lpNorm<Eigen::Infinity>() + bv.lpNorm<Eigen::Infinity>());
}

// Checks one matrix; `expect_singular` is the truth the test was built with (checked against
// the eigenvalues too). Returns the outcome for further checks.
// `congruent`, when given, is a matrix C with m = S C S for a nonsingular diagonal S: by
// Sylvester's law it has the same inertia, and its eigenvalues resolve it when m's are graded
// beyond what a normwise-accurate eigensolver can tell from zero.
Outcome check(const Matrix& m, const std::string& what, bool expect_singular = false,
              const Matrix* congruent = nullptr) {
  const double u = 1e-8;
  const Eigen::MatrixXd a = m.dense();
  const Truth truth = true_inertia(congruent ? congruent->dense() : a);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::vector<double> b(static_cast<std::size_t>(m.n));
  for (double& v : b) v = normal(rng);
  const Outcome out = factor_and_solve(m, b, u);
  SCOPED_TRACE(what);
  if (expect_singular) {
    EXPECT_GT(truth.zero, 0) << "the test's matrix is not singular: smallest |eig| "
                             << truth.smallest << ", largest " << truth.largest;
    EXPECT_EQ(out.info, 3) << "a singular matrix must be reported singular (INFO 3)";
    return out;
  }
  EXPECT_EQ(truth.zero, 0) << "the test's matrix is singular";
  if (out.info == 3) {
    // Allowed only at the rounding level of the matrix.
    EXPECT_LE(truth.smallest, 1e-9 * truth.largest)
        << "reported singular, but the smallest |eigenvalue| of the equilibrated matrix is "
        << truth.smallest << " (largest " << truth.largest << "); paths: sparse "
        << out.delta.sparse << ", dense " << out.delta.dense;
    return out;
  }
  EXPECT_EQ(out.info, 0);
  EXPECT_EQ(out.negative, truth.negative)
      << "inertia: " << truth.positive << " positive, " << truth.negative << " negative";
  if (!out.x.empty()) {
    EXPECT_LE(backward_error(a, out.x, b), 1e-10)
        << "paths: sparse " << out.delta.sparse << ", dense " << out.delta.dense;
  }
  EXPECT_EQ(out.delta.inaccurate_solves, 0);
  return out;
}

// A random sparse KKT system [H + diag(sigma)  J^T; J  -delta I] with n variables and m
// constraints. `h_scale` < 0 makes H indefinite.
struct KktShape {
  int n = 30, m = 10;
  double density = 0.15;
  double h_diag = 1.0;     // diagonal of H (0: zero diagonals)
  double h_offdiag = 0.3;  // size of H's off-diagonal entries (0: diagonal H)
  double delta = 0.0;      // regularisation of the (2,2) block
  unsigned seed = 1;
};
Matrix kkt(const KktShape& s, std::vector<double> row_scale = {}) {
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), coin(0.0, 1.0);
  Matrix a;
  a.n = s.n + s.m;
  for (int i = 0; i < s.n; ++i) {
    if (s.h_diag != 0.0) a.add(i, i, s.h_diag * (1.0 + 0.5 * unit(rng)));
    for (int j = 0; j < i; ++j) {
      if (s.h_offdiag != 0.0 && coin(rng) < s.density) a.add(i, j, s.h_offdiag * unit(rng));
    }
  }
  for (int r = 0; r < s.m; ++r) {
    const double scale = row_scale.empty() ? 1.0 : row_scale[r];
    // Each row gets a guaranteed entry (full row rank with probability one) and random others.
    a.add(s.n + r, r % s.n, scale * (1.0 + coin(rng)));
    for (int j = 0; j < s.n; ++j) {
      if (j != r % s.n && coin(rng) < s.density) a.add(s.n + r, j, scale * unit(rng));
    }
    a.add(s.n + r, s.n + r, -s.delta);  // Ipopt's pattern always holds the diagonal
  }
  return a;
}

TEST(LdlKktFactorisation, EqualityConstrainedConvexKkt) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Outcome out = check(kkt({.seed = seed}), "convex, seed " + std::to_string(seed));
    EXPECT_EQ(out.negative, 10);
  }
}

TEST(LdlKktFactorisation, IndefiniteHessians) {
  // H indefinite; with enough constraints the reduced Hessian may or may not be definite: the
  // inertia must match the eigenvalues either way.
  for (unsigned seed = 1; seed <= 20; ++seed) {
    check(kkt({.m = 12, .h_diag = -0.5, .h_offdiag = 1.0, .seed = seed}),
          "indefinite H, seed " + std::to_string(seed));
  }
}

TEST(LdlKktFactorisation, ZeroHessianAndZeroDiagonals) {
  // H = 0 (a linear objective): every diagonal of the matrix is zero; as many constraints as
  // variables keeps it nonsingular. Needs 2x2 pivots: no 1x1 order exists.
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const Outcome out =
        check(kkt({.n = 20, .m = 20, .h_diag = 0.0, .h_offdiag = 0.0, .seed = seed}),
              "zero H, seed " + std::to_string(seed));
    EXPECT_EQ(out.negative, 20);
    EXPECT_EQ(out.delta.dense, 1) << "the delayed pivots' Schur complement needs Bunch-Kaufman";
  }
  // A few zero diagonals in H (variables that enter only linearly).
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Matrix a = kkt({.seed = seed});
    Matrix b;
    b.n = a.n;
    for (std::size_t e = 0; e < a.val.size(); ++e) {
      const bool zeroed = a.irn[e] == a.icn[e] && a.irn[e] <= 30 && a.irn[e] % 3 == 0;
      b.add(a.irn[e] - 1, a.icn[e] - 1, zeroed ? 0.0 : a.val[e]);
    }
    check(b, "some zero diagonals in H, seed " + std::to_string(seed));
  }
}

TEST(LdlKktFactorisation, NearSingularJacobian) {
  // Two constraint rows differ by 1e-7 (relative): nonsingular, the inertia still (n, m).
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Matrix a = kkt({.seed = seed});
    Matrix b = a;
    std::vector<std::pair<int, double>> row0;
    for (std::size_t e = 0; e < a.val.size(); ++e) {
      if (a.irn[e] == 31 && a.icn[e] <= 30) row0.push_back({a.icn[e] - 1, a.val[e]});
    }
    // Replace row 39 (the last constraint) by row 30's entries, perturbed by 1e-7.
    Matrix c;
    c.n = a.n;
    for (std::size_t e = 0; e < a.val.size(); ++e) {
      if (a.irn[e] == 40 && a.icn[e] <= 30) continue;
      c.add(a.irn[e] - 1, a.icn[e] - 1, a.val[e]);
    }
    for (const auto& [j, v] : row0) c.add(39, j, v * (1.0 + 1e-7 * (j + 1)));
    const Outcome out = check(c, "near-singular J, seed " + std::to_string(seed));
    if (out.info == 0) {
      EXPECT_EQ(out.negative, 10);
    }
  }
}

TEST(LdlKktFactorisation, RankDeficientJacobianIsSingular) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Matrix a = kkt({.seed = seed});
    Matrix c;
    c.n = a.n;
    std::vector<std::pair<int, double>> row0;
    for (std::size_t e = 0; e < a.val.size(); ++e) {
      if (a.irn[e] == 31 && a.icn[e] <= 30) row0.push_back({a.icn[e] - 1, a.val[e]});
    }
    for (std::size_t e = 0; e < a.val.size(); ++e) {
      if (a.irn[e] == 40 && a.icn[e] <= 30) continue;
      c.add(a.irn[e] - 1, a.icn[e] - 1, a.val[e]);
    }
    for (const auto& [j, v] : row0) c.add(39, j, 2.0 * v);  // row 39 = 2 x row 30
    check(c, "rank-deficient J, seed " + std::to_string(seed), true);
    // Ipopt's answer to a singular matrix: delta_c > 0 makes it nonsingular again, inertia
    // (n, m).
    Matrix r = c;
    for (int i = 30; i < 40; ++i) r.add(i, i, -1e-8);
    const Outcome out = check(r, "rank-deficient J + delta_c, seed " + std::to_string(seed));
    if (out.info == 0) {
      EXPECT_EQ(out.negative, 10);
    }
  }
}

TEST(LdlKktFactorisation, BadlyScaledRows) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::vector<double> scale(10);
    for (int r = 0; r < 10; ++r) scale[r] = std::pow(10.0, -8.0 + 16.0 * r / 9.0);
    const Matrix unscaled = kkt({.seed = seed});
    const Outcome out = check(kkt({.seed = seed}, scale),
                              "scaled rows, seed " + std::to_string(seed), false, &unscaled);
    if (out.info == 0) {
      EXPECT_EQ(out.negative, 10);
    }
  }
}

// Ipopt's augmented system: [W + Sx, 0, Jc^T, Jd^T; 0, Ss, 0, -I; Jc, 0, -dc, 0; Jd, -I, 0, 0]
// with barrier diagonals Sx, Ss spread over 1e-10..1e10 (active and inactive bounds near the
// end of an interior-point solve).
Matrix augmented(int n, int mc, int md, unsigned seed, double w_shift) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), coin(0.0, 1.0);
  std::uniform_real_distribution<double> exponent(-10.0, 10.0);
  Matrix a;
  a.n = n + md + mc + md;
  for (int i = 0; i < n; ++i) {
    a.add(i, i, w_shift + unit(rng) + (coin(rng) < 0.5 ? std::pow(10.0, exponent(rng)) : 0.0));
    for (int j = 0; j < i; ++j) {
      if (coin(rng) < 0.1) a.add(i, j, unit(rng));
    }
  }
  for (int s = 0; s < md; ++s) a.add(n + s, n + s, std::pow(10.0, exponent(rng)));
  const int c0 = n + md, d0 = n + md + mc;
  for (int r = 0; r < mc; ++r) {
    a.add(c0 + r, r % n, 1.0 + coin(rng));
    for (int j = 0; j < n; ++j) {
      if (j != r % n && coin(rng) < 0.1) a.add(c0 + r, j, unit(rng));
    }
    a.add(c0 + r, c0 + r, 0.0);
  }
  for (int r = 0; r < md; ++r) {
    for (int j = 0; j < n; ++j) {
      if (coin(rng) < 0.1) a.add(d0 + r, j, unit(rng));
    }
    a.add(d0 + r, n + r, -1.0);
    a.add(d0 + r, d0 + r, 0.0);
  }
  return a;
}

TEST(LdlKktFactorisation, IpoptAugmentedSystemsWithExtremeBarrierDiagonals) {
  int solved = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    for (const double shift : {2.0, -1.0}) {
      const Outcome out =
          check(augmented(60, 15, 40, seed, shift),
                "augmented, seed " + std::to_string(seed) + ", W shift " + std::to_string(shift));
      solved += out.info == 0;
    }
  }
  EXPECT_GE(solved, 50);  // of 60: a singular verdict is allowed only at the rounding level
}

TEST(LdlKktFactorisation, TwoByTwoPivotsAndTinyDiagonals) {
  // [[e, 1], [1, e]] blocks with e = 1e-12: a 1x1 pivot e would have a multiplier 1e12 > 1/u, so
  // the static order is refused for them and Bunch-Kaufman pairs them. Inertia: one positive,
  // one negative per block.
  Matrix a;
  a.n = 40;
  for (int k = 0; k < 20; ++k) {
    a.add(2 * k, 2 * k, 1e-12);
    a.add(2 * k + 1, 2 * k + 1, 1e-12);
    a.add(2 * k + 1, 2 * k, 1.0);
    if (k > 0) a.add(2 * k, 2 * k - 2, 0.25);
  }
  const Outcome out = check(a, "2x2 blocks");
  EXPECT_EQ(out.negative, 20);
  EXPECT_EQ(out.delta.dense, 1);
}

TEST(LdlKktFactorisation, ExactlySingularAndZeroRows) {
  Matrix a = kkt({.seed = 3});
  a.n += 1;  // one more row and column, all zero (a variable that appears nowhere)
  a.add(a.n - 1, a.n - 1, 0.0);
  check(a, "a zero row", true);
}

TEST(LdlKktFactorisation, TooLargeForTheDenseBlockIsRefusedNotGuessed) {
  // 600 pairs of [[0, 1], [1, 0]]: no 1x1 pivot is acceptable anywhere, so all 1200 rows are
  // delayed, more than the dense limit (1000): the factorisation is refused (INFO -5), and Ipopt
  // hands the solve to MUMPS, instead of a guessed inertia.
  Matrix a;
  a.n = 1200;
  for (int k = 0; k < 600; ++k) {
    a.add(2 * k, 2 * k, 0.0);
    a.add(2 * k + 1, 2 * k + 1, 0.0);
    a.add(2 * k + 1, 2 * k, 1.0);
  }
  const Outcome out = factor_and_solve(a, std::vector<double>(1200, 1.0));
  EXPECT_EQ(out.info, -5);
  EXPECT_EQ(out.delta.refused, 1);
}

TEST(LdlKktFactorisation, SystemsBeyondTheDenseLimitAreFactorised) {
  // An equality-constrained system of 1200 rows (beyond the dense limit of 1000): the sparse
  // order with the few delayed pivots' Schur complement factorises it, with the true inertia.
  const Matrix a = kkt({.n = 900, .m = 300, .density = 0.004, .seed = 5});
  const Outcome out = check(a, "n = 1200");
  EXPECT_EQ(out.negative, 300);
  EXPECT_EQ(out.delta.refused, 0);
}

TEST(LdlKktFactorisation, BadIndicesAreRejectedAsMa27Does) {
  Matrix a;
  a.n = 3;
  a.add(0, 0, 1.0);
  a.irn.push_back(5);  // row 5 of a 3 x 3 matrix
  a.icn.push_back(1);
  a.val.push_back(1.0);
  EXPECT_EQ(factor_and_solve(a, {1.0, 1.0, 1.0}).info, 1);
}

}  // namespace
