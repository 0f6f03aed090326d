/* Rest-to-rest B-spline trajectories: the map between variables and
 * control points, bounds, and time scaling. */
#include "poe/trajectory.h"
#include "internal.h"

poe_status poe_trajectory_init(poe_trajectory *tr, int degree, int m, int n, int free_start,
                               int free_end)
{
    if (!tr)
        return POE_ERR_NULL;
    if (degree != 3 && degree != 5)
        return POE_ERR_ARGUMENT;
    if (n < 1 || n > POE_MAX_JOINTS || m < degree + 1 || m > POE_MAX_CONTROL_POINTS)
        return POE_ERR_SIZE;
    if ((free_start != 0 && free_start != 1) || (free_end != 0 && free_end != 1))
        return POE_ERR_ARGUMENT;
    tr->n = n;
    tr->rest = (degree + 1) / 2;
    tr->free_start = free_start;
    tr->free_end = free_end;
    tr->rest_start = tr->rest_end = 1;
    return poe_bspline_uniform(&tr->basis, degree, m, 0, 1);
}

/* The control points tied to the start (lead) and to the end (tail). */
static int lead(const poe_trajectory *tr)
{
    return tr->rest_start ? tr->rest : 1;
}

static int tail(const poe_trajectory *tr)
{
    return tr->rest_end ? tr->rest : 1;
}

static int interior(const poe_trajectory *tr)
{
    return tr->basis.m - lead(tr) - tail(tr);
}

poe_status poe_trajectory_set_rest(poe_trajectory *tr, int rest_start, int rest_end)
{
    if (!tr)
        return POE_ERR_NULL;
    if ((rest_start != 0 && rest_start != 1) || (rest_end != 0 && rest_end != 1))
        return POE_ERR_ARGUMENT;
    tr->rest_start = rest_start;
    tr->rest_end = rest_end;
    return POE_OK;
}

int poe_trajectory_num_variables(const poe_trajectory *tr)
{
    if (!tr)
        return 0;
    return (interior(tr) + tr->free_start + tr->free_end) * tr->n;
}

static poe_status check(const poe_trajectory *tr)
{
    poe_status st;
    if (!tr)
        return POE_ERR_NULL;
    if ((st = poe_bspline_check(&tr->basis)) != POE_OK)
        return st;
    if (tr->n < 1 || tr->n > POE_MAX_JOINTS || tr->rest != (tr->basis.degree + 1) / 2 ||
        interior(tr) < 0)
        return POE_ERR_SIZE;
    if ((tr->rest_start != 0 && tr->rest_start != 1) || (tr->rest_end != 0 && tr->rest_end != 1))
        return POE_ERR_ARGUMENT;
    return POE_OK;
}

/* Where the rows of P come from: row i of P is row src(i) of x, or (-1)
 * the fixed start, (-2) the fixed end. */
static int source_row(const poe_trajectory *tr, int i)
{
    const int m = tr->basis.m, off = tr->free_start;
    if (i < lead(tr))
        return tr->free_start ? 0 : -1;
    if (i >= m - tail(tr))
        return tr->free_end ? off + interior(tr) : -2;
    return off + i - lead(tr);
}

int poe_trajectory_variable_index(const poe_trajectory *tr, int i, int j)
{
    int s;
    if (check(tr) != POE_OK || i < 0 || i >= tr->basis.m || j < 0 || j >= tr->n)
        return -1;
    s = source_row(tr, i);
    return s < 0 ? -1 : s * tr->n + j;
}

poe_status poe_trajectory_control_points(const poe_trajectory *tr, const poe_real *x,
                                         const poe_real *q0, const poe_real *q1, poe_real *P)
{
    poe_status st;
    int i, j, n;
    if ((st = check(tr)) != POE_OK)
        return st;
    if (!x || !P || (!tr->free_start && !q0) || (!tr->free_end && !q1))
        return POE_ERR_NULL;
    n = tr->n;
    if (!poei_all_finite(x, poe_trajectory_num_variables(tr)) ||
        (!tr->free_start && !poei_all_finite(q0, n)) || (!tr->free_end && !poei_all_finite(q1, n)))
        return POE_ERR_NONFINITE;
    for (i = 0; i < tr->basis.m; ++i) {
        const int s = source_row(tr, i);
        const poe_real *row = s == -1 ? q0 : (s == -2 ? q1 : x + s * n);
        for (j = 0; j < n; ++j)
            P[i * n + j] = row[j];
    }
    return POE_OK;
}

poe_status poe_trajectory_variables(const poe_trajectory *tr, const poe_real *P, poe_real *x)
{
    poe_status st;
    int i, j, n;
    if ((st = check(tr)) != POE_OK)
        return st;
    if (!P || !x)
        return POE_ERR_NULL;
    n = tr->n;
    if (!poei_all_finite(P, tr->basis.m * n)) /* the rows of fixed ends too */
        return POE_ERR_NONFINITE;
    for (i = 0; i < tr->basis.m; ++i) {
        const int s = source_row(tr, i);
        if (s >= 0)
            for (j = 0; j < n; ++j)
                x[s * n + j] = P[i * n + j];
    }
    return poei_all_finite(x, poe_trajectory_num_variables(tr)) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_trajectory_straight_line(const poe_trajectory *tr, const poe_real *q0,
                                        const poe_real *q1, poe_real *x)
{
    poe_status st;
    int i, j, n, m, a, b;
    if ((st = check(tr)) != POE_OK)
        return st;
    if (!q0 || !q1 || !x)
        return POE_ERR_NULL;
    n = tr->n;
    m = tr->basis.m;
    a = lead(tr);
    b = tail(tr);
    if (!poei_all_finite(q0, n) || !poei_all_finite(q1, n))
        return POE_ERR_NONFINITE;
    for (i = 0; i < m; ++i) {
        /* the rows tied to the start at q0, those tied to the end at q1,
         * the others evenly between */
        const int k = i < a ? 0 : (i >= m - b ? m - a - b + 1 : i - a + 1);
        const poe_real f = (poe_real)k / (poe_real)(m - a - b + 1);
        const int s = source_row(tr, i);
        if (s >= 0)
            for (j = 0; j < n; ++j)
                x[s * n + j] = q0[j] + f * (q1[j] - q0[j]);
    }
    /* q1 - q0 overflows for ends near the limits of poe_real */
    return poei_all_finite(x, poe_trajectory_num_variables(tr)) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_trajectory_gradient(const poe_trajectory *tr, const poe_real *dP, poe_real *dx)
{
    poe_status st;
    int i, j, n, nx;
    if ((st = check(tr)) != POE_OK)
        return st;
    if (!dP || !dx)
        return POE_ERR_NULL;
    n = tr->n;
    if (!poei_all_finite(dP, tr->basis.m * n)) /* the rows of fixed ends too */
        return POE_ERR_NONFINITE;
    nx = poe_trajectory_num_variables(tr);
    for (i = 0; i < nx; ++i)
        dx[i] = 0;
    for (i = 0; i < tr->basis.m; ++i) {
        const int s = source_row(tr, i);
        if (s >= 0)
            for (j = 0; j < n; ++j)
                dx[s * n + j] += dP[i * n + j];
    }
    return poei_all_finite(dx, nx) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_trajectory_bounds(const poe_trajectory *tr, const poe_real *lower,
                                 const poe_real *upper, poe_real *xl, poe_real *xu)
{
    poe_status st;
    int i, j, n, rows;
    if ((st = check(tr)) != POE_OK)
        return st;
    if (!lower || !upper || !xl || !xu)
        return POE_ERR_NULL;
    n = tr->n;
    for (j = 0; j < n; ++j)
        if (isnan(lower[j]) || isnan(upper[j]))
            return POE_ERR_NONFINITE;
        else if (lower[j] > upper[j])
            return POE_ERR_LIMITS;
    rows = poe_trajectory_num_variables(tr) / n;
    for (i = 0; i < rows; ++i)
        for (j = 0; j < n; ++j) {
            xl[i * n + j] = lower[j];
            xu[i * n + j] = upper[j];
        }
    return POE_OK;
}

static poe_status check_time(const poe_trajectory *tr, const poe_real *P, poe_real T, poe_real t)
{
    poe_status st;
    if ((st = check(tr)) != POE_OK)
        return st;
    if (!P)
        return POE_ERR_NULL;
    if (!isfinite(T) || !isfinite(t))
        return POE_ERR_NONFINITE;
    if (!(T > 0) || t < 0 || t > T)
        return POE_ERR_ARGUMENT;
    return POE_OK;
}

poe_status poe_trajectory_eval(const poe_trajectory *tr, const poe_real *P, poe_real T,
                               poe_real t, poe_real *q, poe_real *qd, poe_real *qdd,
                               poe_real *qddd)
{
    poe_status st;
    int j;
    const poe_real s = t / T;
    if ((st = check_time(tr, P, T, t)) != POE_OK)
        return st;
    /* q(t) = Q(s): each time derivative brings a factor 1 / T */
    if ((st = poe_bspline_eval(&tr->basis, P, tr->n, s > 1 ? 1 : s, q, qd, qdd, qddd)) != POE_OK)
        return st;
    for (j = 0; j < tr->n; ++j) {
        if (qd)
            qd[j] /= T;
        if (qdd)
            qdd[j] /= T * T;
        if (qddd)
            qddd[j] /= T * T * T;
    }
    /* a short T overflows the derivatives (and T * T can underflow) */
    return (!qd || poei_all_finite(qd, tr->n)) && (!qdd || poei_all_finite(qdd, tr->n)) &&
                   (!qddd || poei_all_finite(qddd, tr->n))
               ? POE_OK
               : POE_ERR_NONFINITE;
}

poe_status poe_trajectory_eval_dT(const poe_trajectory *tr, const poe_real *P, poe_real T,
                                  poe_real t, poe_real *dq_dT, poe_real *dqd_dT,
                                  poe_real *dqdd_dT)
{
    poe_real qd[POE_MAX_JOINTS], qdd[POE_MAX_JOINTS];
    poe_status st;
    int j;
    if (!dq_dT || !dqd_dT || !dqdd_dT)
        return POE_ERR_NULL;
    if ((st = poe_trajectory_eval(tr, P, T, t, NULL, qd, qdd, NULL)) != POE_OK)
        return st;
    for (j = 0; j < tr->n; ++j) {
        dq_dT[j] = 0;
        dqd_dT[j] = -qd[j] / T;
        dqdd_dT[j] = -2 * qdd[j] / T;
    }
    return poei_all_finite(dqd_dT, tr->n) && poei_all_finite(dqdd_dT, tr->n) ? POE_OK : POE_ERR_NONFINITE;
}
