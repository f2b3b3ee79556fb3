// A stand-in for a real HSL library (coinhsl), for tests/ipopt_hsl_loading_test.cpp only: built
// into the build tree as libhsl.so, never installed. It exports MA27's four routines under
// HSL's own names, as a real libhsl.so does, with a dense factorisation behind them (LAPACK's
// Bunch-Kaufman dsytrf: no HSL code), and counts its calls, so that the test can tell which
// library Ipopt's `linear_solver = ma27` ran.
#include <algorithm>
#include <vector>

extern "C" {
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info);
}

namespace {
long long calls = 0;
}

extern "C" {

long long standin_hsl_calls() { return calls; }

void ma27id_(int* icntl, double* cntl) {
  ++calls;
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
}

// A holds the NZ values, then the dense factor (N^2); IW the pivots of dsytrf.
void ma27ad_(int* n, int* nz, const int*, const int*, int*, int*, int*, int*, int* nsteps,
             int* iflag, int*, double*, int* info, double* ops) {
  ++calls;
  std::fill(info, info + 20, 0);
  *iflag = 0;
  *nsteps = 1;
  info[4] = *nz + *n * *n;
  info[5] = *n + 1;
  *ops = 0.0;
}

void ma27bd_(int* n_, int* nz_, const int* irn, const int* icn, double* a, int* la, int* iw,
             int* liw, int*, int*, int* maxfrt, int*, int*, double*, int* info) {
  ++calls;
  const int n = *n_, nz = *nz_;
  std::fill(info, info + 20, 0);
  *maxfrt = n;
  if (*la < nz + n * n) {
    info[0] = -4;
    info[1] = nz + n * n;
    return;
  }
  if (*liw < n + 1) {
    info[0] = -3;
    info[1] = n + 1;
    return;
  }
  double* f = a + nz;
  std::fill(f, f + n * n, 0.0);
  for (int e = 0; e < nz; ++e) {
    f[std::max(irn[e], icn[e]) - 1 + (std::min(irn[e], icn[e]) - 1) * n] += a[e];
  }
  int lwork = 64 * n, lapack_info = 0;
  std::vector<double> work(static_cast<std::size_t>(lwork));
  dsytrf_("L", &n, f, &n, iw + 1, work.data(), &lwork, &lapack_info);
  if (lapack_info != 0) {
    info[0] = 3;  // singular
    return;
  }
  int negative = 0;
  for (int k = 0; k < n; ++k) {
    if (iw[1 + k] > 0) {
      negative += f[k + k * n] < 0.0;
    } else {  // a 2x2 block: one negative eigenvalue if its determinant is negative
      const double det =
          f[k + k * n] * f[k + 1 + (k + 1) * n] - f[k + 1 + k * n] * f[k + 1 + k * n];
      negative += det < 0.0 ? 1 : (f[k + k * n] < 0.0 ? 2 : 0);
      ++k;
    }
  }
  iw[0] = nz;
  info[14] = negative;
}

void ma27cd_(int* n, double* a, int*, int* iw, int*, double*, int*, double* rhs, int*, int*, int*,
             double*) {
  ++calls;
  const int one = 1;
  int lapack_info = 0;
  dsytrs_("L", n, &one, a + iw[0], n, iw + 1, rhs, n, &lapack_info);
}

}  // extern "C"
