/* Rows on a point of a link along a B-spline path (cartesian_rows.h). The
 * rows of one entry at one time are a group: consecutive in the term's
 * numbering and in the NLP's order, they share the forward kinematics, the
 * Jacobians and, for the Hessian, one local matrix. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cartesian_rows.h"
#include "node.h"

#define N POE_MAX_JOINTS

/* What the rows of one group share: q at its time, the components'
 * values and their derivatives with respect to q. */
typedef struct group {
    poe_real q[N];
    poe_real value[OPT_COMPONENTS];
    poe_real Jw[6 * N];  /* the point's world Jacobian: rows w, then dx/dq */
    poe_real Jr[3 * N];  /* d log(target.R^T R) / dq */
    poe_real Jt[N];      /* d (up . R axis) / dq */
    poe_real u[3], up[3];/* R axis and up, unit */
} group;

poe_status poei_opt_cartesian_rows_init(opt_cartesian_rows *c, const opt_view *v)
{
    const int nc = (v->tr->basis.degree + 1) * v->tr->n + 2; /* T and m free */
    memset(c, 0, sizeof *c);
    c->n = v->tr->n;
    c->p = v->tr->basis.degree;
    c->pending = -1;
    c->H = malloc(sizeof(double) * (size_t)(nc * nc));
    c->Hq = malloc(sizeof(double) * (size_t)(c->n * c->n));
    return c->H && c->Hq ? POE_OK : POE_ERR_SIZE;
}

void poei_opt_cartesian_rows_free(opt_cartesian_rows *c)
{
    poei_opt_points_free(&c->pt);
    free(c->row);
    free(c->H);
    free(c->Hq);
}

poe_status poei_opt_cartesian_time(opt_cartesian_rows *c, const poe_bspline *b, poe_real s,
                                   int *point)
{
    *point = c->pt.count;
    return poei_opt_points_add(&c->pt, b, &s, 1);
}

poe_status poei_opt_cartesian_row(opt_cartesian_rows *c, int point, int entry, int component,
                                  double lo, double hi)
{
    opt_cartesian_row *r;
    if (c->count == c->room) {
        const int room = c->room ? 2 * c->room : 16;
        opt_cartesian_row *row = realloc(c->row, sizeof *row * (size_t)room);
        if (!row)
            return POE_ERR_SIZE;
        c->row = row;
        c->room = room;
    }
    r = &c->row[c->count++];
    r->point = point;
    r->entry = entry;
    r->component = component;
    r->lo = lo;
    r->hi = hi;
    return POE_OK;
}

int poei_opt_cartesian_is_instant(const poe_cartesian *k)
{
    return k->when <= POE_CARTESIAN_FRACTION;
}

int poei_opt_cartesian_count(const poe_opt_problem *pb, int instants)
{
    int k, count = 0;
    for (k = 0; k < pb->ncartesian; ++k)
        count += poei_opt_cartesian_is_instant(&pb->cartesian[k]) == instants;
    return count;
}

poe_real poei_opt_cartesian_instant(const poe_opt_problem *pb, const poe_cartesian *k)
{
    switch (k->when) {
    case POE_CARTESIAN_START: return 0;
    case POE_CARTESIAN_END: return 1;
    case POE_CARTESIAN_TIME: return k->time[0] / pb->trajectory.duration;
    default: return k->time[0];
    }
}

void poei_opt_cartesian_interval(const poe_opt_problem *pb, const poe_cartesian *k,
                                 poe_real *s0, poe_real *s1)
{
    const poe_real scale = k->when == POE_CARTESIAN_DURING ? pb->trajectory.duration : 1;
    *s0 = k->time[0] / scale;
    *s1 = k->time[1] / scale;
}

int poei_opt_cartesian_fixed(const poe_opt_problem *pb, poe_real s)
{
    return (s == 0 && !pb->trajectory.free_start) || (s == 1 && !pb->trajectory.free_end);
}

/* u = a / |a| (a is not 0: poe_opt_check). */
static void unit(const poe_real a[3], poe_real u[3])
{
    const poe_real r = (poe_real)sqrt((double)(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
    int i;
    for (i = 0; i < 3; ++i)
        u[i] = a[i] / r;
}

static void cross(const poe_real a[3], const poe_real b[3], poe_real c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static poe_real dot(const poe_real a[3], const poe_real b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The values at q into g (and R axis, up into g->u, g->up), after forward
 * kinematics into d. */
static poe_status values(const poe_model *m, poe_data *d, const poe_cartesian *k,
                         const poe_real *q, group *g)
{
    const poe_transform *X;
    poe_real Rrel[9], axis[3];
    poe_status st;
    int a, b;
    if ((st = poe_forward_kinematics(m, d, q)) != POE_OK)
        return st;
    X = &d->X[k->link];
    for (a = 0; a < 3; ++a)
        g->value[OPT_POINT_X + a] = X->p[a] + X->R[a][0] * k->point[0] +
                                    X->R[a][1] * k->point[1] + X->R[a][2] * k->point[2];
    for (a = 0; a < 3; ++a)
        g->value[OPT_ROTATION + a] = 0;
    g->value[OPT_TILT] = 0;
    if (k->rotation_axes) {
        for (a = 0; a < 3; ++a)
            for (b = 0; b < 3; ++b)
                Rrel[3 * a + b] = k->target.R[0][a] * X->R[0][b] +
                                  k->target.R[1][a] * X->R[1][b] +
                                  k->target.R[2][a] * X->R[2][b];
        if ((st = poe_so3_log(Rrel, g->value + OPT_ROTATION)) != POE_OK)
            return st;
    }
    if (k->tilt > 0) {
        unit(k->axis, axis);
        unit(k->up, g->up);
        for (a = 0; a < 3; ++a)
            g->u[a] = X->R[a][0] * axis[0] + X->R[a][1] * axis[1] + X->R[a][2] * axis[2];
        g->value[OPT_TILT] = dot(g->up, g->u);
    }
    return POE_OK;
}

poe_status poei_opt_cartesian_values(const poe_model *m, poe_data *d, const poe_cartesian *k,
                                     const poe_real *q, poe_real *value)
{
    group g;
    const poe_status st = values(m, d, k, q, &g);
    memcpy(value, g.value, sizeof g.value);
    return st;
}

/* q at row r's time into g->q, and the values. */
static poe_status group_values(const opt_cartesian_rows *c, const opt_view *v, int r, group *g)
{
    const int pt = c->row[r].point;
    poe_real qd[N], qdd[N];
    poei_opt_node_state(v->P, c->n, c->p, c->pt.first[pt],
                        poei_opt_point_basis(&c->pt, &v->tr->basis, pt), 1, g->q, qd, qdd);
    return values(v->model, v->d, &v->pb->cartesian[c->row[r].entry], g->q, g);
}

/* The derivatives of the values with respect to q at g->q (after
 * group_values). */
static poe_status group_jacobian(const opt_view *v, const poe_cartesian *k, group *g)
{
    const int n = v->model->n;
    poe_real Jb[6 * N], me[3], Jri[9], wl[3], uxup[3];
    poe_status st;
    int a, b, l;
    if ((st = poe_jacobian(v->model, v->d, g->q, k->link, k->point, POE_FRAME_WORLD, g->Jw)) !=
        POE_OK)
        return st;
    if (k->rotation_axes) {
        if ((st = poe_jacobian(v->model, v->d, g->q, k->link, k->point, POE_FRAME_BODY, Jb)) !=
            POE_OK)
            return st;
        for (a = 0; a < 3; ++a) /* J_r^-1(e) = J_l^-1(-e) */
            me[a] = -g->value[OPT_ROTATION + a];
        if ((st = poe_so3_left_jacobian_inv(me, Jri)) != POE_OK)
            return st;
        for (a = 0; a < 3; ++a)
            for (l = 0; l < n; ++l) {
                poe_real s = 0;
                for (b = 0; b < 3; ++b)
                    s += Jri[3 * a + b] * Jb[b * n + l];
                g->Jr[a * n + l] = s;
            }
    }
    if (k->tilt > 0) {
        cross(g->u, g->up, uxup);
        for (l = 0; l < n; ++l) {
            for (a = 0; a < 3; ++a)
                wl[a] = g->Jw[a * n + l];
            g->Jt[l] = dot(wl, uxup);
        }
    }
    return POE_OK;
}

/* Component c's derivative with respect to q_l. */
static poe_real derivative(const group *g, int n, int component, int l)
{
    if (component < OPT_ROTATION)
        return g->Jw[(3 + component - OPT_POINT_X) * n + l];
    if (component < OPT_TILT)
        return g->Jr[(component - OPT_ROTATION) * n + l];
    return g->Jt[l];
}

/* Row r begins a group (its time or entry differs from row r - 1's). */
static int group_start(const opt_cartesian_rows *c, int r)
{
    return r == 0 || c->row[r].point != c->row[r - 1].point ||
           c->row[r].entry != c->row[r - 1].entry;
}

int poei_opt_cartesian_rows_count(const void *self)
{
    return ((const opt_cartesian_rows *)self)->count;
}

poe_real poei_opt_cartesian_rows_time(const void *self, int r)
{
    const opt_cartesian_rows *c = self;
    return c->pt.s[c->row[r].point];
}

void poei_opt_cartesian_rows_bounds(const void *self, double *gl, double *gu)
{
    const opt_cartesian_rows *c = self;
    int r;
    for (r = 0; r < c->count; ++r) {
        gl[r] = c->row[r].lo;
        gu[r] = c->row[r].hi;
    }
}

void poei_opt_cartesian_rows_entry(const void *self, int r, int *joint, int *entry)
{
    const opt_cartesian_rows *c = self;
    *joint = c->row[r].component;
    *entry = c->row[r].entry;
}

/* Joint l is on the chain from the base to link k. */
static int on_chain(const poe_model *m, int link, int l)
{
    int i;
    for (i = link; i >= 0; i = m->parent[i])
        if (i == l)
            return 1;
    return 0;
}

/* The joints of the chain of the control points of the span whose basis
 * is not 0 at the row's time. */
void poei_opt_cartesian_rows_columns(const void *self, const opt_view *v, int r, opt_columns *cols)
{
    const opt_cartesian_rows *c = self;
    const int pt = c->row[r].point, first = c->pt.first[pt];
    const int link = v->pb->cartesian[c->row[r].entry].link;
    const poe_real *B = poei_opt_point_basis(&c->pt, &v->tr->basis, pt);
    int i, l;
    for (i = 0; i <= c->p; ++i)
        for (l = 0; l < c->n; ++l)
            if (B[i] != 0 && on_chain(v->model, link, l))
                poei_opt_column(cols, v->var[(first + i) * c->n + l]);
}

poe_status poei_opt_cartesian_rows_values(void *self, const opt_view *v, double *out)
{
    const opt_cartesian_rows *c = self;
    group g;
    poe_status st;
    int r;
    for (r = 0; r < c->count; ++r) {
        if (group_start(c, r) && (st = group_values(c, v, r, &g)) != POE_OK)
            return st;
        out[r] = (double)g.value[c->row[r].component];
        if (!isfinite(out[r]))
            return POE_ERR_NONFINITE;
    }
    return POE_OK;
}

poe_status poei_opt_cartesian_rows_jacobian(void *self, const opt_view *v,
                                            const opt_structure *s, double *out)
{
    const opt_cartesian_rows *c = self;
    const int n = c->n;
    group g;
    poe_status st;
    int r, i, l;
    for (r = 0; r < c->count; ++r) {
        const int pt = c->row[r].point, first = c->pt.first[pt];
        const poe_real *B = poei_opt_point_basis(&c->pt, &v->tr->basis, pt);
        if (group_start(c, r) &&
            ((st = group_values(c, v, r, &g)) != POE_OK ||
             (st = group_jacobian(v, &v->pb->cartesian[c->row[r].entry], &g)) != POE_OK))
            return st;
        for (i = 0; i <= c->p; ++i)
            for (l = 0; l < n; ++l) {
                const int col = v->var[(first + i) * n + l];
                if (col >= 0 && B[i] != 0)
                    v->dense[col] += (double)(B[i] * derivative(&g, n, c->row[r].component, l));
            }
        poei_opt_gather(v, s, r, out);
    }
    return POE_OK;
}

/* Hq (n x n) += sum_a lambda_a d2x_a/dq2 + lambda_tilt d2(up . R axis)/dq2,
 * exactly (the header's formulas), on the chain's joints. */
static void exact_curvature(const opt_cartesian_rows *c, const group *g, double *Hq)
{
    const int n = c->n;
    const double *lam = c->lambda;
    poe_real wi[3], wj[3], Jj[3], t[3], wju[3], t2[3];
    int i, j, a;
    for (i = 0; i < n; ++i)
        for (j = i; j < n; ++j) {
            double h = 0;
            for (a = 0; a < 3; ++a) {
                wi[a] = g->Jw[a * n + i];
                wj[a] = g->Jw[a * n + j];
                Jj[a] = g->Jw[(3 + a) * n + j];
            }
            cross(wi, Jj, t);
            for (a = 0; a < 3; ++a)
                h += lam[OPT_POINT_X + a] * (double)t[a];
            if (lam[OPT_TILT] != 0) {
                cross(wj, g->u, wju);
                cross(wi, wju, t2);
                h += lam[OPT_TILT] * (double)dot(g->up, t2);
            }
            Hq[i * n + j] += h;
            if (j != i)
                Hq[j * n + i] += h;
        }
}

/* f(q) = sum_a lambda_rot_a d e_a/dq at q into f (n). */
static poe_status rotation_product(const opt_cartesian_rows *c, const opt_view *v,
                                   const poe_cartesian *k, const poe_real *q, group *g,
                                   poe_real *f)
{
    const int n = c->n;
    poe_status st;
    int a, l;
    memcpy(g->q, q, sizeof(poe_real) * (size_t)n);
    if ((st = values(v->model, v->d, k, g->q, g)) != POE_OK ||
        (st = group_jacobian(v, k, g)) != POE_OK)
        return st;
    for (l = 0; l < n; ++l) {
        poe_real s = 0;
        for (a = 0; a < 3; ++a)
            s += (poe_real)c->lambda[OPT_ROTATION + a] * g->Jr[a * n + l];
        f[l] = s;
    }
    return POE_OK;
}

/* Hq += d/dq (lambda_rot^T de/dq) by forward differences along the chain's
 * joints, symmetrized. */
static poe_status rotation_curvature(const opt_cartesian_rows *c, const opt_view *v,
                                     const poe_cartesian *k, const poe_real *q, double *Hq)
{
    const int n = c->n;
    poe_real qs[N], f0[N], f1[N];
    group g;
    poe_status st;
    int i, l;
    if ((st = rotation_product(c, v, k, q, &g, f0)) != POE_OK)
        return st;
    for (l = 0; l < n; ++l) {
        poe_real h;
        if (!on_chain(v->model, k->link, l))
            continue;
        memcpy(qs, q, sizeof(poe_real) * (size_t)n);
        h = (poe_real)1.5e-8 * (1 + (poe_real)fabs((double)q[l]));
        qs[l] += h;
        h = qs[l] - q[l]; /* the step as represented */
        if ((st = rotation_product(c, v, k, qs, &g, f1)) != POE_OK)
            return st;
        for (i = 0; i < n; ++i) {
            const double d = (double)((f1[i] - f0[i]) / h) / 2;
            Hq[i * n + l] += d;
            Hq[l * n + i] += d;
        }
    }
    return POE_OK;
}

/* The curvature of the group of row r, weighted by c->lambda, into values. */
static poe_status curvature(opt_cartesian_rows *c, const opt_view *v, const opt_hessian *h,
                            int r, double *values)
{
    const poe_cartesian *k = &v->pb->cartesian[c->row[r].entry];
    const int n = c->n, p = c->p, nc = poei_opt_local_columns(v), pt = c->row[r].point;
    const poe_real *B = poei_opt_point_basis(&c->pt, &v->tr->basis, pt);
    double *Hq = c->Hq;
    group g;
    poe_status st;
    int a, b, i, j;
    for (a = 0; a < OPT_COMPONENTS && c->lambda[a] == 0; ++a)
        ;
    if (a == OPT_COMPONENTS)
        return POE_OK;
    if ((st = group_values(c, v, r, &g)) != POE_OK || (st = group_jacobian(v, k, &g)) != POE_OK)
        return st;
    memset(Hq, 0, sizeof(double) * (size_t)(n * n));
    exact_curvature(c, &g, Hq);
    if ((c->lambda[OPT_ROTATION] != 0 || c->lambda[OPT_ROTATION + 1] != 0 ||
         c->lambda[OPT_ROTATION + 2] != 0) &&
        (st = rotation_curvature(c, v, k, g.q, Hq)) != POE_OK)
        return st;
    memset(c->H, 0, sizeof(double) * (size_t)(nc * nc));
    for (a = 0; a <= p; ++a)
        for (b = 0; b <= p; ++b)
            for (i = 0; i < n; ++i)
                for (j = 0; j < n; ++j)
                    c->H[(a * n + i) * nc + b * n + j] =
                        (double)(B[a] * B[b]) * Hq[i * n + j];
    poei_opt_hessian_scatter(h, c->H, c->pt.first[pt], 1, values);
    return POE_OK;
}

/* The multipliers of a group are gathered, and its curvature added when
 * the next group begins (and at the end). */
poe_status poei_opt_cartesian_rows_hessian(void *self, const opt_view *v, const opt_hessian *h,
                                           int r, double lambda, double *values)
{
    opt_cartesian_rows *c = self;
    poe_status st;
    const int p = c->pending;
    if (p < 0 || c->row[p].point != c->row[r].point || c->row[p].entry != c->row[r].entry) {
        if (p >= 0 && (st = curvature(c, v, h, p, values)) != POE_OK)
            return st;
        memset(c->lambda, 0, sizeof c->lambda);
        c->pending = r;
    }
    c->lambda[c->row[r].component] = lambda;
    return POE_OK;
}

poe_status poei_opt_cartesian_rows_done(void *self, const opt_view *v, const opt_hessian *h,
                                        double *values)
{
    opt_cartesian_rows *c = self;
    const int p = c->pending;
    c->pending = -1;
    return p >= 0 ? curvature(c, v, h, p, values) : POE_OK;
}
