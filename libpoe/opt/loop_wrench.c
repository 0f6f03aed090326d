/* The cut wrenches of the loops at a node and their derivatives
 * (loop_wrench.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "dense.h"
#include "loop_wrench.h"

/* A pivot of the KKT matrix below this fraction of the largest is rounding:
 * the matrix is singular. */
#define PIVOT_TOL 1e-12

poe_status poei_opt_loop_wrench_init(opt_loop_wrench *L, const poe_opt_problem *pb)
{
    const poe_model *m = pb->model;
    const int n = m->n;
    poe_status st;
    int j, nk;
    memset(L, 0, sizeof *L);
    L->loops = pb->loops.loop;
    L->count = pb->loops.count;
    L->n = n;
    if ((st = poe_loops_check(m, pb->loops.loop, pb->loops.count, &L->k)) != POE_OK)
        return st;
    for (j = 0; j < n; ++j) {
        const double w = (double)pb->cost.weights[j];
        L->W[j] = m->passive[j] ? 0 : w * w;
        if (m->passive[j])
            L->passive[L->p++] = j;
    }
    nk = L->k + L->p;
    L->A = malloc(sizeof(double) * (size_t)(n * L->k));
    L->K = malloc(sizeof(double) * (size_t)(nk * nk));
    L->Z = malloc(sizeof(double) * (size_t)(nk * (n + L->k)));
    L->P = malloc(sizeof(double) * (size_t)(n * n));
    L->T = malloc(sizeof(double) * (size_t)(n * n));
    L->J = malloc(sizeof(poe_real) * (size_t)(L->k * n));
    L->U = malloc(sizeof(poe_real) * (size_t)(n * n));
    L->D = malloc(sizeof(poe_real) * (size_t)(L->k * n));
    L->piv = malloc(sizeof(int) * (size_t)nk);
    if (!L->A || !L->K || !L->Z || !L->P || !L->T || !L->J || !L->U || !L->D || !L->piv)
        return POE_ERR_SIZE;
    return POE_OK;
}

void poei_opt_loop_wrench_free(opt_loop_wrench *L)
{
    free(L->A);
    free(L->K);
    free(L->Z);
    free(L->P);
    free(L->T);
    free(L->J);
    free(L->U);
    free(L->D);
    free(L->piv);
}

/* K of A = J_c^T, the passive rows scaled by sigma (so that they are as
 * large as the effort's block), factored. */
static poe_status factor(opt_loop_wrench *L)
{
    const int n = L->n, k = L->k, p = L->p, nk = k + p;
    double *K = L->K, top = 0, side = 0, lo = INFINITY, hi = 0;
    int a, b, i, j;
    for (a = 0; a < k; ++a)
        for (b = 0; b <= a; ++b) {
            double s = 0;
            for (j = 0; j < n; ++j)
                s += L->A[j * k + a] * L->W[j] * L->A[j * k + b];
            K[a * nk + b] = K[b * nk + a] = s;
            top = fmax(top, fabs(s));
        }
    for (i = 0; i < p; ++i)
        for (a = 0; a < k; ++a)
            side = fmax(side, fabs(L->A[L->passive[i] * k + a]));
    L->sigma = side > 0 && top > 0 ? top / side : 1;
    for (i = 0; i < p; ++i) {
        for (a = 0; a < k; ++a)
            K[(k + i) * nk + a] = K[a * nk + k + i] = L->sigma * L->A[L->passive[i] * k + a];
        for (b = 0; b < p; ++b)
            K[(k + i) * nk + k + b] = 0;
    }
    if (poei_opt_lu(nk, K, L->piv) != POE_OK)
        return POE_ERR_SINGULAR;
    for (i = 0; i < nk; ++i) {
        lo = fmin(lo, fabs(K[i * nk + i]));
        hi = fmax(hi, fabs(K[i * nk + i]));
    }
    return lo > PIVOT_TOL * hi ? POE_OK : POE_ERR_SINGULAR;
}

/* The loops' wrenches (n, f), six per loop, of the held components lambda. */
static void spread(opt_loop_wrench *L)
{
    int l, a, row = 0;
    for (l = 0; l < L->count; ++l)
        for (a = 0; a < 6; ++a) {
            const int mask = a < 3 ? L->loops[l].rotation_axes : L->loops[l].axes;
            L->w[6 * l + a] = mask >> (a % 3) & 1 ? L->lambda[row++] : 0;
        }
}

poe_status poei_opt_loop_wrench_solve(opt_loop_wrench *L, const poe_model *m, poe_data *d,
                                      const poe_real *q, poe_real *tau, poe_real *w)
{
    const int n = L->n, k = L->k, p = L->p;
    double r[POE_MAX_LOOP_ROWS + POE_MAX_JOINTS];
    poe_status st;
    int a, i, j;
    if ((st = poe_loop_jacobian(m, d, L->loops, L->count, q, L->J)) != POE_OK)
        return st;
    for (a = 0; a < k; ++a)
        for (j = 0; j < n; ++j)
            L->A[j * k + a] = (double)L->J[a * n + j];
    if ((st = factor(L)) != POE_OK)
        return st;
    for (a = 0; a < k; ++a) { /* -A^T W tau0; -sigma S tau0 */
        double s = 0;
        for (j = 0; j < n; ++j)
            s += L->A[j * k + a] * L->W[j] * (double)tau[j];
        r[a] = -s;
    }
    for (i = 0; i < p; ++i)
        r[k + i] = -L->sigma * (double)tau[L->passive[i]];
    poei_opt_lu_solve(k + p, L->K, L->piv, r, 1);
    for (j = 0; j < n; ++j) {
        double s = 0;
        for (a = 0; a < k; ++a)
            s += L->A[j * k + a] * r[a];
        tau[j] += (poe_real)s;
        L->g[j] = (poe_real)(L->W[j] * (double)tau[j]);
    }
    for (i = 0; i < p; ++i)
        L->g[L->passive[i]] += (poe_real)(L->sigma * r[k + i]);
    for (a = 0; a < k; ++a)
        L->lambda[a] = (poe_real)r[a];
    spread(L);
    if (w)
        memcpy(w, L->w, sizeof(poe_real) * (size_t)(6 * L->count));
    return POE_OK;
}

/* Z = K^-1 [A^T W, 1; sigma S, 0], and P = 1 - A Z_lambda from its first n
 * columns. */
static void projector(opt_loop_wrench *L)
{
    const int n = L->n, k = L->k, p = L->p, nk = k + p, cols = n + k;
    double *Z = L->Z;
    int a, i, j;
    memset(Z, 0, sizeof(double) * (size_t)(nk * cols));
    for (a = 0; a < k; ++a) {
        for (j = 0; j < n; ++j)
            Z[a * cols + j] = L->A[j * k + a] * L->W[j];
        Z[a * cols + n + a] = 1;
    }
    for (i = 0; i < p; ++i)
        Z[(k + i) * cols + L->passive[i]] = L->sigma;
    poei_opt_lu_solve(nk, L->K, L->piv, Z, cols);
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            double s = i == j;
            for (a = 0; a < k; ++a)
                s -= L->A[i * k + a] * Z[a * cols + j];
            L->P[i * n + j] = s;
        }
}

/* X (n x n) = P X, with L->T as scratch. */
static void project_matrix(const opt_loop_wrench *L, poe_real *X)
{
    const int n = L->n;
    int i, j, c;
    for (i = 0; i < n; ++i)
        for (c = 0; c < n; ++c) {
            double s = 0;
            for (j = 0; j < n; ++j)
                s += L->P[i * n + j] * (double)X[j * n + c];
            L->T[i * n + c] = s;
        }
    for (i = 0; i < n * n; ++i)
        X[i] = (poe_real)L->T[i];
}

void poei_opt_loop_wrench_project(const opt_loop_wrench *L, poe_real *x)
{
    const int n = L->n;
    double y[POE_MAX_JOINTS];
    int i, j;
    for (i = 0; i < n; ++i) {
        y[i] = 0;
        for (j = 0; j < n; ++j)
            y[i] += L->P[i * n + j] * (double)x[j];
    }
    for (i = 0; i < n; ++i)
        x[i] = (poe_real)y[i];
}

poe_status poei_opt_loop_wrench_linearize(opt_loop_wrench *L, const poe_model *m, poe_data *d,
                                          const poe_real *q, poe_real *dq, poe_real *dqd,
                                          poe_real *dqdd)
{
    const int n = L->n, k = L->k, cols = n + k;
    poe_real tl[POE_MAX_JOINTS];
    poe_status st;
    int a, b, i, j;
    projector(L);
    if ((st = poe_loop_wrench_torque(m, d, L->loops, L->count, q, L->w, tl, L->U)) != POE_OK ||
        (st = poe_loop_velocity_derivative(m, d, L->loops, L->count, q, L->g, L->D)) != POE_OK)
        return st;
    /* dtau/dq = P (dtau0/dq + U) - A Kll dJg, Kll = Z's last k columns' lambda rows */
    for (i = 0; i < n * n; ++i)
        dq[i] += L->U[i];
    project_matrix(L, dq);
    for (a = 0; a < k; ++a) /* T = Kll dJg (k x n; k <= n) */
        for (j = 0; j < n; ++j) {
            double s = 0;
            for (b = 0; b < k; ++b)
                s += L->Z[a * cols + n + b] * (double)L->D[b * n + j];
            L->T[a * n + j] = s;
        }
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            double s = 0;
            for (a = 0; a < k; ++a)
                s += L->A[i * k + a] * L->T[a * n + j];
            dq[i * n + j] -= (poe_real)s;
        }
    project_matrix(L, dqd);
    project_matrix(L, dqdd);
    return POE_OK;
}
