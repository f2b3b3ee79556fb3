// The project's factorisation of Ipopt's KKT systems (contract: ldl_kkt.h).
//
// Why: at the sizes of a stage solve (KKT systems of 100-250 rows) MUMPS 5.5 spends most of its
// time on per-call bookkeeping (dmumps_compute_memory_save, workspace allocation): ~60% of an SCA
// stage solve (docs/PERFORMANCE.md). A sparse LDL^T in a fill-reducing order costs a few
// microseconds there. What Ipopt needs from it besides the solution is the inertia (the number
// of negative eigenvalues), read from the signs of D (Sylvester's law of inertia); that count is
// only as good as the factorisation is stable. So every factorisation takes one of two paths,
// and neither trusts a pivot it cannot vouch for:
//
// 1. Sparse, static order (SuiteSparse AMD + LDL, Davis 2005). The AMD order of the pattern
//    (MA27AD) is adjusted to the values (MA27BD): a row whose diagonal fails the threshold test
//    |a_jj| > u max_i |a_ij| (the zero diagonal of an equality constraint's row) is deferred
//    until one of its neighbours has been eliminated, which makes its diagonal nonzero. Then
//    LDL^T with 1x1 pivots in that order, ACCEPTED only when every multiplier satisfies
//    |l_ij| <= 1/u and every pivot is finite and above the rounding level N eps max|a_ij|.
//    That is MA27's own threshold-pivoting test with u = CNTL(1) (Ipopt's ma27_pivtol), passed
//    by the static order: the factor is then as stable (element growth bounded by (1 + 1/u) per
//    step) and its inertia as trustworthy as MA27's, without a pivot search.
// 2. Dense Bunch-Kaufman (LAPACK dsytrf: 1x1 and 2x2 pivots, growth bounded independently of
//    the values) when the static order is refused, for N <= kDenseLimit. The inertia is counted
//    from D's 1x1 blocks and the eigenvalue signs of its 2x2 blocks. Beyond kDenseLimit the
//    factorisation is refused (INFO -5): Ipopt stops with Error_In_Step_Computation and
//    IpoptSolver solves again with MUMPS (ipopt_solver.hpp), which pivots sparsely.
//
// A pivot at the rounding level (|d| <= N eps max|a_ij|, for a 2x2 block its smaller
// eigenvalue) is a singular matrix (INFO 3): its sign is not determined by the data, so no
// inertia is reported; Ipopt then regularises (delta_c, delta_w), as it does for MA27's
// singular matrices. Every solve (MA27CD) is refined against the matrix itself (residual in the
// triplets, corrections with the factor) to a normwise backward error |b - A x| / (|A| |x| + |b|)
// (infinity norms) of 1e-14 when reachable; solves that stay above 1e-10 are counted per
// thread, and IpoptSolver retries a "successful" solve with MUMPS when its final factorisation
// had such a solve (its direction was not to be trusted).
//
// State between the calls lives in the arrays Ipopt owns, as MA27 keeps it: MA27AD stores the
// AMD order in IKEEP; MA27BD stores the matrix norm and the factor in A after the NZ values, and
// the path, the order, the factor's pattern and a copy of the triplets' indices (for the
// residuals) in IW. No global state: the calls are reentrant.
#include "isac/solvers/ldl_kkt/ldl_kkt.h"

extern "C" {  // SuiteSparse's C headers (ldl.h has no extern "C" of its own)
#include <amd.h>
#include <ldl.h>

void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info);
}

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace {

constexpr int kMagic = 0x1d127b;
// IW: [magic, N, NZ, path, lnz, ...]; sparse: P (N), Lp (N + 1), Li (lnz); dense: IPIV (N);
// then IRN (NZ), ICN (NZ). A: [values (NZ), |A|_inf, sparse: D (N), Lx (lnz); dense: F (N^2)].
constexpr int kHeader = 5;
constexpr int kSparse = 1;
constexpr int kDense = 2;
// The largest order factorised densely: dsytrf with the reference BLAS takes 1.2 ms at N = 250
// and 69 ms at N = 1000 on the 2-core machine of docs/PERFORMANCE.md.
constexpr int kDenseLimit = 1000;
constexpr int kMaxRefinements = 4;
constexpr double kTargetBackwardError = 1e-14;
constexpr double kInaccurate = 1e-10;
constexpr double kEps = std::numeric_limits<double>::epsilon();

thread_local isac_ldl_kkt_counters counters{};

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

// The AMD order adjusted to the values: a row that fails the threshold test on its diagonal
// waits until a neighbour has been eliminated (then fill gives it a nonzero diagonal).
void defer_weak_pivots(int n, const std::vector<int>& ap, const std::vector<int>& ai,
                       const std::vector<double>& diag, const std::vector<double>& column_max,
                       double u, const int* amd, int* perm) {
  std::vector<char> placed(static_cast<std::size_t>(n), 0), waiting(static_cast<std::size_t>(n), 0);
  std::vector<int> ready;
  int k = 0;
  const auto place = [&](int first) {
    ready.assign(1, first);
    while (!ready.empty()) {
      const int j = ready.back();
      ready.pop_back();
      if (placed[j]) continue;
      placed[j] = 1;
      waiting[j] = 0;
      perm[k++] = j;
      for (int p = ap[j]; p < ap[j + 1]; ++p) {
        if (waiting[ai[p]]) ready.push_back(ai[p]);
      }
    }
  };
  for (int t = 0; t < n; ++t) {
    const int j = amd[t];
    if (placed[j]) continue;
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
  for (int t = 0; t < n; ++t) {
    if (!placed[amd[t]]) place(amd[t]);
  }
}

struct Scratch {
  std::vector<int> ap, ai, lp, parent, lnz, flag, pattern, pinv;
  std::vector<double> ax, y, diag, column_max, work, x, r, dx;
};
thread_local Scratch scratch;

// Inertia of the dense Bunch-Kaufman factor (lower, column-major); false when a pivot is at
// the rounding level `tiny` (singular).
bool dense_inertia(int n, const double* f, const int* ipiv, double tiny, int& negative) {
  negative = 0;
  for (int k = 0; k < n; ++k) {
    if (ipiv[k] > 0) {
      const double d = f[k + static_cast<long>(k) * n];
      if (!std::isfinite(d) || std::abs(d) <= tiny) return false;
      negative += d < 0.0;
    } else {
      const double a = f[k + static_cast<long>(k) * n];
      const double b = f[k + 1 + static_cast<long>(k) * n];
      const double c = f[k + 1 + static_cast<long>(k + 1) * n];
      const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
      const double l1 = mean - radius, l2 = mean + radius;  // the block's eigenvalues
      if (!std::isfinite(l1) || !std::isfinite(l2)) return false;
      if (std::min(std::abs(l1), std::abs(l2)) <= tiny) return false;
      negative += (l1 < 0.0) + (l2 < 0.0);
      ++k;
    }
  }
  return true;
}

void apply_factor(int n, const double* a, const int* iw, double* x, double* w) {
  const int nz = iw[2];
  const double* factor = a + nz + 1;
  if (iw[3] == kSparse) {
    const int lnz = iw[4];
    (void)lnz;
    const int* perm = iw + kHeader;
    const int* lp = perm + n;
    const int* li = lp + n + 1;
    const double* d = factor;
    const double* lx = d + n;
    ldl_perm(n, w, x, const_cast<int*>(perm));
    ldl_lsolve(n, w, const_cast<int*>(lp), const_cast<int*>(li), const_cast<double*>(lx));
    ldl_dsolve(n, w, const_cast<double*>(d));
    ldl_ltsolve(n, w, const_cast<int*>(lp), const_cast<int*>(li), const_cast<double*>(lx));
    ldl_permt(n, x, w, const_cast<int*>(perm));
  } else {
    const int one = 1;
    int info = 0;
    dsytrs_("L", &n, &one, factor, &n, iw + kHeader, x, &n, &info);
  }
}

}  // namespace

extern "C" {

int isac_ldl_kkt_version() { return 2; }

void isac_ldl_kkt_thread_counters(isac_ldl_kkt_counters* out) {
  if (out) *out = counters;
}

// Controls: ICNTL(1..30) unused, CNTL(1) the threshold u (Ipopt overwrites it with ma27_pivtol
// before every factorisation).
void isac_ldl_kkt_ma27id(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 0.01;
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
  // The factor's size in the AMD order (MA27BD asks for more if deferred rows add fill).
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
  // Diagonal (duplicates summed), largest entry of each column, |A|_inf and max |a_ij|.
  s.diag.assign(static_cast<std::size_t>(n), 0.0);
  s.column_max.assign(static_cast<std::size_t>(n), 0.0);
  double anorm = 0.0, amax = 0.0;
  for (int j = 0; j < n; ++j) {
    double row_sum = 0.0;
    for (int p = s.ap[j]; p < s.ap[j + 1]; ++p) {
      const double v = std::abs(s.ax[p]);
      if (s.ai[p] == j) s.diag[j] += s.ax[p];
      s.column_max[j] = std::max(s.column_max[j], v);
      row_sum += v;
    }
    anorm = std::max(anorm, row_sum);
  }
  for (int j = 0; j < n; ++j) {
    s.column_max[j] = std::max(s.column_max[j], std::abs(s.diag[j]));
    amax = std::max(amax, s.column_max[j]);
  }
  if (!std::isfinite(anorm)) {
    info[0] = -5;
    return;
  }
  const double tiny = n * kEps * amax;
  ++counters.factorisations;
  counters.last_inaccurate = 0;

  // 1. Sparse, in the AMD order with weak diagonals deferred; accepted on MA27's threshold test.
  s.pinv.resize(static_cast<std::size_t>(n));
  std::vector<int> perm(static_cast<std::size_t>(n));
  defer_weak_pivots(n, s.ap, s.ai, s.diag, s.column_max, u, ikeep, perm.data());
  for (int k = 0; k < n; ++k) s.pinv[perm[k]] = k;
  s.lp.resize(static_cast<std::size_t>(n) + 1);
  s.parent.resize(static_cast<std::size_t>(n));
  s.lnz.resize(static_cast<std::size_t>(n));
  s.flag.resize(static_cast<std::size_t>(n));
  ldl_symbolic(n, s.ap.data(), s.ai.data(), s.lp.data(), s.parent.data(), s.lnz.data(),
               s.flag.data(), perm.data(), s.pinv.data());
  const int l = s.lp[n];
  const long need_iw = kHeader + 2L * n + 1 + l + 2L * nz;
  const long need_a = static_cast<long>(nz) + 1 + n + l;
  if (*liw < need_iw) {
    info[0] = -3;
    info[1] = static_cast<int>(need_iw);
    --counters.factorisations;
    return;
  }
  if (*la < need_a) {
    info[0] = -4;
    info[1] = static_cast<int>(need_a);
    --counters.factorisations;
    return;
  }
  a[nz] = anorm;
  double* d = a + nz + 1;
  double* lx = d + n;
  int* li = iw + kHeader + 2 * n + 1;
  s.y.resize(static_cast<std::size_t>(n));
  s.pattern.resize(static_cast<std::size_t>(n));
  const int done = ldl_numeric(n, s.ap.data(), s.ai.data(), s.ax.data(), s.lp.data(),
                               s.parent.data(), s.lnz.data(), li, lx, d, s.y.data(),
                               s.pattern.data(), s.flag.data(), perm.data(), s.pinv.data());
  bool accepted = done == n;
  int negative = 0;
  for (int k = 0; k < n && accepted; ++k) {
    accepted = std::isfinite(d[k]) && std::abs(d[k]) > tiny;
    negative += d[k] < 0.0;
  }
  const double bound = 1.0 / u;
  for (int p = 0; p < l && accepted; ++p) accepted = std::abs(lx[p]) <= bound;  // NaN fails
  if (accepted) {
    iw[1] = n;
    iw[2] = nz;
    iw[3] = kSparse;
    iw[4] = l;
    std::copy(perm.begin(), perm.end(), iw + kHeader);
    std::copy(s.lp.begin(), s.lp.end(), iw + kHeader + n);
    std::copy(irn, irn + nz, li + l);
    std::copy(icn, icn + nz, li + l + nz);
    iw[0] = kMagic;
    info[14] = negative;
    ++counters.sparse;
    return;
  }

  // 2. Dense Bunch-Kaufman.
  if (n > kDenseLimit) {
    info[0] = -5;
    ++counters.refused;
    return;
  }
  const long need_a_dense = static_cast<long>(nz) + 1 + static_cast<long>(n) * n;
  const long need_iw_dense = kHeader + static_cast<long>(n) + 2L * nz;
  if (*la < need_a_dense) {
    info[0] = -4;
    info[1] = static_cast<int>(need_a_dense);
    --counters.factorisations;
    return;
  }
  if (*liw < need_iw_dense) {
    info[0] = -3;
    info[1] = static_cast<int>(need_iw_dense);
    --counters.factorisations;
    return;
  }
  double* f = a + nz + 1;
  std::fill(f, f + static_cast<long>(n) * n, 0.0);
  for (int e = 0; e < nz; ++e) {
    const int i = std::max(irn[e], icn[e]) - 1, j = std::min(irn[e], icn[e]) - 1;
    f[i + static_cast<long>(j) * n] += a[e];  // the lower triangle
  }
  int* ipiv = iw + kHeader;
  const int lwork = 64 * n;
  s.work.resize(static_cast<std::size_t>(lwork));
  int lapack_info = 0;
  dsytrf_("L", &n, f, &n, ipiv, s.work.data(), &lwork, &lapack_info);
  if (lapack_info < 0 || !dense_inertia(n, f, ipiv, tiny, negative)) {
    info[0] = 3;
    ++counters.singular;
    return;
  }
  iw[1] = n;
  iw[2] = nz;
  iw[3] = kDense;
  iw[4] = 0;
  std::copy(irn, irn + nz, iw + kHeader + n);
  std::copy(icn, icn + nz, iw + kHeader + n + nz);
  iw[0] = kMagic;
  info[14] = negative;
  ++counters.dense;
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
  const int nz = iw[2];
  const int* irn = iw + kHeader + (iw[3] == kSparse ? 2 * n + 1 + iw[4] : n);
  const int* icn = irn + nz;
  const double anorm = a[nz];
  Scratch& s = scratch;
  s.x.assign(rhs, rhs + n);  // b
  s.r.resize(static_cast<std::size_t>(n));
  s.dx.resize(static_cast<std::size_t>(n));
  apply_factor(n, a, iw, rhs, w);  // rhs now holds x
  double bnorm = 0.0;
  for (int i = 0; i < n; ++i) bnorm = std::max(bnorm, std::abs(s.x[i]));
  double best = std::numeric_limits<double>::infinity();
  for (int step = 0;; ++step) {
    // r = b - A x over the triplets (one triangle, symmetric).
    std::copy(s.x.begin(), s.x.end(), s.r.begin());
    for (int e = 0; e < nz; ++e) {
      const int i = irn[e] - 1, j = icn[e] - 1;
      s.r[i] -= a[e] * rhs[j];
      if (i != j) s.r[j] -= a[e] * rhs[i];
    }
    double rnorm = 0.0, xnorm = 0.0;
    for (int i = 0; i < n; ++i) {
      rnorm = std::max(rnorm, std::abs(s.r[i]));
      xnorm = std::max(xnorm, std::abs(rhs[i]));
    }
    const double denominator = anorm * xnorm + bnorm;
    double omega = denominator > 0.0 ? rnorm / denominator : 0.0;
    if (!std::isfinite(omega) || !std::isfinite(xnorm))
      omega = std::numeric_limits<double>::infinity();
    if (step > 0 && !(omega < 0.5 * best)) {
      // The last correction did not halve the error: undo it and stop.
      for (int i = 0; i < n; ++i) rhs[i] -= s.dx[i];
      omega = best;
      best = omega;
      break;
    }
    best = omega;
    if (omega <= kTargetBackwardError || step == kMaxRefinements) break;
    std::copy(s.r.begin(), s.r.end(), s.dx.begin());
    apply_factor(n, a, iw, s.dx.data(), w);
    for (int i = 0; i < n; ++i) rhs[i] += s.dx[i];
    ++counters.refinements;
  }
  counters.worst_backward_error = std::max(counters.worst_backward_error, best);
  if (!(best <= kInaccurate)) {
    ++counters.inaccurate_solves;
    ++counters.last_inaccurate;
  }
}

}  // extern "C"
