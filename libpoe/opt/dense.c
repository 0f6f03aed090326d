/* Dense factorizations for the optimizer layer (dense.h). The matrices are
 * small (the passive joints, three wrench components per control point, at
 * most POE_HESSIAN_CHECK_MAX variables), so the textbook algorithms
 * unblocked: Golub & Van Loan, Matrix Computations, 4th ed., algorithms
 * 4.2.1 (Cholesky, by columns) and 3.4.1 (Gaussian elimination with partial
 * pivoting). Each entry is the same sum in the same order whichever routine
 * calls, so results do not depend on the caller. */
#include <math.h>
#include <stddef.h>
#include "dense.h"

poe_status poei_opt_cholesky(int k, double *A, double min_pivot)
{
    int i, j, l;
    for (j = 0; j < k; ++j) {
        double d = A[(size_t)j * k + j];
        for (l = 0; l < j; ++l)
            d -= A[(size_t)j * k + l] * A[(size_t)j * k + l];
        if (!(d > min_pivot))
            return POE_ERR_SINGULAR;
        d = sqrt(d);
        A[(size_t)j * k + j] = d;
        for (i = j + 1; i < k; ++i) {
            double e = A[(size_t)i * k + j];
            for (l = 0; l < j; ++l)
                e -= A[(size_t)i * k + l] * A[(size_t)j * k + l];
            A[(size_t)i * k + j] = e / d;
        }
    }
    return POE_OK;
}

void poei_opt_cholesky_solve(int k, const double *L, double *b)
{
    int i, l;
    for (i = 0; i < k; ++i) { /* L y = b */
        for (l = 0; l < i; ++l)
            b[i] -= L[(size_t)i * k + l] * b[l];
        b[i] /= L[(size_t)i * k + i];
    }
    for (i = k - 1; i >= 0; --i) { /* L^T x = y */
        for (l = i + 1; l < k; ++l)
            b[i] -= L[(size_t)l * k + i] * b[l];
        b[i] /= L[(size_t)i * k + i];
    }
}

static void swap_rows(double *A, int cols, int a, int b)
{
    int j;
    for (j = 0; j < cols; ++j) {
        const double t = A[(size_t)a * cols + j];
        A[(size_t)a * cols + j] = A[(size_t)b * cols + j];
        A[(size_t)b * cols + j] = t;
    }
}

poe_status poei_opt_lu(int k, double *A, int *piv)
{
    int i, j, r;
    for (i = 0; i < k; ++i) {
        int best = i;
        for (r = i + 1; r < k; ++r)
            if (fabs(A[r * k + i]) > fabs(A[best * k + i]))
                best = r;
        piv[i] = best;
        if (best != i)
            swap_rows(A, k, i, best);
        if (!(fabs(A[i * k + i]) > 0))
            return POE_ERR_SINGULAR;
        for (r = i + 1; r < k; ++r) {
            const double f = A[r * k + i] /= A[i * k + i];
            for (j = i + 1; j < k; ++j)
                A[r * k + j] -= f * A[i * k + j];
        }
    }
    return POE_OK;
}

void poei_opt_lu_solve(int k, const double *A, const int *piv, double *B, int cols)
{
    int i, r, c;
    for (c = 0; c < cols; ++c) {
        for (i = 0; i < k; ++i)
            if (piv[i] != i) {
                const double t = B[i * cols + c];
                B[i * cols + c] = B[piv[i] * cols + c];
                B[piv[i] * cols + c] = t;
            }
        for (i = 1; i < k; ++i)
            for (r = 0; r < i; ++r)
                B[i * cols + c] -= A[i * k + r] * B[r * cols + c];
        for (i = k - 1; i >= 0; --i) {
            for (r = i + 1; r < k; ++r)
                B[i * cols + c] -= A[i * k + r] * B[r * cols + c];
            B[i * cols + c] /= A[i * k + i];
        }
    }
}
