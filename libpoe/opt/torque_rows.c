/* Rows on the joint torques at the check times and at the times a
 * refinement adds (torque_rows.h, nlp.h's opt_dense). Row
 * tau_j(t_k) depends on the control points of t_k's span (all joints), on
 * T (qd, qdd scale as 1/T, 1/T^2 at fixed s) and on the payload mass:
 *
 *   dtau_j/dp_(i,l) = dtau_j/dq_l B_i + dtau_j/dqd_l B_i' / T + dtau_j/dqdd_l B_i'' / T^2,
 *   dtau_j/dT = -(dtau_j/dqd qd + 2 dtau_j/dqdd qdd) / T,   dtau_j/dm = tau_unit,j
 *
 * (node.h). The curvature of the rows of one check time, weighted by their
 * multipliers g_j, is that of phi = g . tau(y(z), m) at its state:
 * poei_opt_node_curvature, once for all the rows of the time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "node.h"
#include "torque_rows.h"

#define N POE_MAX_JOINTS

typedef struct torque_row {
    int    point, joint;
    double lo, hi;
} torque_row;

typedef struct torque_rows {
    opt_points  pt;
    torque_row *row;
    int         count, room;
    const char *label;           /* the dense check's, or NULL: none */
    int         limited[N];      /* joint j has rows, within lo[j] .. hi[j] */
    double      lo[N], hi[N];
    opt_node    node;
    int         pending; /* the Hessian: the check time whose multipliers g holds, or -1 */
    poe_real    g[N];
} torque_rows;

/* Room for more rows. */
static int reserve(torque_rows *t, int more)
{
    torque_row *row;
    if (t->count + more <= t->room)
        return 1;
    if (!(row = realloc(t->row, sizeof(torque_row) * (size_t)(t->count + more))))
        return 0;
    t->row = row;
    t->room = t->count + more;
    return 1;
}

static void add_row(torque_rows *t, int k, int j)
{
    torque_row *r = &t->row[t->count++];
    r->point = k;
    r->joint = j;
    r->lo = t->lo[j];
    r->hi = t->hi[j];
}

poe_status poei_opt_torque_rows_create(opt_build *b, opt_torque_row_rule rule,
                                       const char *label, void **self, const char **why)
{
    const int K = b->pb->limits.check_points, n = b->model->n;
    torque_rows *t = calloc(1, sizeof *t);
    int k, j;
    *self = t;
    if (!t || !reserve(t, K * n) || poei_opt_check_times(&t->pt, &b->v->tr->basis, K) != POE_OK ||
        poei_opt_node_init(&t->node, b->v) != POE_OK)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    t->pending = -1;
    t->label = label;
    for (j = 0; j < n; ++j)
        t->limited[j] = rule(b->pb, j, &t->lo[j], &t->hi[j]);
    for (k = 0; k < K; ++k)
        for (j = 0; j < n; ++j)
            if (t->limited[j])
                add_row(t, k, j);
    return POE_OK;
}

void poei_opt_torque_rows_destroy(void *self)
{
    torque_rows *t = self;
    if (!t)
        return;
    poei_opt_points_free(&t->pt);
    poei_opt_node_free(&t->node);
    free(t->row);
    free(t);
}

int poei_opt_torque_rows_count(const void *self)
{
    return ((const torque_rows *)self)->count;
}

poe_real poei_opt_torque_rows_time(const void *self, int r)
{
    const torque_rows *t = self;
    return t->pt.s[t->row[r].point];
}

void poei_opt_torque_rows_bounds(const void *self, double *gl, double *gu)
{
    const torque_rows *t = self;
    int r;
    for (r = 0; r < t->count; ++r) {
        gl[r] = t->row[r].lo;
        gu[r] = t->row[r].hi;
    }
}

void poei_opt_torque_rows_entry(const void *self, int r, int *joint, int *entry)
{
    *joint = ((const torque_rows *)self)->row[r].joint;
    (void)entry;
}

/* Every joint's control points of the span, then T and the mass. */
void poei_opt_torque_rows_columns(const void *self, const opt_view *v, int r, opt_columns *c)
{
    const torque_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree, f = t->pt.first[t->row[r].point];
    int i, l;
    for (i = f; i <= f + p; ++i)
        for (l = 0; l < n; ++l)
            poei_opt_column(c, v->var[i * n + l]);
    poei_opt_column(c, v->ixT);
    poei_opt_column(c, v->ixm);
}

static void state(const torque_rows *t, const opt_view *v, int k, poe_real *q, poe_real *qd,
                  poe_real *qdd)
{
    poei_opt_node_state(v->P, v->tr->n, v->tr->basis.degree, t->pt.first[k],
                        poei_opt_point_basis(&t->pt, &v->tr->basis, k), v->T, q, qd, qdd);
}

poe_status poei_opt_torque_rows_values(void *self, const opt_view *v, double *g)
{
    const torque_rows *t = self;
    poe_real q[N], qd[N], qdd[N], tau[N];
    poe_status st;
    int r, k = -1;
    for (r = 0; r < t->count; ++r) {
        if (t->row[r].point != k) {
            k = t->row[r].point;
            state(t, v, k, q, qd, qdd);
            if ((st = poei_opt_node_torque(v, q, qd, qdd, tau, NULL)) != POE_OK)
                return st;
        }
        g[r] = (double)tau[t->row[r].joint];
        if (!isfinite(g[r]))
            return POE_ERR_NONFINITE;
    }
    return POE_OK;
}

int poei_opt_torque_rows_entries(const void *self)
{
    const torque_rows *t = self;
    int j;
    for (j = 0; t->label && j < N; ++j)
        if (t->limited[j])
            return 1;
    return 0;
}

/* How far tau_j is beyond its bounds, relative to the larger of them. */
static double excess(const torque_rows *t, int j, double tau)
{
    return fmax(tau - t->hi[j], t->lo[j] - tau) / fmax(fabs(t->lo[j]), fabs(t->hi[j]));
}

/* The torques on the grid, each limited joint's violation tracked. */
poe_status poei_opt_torque_rows_dense(void *self, const opt_view *v, const poe_real *s,
                                      int count, opt_dense *out)
{
    const torque_rows *t = self;
    const int n = v->tr->n, p = v->tr->basis.degree;
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[N], qd[N], qdd[N], tau[N];
    opt_peaks peak[N];
    poe_status st;
    int i, j, first, kink;
    out->label = t->label;
    out->item = -1;
    out->tolerance = OPT_TORQUE_TOLERANCE;
    memset(peak, 0, sizeof peak);
    for (i = 0; i < count; ++i) {
        if ((st = poe_bspline_basis(&v->tr->basis, s[i], 2, &first, B)) != POE_OK)
            return st;
        poei_opt_node_state(v->P, n, p, first, B, v->T, q, qd, qdd);
        if ((st = poei_opt_node_torque(v, q, qd, qdd, tau, NULL)) != POE_OK)
            return st;
        kink = poei_opt_kink(&v->tr->basis, first, s[i], 2);
        for (j = 0; j < n; ++j)
            if (t->limited[j])
                poei_opt_peaks_feed(&peak[j], s[i], excess(t, j, (double)tau[j]), kink, j, out);
    }
    for (j = 0; j < n; ++j)
        if (t->limited[j])
            poei_opt_peaks_end(&peak[j], j, out);
    return POE_OK;
}

/* 1 when joint j has a row within OPT_REFINE_APART of s. */
static int has_row_near(const torque_rows *t, int j, poe_real s)
{
    int r;
    for (r = 0; r < t->count; ++r)
        if (t->row[r].joint == j && fabs((double)(t->pt.s[t->row[r].point] - s)) < OPT_REFINE_APART)
            return 1;
    return 0;
}

/* The times of joint j's rows nearest s on either side into *left and
 * *right (-1, 2: none). */
static void neighbours(const torque_rows *t, int j, poe_real s, double *left, double *right)
{
    int r;
    *left = -1;
    *right = 2;
    for (r = 0; r < t->count; ++r)
        if (t->row[r].joint == j) {
            const double u = (double)t->pt.s[t->row[r].point];
            if (u < (double)s && u > *left)
                *left = u;
            if (u > (double)s && u < *right)
                *right = u;
        }
}

/* Joint j's row at time s, unless it has one there. */
static poe_status add_row_at(torque_rows *t, const opt_view *v, int j, poe_real s)
{
    poe_status st;
    if (has_row_near(t, j, s))
        return POE_OK;
    if ((st = poei_opt_points_add(&t->pt, &v->tr->basis, &s, 1)) != POE_OK)
        return st;
    add_row(t, t->pt.count - 1, j);
    return POE_OK;
}

/* At each maximum found, a row for its joint, and rows halfway to the
 * joint's nearest rows on either side. A torque limit of an optimum is
 * often active along an arc: held at the rows, the torque bulges between
 * them, and a row at the peak alone moves the bulge beside it, one pass
 * each; halving the spacing on both sides cuts the bulges there to about
 * a quarter (they grow as its square): fewer passes (bench/README.md). */
poe_status poei_opt_torque_rows_refine(void *self, const opt_view *v, const opt_dense *found)
{
    torque_rows *t = self;
    const int count = found->count < found->max ? found->count : found->max;
    poe_status st = POE_OK;
    int i;
    if (!reserve(t, 3 * count))
        return POE_ERR_SIZE;
    for (i = 0; i < count && st == POE_OK; ++i) {
        const int j = found->index[i];
        const poe_real s = found->s[i];
        double left, right;
        if (has_row_near(t, j, s))
            continue;
        neighbours(t, j, s, &left, &right);
        st = add_row_at(t, v, j, s);
        if (st == POE_OK && left >= 0)
            st = add_row_at(t, v, j, (poe_real)((left + (double)s) / 2));
        if (st == POE_OK && right <= 1)
            st = add_row_at(t, v, j, (poe_real)(((double)s + right) / 2));
    }
    return st;
}

/* Row r's derivative into v->dense, at the state of its check time (q,
 * qd, qdd, the node's linearization, dtau/dm). */
static void row_derivative(const torque_rows *t, const opt_view *v, int r, const poe_real *qd,
                           const poe_real *qdd, const poe_real *tau_m)
{
    const int n = v->tr->n, p = v->tr->basis.degree, j = t->row[r].joint;
    const int f = t->pt.first[t->row[r].point];
    const poe_real *B = poei_opt_point_basis(&t->pt, &v->tr->basis, t->row[r].point);
    const poe_real T = v->T, *dq = t->node.dq, *dqd = t->node.dqd, *dqdd = t->node.dqdd;
    int i, l;
    for (i = 0; i <= p; ++i)
        for (l = 0; l < n; ++l) {
            const int c = v->var[(f + i) * n + l];
            if (c >= 0)
                v->dense[c] += (double)(dq[j * n + l] * B[i] + dqd[j * n + l] * B[p + 1 + i] / T +
                                        dqdd[j * n + l] * B[2 * (p + 1) + i] / (T * T));
        }
    if (v->ixT >= 0) { /* at fixed s: dqd/dT = -qd/T, dqdd/dT = -2 qdd/T */
        poe_real s = 0;
        for (l = 0; l < n; ++l)
            s -= dqd[j * n + l] * qd[l] / T + 2 * dqdd[j * n + l] * qdd[l] / T;
        v->dense[v->ixT] += (double)s;
    }
    if (v->ixm >= 0)
        v->dense[v->ixm] += (double)tau_m[j];
}

poe_status poei_opt_torque_rows_jacobian(void *self, const opt_view *v, const opt_structure *s,
                                         double *values)
{
    torque_rows *t = self;
    poe_real q[N], qd[N], qdd[N], tau_m[N];
    poe_status st;
    int r, k = -1;
    for (r = 0; r < t->count; ++r) {
        if (t->row[r].point != k) {
            k = t->row[r].point;
            state(t, v, k, q, qd, qdd);
            if ((st = poei_opt_node_linearize(&t->node, v, q, qd, qdd, NULL)) != POE_OK ||
                (v->ixm >= 0 &&
                 (st = poei_opt_node_mass_torque(v, q, qd, qdd, tau_m)) != POE_OK))
                return st;
        }
        row_derivative(t, v, r, qd, qdd, tau_m);
        poei_opt_gather(v, s, r, values);
    }
    return POE_OK;
}

/* The curvature of the rows of check time k, weighted by t->g, into
 * values (the basis scaled to t first, as node.h wants it). */
static poe_status curvature_at(torque_rows *t, const opt_view *v, const opt_hessian *h, int k,
                               double *values)
{
    const int n = v->tr->n, p = v->tr->basis.degree, first = t->pt.first[k];
    const poe_real T = v->T, *Bs = poei_opt_point_basis(&t->pt, &v->tr->basis, k);
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[N], qd[N], qdd[N];
    poe_status st;
    int j, r;
    for (j = 0; j < n && t->g[j] == 0; ++j)
        ;
    if (j == n)
        return POE_OK;
    for (r = 0; r <= p; ++r) {
        B[r] = Bs[r];
        B[p + 1 + r] = Bs[p + 1 + r] / T;
        B[2 * (p + 1) + r] = Bs[2 * (p + 1) + r] / (T * T);
    }
    poei_opt_node_state(v->P, n, p, first, B, 1, q, qd, qdd);
    if ((st = poei_opt_node_linearize(&t->node, v, q, qd, qdd, NULL)) != POE_OK ||
        (st = poei_opt_node_curvature(&t->node, v, B, q, qd, qdd, t->g)) != POE_OK)
        return st;
    poei_opt_hessian_scatter(h, t->node.Y, first, 1, values);
    return POE_OK;
}

/* The multipliers of one check time's rows are gathered, and its
 * curvature added when the rows of the next time begin (and at the end). */
poe_status poei_opt_torque_rows_hessian(void *self, const opt_view *v, const opt_hessian *h,
                                        int r, double lambda, double *values)
{
    torque_rows *t = self;
    const int k = t->row[r].point;
    poe_status st;
    if (k != t->pending) {
        if (t->pending >= 0 && (st = curvature_at(t, v, h, t->pending, values)) != POE_OK)
            return st;
        memset(t->g, 0, sizeof t->g);
        t->pending = k;
    }
    t->g[t->row[r].joint] = (poe_real)lambda;
    return POE_OK;
}

poe_status poei_opt_torque_rows_done(void *self, const opt_view *v, const opt_hessian *h,
                                     double *values)
{
    torque_rows *t = self;
    const int k = t->pending;
    t->pending = -1;
    return k >= 0 ? curvature_at(t, v, h, k, values) : POE_OK;
}
