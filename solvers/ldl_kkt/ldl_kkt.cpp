// The project's factorisation of Ipopt's KKT systems (contract: ldl_kkt.h).
//
// Why: at the sizes of a stage solve (KKT systems of 100-250 rows) MUMPS 5.5 spends most of its
// time on per-call bookkeeping (dmumps_compute_memory_save, workspace allocation): ~60% of an SCA
// stage solve (docs/PERFORMANCE.md). A sparse LDL^T in a fill-reducing order costs a few
// microseconds there. What Ipopt needs from it besides the solution is the inertia (the number
// of negative eigenvalues), read from the signs of D (Sylvester's law of inertia); that count is
// only as good as the factorisation is stable, so no pivot is used that cannot be vouched for.
//
// The method: a two-level symmetric indefinite LDL^T of P A P^T,
//
//     [A11 A12]   [L11  0] [D1  0] [L11^T L21^T]
//     [A21 A22] = [L21  I] [ 0  S] [ 0      I  ],   S = A22 - L21 D1 L21^T,
//
// 1. A11: the accepted pivots, in SuiteSparse's AMD order (MA27AD) adjusted to the values
//    (MA27BD: a row whose diagonal fails |a_jj| > u max_i |a_ij|, the zero diagonal of an
//    equality constraint's row, waits until a neighbour has been eliminated), factorised by
//    SuiteSparse's LDL with 1x1 pivots (Davis 2005). A pivot is accepted when every multiplier
//    of its column, in L11 and in L21, satisfies |l_ij| <= 1/u and it is above its rounding
//    level: MA27's own threshold test with u = CNTL(1) (Ipopt's ma27_pivtol), so element growth
//    is bounded by (1 + 1/u) per step as in MA27, without a pivot search.
// 2. A22 / S: the delayed pivots (those that failed the test; they are moved behind all others
//    and the factorisation is repeated, at most kAttempts times), whose Schur complement S is
//    factorised densely by Bunch-Kaufman (LAPACK dsytrf: 1x1 and 2x2 pivots, growth bounded
//    whatever the values). This is MA27's treatment of delayed pivots with one dense root front.
//    When nothing passes (or in the last attempt), S is all of A. At most kDenseLimit delayed
//    pivots: beyond, the factorisation is refused (INFO -5): Ipopt stops with
//    Error_In_Step_Computation and IpoptSolver solves again with MUMPS (ipopt_solver.hpp).
//
// Inertia: the negative pivots of D1 plus the negative eigenvalues of S's 1x1 and 2x2 blocks
// (Haynsworth's inertia additivity: In(A) = In(A11) + In(S)). A pivot at its rounding level
// (|d_k| <= n eps s_k, s_k the size of the terms whose sum is d_k) is not accepted in A11; in S
// it makes the matrix singular (INFO 3): its sign is not determined by the data, so no inertia
// is reported, and Ipopt regularises (delta_c, delta_w) as for MA27's singular matrices.
//
// Solves (MA27CD) are refined against the matrix itself (the residual over the triplets,
// corrections with the factor) to a normwise backward error |b - A x| / (|A| |x| + |b|)
// (infinity norms) of 1e-14 when reachable; a solve left above 1e-10 is counted per thread, and
// IpoptSolver retries a "successful" solve with MUMPS when its final factorisation had one.
//
// State between the calls lives in the arrays Ipopt owns, as MA27 keeps it: MA27AD stores the
// AMD order in IKEEP; MA27BD stores |A|, D1, L11, Y = L11^-1 A12 and S's factor in A after the NZ
// values, and the order, L11's pattern, S's pivots and a copy of the triplets' indices (for the
// residuals) in IW. No global state: the calls are reentrant.
#include "isac/solvers/ldl_kkt/ldl_kkt.h"

extern "C" {  // SuiteSparse's C headers (ldl.h has no extern "C" of its own)
#include <amd.h>
#include <ldl.h>

// LAPACK / BLAS (Fortran calling convention).
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
            const double* beta, double* c, const int* ldc);
}

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace {

constexpr int kMagic = 0x1d127c;
// IW: [magic, N, NZ, n1, lnz, m, nj, P (N), Lp (n1 + 1), Li (lnz), IPIV (m), IRN (NZ), ICN (NZ),
//      J (nj <= n1)].
// A:  [values (NZ), |A|_inf, D1 (n1), Lx (lnz), S's factor (m x m), E (m), Y (nj x m)], Y's rows
// the nj rows J of L11^-1 A12 that are not zero.
constexpr int kHeader = 7;
// The largest dense block: dsytrf with the reference BLAS takes 1.2 ms at N = 250 and 69 ms at
// N = 1000 on the 2-core machine of docs/PERFORMANCE.md.
constexpr int kDenseLimit = 1000;
// Orders tried (each delays the failed pivots of the last); the last one is dense throughout.
constexpr int kAttempts = 8;
constexpr int kMaxRefinements = 4;
constexpr double kTargetBackwardError = 1e-14;
constexpr double kInaccurate = ISAC_LDL_KKT_DEFAULT_INACCURATE_ABOVE;
constexpr double kEps = std::numeric_limits<double>::epsilon();

thread_local isac_ldl_kkt_counters counters{};
thread_local double inaccurate_above = kInaccurate;  // isac_ldl_kkt_set_inaccurate_above

// The full symmetric pattern (both triangles, duplicates kept) of the triplets, 0-based, in
// compressed columns; with `values`, their values. False for an index out of range.
bool compress(int n, int nz, const int* irn, const int* icn, const double* values,
              std::vector<int>& ap, std::vector<int>& ai, std::vector<double>* ax) {
  ap.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int e = 0; e < nz; ++e) {
    const int i = irn[e] - 1, j = icn[e] - 1;
    if (i < 0 || j < 0 || i >= n || j >= n) return false;
    ++ap[j + 1];
    if (i != j) ++ap[i + 1];
  }
  for (int j = 0; j < n; ++j) ap[j + 1] += ap[j];
  ai.resize(static_cast<std::size_t>(ap[n]));
  if (ax) ax->resize(ai.size());
  std::vector<int> next(ap.begin(), ap.end() - 1);
  for (int e = 0; e < nz; ++e) {
    const int i = irn[e] - 1, j = icn[e] - 1;
    const int p = next[j]++;
    ai[p] = i;
    if (ax) (*ax)[p] = values[e];
    if (i != j) {
      const int q = next[i]++;
      ai[q] = j;
      if (ax) (*ax)[q] = values[e];
    }
  }
  return true;
}

// The order `order` (count nodes) adjusted to the values, into `out`: a node that fails the
// threshold test on its diagonal waits until a neighbour has been eliminated (fill then gives it
// a nonzero diagonal); those that never get such a neighbour come last. `candidate` marks the
// nodes of `order` (the others are delayed: they are not eliminated before any of these).
// Returns how many come before those last ones (which MA27BD delays at once: each would fail).
int defer_weak_pivots(const std::vector<int>& ap, const std::vector<int>& ai,
                      const std::vector<double>& diag, const std::vector<double>& column_max,
                      double u, const int* order, int count, const std::vector<char>& candidate,
                      int* out) {
  const std::size_t n = diag.size();
  thread_local std::vector<char> placed, waiting;
  thread_local std::vector<int> ready;
  placed.assign(n, 0);
  waiting.assign(n, 0);
  int k = 0;
  const auto place = [&](int first) {
    ready.assign(1, first);
    while (!ready.empty()) {
      const int j = ready.back();
      ready.pop_back();
      if (placed[j]) continue;
      placed[j] = 1;
      waiting[j] = 0;
      out[k++] = j;
      for (int p = ap[j]; p < ap[j + 1]; ++p) {
        if (waiting[ai[p]]) ready.push_back(ai[p]);
      }
    }
  };
  for (int t = 0; t < count; ++t) {
    const int j = order[t];
    if (placed[j] || !candidate[j]) continue;
    const bool weak = !(std::abs(diag[j]) > u * column_max[j]);
    bool neighbour_done = false;
    for (int p = ap[j]; p < ap[j + 1] && weak && !neighbour_done; ++p) {
      neighbour_done = ai[p] != j && placed[ai[p]];
    }
    if (weak && !neighbour_done) {
      waiting[j] = 1;
    } else {
      place(j);
    }
  }
  const int normal = k;
  for (int t = 0; t < count; ++t) {
    if (!placed[order[t]] && candidate[order[t]]) place(order[t]);
  }
  return normal;
}

struct Scratch {
  std::vector<int> ap, ai, lp, parent, lnz, flag, pattern, pinv, perm, next;
  std::vector<char> bad, candidate;
  std::vector<double> ax, y, diag, column_max, work, x, r, dx, base;
};
thread_local Scratch scratch;

// Inertia of a dense Bunch-Kaufman factor of order m (lower, column-major: LAPACK's D and L in
// F, with IPIV) of an equilibrated matrix (entries and rounding errors <= 1). False when a
// pivot, or the smaller eigenvalue of a 2x2 block, is at the rounding level n eps (singular).
bool dense_inertia(int m, int n, const double* f, const int* ipiv, int& negative) {
  const auto at = [&](int i, int j) { return f[i + static_cast<long>(j) * m]; };
  const double tiny = n * kEps;
  negative = 0;
  for (int k = 0; k < m; ++k) {
    if (ipiv[k] > 0) {
      const double d = at(k, k);
      if (!std::isfinite(d) || !(std::abs(d) > tiny)) return false;
      negative += d < 0.0;
    } else {
      const double a = at(k, k), b = at(k + 1, k), c = at(k + 1, k + 1);
      const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
      const double l1 = mean - radius, l2 = mean + radius;  // the block's eigenvalues
      if (!std::isfinite(l1) || !std::isfinite(l2)) return false;
      if (!(std::min(std::abs(l1), std::abs(l2)) > tiny)) return false;
      negative += (l1 < 0.0) + (l2 < 0.0);
      ++k;
    }
  }
  return true;
}

// The parts of the factor in A and IW.
struct Factor {
  int n, nz, n1, lnz, m, nj;
  const int *perm, *lp, *li, *ipiv, *irn, *icn, *rows;
  const double *anorm, *d, *lx, *y, *sf, *ss;
};
Factor view(const double* a, const int* iw) {
  Factor f{};
  f.n = iw[1];
  f.nz = iw[2];
  f.n1 = iw[3];
  f.lnz = iw[4];
  f.m = iw[5];
  f.nj = iw[6];
  f.perm = iw + kHeader;
  f.lp = f.perm + f.n;
  f.li = f.lp + f.n1 + 1;
  f.ipiv = f.li + f.lnz;
  f.irn = f.ipiv + f.m;
  f.icn = f.irn + f.nz;
  f.rows = f.icn + f.nz;
  f.anorm = a + f.nz;
  f.d = f.anorm + 1;
  f.lx = f.d + f.n1;
  f.sf = f.lx + f.lnz;
  f.ss = f.sf + static_cast<long>(f.m) * f.m;
  f.y = f.ss + f.m;
  return f;
}

// x := A^-1 x with the factor (w: n entries of work space).
void apply_factor(const Factor& f, double* x, double* w) {
  const int n = f.n, n1 = f.n1, m = f.m;
  auto* lp = const_cast<int*>(f.lp);
  auto* li = const_cast<int*>(f.li);
  auto* lx = const_cast<double*>(f.lx);
  ldl_perm(n, w, x, const_cast<int*>(f.perm));
  ldl_lsolve(n1, w, lp, li, lx);  // w1 = L11^-1 b1
  double* w2 = w + n1;
  const int nj = f.nj;
  for (int t = 0; t < m; ++t) {  // w2 = b2 - L21 w1 = b2 - Y^T D1^-1 w1
    const double* yt = f.y + static_cast<long>(t) * nj;
    double sum = 0.0;
    for (int q = 0; q < nj; ++q) sum += yt[q] * w[f.rows[q]] / f.d[f.rows[q]];
    w2[t] -= sum;
  }
  ldl_dsolve(n1, w, const_cast<double*>(f.d));  // v1 = D1^-1 w1
  if (m > 0) {                                  // v2 = S^-1 w2 = E (E S E)^-1 E w2
    const int one = 1;
    int info = 0;
    for (int t = 0; t < m; ++t) w2[t] *= f.ss[t];
    dsytrs_("L", &m, &one, f.sf, &m, f.ipiv, w2, &m, &info);
    for (int t = 0; t < m; ++t) w2[t] *= f.ss[t];
  }
  for (int t = 0; t < m; ++t) {  // v1 -= L21^T v2 = D1^-1 Y v2
    const double* yt = f.y + static_cast<long>(t) * nj;
    const double v = w2[t];
    if (v == 0.0) continue;
    for (int q = 0; q < nj; ++q) w[f.rows[q]] -= yt[q] * v / f.d[f.rows[q]];
  }
  ldl_ltsolve(n1, w, lp, li, lx);  // x1 = L11^-T v1
  ldl_permt(n, x, w, const_cast<int*>(f.perm));
}

}  // namespace

extern "C" {

int isac_ldl_kkt_version() { return 3; }

void isac_ldl_kkt_thread_counters(isac_ldl_kkt_counters* out) {
  if (out) *out = counters;
}

double isac_ldl_kkt_set_inaccurate_above(double limit) {
  const double previous = inaccurate_above;
  if (limit > 0.0) inaccurate_above = limit;  // NaN and <= 0 are ignored
  return previous;
}

// Controls: ICNTL(1..30) unused, CNTL(1) the threshold u (Ipopt overwrites it with ma27_pivtol
// before every factorisation).
void isac_ldl_kkt_ma27id(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 1e-8;
}

void isac_ldl_kkt_ma27ad(int* n_, int* nz_, const int* irn, const int* icn, int* /*iw*/,
                         int* /*liw*/, int* ikeep, int* /*iw1*/, int* nsteps, int* iflag,
                         int* /*icntl*/, double* /*cntl*/, int* info, double* ops) {
  const int n = *n_, nz = *nz_;
  std::fill(info, info + 20, 0);
  *iflag = 0;
  Scratch& s = scratch;
  if (n < 1 || nz < 0 || !compress(n, nz, irn, icn, nullptr, s.ap, s.ai, nullptr)) {
    info[0] = 1;  // MA27: an index out of range
    return;
  }
  double control[AMD_CONTROL], amd_info[AMD_INFO];
  amd_defaults(control);
  const int status = amd_order(n, s.ap.data(), s.ai.data(), ikeep, control, amd_info);
  if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) {
    info[0] = -1;
    return;
  }
  // The factor's size in the AMD order with nothing delayed (MA27BD asks for more if needed).
  s.pinv.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) s.pinv[ikeep[k]] = k;
  s.lp.resize(static_cast<std::size_t>(n) + 1);
  s.parent.resize(static_cast<std::size_t>(n));
  s.lnz.resize(static_cast<std::size_t>(n));
  s.flag.resize(static_cast<std::size_t>(n));
  ldl_symbolic(n, s.ap.data(), s.ai.data(), s.lp.data(), s.parent.data(), s.lnz.data(),
               s.flag.data(), ikeep, s.pinv.data());
  const int l = s.lp[n];
  *nsteps = 1;
  info[4] = nz + 1 + n + l;                    // NRLNEC
  info[5] = kHeader + 2 * n + 1 + l + 2 * nz;  // NIRNEC
  double flops = 0.0;
  for (int k = 0; k < n; ++k) flops += static_cast<double>(s.lnz[k]) * (s.lnz[k] + 2);
  *ops = flops;
}

void isac_ldl_kkt_ma27bd(int* n_, int* nz_, const int* irn, const int* icn, double* a, int* la,
                         int* iw, int* liw, int* ikeep, int* /*nsteps*/, int* maxfrt, int* /*iw1*/,
                         int* /*icntl*/, double* cntl, int* info) {
  const int n = *n_, nz = *nz_;
  std::fill(info, info + 20, 0);
  Scratch& s = scratch;
  if (!compress(n, nz, irn, icn, a, s.ap, s.ai, &s.ax)) {
    info[0] = 1;
    return;
  }
  iw[0] = 0;  // no usable factor until one is accepted
  *maxfrt = n;
  const double u = std::min(std::max(cntl[0], 1e-12), 0.5);
  const double bound = 1.0 / u;
  // Diagonal (duplicates summed), the largest entry of each column, and |A|_inf.
  s.diag.assign(static_cast<std::size_t>(n), 0.0);
  s.column_max.assign(static_cast<std::size_t>(n), 0.0);
  double anorm = 0.0;
  for (int j = 0; j < n; ++j) {
    double sum = 0.0;  // of column j = of row j (symmetric)
    for (int p = s.ap[j]; p < s.ap[j + 1]; ++p) {
      if (s.ai[p] == j) s.diag[j] += s.ax[p];
      s.column_max[j] = std::max(s.column_max[j], std::abs(s.ax[p]));
      sum += std::abs(s.ax[p]);
    }
    s.column_max[j] = std::max(s.column_max[j], std::abs(s.diag[j]));
    anorm = std::max(anorm, sum);
  }
  if (!std::isfinite(anorm)) {
    info[0] = -5;  // Ipopt checks its values first; this is a matrix no factor can serve
    return;
  }
  s.perm.resize(static_cast<std::size_t>(n));
  s.candidate.assign(static_cast<std::size_t>(n), 1);
  int n1 = defer_weak_pivots(s.ap, s.ai, s.diag, s.column_max, u, ikeep, n, s.candidate,
                             s.perm.data());  // the leading part of perm; perm[n1..n) delayed
  s.pinv.resize(static_cast<std::size_t>(n));
  s.lp.resize(static_cast<std::size_t>(n) + 1);
  s.parent.resize(static_cast<std::size_t>(n));
  s.lnz.resize(static_cast<std::size_t>(n));
  s.flag.resize(static_cast<std::size_t>(n));
  s.y.resize(static_cast<std::size_t>(n));
  s.pattern.resize(static_cast<std::size_t>(n));
  s.bad.assign(static_cast<std::size_t>(n), 0);
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    // The last attempt: Bunch-Kaufman throughout, when the matrix is small enough.
    if (attempt == kAttempts - 1 && n <= kDenseLimit) n1 = 0;
    const int m = n - n1;
    if (m > kDenseLimit) {
      info[0] = -5;
      ++counters.refused;
      ++counters.factorisations;
      return;
    }
    for (int k = 0; k < n; ++k) s.pinv[s.perm[k]] = k;
    // The leading block: LDL looks only at entries whose rows come before the current pivot's,
    // so an order of n1 pivots factorises A11 and ignores the delayed rows.
    ldl_symbolic(n1, s.ap.data(), s.ai.data(), s.lp.data(), s.parent.data(), s.lnz.data(),
                 s.flag.data(), s.perm.data(), s.pinv.data());
    const int l = s.lp[n1];
    const long need_iw = kHeader + n + (n1 + 1L) + l + m + 2L * nz + n1;
    const long need_a = nz + 1L + n1 + l + static_cast<long>(n1) * m + static_cast<long>(m) * m + m;
    if (*liw < need_iw || *la < need_a) {
      info[0] = *liw < need_iw ? -3 : -4;
      info[1] = static_cast<int>(*liw < need_iw ? need_iw : need_a);
      return;
    }
    iw[1] = n;
    iw[2] = nz;
    iw[3] = n1;
    iw[4] = l;
    iw[5] = m;
    iw[6] = n1;  // Y's rows until they are compacted
    std::copy(s.perm.begin(), s.perm.end(), iw + kHeader);
    std::copy(s.lp.begin(), s.lp.begin() + n1 + 1, iw + kHeader + n);
    a[nz] = anorm;
    const Factor f = view(a, iw);
    auto* d = const_cast<double*>(f.d);
    auto* lx = const_cast<double*>(f.lx);
    auto* li = const_cast<int*>(f.li);
    const int done = ldl_numeric(n1, s.ap.data(), s.ai.data(), s.ax.data(), s.lp.data(),
                                 s.parent.data(), s.lnz.data(), li, lx, d, s.y.data(),
                                 s.pattern.data(), s.flag.data(), s.perm.data(), s.pinv.data());
    // Failed pivots of A11: a multiplier above 1/u in their column (NaN too), or a pivot at its
    // rounding level: |d_k| <= n eps s_k, s_k = |a_kk| + sum_j l_kj^2 |d_j|. (LDL computes L
    // by rows: when it stops at a zero pivot, column j holds its first Lnz[j] entries only.)
    std::fill(s.bad.begin(), s.bad.end(), 0);
    std::fill(s.y.begin(), s.y.end(), 0.0);
    for (int j = 0; j < done; ++j) {
      for (int p = s.lp[j]; p < s.lp[j] + s.lnz[j]; ++p) {
        if (!(std::abs(lx[p]) <= bound)) s.bad[j] = 1;
        s.y[li[p]] += lx[p] * lx[p] * std::abs(d[j]);
      }
    }
    int failed = 0;
    for (int k = 0; k < n1; ++k) {
      const double scale = s.y[k] + std::abs(s.diag[s.perm[k]]);
      if (k >= done || !std::isfinite(d[k]) || !(std::abs(d[k]) > n * kEps * scale)) s.bad[k] = 1;
      failed += s.bad[k];
      if (k == done) break;  // nothing after a zero pivot was computed
    }
    // Y = L11^-1 A12 (column t for the delayed row perm[n1 + t]), its multipliers
    // L21 = Y^T D1^-1 checked against 1/u, and S = A22 - Y^T D1^-1 Y.
    auto* yv = const_cast<double*>(f.y);
    auto* sf = const_cast<double*>(f.sf);
    if (!failed && m > 0) {
      std::fill(sf, sf + static_cast<long>(m) * m, 0.0);
      s.base.assign(static_cast<std::size_t>(m), 0.0);
      for (int t = 0; t < m; ++t) {
        double* yt = yv + static_cast<long>(t) * n1;
        std::fill(yt, yt + n1, 0.0);
        const int b = s.perm[n1 + t];
        for (int p = s.ap[b]; p < s.ap[b + 1]; ++p) {
          const int k = s.pinv[s.ai[p]];
          if (k < n1) {
            yt[k] += s.ax[p];
          } else {
            sf[(k - n1) + static_cast<long>(t) * m] += s.ax[p];
          }
        }
        ldl_lsolve(n1, yt, s.lp.data(), li, lx);
        double terms = 0.0;
        for (int j = 0; j < n1; ++j) {
          if (!(std::abs(yt[j]) <= bound * std::abs(d[j]))) {
            s.bad[j] = 1;
            ++failed;
          }
          terms += yt[j] * yt[j] / std::abs(d[j]);
        }
        s.base[t] = s.column_max[b] + terms;
      }
      if (!failed) {
        // Y keeps its nonzero rows J only (in place: row q of column t moves to an earlier
        // place); then S -= Y^T W with W = D1^-1 Y over those rows.
        auto* rows = const_cast<int*>(f.rows);
        int nj = 0;
        for (int j = 0; j < n1; ++j) {
          bool nonzero = false;
          for (int t = 0; t < m && !nonzero; ++t)
            nonzero = yv[j + static_cast<long>(t) * n1] != 0.0;
          if (nonzero) rows[nj++] = j;
        }
        for (int t = 0; t < m; ++t) {
          for (int q = 0; q < nj; ++q) {
            yv[q + static_cast<long>(t) * nj] = yv[rows[q] + static_cast<long>(t) * n1];
          }
        }
        iw[6] = nj;
        if (nj > 0) {
          s.work.resize(static_cast<std::size_t>(nj) * m);
          for (int t = 0; t < m; ++t) {
            for (int q = 0; q < nj; ++q) {
              s.work[q + static_cast<std::size_t>(t) * nj] =
                  yv[q + static_cast<long>(t) * nj] / d[rows[q]];
            }
          }
          const double minus_one = -1.0, one = 1.0;
          dgemm_("T", "N", &m, &m, &nj, &minus_one, yv, &nj, s.work.data(), &nj, &one, sf, &m);
        }
      }
    }
    if (failed) {
      // Delay the failed pivots behind all others; the accepted ones keep their order, adjusted
      // again so that no weak diagonal comes before its first neighbour (a delayed neighbour
      // no longer counts).
      s.next.clear();
      for (int k = 0; k < n1; ++k) {
        if (!s.bad[k]) s.next.push_back(s.perm[k]);
      }
      const int kept = static_cast<int>(s.next.size());
      for (int k = 0; k < n1; ++k) {
        if (s.bad[k]) s.next.push_back(s.perm[k]);
      }
      for (int k = n1; k < n; ++k) s.next.push_back(s.perm[k]);
      std::fill(s.candidate.begin(), s.candidate.end(), 0);
      for (int k = 0; k < kept; ++k) s.candidate[s.next[k]] = 1;
      n1 = defer_weak_pivots(s.ap, s.ai, s.diag, s.column_max, u, s.next.data(), kept, s.candidate,
                             s.perm.data());
      std::copy(s.next.begin() + kept, s.next.end(), s.perm.begin() + kept);
      continue;
    }
    int negative = 0;
    for (int k = 0; k < n1; ++k) negative += d[k] < 0.0;
    if (m > 0) {
      // S's factor is that of E S E, E = diag(1 / sqrt(max(max_j |s_tj|, base_t))): the same
      // inertia (Sylvester), entries <= 1, and the rounding errors of forming S (<= eps times
      // the terms that cancelled, base_t on the diagonal and, by Cauchy-Schwarz, at most
      // sqrt(base_t base_r) off it) <= eps: so n eps is the rounding level of every pivot,
      // however the rows of the matrix are graded.
      auto* ss = const_cast<double*>(f.ss);
      if (n1 == 0) {  // S = A: the rows' own sizes
        for (int t = 0; t < m; ++t) s.base[t] = s.column_max[s.perm[t]];
      }
      for (int t = 0; t < m; ++t) {
        double big = s.base[t];
        for (int r = 0; r < m; ++r) big = std::max(big, std::abs(sf[r + static_cast<long>(t) * m]));
        ss[t] = (big > 0.0 && std::isfinite(big) ? 1.0 / std::sqrt(big) : 1.0);
      }
      for (int t = 0; t < m; ++t) {
        for (int r = 0; r < m; ++r) sf[r + static_cast<long>(t) * m] *= ss[r] * ss[t];
      }
      int lapack_info = 0, negative_s = 0;
      const int lwork = 64 * m;
      s.work.resize(static_cast<std::size_t>(lwork));
      auto* ipiv = const_cast<int*>(f.ipiv);
      dsytrf_("L", &m, sf, &m, ipiv, s.work.data(), &lwork, &lapack_info);
      if (lapack_info < 0 || !dense_inertia(m, n, sf, ipiv, negative_s)) {
        info[0] = 3;
        ++counters.singular;
        ++counters.factorisations;
        counters.last_inaccurate = 0;
        return;
      }
      negative += negative_s;
    }
    std::copy(irn, irn + nz, const_cast<int*>(f.irn));
    std::copy(icn, icn + nz, const_cast<int*>(f.icn));
    iw[0] = kMagic;
    info[14] = negative;
    ++counters.factorisations;
    ++(m == 0 ? counters.sparse : counters.dense);
    counters.last_inaccurate = 0;
    return;
  }
  // Too large for a dense factorisation, and the delays did not settle in kAttempts orders.
  info[0] = -5;
  ++counters.refused;
  ++counters.factorisations;
}

void isac_ldl_kkt_ma27cd(int* n_, double* a, int* /*la*/, int* iw, int* /*liw*/, double* w,
                         int* /*maxfrt*/, double* rhs, int* /*iw1*/, int* /*nsteps*/,
                         int* /*icntl*/, double* /*cntl*/) {
  const int n = *n_;
  ++counters.solves;
  if (iw[0] != kMagic || iw[1] != n) {
    std::fill(rhs, rhs + n, std::nan(""));  // no factor: Ipopt's residual check rejects it
    ++counters.inaccurate_solves;
    ++counters.last_inaccurate;
    return;
  }
  const Factor f = view(a, iw);
  Scratch& s = scratch;
  s.x.assign(rhs, rhs + n);  // b
  s.r.resize(static_cast<std::size_t>(n));
  s.dx.assign(static_cast<std::size_t>(n), 0.0);
  apply_factor(f, rhs, w);  // rhs now holds x
  double bnorm = 0.0;
  for (int i = 0; i < n; ++i) bnorm = std::max(bnorm, std::abs(s.x[i]));
  double best = std::numeric_limits<double>::infinity();
  for (int step = 0;; ++step) {
    // r = b - A x over the triplets (one triangle of a symmetric matrix).
    std::copy(s.x.begin(), s.x.end(), s.r.begin());
    for (int e = 0; e < f.nz; ++e) {
      const int i = f.irn[e] - 1, j = f.icn[e] - 1;
      s.r[i] -= a[e] * rhs[j];
      if (i != j) s.r[j] -= a[e] * rhs[i];
    }
    double rnorm = 0.0, xnorm = 0.0;
    for (int i = 0; i < n; ++i) {
      rnorm = std::max(rnorm, std::abs(s.r[i]));
      xnorm = std::max(xnorm, std::abs(rhs[i]));
    }
    const double denominator = *f.anorm * xnorm + bnorm;
    double omega = denominator > 0.0 ? rnorm / denominator : 0.0;
    if (!std::isfinite(omega)) omega = std::numeric_limits<double>::infinity();
    if (step > 0 && !(omega < 0.5 * best)) {
      // The last correction did not halve the error: undo it and stop.
      for (int i = 0; i < n; ++i) rhs[i] -= s.dx[i];
      break;
    }
    best = omega;
    if (omega <= kTargetBackwardError || step == kMaxRefinements) break;
    std::copy(s.r.begin(), s.r.end(), s.dx.begin());
    apply_factor(f, s.dx.data(), w);
    for (int i = 0; i < n; ++i) rhs[i] += s.dx[i];
    ++counters.refinements;
  }
  counters.worst_backward_error = std::max(counters.worst_backward_error, best);
  if (!(best <= inaccurate_above)) {
    ++counters.inaccurate_solves;
    ++counters.last_inaccurate;
  }
}

}  // extern "C"
