/* Sampled derivative rows at the check times: q_j^(r)(t_k) = sum_i
 * B_i^(r)(s_k) p_ij / T^r for r = 1, 2, 3 (velocity, acceleration, jerk)
 * within the joint's limit (limits.method POE_LIMITS_SAMPLED), and, at an
 * end that is not at rest, the given velocities as equalities
 * (start_velocity_set, end_velocity_set; with either method). No velocity
 * limit rows at an end at rest, where qd = 0 by construction; none for a
 * joint that is not a B-spline or is locked. A row is linear in the
 * control points; with a free duration dg/dT = -r g / T, and its curvature
 * is d2g/dp_ij dT = -r B_i^(r) / T^(r+1), d2g/dT2 = r (r + 1) g / T^2
 * (exact). The limits hold at the check times only: the dense check (nlp.h,
 * opt_dense) reports how far they are exceeded between them. */
#include <math.h>
#include <stdlib.h>
#include "nlp.h"

#define N POE_MAX_JOINTS

typedef struct sampled_row {
    int    point, joint;
    double lo, hi;
} sampled_row;

typedef struct sampled_rows {
    int          order;
    opt_points   pt;
    sampled_row *row;
    int          count;
    int          limited; /* some joint has limit rows */
} sampled_rows;

static void destroy(void *self)
{
    sampled_rows *t = self;
    if (!t)
        return;
    poei_opt_points_free(&t->pt);
    free(t->row);
    free(t);
}

static void add_row(sampled_rows *t, int k, int j, double lo, double hi)
{
    sampled_row *r = &t->row[t->count++];
    r->point = k;
    r->joint = j;
    r->lo = lo;
    r->hi = hi;
}

/* The rows of check time k: at an end the given velocity, else the limit
 * unless a velocity at an end at rest. */
static void rows_at(sampled_rows *t, const opt_view *v, int k)
{
    const poe_opt_trajectory *tr = &v->pb->trajectory;
    const poe_real *L = poei_opt_derivative_limits(v->pb, t->order);
    const int K = t->pt.count, end = k == 0 ? 1 : (k == K - 1 ? 2 : 0);
    const int rest = t->order == 1 && (end == 1 ? tr->rest_start : (end == 2 ? tr->rest_end : 0));
    const int limits = v->pb->limits.method == POE_LIMITS_SAMPLED;
    int j;
    for (j = 0; j < v->model->n; ++j) {
        const int set = t->order == 1 && (end == 1 ? tr->start_velocity_set[j]
                                                    : (end == 2 ? tr->end_velocity_set[j] : 0));
        const poe_real given = end == 1 ? tr->start_velocity[j] : tr->end_velocity[j];
        if (!v->spline[j] || tr->locked[j])
            continue;
        if (set)
            add_row(t, k, j, given, given);
        else if (limits && !rest && poei_opt_limited(L[j]))
            add_row(t, k, j, -L[j], L[j]);
    }
}

static poe_status create(opt_build *b, int order, void **self, const char **why)
{
    const int K = b->pb->limits.check_points;
    sampled_rows *t = calloc(1, sizeof *t);
    int k;
    *self = t;
    if (!t || !(t->row = malloc(sizeof(sampled_row) * (size_t)K * (size_t)b->model->n)) ||
        poei_opt_check_times(&t->pt, &b->v->tr->basis, K) != POE_OK)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    t->order = order;
    t->limited = poei_opt_derivative_limited(b->pb, order, POE_LIMITS_SAMPLED);
    for (k = 0; k < K; ++k)
        rows_at(t, b->v, k);
    return POE_OK;
}

OPT_PER_ORDER(create, POE_LIMITS_SAMPLED)

/* The velocity rows: sampled limits, or given end velocities. */
static int applies_velocity(const poe_opt_problem *pb)
{
    int j;
    for (j = 0; j < pb->model->n; ++j)
        if (pb->trajectory.start_velocity_set[j] || pb->trajectory.end_velocity_set[j])
            return 1;
    return limits_velocity(pb);
}

static int rows(const void *self)
{
    return ((const sampled_rows *)self)->count;
}

static poe_real row_time(const void *self, int r)
{
    const sampled_rows *t = self;
    return t->pt.s[t->row[r].point];
}

static void row_entry(const void *self, int r, int *joint, int *entry)
{
    *joint = ((const sampled_rows *)self)->row[r].joint;
    (void)entry;
}

static void row_bounds(const void *self, double *gl, double *gu)
{
    const sampled_rows *t = self;
    int r;
    for (r = 0; r < t->count; ++r) {
        gl[r] = t->row[r].lo;
        gu[r] = t->row[r].hi;
    }
}

/* The joint's control points of the span, then T. */
static void row_columns(const void *self, const opt_view *v, int r, opt_columns *c)
{
    const sampled_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree, f = t->pt.first[t->row[r].point];
    int i;
    for (i = f; i <= f + p; ++i)
        poei_opt_column(c, v->var[i * n + t->row[r].joint]);
    poei_opt_column(c, v->ixT);
}

/* The basis derivative of order r at row r's time, and the row's value. */
static const poe_real *row_basis(const sampled_rows *t, const opt_view *v, int r, double *g)
{
    const int n = v->tr->n, p = v->tr->basis.degree, j = t->row[r].joint;
    const int f = t->pt.first[t->row[r].point];
    const poe_real *B = poei_opt_point_basis(&t->pt, &v->tr->basis, t->row[r].point) +
                        t->order * (p + 1);
    double sum = 0;
    int i;
    for (i = 0; i <= p; ++i)
        sum += (double)(B[i] * v->P[(f + i) * n + j]);
    *g = sum / pow((double)v->T, t->order);
    return B;
}

static poe_status constraints(void *self, const opt_view *v, double *g)
{
    const sampled_rows *t = self;
    int r;
    for (r = 0; r < t->count; ++r) {
        row_basis(t, v, r, &g[r]);
        if (!isfinite(g[r]))
            return POE_ERR_NONFINITE;
    }
    return POE_OK;
}

/* dg/dp_(f + i),j = B_i^(r) / T^r; at fixed s, dg/dT = -r g / T. */
static poe_status jacobian(void *self, const opt_view *v, const opt_structure *s, double *values)
{
    const sampled_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree;
    const double Tr = pow((double)v->T, t->order);
    int r, i;
    for (r = 0; r < t->count; ++r) {
        const int j = t->row[r].joint, f = t->pt.first[t->row[r].point];
        double g;
        const poe_real *B = row_basis(t, v, r, &g);
        for (i = 0; i <= p; ++i) {
            const int c = v->var[(f + i) * n + j];
            if (c >= 0)
                v->dense[c] += (double)B[i] / Tr;
        }
        if (v->ixT >= 0)
            v->dense[v->ixT] += -t->order * g / (double)v->T;
        poei_opt_gather(v, s, r, values);
    }
    return POE_OK;
}

/* With a free duration: lambda (d2g/dp dT, d2g/dT2). */
static poe_status row_hessian(void *self, const opt_view *v, const opt_hessian *h, int r,
                              double lambda, double *values)
{
    const sampled_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree, j = t->row[r].joint;
    const int f = t->pt.first[t->row[r].point], o = t->order;
    const double T = (double)v->T, Tr1 = pow(T, o + 1);
    double g;
    const poe_real *B;
    int i;
    if (v->ixT < 0 || lambda == 0)
        return POE_OK;
    B = row_basis(t, v, r, &g);
    for (i = 0; i <= p; ++i) {
        const int c = v->var[(f + i) * n + j];
        if (c >= 0)
            values[poei_opt_hessian_position(h, v->ixT, c)] -= lambda * o * (double)B[i] / Tr1;
    }
    values[poei_opt_hessian_position(h, v->ixT, v->ixT)] += lambda * o * (o + 1) * g / (T * T);
    return POE_OK;
}

static int dense_entries(const void *self)
{
    return ((const sampled_rows *)self)->limited;
}

static poe_status dense(void *self, const opt_view *v, const poe_real *s, int count,
                        opt_dense *out)
{
    const sampled_rows *t = self;
    return poei_opt_derivative_dense(v, t->order, s, count, out);
}

const opt_term_ops poei_opt_velocity_rows =
    OPT_ORDER_ROWS("velocity rows", applies_velocity, create_velocity);
const opt_term_ops poei_opt_acceleration_rows =
    OPT_ORDER_ROWS("acceleration rows", limits_acceleration, create_acceleration);
const opt_term_ops poei_opt_jerk_rows =
    OPT_ORDER_ROWS("jerk rows", limits_jerk, create_jerk);
