/* poe/cholesky.h - Cholesky factorization of a symmetric positive definite
 * matrix, for the mass matrix. */
#ifndef POE_CHOLESKY_H
#define POE_CHOLESKY_H

#include "poe/config.h"
#include "poe/status.h"

/* A = L L^T in place: A (n x n, row-major) receives L in its lower triangle
 * (the strict upper triangle is left as it was). POE_ERR_SINGULAR when a
 * pivot is not above 100 n eps times its diagonal entry A_ii (eps the
 * machine epsilon of poe_real): A is then singular to working precision. */
poe_status poe_cholesky(int n, poe_real *A);

/* Solves L L^T x = b in place (b becomes x), L from poe_cholesky. */
poe_status poe_cholesky_solve(int n, const poe_real *L, poe_real *b);

#endif
