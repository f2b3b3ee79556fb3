/* libisac_ldl_kkt: the project's symmetric indefinite factorisation of Ipopt's KKT systems.
 *
 * Contract
 *  - Four routines with the calling convention of HSL MA27 (MA27ID, MA27AD, MA27BD, MA27CD; the
 *    argument lists of Ipopt 3.11's HSLLoader.h, ma27id_t ... ma27cd_t), under this library's own
 *    names. Nothing here is named or exported as HSL's: IpoptSolver hands the four function
 *    pointers to Ipopt through HSLLoader.h's documented LSL_setMA27 for the solves that ask for
 *    linear_solver "ldl" (solvers/ipopt_solver.cpp says why that route).
 *  - The matrix: order N, NZ triplets (IRN, ICN, 1-based) of one triangle with the values in
 *    A(1..NZ); duplicates are summed, as in MA27.
 *  - MA27AD: INFO(1) = 0 or 1 (an index out of range); INFO(5), INFO(6): the lengths of A and IW
 *    that MA27BD needs for the sparse factor. IKEEP (3N) is unused (the order depends on the
 *    values and is chosen in MA27BD).
 *  - MA27BD: INFO(1) = 0 (factorised; INFO(15) = the number of negative eigenvalues),
 *    3 (singular: a pivot at the rounding level of the matrix, |d| <= N eps max|a_ij|),
 *    -3 / -4 (IW / A too small; INFO(2) = the length needed; Ipopt then grows it and calls
 *    again), -5 (the system is larger than kDenseLimit and the sparse order was refused:
 *    Ipopt reports an error in the step computation and IpoptSolver solves with MUMPS).
 *    CNTL(1) is the pivot threshold u of the sparse path (Ipopt's ma27_pivtol).
 *  - MA27CD: the solution of A x = RHS in place, refined against A to a normwise backward error
 *    of at most 1e-14 when reachable (at most kMaxRefinements corrections).
 *  - Reentrant: all state is in the caller's arrays; scratch space is per thread.
 */
#ifndef ISAC_SOLVERS_LDL_KKT_LDL_KKT_H_
#define ISAC_SOLVERS_LDL_KKT_LDL_KKT_H_

#if defined(ISAC_LDL_KKT_BUILDING)
#define ISAC_LDL_KKT_API __attribute__((visibility("default")))
#else
#define ISAC_LDL_KKT_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

ISAC_LDL_KKT_API int isac_ldl_kkt_version(void);

ISAC_LDL_KKT_API void isac_ldl_kkt_ma27id(int* icntl, double* cntl);
ISAC_LDL_KKT_API void isac_ldl_kkt_ma27ad(int* n, int* nz, const int* irn, const int* icn, int* iw,
                                          int* liw, int* ikeep, int* iw1, int* nsteps, int* iflag,
                                          int* icntl, double* cntl, int* info, double* ops);
ISAC_LDL_KKT_API void isac_ldl_kkt_ma27bd(int* n, int* nz, const int* irn, const int* icn,
                                          double* a, int* la, int* iw, int* liw, int* ikeep,
                                          int* nsteps, int* maxfrt, int* iw1, int* icntl,
                                          double* cntl, int* info);
ISAC_LDL_KKT_API void isac_ldl_kkt_ma27cd(int* n, double* a, int* la, int* iw, int* liw, double* w,
                                          int* maxfrt, double* rhs, int* iw1, int* nsteps,
                                          int* icntl, double* cntl);

/* What the factorisations and solves of the calling thread did since the thread started
 * (counters only grow; take differences around a solve). */
typedef struct isac_ldl_kkt_counters {
  long long factorisations;    /* MA27BD calls that factorised (any outcome but -3/-4) */
  long long sparse;            /* ... accepted on the sparse static-order path */
  long long dense;             /* ... by dense Bunch-Kaufman (LAPACK dsytrf) */
  long long singular;          /* ... reported singular (INFO(1) = 3) */
  long long refused;           /* ... too large for the dense path (INFO(1) = -5) */
  long long solves;            /* MA27CD calls */
  long long refinements;       /* correction steps of iterative refinement */
  long long inaccurate_solves; /* solves whose backward error stayed above the limit in force */
  long long last_inaccurate;   /* inaccurate solves since the latest factorisation */
  double worst_backward_error; /* the largest final backward error of any solve */
} isac_ldl_kkt_counters;

ISAC_LDL_KKT_API void isac_ldl_kkt_thread_counters(isac_ldl_kkt_counters* out);

/* The default of isac_ldl_kkt_set_inaccurate_above's limit (and of the ipopt solver's
 * ldl_inaccurate_above option, which sets it): one definition for both. */
#define ISAC_LDL_KKT_DEFAULT_INACCURATE_ABOVE 1e-10

/* The backward error above which a solve of the calling thread counts as inaccurate
 * (inaccurate_solves, last_inaccurate): ISAC_LDL_KKT_DEFAULT_INACCURATE_ABOVE until set; a
 * value that is not > 0 is ignored. Returns the limit in force before the call. Since
 * version 3. */
ISAC_LDL_KKT_API double isac_ldl_kkt_set_inaccurate_above(double limit);

#ifdef __cplusplus
}
#endif

#endif /* ISAC_SOLVERS_LDL_KKT_LDL_KKT_H_ */
