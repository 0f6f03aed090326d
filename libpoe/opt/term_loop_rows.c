/* Loop closure rows: each loop's held closure error (poe/loops.h) within
 * half its tolerance, -tol/2 <= e_r(q(s_k)) <= tol/2, at the effort's
 * quadrature nodes, the check times and the problem's extra times (rows
 * that a dense check after a solve adds where the loops opened between
 * these; docs/closed_chains.md). A band, not an equality: a B-spline cannot
 * follow the nonlinear closure exactly at more times than it has control
 * points, only within a tolerance. The rows of time s_k depend on every
 * joint's control points of its span, through poe_loop_error's exact
 * derivative,
 *   de_r/dp_(i,l) = de_r/dq_l B_i(s_k),
 * and not on T (at fixed s) or the payload mass. Their curvature is left
 * out (hessian "auto" then picks the limited-memory one). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "loop_wrench.h"
#include "node.h"

#define N POE_MAX_JOINTS

typedef struct loop_rows {
    opt_points pt;
    int        k;                        /* rows per time */
    double     half[POE_MAX_LOOP_ROWS];  /* each row's bound */
    poe_real  *e, *D;                    /* the error and its derivative at a time */
} loop_rows;

static int applies(const poe_opt_problem *pb)
{
    return pb->loops.count > 0;
}

static int compare_reals(const void *a, const void *b)
{
    const poe_real x = *(const poe_real *)a, y = *(const poe_real *)b;
    return x < y ? -1 : x > y;
}

/* The times of the rows: the quadrature nodes, the check times and the
 * extra ones, sorted, without repeats, and without an end that is fixed
 * (its configuration is, and closes the loops: poe_opt_check). */
static poe_status row_times(const opt_build *b, loop_rows *t)
{
    const poe_opt_problem *pb = b->pb;
    const poe_bspline *bs = &b->v->tr->basis;
    const int p = bs->degree, G = pb->cost.quadrature_points, K = pb->limits.check_points;
    const int most = (bs->m - p) * G + K + pb->loops.nextra;
    const poe_real *gx, *gw;
    poe_real *s = malloc(sizeof(poe_real) * (size_t)(most + 1));
    poe_status st;
    int i, k, count = 0, kept = 0;
    if (!s)
        return POE_ERR_SIZE;
    if ((st = poe_gauss_legendre(G, &gx, &gw)) != POE_OK) {
        free(s);
        return st;
    }
    for (i = p; i < bs->m; ++i) {
        const poe_real u0 = bs->knots[i], u1 = bs->knots[i + 1];
        for (k = 0; u1 > u0 && k < G; ++k)
            s[count++] = (u0 + u1) / 2 + (u1 - u0) / 2 * gx[k];
    }
    for (k = 0; k < K; ++k)
        s[count++] = (poe_real)k / (poe_real)(K - 1);
    for (k = 0; k < pb->loops.nextra; ++k)
        s[count++] = pb->loops.extra[k];
    qsort(s, (size_t)count, sizeof *s, compare_reals);
    for (k = 0; k < count; ++k) {
        if ((s[k] <= 0 && !pb->trajectory.free_start) || (s[k] >= 1 && !pb->trajectory.free_end))
            continue;
        if (kept > 0 && s[k] - s[kept - 1] < 1e-12)
            continue;
        s[kept++] = s[k];
    }
    st = poei_opt_points_add(&t->pt, bs, s, kept);
    free(s);
    return st;
}

/* Why the cut wrenches have no solution at q (poei_opt_loop_wrench_solve
 * failed there): redundant rows, or passive joints the loops cannot hold. */
static const char *no_wrench(const opt_build *b, const poe_real *q)
{
    const poe_model *m = b->model;
    const int n = m->n;
    poe_real J[POE_MAX_LOOP_ROWS * N], G[POE_MAX_LOOP_ROWS * POE_MAX_LOOP_ROWS];
    int k, r, c, j;
    poe_loops_check(m, b->pb->loops.loop, b->pb->loops.count, &k);
    if (poe_loop_jacobian(m, b->v->d, b->pb->loops.loop, b->pb->loops.count, q, J) != POE_OK)
        return "the loops' Jacobian cannot be computed at the start";
    for (r = 0; r < k; ++r)
        for (c = 0; c < k; ++c) {
            poe_real s = 0;
            for (j = 0; j < n; ++j)
                s += J[r * n + j] * J[c * n + j];
            G[r * k + c] = s;
        }
    if (poe_cholesky(k, G) != POE_OK)
        return "the loops hold redundant components at the start configuration (their "
               "Jacobian has lower rank than the components held: an axis no joint moves "
               "along, or a loop held twice); hold fewer axes";
    return "the loops' cut wrenches cannot hold the passive joints' torques at zero at the "
           "start configuration (a passive joint outside every loop, or more passive joints "
           "than held loop components)";
}

static void destroy(void *self)
{
    loop_rows *t = self;
    if (!t)
        return;
    poei_opt_points_free(&t->pt);
    free(t->e);
    free(t->D);
    free(t);
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    const poe_opt_problem *pb = b->pb;
    const int n = b->model->n;
    poe_real tau[N], zero[N] = {0};
    loop_rows *t = calloc(1, sizeof *t);
    int l, r, row = 0;
    *self = t;
    if (!t)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    poe_loops_check(b->model, pb->loops.loop, pb->loops.count, &t->k);
    for (l = 0; l < pb->loops.count; ++l)
        for (r = 0; r < 6; ++r)
            if ((r < 3 ? pb->loops.loop[l].rotation_axes : pb->loops.loop[l].axes) >> (r % 3) & 1)
                t->half[row++] = (double)pb->loops.tolerance[l] / 2;
    t->e = malloc(sizeof(poe_real) * (size_t)t->k);
    t->D = malloc(sizeof(poe_real) * (size_t)(t->k * n));
    if (!t->e || !t->D || row_times(b, t) != POE_OK)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    /* the cut wrenches exist at the start (at rest), or the problem is refused */
    if (poe_rnea(b->model, b->v->d, pb->trajectory.q_start, zero, zero, tau) != POE_OK ||
        poei_opt_loop_wrench_solve(b->v->wrench, b->model, b->v->d, pb->trajectory.q_start, tau,
                                   NULL) != POE_OK)
        return poei_opt_refuse(why, no_wrench(b, pb->trajectory.q_start), POE_ERR_SINGULAR);
    return POE_OK;
}

static int rows(const void *self)
{
    const loop_rows *t = self;
    return t->pt.count * t->k;
}

static poe_real row_time(const void *self, int r)
{
    const loop_rows *t = self;
    return t->pt.s[r / t->k];
}

static void row_bounds(const void *self, double *gl, double *gu)
{
    const loop_rows *t = self;
    int r;
    for (r = 0; r < rows(self); ++r) {
        gl[r] = -t->half[r % t->k];
        gu[r] = t->half[r % t->k];
    }
}

/* Every joint's control points of the time's span. */
static void row_columns(const void *self, const opt_view *v, int r, opt_columns *c)
{
    const loop_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree, f = t->pt.first[r / t->k];
    int i, l;
    for (i = f; i <= f + p; ++i)
        for (l = 0; l < n; ++l)
            poei_opt_column(c, v->var[i * n + l]);
}

/* The error (and with D its derivative) at time k into t->e, t->D. */
static poe_status error_at(loop_rows *t, const opt_view *v, int k, int derivative)
{
    poe_real q[N], qd[N], qdd[N];
    poei_opt_node_state(v->P, v->tr->n, v->tr->basis.degree, t->pt.first[k],
                        poei_opt_point_basis(&t->pt, &v->tr->basis, k), v->T, q, qd, qdd);
    return poe_loop_error(v->model, v->d, v->pb->loops.loop, v->pb->loops.count, q, t->e,
                          derivative ? t->D : NULL);
}

static poe_status constraints(void *self, const opt_view *v, double *g)
{
    loop_rows *t = self;
    poe_status st;
    int k, r;
    for (k = 0; k < t->pt.count; ++k) {
        if ((st = error_at(t, v, k, 0)) != POE_OK)
            return st;
        for (r = 0; r < t->k; ++r)
            g[k * t->k + r] = (double)t->e[r];
    }
    return POE_OK;
}

static poe_status jacobian(void *self, const opt_view *v, const opt_structure *s,
                           double *values)
{
    loop_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree;
    poe_status st;
    int k, r, i, l;
    for (k = 0; k < t->pt.count; ++k) {
        const poe_real *B = poei_opt_point_basis(&t->pt, &v->tr->basis, k);
        const int f = t->pt.first[k];
        if ((st = error_at(t, v, k, 1)) != POE_OK)
            return st;
        for (r = 0; r < t->k; ++r) {
            for (i = 0; i <= p; ++i)
                for (l = 0; l < n; ++l) {
                    const int c = v->var[(f + i) * n + l];
                    if (c >= 0)
                        v->dense[c] += (double)(t->D[r * n + l] * B[i]);
                }
            poei_opt_gather(v, s, k * t->k + r, values);
        }
    }
    return POE_OK;
}

const opt_term_ops poei_opt_loop_rows = {
    .name = "loop rows",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    .rows = rows,
    .row_time = row_time,
    .row_bounds = row_bounds,
    .row_columns = row_columns,
    .constraints = constraints,
    .jacobian = jacobian,
    .curvature = OPT_CURVATURE_LEFT_OUT,
};
