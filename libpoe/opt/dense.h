/* dense.h - the optimizer layer's dense linear algebra (internal to
 * libpoe_opt): Cholesky for symmetric positive definite systems (the
 * Hessian's positive definiteness check) and LU with partial pivoting (the
 * passive block of the mass matrix of integrated joints, the loops' cut
 * wrenches, loop_wrench.c). Double precision, row-major, in place, no allocation. */
#ifndef POE_OPT_DENSE_H
#define POE_OPT_DENSE_H

#include "poe/status.h"

/* A = L L^T for the symmetric k x k matrix A, read from its lower triangle;
 * L replaces it there. POE_ERR_SINGULAR when a pivot is not above
 * min_pivot (0 for "positive definite"). */
poe_status poei_opt_cholesky(int k, double *A, double min_pivot);

/* Solves L L^T x = b in place (b becomes x), L from poei_opt_cholesky. */
void poei_opt_cholesky_solve(int k, const double *L, double *b);

/* P A = L U in place for the k x k matrix A (unit lower L below the
 * diagonal, U on and above it); piv[i]: the row swapped with row i at step
 * i. POE_ERR_SINGULAR when a pivot is exactly 0. */
poe_status poei_opt_lu(int k, double *A, int *piv);

/* Solves A X = B in place for the cols columns of B (k x cols, row-major),
 * A and piv from poei_opt_lu. */
void poei_opt_lu_solve(int k, const double *A, const int *piv, double *B, int cols);

#endif
