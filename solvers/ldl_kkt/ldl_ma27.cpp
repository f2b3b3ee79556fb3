// The project's sparse LDL^T for Ipopt's KKT systems, behind the MA27 calling convention.
//
// Why: at the sizes of a stage solve (KKT systems of 100-250 rows) MUMPS 5.5 spends most of
// its time on per-call bookkeeping (dmumps_compute_memory_save, Fortran string SELECT CASE,
// workspace allocation), ~60% of an SCA stage solve (perf, docs/PERFORMANCE.md). Debian's
// Ipopt 3.11 has no custom linear-solver interface in its installed headers, but its MA27
// interface is compiled in and resolves MA27AD/BD/CD/ID at run time from a library named
// libhsl.so (Ipopt's HSL loader, dlopen("libhsl.so")). This file is that library, with no
// HSL code: SuiteSparse's AMD ordering and LDL factorisation (Davis, "Algorithm 849", 2005).
// `isac_solvers` links it, so the dlopen finds it already loaded by its soname.
//
// The method: a fill-reducing AMD order of the whole KKT pattern, then LDL^T with 1x1 pivots
// in that static order (no pivoting). The inertia is counted from the signs of D (Sylvester's
// law: exact for the factorised matrix). In Ipopt's augmented system every inequality has a
// slack with a positive diagonal and one off-diagonal entry, so AMD eliminates the slacks
// first and the constraint rows get a nonzero diagonal before they are pivots. Without
// pivoting the factorisation can be less accurate than MUMPS's on ill-conditioned systems
// (measured: an SCA subproblem that MUMPS solves can crawl to the iteration limit), so
// IpoptSolver solves again with MUMPS when a solve with it fails (ipopt_solver.hpp). A pivot that
// is not finite or below CNTL(1) times the largest entry of its column makes the factorisation
// report a singular matrix (MA27's IFLAG 3): Ipopt then regularises (delta_c > 0, delta_w) and
// factorises again, which is how it treats MA27's singular matrices too. Ipopt raises CNTL(1)
// (ma27_pivtol, up to ma27_pivtolmax) when a solution's residual is poor.
//
// State between the calls lives in the arrays Ipopt owns, as MA27 keeps it: MA27AD stores the
// order in IKEEP; MA27BD stores the factors (D, L) in A after the matrix's NZ values, and the
// order, the column pointers and row indices of L in IW; MA27CD reads them from there. No
// global state: the calls are reentrant.
extern "C" {  // SuiteSparse's C headers (ldl.h has no extern "C" of its own)
#include <amd.h>
#include <ldl.h>
}

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

constexpr int kMagic = 0x1d127a;
// IW layout after MA27BD: [magic, N, NZ (offset of D in A), lnz, P (N), Lp (N + 1), Li (lnz)].
constexpr int kHeader = 4;

// The full symmetric pattern (both triangles, duplicates and the diagonal kept as given) of
// the triplets, 0-based, in compressed columns. With `values`, Ax holds the values (each
// off-diagonal entry in both of its columns). Returns false for an index out of range.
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

// The factor's size for the order in ikeep (P in [0, n), Pinv in [n, 2n)).
int factor_nonzeros(int n, std::vector<int>& ap, std::vector<int>& ai, int* perm, int* pinv,
                    std::vector<int>& lp, std::vector<int>& parent, std::vector<int>& lnz,
                    std::vector<int>& flag) {
  lp.resize(static_cast<std::size_t>(n) + 1);
  parent.resize(static_cast<std::size_t>(n));
  lnz.resize(static_cast<std::size_t>(n));
  flag.resize(static_cast<std::size_t>(n));
  ldl_symbolic(n, ap.data(), ai.data(), lp.data(), parent.data(), lnz.data(), flag.data(), perm,
               pinv);
  return lp[n];
}

}  // namespace

extern "C" {

// A symbol of this library only (libipopt.so exports forwarding ma27*_ symbols of its own),
// for IpoptSolver to reference and to find the library by.
int isac_ldl_kkt_version() { return 1; }

// Controls: ICNTL(1..30), CNTL(1..5). CNTL(1) is the pivot threshold (relative to the largest
// entry of the pivot's column); Ipopt overwrites it with ma27_pivtol before every factorisation.
void ma27id_(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 1e-8;
}

// Analysis: the AMD order of the pattern, into IKEEP; INFO(5), INFO(6) the sizes of A and IW
// that MA27BD needs.
void ma27ad_(int* n_, int* nz_, const int* irn, const int* icn, int* /*iw*/, int* /*liw*/,
             int* ikeep, int* /*iw1*/, int* nsteps, int* iflag, int* /*icntl*/, double* /*cntl*/,
             int* info, double* ops) {
  const int n = *n_, nz = *nz_;
  std::fill(info, info + 20, 0);
  *iflag = 0;
  std::vector<int> ap, ai;
  if (n < 1 || nz < 0 || !compress(n, nz, irn, icn, nullptr, ap, ai, nullptr)) {
    info[0] = 1;  // MA27: an index out of range
    return;
  }
  int* perm = ikeep;
  int* pinv = ikeep + n;
  double control[AMD_CONTROL], amd_info[AMD_INFO];
  amd_defaults(control);
  const int status = amd_order(n, ap.data(), ai.data(), perm, control, amd_info);
  if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) {
    info[0] = -1;
    return;
  }
  for (int k = 0; k < n; ++k) pinv[perm[k]] = k;
  std::vector<int> lp, parent, lnz, flag;
  const int l = factor_nonzeros(n, ap, ai, perm, pinv, lp, parent, lnz, flag);
  *nsteps = 1;
  info[4] = nz + n + l + 1;           // NRLNEC: A holds the matrix, D and L
  info[5] = kHeader + 2 * n + 1 + l;  // NIRNEC: IW holds the header, P, Lp and Li
  double flops = 0.0;
  for (int k = 0; k < n; ++k) flops += static_cast<double>(lnz[k]) * (lnz[k] + 2);
  *ops = flops;
}

// Factorisation of the NZ values in A(1..NZ). INFO(1): 0, 3 (singular: a pivot not finite or
// below CNTL(1) times the largest entry of its column), -3 / -4 (IW / A too small; INFO(2) the size
// needed). INFO(15): the number of negative pivots.
void ma27bd_(int* n_, int* nz_, const int* irn, const int* icn, double* a, int* la, int* iw,
             int* liw, int* ikeep, int* /*nsteps*/, int* maxfrt, int* /*iw1*/, int* /*icntl*/,
             double* cntl, int* info) {
  const int n = *n_, nz = *nz_;
  std::fill(info, info + 20, 0);
  thread_local std::vector<int> ap, ai, lp, parent, lnz, flag, pattern;
  thread_local std::vector<double> ax, y;
  if (!compress(n, nz, irn, icn, a, ap, ai, &ax)) {
    info[0] = 1;
    return;
  }
  int* perm = ikeep;
  int* pinv = ikeep + n;
  const int l = factor_nonzeros(n, ap, ai, perm, pinv, lp, parent, lnz, flag);
  const long need_iw = kHeader + 2L * n + 1 + l;
  const long need_a = static_cast<long>(nz) + n + l;
  if (*liw < need_iw) {
    info[0] = -3;
    info[1] = static_cast<int>(need_iw);
    return;
  }
  if (*la < need_a) {
    info[0] = -4;
    info[1] = static_cast<int>(need_a);
    return;
  }
  // The largest entry of each column of the matrix, for the relative pivot test.
  thread_local std::vector<double> column_max;
  column_max.assign(static_cast<std::size_t>(n), 0.0);
  for (int j = 0; j < n; ++j) {
    for (int p = ap[j]; p < ap[j + 1]; ++p)
      column_max[j] = std::max(column_max[j], std::abs(ax[p]));
  }
  double* d = a + nz;
  double* lx = d + n;
  iw[0] = kMagic;
  iw[1] = n;
  iw[2] = nz;
  iw[3] = l;
  std::copy(perm, perm + n, iw + kHeader);
  std::copy(lp.begin(), lp.end(), iw + kHeader + n);
  int* li = iw + kHeader + 2 * n + 1;
  y.resize(static_cast<std::size_t>(n));
  pattern.resize(static_cast<std::size_t>(n));
  const int done =
      ldl_numeric(n, ap.data(), ai.data(), ax.data(), lp.data(), parent.data(), lnz.data(), li, lx,
                  d, y.data(), pattern.data(), flag.data(), perm, pinv);
  *maxfrt = n;  // the length of W that MA27CD gets: a work vector
  const double threshold = std::max(cntl[0], 0.0);
  int negative = 0;
  bool singular = done != n;
  for (int k = 0; k < n && !singular; ++k) {
    if (!std::isfinite(d[k]) || std::abs(d[k]) <= threshold * column_max[perm[k]]) singular = true;
    negative += d[k] < 0.0 ? 1 : 0;
  }
  for (int p = 0; p < l && !singular; ++p) {
    if (!std::isfinite(lx[p])) singular = true;
  }
  if (singular) {
    info[0] = 3;
    iw[0] = 0;  // no usable factor
    return;
  }
  info[14] = negative;
}

// Solution of A x = RHS with the factors of MA27BD, in place; W has MAXFRT >= N entries.
void ma27cd_(int* n_, double* a, int* /*la*/, int* iw, int* /*liw*/, double* w, int* /*maxfrt*/,
             double* rhs, int* /*iw1*/, int* /*nsteps*/, int* /*icntl*/, double* /*cntl*/) {
  const int n = *n_;
  if (iw[0] != kMagic || iw[1] != n) {
    std::fill(rhs, rhs + n, std::nan(""));  // no factor: Ipopt's residual check rejects it
    return;
  }
  const int nz = iw[2];
  int* perm = iw + kHeader;
  int* lp = perm + n;
  int* li = lp + n + 1;
  double* d = a + nz;
  double* lx = d + n;
  ldl_perm(n, w, rhs, perm);
  ldl_lsolve(n, w, lp, li, lx);
  ldl_dsolve(n, w, d);
  ldl_ltsolve(n, w, lp, li, lx);
  ldl_permt(n, rhs, w, perm);
}

}  // extern "C"
