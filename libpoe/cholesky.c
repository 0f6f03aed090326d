/* Cholesky-Banachiewicz factorization, row by row (Golub & Van Loan 4.2). */
#include "poe/cholesky.h"
#include "internal.h"
#include "lie.h"

poe_status poe_cholesky(int n, poe_real *A)
{
    const poe_real tol = POEI_TOL_SINGULAR(n);
    int i, j, k;
    if (!A)
        return POE_ERR_NULL;
    if (n < 1 || n > POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    if (!poei_all_finite(A, n * n))
        return POE_ERR_NONFINITE;
    for (i = 0; i < n; ++i) {
        for (j = 0; j <= i; ++j) {
            poe_real s = A[i * n + j];
            for (k = 0; k < j; ++k)
                s -= A[i * n + k] * A[j * n + k];
            if (i == j) {
                /* the pivot against its own diagonal entry (internal.h) */
                if (!(s > tol * A[i * n + i]) || !(s > 0))
                    return POE_ERR_SINGULAR;
                A[i * n + i] = SQRT(s);
            } else {
                A[i * n + j] = s / A[j * n + j];
            }
        }
    }
    return POE_OK;
}

poe_status poe_cholesky_solve(int n, const poe_real *L, poe_real *b)
{
    int i, k;
    if (!L || !b)
        return POE_ERR_NULL;
    if (n < 1 || n > POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    for (i = 0; i < n; ++i) /* the lower triangle of L (an infinite pivot would give 0) */
        if (!poei_all_finite(L + i * n, i + 1))
            return POE_ERR_NONFINITE;
    if (!poei_all_finite(b, n))
        return POE_ERR_NONFINITE;
    for (i = 0; i < n; ++i) { /* L y = b */
        poe_real s = b[i];
        for (k = 0; k < i; ++k)
            s -= L[i * n + k] * b[k];
        b[i] = s / L[i * n + i];
    }
    for (i = n - 1; i >= 0; --i) { /* L^T x = y */
        poe_real s = b[i];
        for (k = i + 1; k < n; ++k)
            s -= L[k * n + i] * b[k];
        b[i] = s / L[i * n + i];
    }
    return poei_all_finite(b, n) ? POE_OK : POE_ERR_NONFINITE;
}
