/* Velocity rows at the check times: qd_j(t_k) = sum_i B_i'(s_k) p_ij / T
 * within the model's velocity limits (limits.velocity), and at an end that
 * is not at rest the given velocities as equalities (start_velocity_set,
 * end_velocity_set). No limit rows at an end at rest, where qd = 0 by
 * construction; none for a joint that is not a B-spline. A row is linear
 * in the control points; with a free duration dqd/dT = -qd / T, and its
 * curvature is d2qd/dp_ij dT = -B_i' / T^2, d2qd/dT2 = 2 qd / T^2
 * (exact). */
#include <math.h>
#include <stdlib.h>
#include "node.h"

#define N POE_MAX_JOINTS

typedef struct velocity_row {
    int    point, joint;
    double lo, hi;
} velocity_row;

typedef struct velocity_rows {
    opt_points    pt;
    velocity_row *row;
    int           count;
} velocity_rows;

static int applies(const poe_opt_problem *pb)
{
    int j;
    for (j = 0; j < pb->model->n; ++j)
        if (pb->trajectory.start_velocity_set[j] || pb->trajectory.end_velocity_set[j])
            return 1;
    return pb->limits.velocity;
}

static void destroy(void *self)
{
    velocity_rows *t = self;
    if (!t)
        return;
    poei_opt_points_free(&t->pt);
    free(t->row);
    free(t);
}

static void add_row(velocity_rows *t, int k, int j, double lo, double hi)
{
    velocity_row *r = &t->row[t->count++];
    r->point = k;
    r->joint = j;
    r->lo = lo;
    r->hi = hi;
}

/* The rows of check time k: at an end the given velocity, else the limit
 * unless at rest. */
static void rows_at(velocity_rows *t, const opt_view *v, int k)
{
    const poe_opt_trajectory *tr = &v->pb->trajectory;
    const poe_model *m = v->model;
    const int K = t->pt.count, end = k == 0 ? 1 : (k == K - 1 ? 2 : 0);
    const int rest = end == 1 ? tr->rest_start : (end == 2 ? tr->rest_end : 0);
    int j;
    for (j = 0; j < m->n; ++j) {
        const int set = end == 1 ? tr->start_velocity_set[j]
                                 : (end == 2 ? tr->end_velocity_set[j] : 0);
        const poe_real given = end == 1 ? tr->start_velocity[j] : tr->end_velocity[j];
        if (!v->spline[j])
            continue;
        if (set)
            add_row(t, k, j, given, given);
        else if (v->pb->limits.velocity && !rest && isfinite(m->velocity[j]))
            add_row(t, k, j, -m->velocity[j], m->velocity[j]);
    }
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    const int K = b->pb->limits.check_points;
    velocity_rows *t = calloc(1, sizeof *t);
    int k;
    *self = t;
    if (!t || !(t->row = malloc(sizeof(velocity_row) * (size_t)K * (size_t)b->model->n)) ||
        poei_opt_check_times(&t->pt, &b->v->tr->basis, K) != POE_OK)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (k = 0; k < K; ++k)
        rows_at(t, b->v, k);
    return POE_OK;
}

static int rows(const void *self)
{
    return ((const velocity_rows *)self)->count;
}

static poe_real row_time(const void *self, int r)
{
    const velocity_rows *t = self;
    return t->pt.s[t->row[r].point];
}

static void row_bounds(const void *self, double *gl, double *gu)
{
    const velocity_rows *t = self;
    int r;
    for (r = 0; r < t->count; ++r) {
        gl[r] = t->row[r].lo;
        gu[r] = t->row[r].hi;
    }
}

/* The joint's control points of the span, then T. */
static void row_columns(const void *self, const opt_view *v, int r, opt_columns *c)
{
    const velocity_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree, f = t->pt.first[t->row[r].point];
    int i;
    for (i = f; i <= f + p; ++i)
        poei_opt_column(c, v->var[i * n + t->row[r].joint]);
    poei_opt_column(c, v->ixT);
}

/* The state at check time k into q, qd, qdd. */
static void state(const velocity_rows *t, const opt_view *v, int k, poe_real *q, poe_real *qd,
                  poe_real *qdd)
{
    poei_opt_node_state(v->P, v->tr->n, v->tr->basis.degree, t->pt.first[k],
                        poei_opt_point_basis(&t->pt, &v->tr->basis, k), v->T, q, qd, qdd);
}

static poe_status constraints(void *self, const opt_view *v, double *g)
{
    const velocity_rows *t = self;
    poe_real q[N], qd[N], qdd[N];
    int r, k = -1;
    for (r = 0; r < t->count; ++r) {
        if (t->row[r].point != k) {
            k = t->row[r].point;
            state(t, v, k, q, qd, qdd);
        }
        g[r] = (double)qd[t->row[r].joint];
        if (!isfinite(g[r]))
            return POE_ERR_NONFINITE;
    }
    return POE_OK;
}

/* qd_j = sum_r B'_r p_(f + r),j / T; at fixed s, dqd_j/dT = -qd_j / T. */
static poe_status jacobian(void *self, const opt_view *v, const opt_structure *s, double *values)
{
    const velocity_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree;
    poe_real q[N], qd[N], qdd[N];
    int r, i, k = -1;
    for (r = 0; r < t->count; ++r) {
        const int j = t->row[r].joint, f = t->pt.first[t->row[r].point];
        const poe_real *B = poei_opt_point_basis(&t->pt, &v->tr->basis, t->row[r].point);
        if (t->row[r].point != k) {
            k = t->row[r].point;
            state(t, v, k, q, qd, qdd);
        }
        for (i = 0; i <= p; ++i) {
            const int c = v->var[(f + i) * n + j];
            if (c >= 0)
                v->dense[c] += (double)(B[p + 1 + i] / v->T);
        }
        if (v->ixT >= 0)
            v->dense[v->ixT] += (double)(-qd[j] / v->T);
        poei_opt_gather(v, s, r, values);
    }
    return POE_OK;
}

/* With a free duration: lambda (d2qd_j/dp dT, d2qd_j/dT2). */
static poe_status row_hessian(void *self, const opt_view *v, const opt_hessian *h, int r,
                              double lambda, double *values)
{
    const velocity_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree, j = t->row[r].joint;
    const int f = t->pt.first[t->row[r].point];
    const poe_real *B = poei_opt_point_basis(&t->pt, &v->tr->basis, t->row[r].point);
    const poe_real T = v->T;
    double qd = 0;
    int i;
    if (v->ixT < 0 || lambda == 0)
        return POE_OK;
    for (i = 0; i <= p; ++i) {
        const int c = v->var[(f + i) * n + j];
        qd += (double)(B[p + 1 + i] * v->P[(f + i) * n + j] / T);
        if (c >= 0)
            values[poei_opt_hessian_position(h, v->ixT, c)] -=
                lambda * (double)(B[p + 1 + i] / (T * T));
    }
    values[poei_opt_hessian_position(h, v->ixT, v->ixT)] += lambda * 2 * qd / (double)(T * T);
    return POE_OK;
}

const opt_term_ops poei_opt_velocity_rows = {
    .name = "velocity rows",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    .rows = rows,
    .row_time = row_time,
    .row_bounds = row_bounds,
    .row_columns = row_columns,
    .constraints = constraints,
    .jacobian = jacobian,
    .curvature = OPT_CURVATURE_EXACT,
    .row_hessian = row_hessian,
};
