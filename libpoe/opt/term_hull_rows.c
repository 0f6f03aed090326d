/* Derivative limits along the whole motion by the convex hull (limits.method
 * POE_LIMITS_HULL): the r-th derivative in s of a clamped B-spline of
 * degree p with control points p_i is a B-spline of degree p - r with
 * control points linear in them (Piegl & Tiller, The NURBS Book, eq. 3.8),
 *
 *   Q_i^(k) = (p - k + 1) / (u_(i+p+1) - u_(i+k)) (Q_(i+1)^(k-1) - Q_i^(k-1)),
 *   Q^(0) = p,   i = 0 .. m - k - 1,
 *
 * and a B-spline lies in the convex hull of its control points, so
 * |Q_i^(r)| <= L T^r for all i bounds |q^(r)(t)| = |d^r q / ds^r| / T^r by L
 * at every instant. With the duration fixed each Q_i^(r) is one row,
 * Q_i^(r) / (L T^r) within [-1, 1]; with it free, two rows, Q_i^(r) / L -
 * T^r <= 0 and Q_i^(r) / L + T^r >= 0, linear in the control points, with
 * d/dT = -+ r T^(r-1) and the curvature d2/dT2 = -+ r (r - 1) T^(r-2)
 * (exact). Rows with no free variable (the repeated control points of an
 * end at rest, a locked joint) are left out. One term per order: velocity,
 * acceleration, jerk. */
#include <math.h>
#include <stdlib.h>
#include "nlp.h"

#define MAX_ORDER 3

typedef struct hull_row {
    int      joint, first; /* the row's control points are first .. first + order */
    int      sign;         /* 0: T fixed (one row); +1: Q - L T^r <= 0; -1: Q + L T^r >= 0 */
    poe_real coef[MAX_ORDER + 1];
    poe_real s;            /* where along the motion it bounds (the middle of its
                              function's support): its place in the rows' order */
} hull_row;

typedef struct hull_rows {
    int       order;
    hull_row *row;
    int       count;
} hull_rows;

static void destroy(void *self)
{
    hull_rows *t = self;
    if (!t)
        return;
    free(t->row);
    free(t);
}

/* The coefficients c_e (e = 0 .. r) of Q_i^(r) = sum_e c_e p_(i+e), by the
 * recursion above: level[a] holds Q_(i+a)^(k) over p_(i+a) .. p_(i+a+k). */
static void derivative_coefficients(const poe_bspline *b, int i, int r, poe_real *c)
{
    const int p = b->degree;
    poe_real level[MAX_ORDER + 1][MAX_ORDER + 1];
    int k, a, e;
    for (a = 0; a <= r; ++a)
        level[a][0] = 1;
    for (k = 1; k <= r; ++k)
        for (a = 0; a + k <= r; ++a) {
            const poe_real f =
                (poe_real)(p - k + 1) / (b->knots[i + a + p + 1] - b->knots[i + a + k]);
            poe_real next[MAX_ORDER + 1];
            for (e = 0; e <= k; ++e)
                next[e] = f * ((e > 0 ? level[a + 1][e - 1] : 0) - (e < k ? level[a][e] : 0));
            for (e = 0; e <= k; ++e)
                level[a][e] = next[e];
        }
    for (e = 0; e <= r; ++e)
        c[e] = level[0][e];
}

/* 1 when some variable has a coefficient in the row (the repeated control
 * points share one: theirs are summed). */
static int has_variable(const opt_view *v, const hull_row *h, int order)
{
    const int n = v->tr->n;
    double scale = 0;
    int k, l;
    for (k = 0; k <= order; ++k)
        scale = fmax(scale, fabs((double)h->coef[k]));
    for (k = 0; k <= order; ++k) {
        const int c = v->var[(h->first + k) * n + h->joint];
        double sum = 0;
        if (c < 0)
            continue;
        for (l = 0; l <= order; ++l)
            if (v->var[(h->first + l) * n + h->joint] == c)
                sum += (double)h->coef[l];
        if (fabs(sum) > 1e-12 * scale)
            return 1;
    }
    return 0;
}

static poe_status create(opt_build *b, int order, void **self, const char **why)
{
    const opt_view *v = b->v;
    const poe_bspline *basis = &v->tr->basis;
    const poe_real *L = poei_opt_derivative_limits(b->pb, order);
    const int n = v->tr->n, m = basis->m, p = basis->degree, free_T = v->ixT >= 0;
    hull_rows *t = calloc(1, sizeof *t);
    int i, j, side;
    *self = t;
    if (!t || !(t->row = malloc(sizeof(hull_row) * (size_t)(2 * m * n + 1))))
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    t->order = order;
    for (i = 0; i + order < m; ++i)
        for (j = 0; j < n; ++j) {
            hull_row h;
            if (!v->spline[j] || b->pb->trajectory.locked[j] || !poei_opt_limited(L[j]))
                continue;
            h.joint = j;
            h.first = i;
            derivative_coefficients(basis, i, order, h.coef);
            h.s = (basis->knots[i + order] + basis->knots[i + p + 1]) / 2;
            if (!has_variable(v, &h, order))
                continue;
            for (side = 0; side < 1 + free_T; ++side) {
                h.sign = free_T ? (side ? -1 : 1) : 0;
                t->row[t->count++] = h;
            }
        }
    return POE_OK;
}

OPT_PER_ORDER(create, POE_LIMITS_HULL)

static int rows(const void *self)
{
    return ((const hull_rows *)self)->count;
}

static poe_real row_time(const void *self, int r)
{
    return ((const hull_rows *)self)->row[r].s;
}

/* Q / (L T^r) within [-1, 1] (T fixed); Q / L - T^r <= 0, Q / L + T^r >= 0. */
static void row_entry(const void *self, int r, int *joint, int *entry)
{
    *joint = ((const hull_rows *)self)->row[r].joint;
    (void)entry;
}

static void row_bounds(const void *self, double *gl, double *gu)
{
    const hull_rows *t = self;
    int r;
    for (r = 0; r < t->count; ++r) {
        const int sign = t->row[r].sign;
        gl[r] = sign > 0 ? -OPT_INF : (sign < 0 ? 0 : -1);
        gu[r] = sign < 0 ? OPT_INF : (sign > 0 ? 0 : 1);
    }
}

/* The row's control points of its joint, then T. */
static void row_columns(const void *self, const opt_view *v, int r, opt_columns *c)
{
    const hull_rows *t = self;
    const hull_row *h = &t->row[r];
    int k;
    for (k = 0; k <= t->order; ++k)
        poei_opt_column(c, v->var[(h->first + k) * v->tr->n + h->joint]);
    if (h->sign)
        poei_opt_column(c, v->ixT);
}

/* The scale of row h's Q: 1 / L, or 1 / (L T^r) with T fixed. */
static double row_scale(const hull_rows *t, const opt_view *v, const hull_row *h)
{
    const double L = (double)poei_opt_derivative_limits(v->pb, t->order)[h->joint];
    return h->sign ? 1 / L : 1 / (L * pow((double)v->T, t->order));
}

static poe_status constraints(void *self, const opt_view *v, double *g)
{
    const hull_rows *t = self;
    const int n = v->tr->n;
    int r, k;
    for (r = 0; r < t->count; ++r) {
        const hull_row *h = &t->row[r];
        double q = 0;
        for (k = 0; k <= t->order; ++k)
            q += (double)(h->coef[k] * v->P[(h->first + k) * n + h->joint]);
        g[r] = q * row_scale(t, v, h) - h->sign * pow((double)v->T, t->order);
        if (!isfinite(g[r]))
            return POE_ERR_NONFINITE;
    }
    return POE_OK;
}

static poe_status jacobian(void *self, const opt_view *v, const opt_structure *s, double *values)
{
    const hull_rows *t = self;
    const int n = v->tr->n, o = t->order;
    int r, k;
    for (r = 0; r < t->count; ++r) {
        const hull_row *h = &t->row[r];
        const double scale = row_scale(t, v, h);
        for (k = 0; k <= o; ++k) {
            const int c = v->var[(h->first + k) * n + h->joint];
            if (c >= 0)
                v->dense[c] += (double)h->coef[k] * scale;
        }
        if (h->sign)
            v->dense[v->ixT] -= h->sign * o * pow((double)v->T, o - 1);
        poei_opt_gather(v, s, r, values);
    }
    return POE_OK;
}

/* d2g/dT2 = -sign r (r - 1) T^(r-2); the rest is linear. */
static poe_status row_hessian(void *self, const opt_view *v, const opt_hessian *h, int r,
                              double lambda, double *values)
{
    const hull_rows *t = self;
    const int o = t->order, sign = t->row[r].sign;
    if (!sign || o < 2 || lambda == 0)
        return POE_OK;
    values[poei_opt_hessian_position(h, v->ixT, v->ixT)] -=
        lambda * sign * o * (o - 1) * pow((double)v->T, o - 2);
    return POE_OK;
}

static int dense_entries(const void *self)
{
    (void)self;
    return 1;
}

static poe_status dense(void *self, const opt_view *v, const poe_real *s, int count,
                        opt_dense *out)
{
    return poei_opt_derivative_dense(v, ((const hull_rows *)self)->order, s, count, out);
}

const opt_term_ops poei_opt_hull_velocity =
    OPT_ORDER_ROWS("velocity hull rows", limits_velocity, create_velocity);
const opt_term_ops poei_opt_hull_acceleration =
    OPT_ORDER_ROWS("acceleration hull rows", limits_acceleration, create_acceleration);
const opt_term_ops poei_opt_hull_jerk =
    OPT_ORDER_ROWS("jerk hull rows", limits_jerk, create_jerk);
