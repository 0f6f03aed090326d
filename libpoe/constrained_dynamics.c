/* Forward dynamics with loop closures by the Schur complement of the KKT
 * system (Featherstone, "Rigid Body Dynamics Algorithms", 8.1-8.3), with
 * Baumgarte stabilization (Baumgarte 1972). */
#include "poe/constrained_dynamics.h"
#include "poe/cholesky.h"
#include "poe/forward_dynamics.h"
#include "poe/kinematics.h"
#include "internal.h"

static poe_real dot(const poe_real *a, const poe_real *b, int n)
{
    poe_real s = 0;
    int k;
    for (k = 0; k < n; ++k)
        s += a[k] * b[k];
    return s;
}

/* The wrenches of the loops, six components each, from the k held ones. */
static void spread_wrenches(const poe_loop *loops, int count, const poe_real *wk, poe_real *w)
{
    int l, r, row = 0;
    for (l = 0; l < count; ++l)
        for (r = 0; r < 6; ++r) {
            const int mask = r < 3 ? loops[l].rotation_axes : loops[l].axes;
            w[6 * l + r] = mask >> (r % 3) & 1 ? wk[row++] : 0;
        }
}

static poe_status check_rates(poe_real alpha, poe_real beta)
{
    if (!isfinite(alpha) || !isfinite(beta))
        return POE_ERR_NONFINITE;
    return alpha >= 0 && beta >= 0 ? POE_OK : POE_ERR_ARGUMENT;
}

poe_status poe_constrained_forward_dynamics(const poe_model *m, poe_data *d, poe_loop_data *ld,
                                            const poe_loop *loops, int count, const poe_real *q,
                                            const poe_real *qd, const poe_real *tau,
                                            poe_real alpha, poe_real beta, poe_real *qdd,
                                            poe_real *w)
{
    poe_real wk[POE_MAX_LOOP_ROWS];
    poe_status st;
    int n, k, r, s, j;
    if ((st = poei_check_dynamics(m, d, q, qd, tau, NULL, qdd)) != POE_OK)
        return st;
    if (!ld || (count > 0 && !w))
        return POE_ERR_NULL;
    if ((st = poe_loops_check(m, loops, count, &k)) != POE_OK ||
        (st = check_rates(alpha, beta)) != POE_OK)
        return st;
    n = m->n;
    if (k > n) /* more rows than joints: redundant */
        return POE_ERR_SINGULAR;
    if ((st = poe_forward_dynamics_crba(m, d, q, qd, tau, NULL, qdd)) != POE_OK || count == 0)
        return st;
    if ((st = poe_forward_kinematics(m, d, q)) != POE_OK ||
        (st = poei_loops_eval(m, d, loops, count, qd, ld->e, NULL, ld->J, ld->nu, ld->gamma)) !=
            POE_OK)
        return st;
    for (r = 0; r < k; ++r) {
        /* gamma = -Jd qd - 2 alpha nu - beta^2 e; Y_r = M^-1 J_r^T */
        ld->gamma[r] = -ld->gamma[r] - 2 * alpha * ld->nu[r] - beta * beta * ld->e[r];
        for (j = 0; j < n; ++j)
            ld->Y[r * n + j] = ld->J[r * n + j];
        if ((st = poe_cholesky_solve(n, d->Mq, ld->Y + r * n)) != POE_OK)
            return st;
    }
    for (r = 0; r < k; ++r) {
        for (s = 0; s <= r; ++s)
            ld->A[r * k + s] = ld->A[s * k + r] = dot(ld->J + r * n, ld->Y + s * n, n);
        wk[r] = dot(ld->J + r * n, qdd, n) - ld->gamma[r];
    }
    if ((st = poe_cholesky(k, ld->A)) != POE_OK || (st = poe_cholesky_solve(k, ld->A, wk)) != POE_OK)
        return st;
    for (r = 0; r < k; ++r)
        for (j = 0; j < n; ++j)
            qdd[j] -= ld->Y[r * n + j] * wk[r];
    spread_wrenches(loops, count, wk, w);
    return poei_all_finite(qdd, n) && poei_all_finite(w, 6 * count) ? POE_OK : POE_ERR_NONFINITE;
}
