/* Cartesian constraints at an end: a point of a link at a target position
 * (the components of position_axes) and the link's orientation at a target
 * (the components of log(R_target^T R) in rotation_axes), at t = 0 or t = T
 * (at_end), where q is the first or last control point. Point rows, one per
 * constrained component. The position rows' Jacobian is the point's world
 * Jacobian; the orientation rows' is J_r^-1(e) times the body angular
 * velocity rows (e = log(R_t^T R), d e = J_r(e)^-1 w_body). Their
 * curvature is not computed. */
#include <math.h>
#include <stdlib.h>
#include "nlp.h"

#define N POE_MAX_JOINTS

typedef struct cartesian_row {
    int constraint, component; /* 0..2: position x, y, z; 3..5: rotation */
} cartesian_row;

typedef struct cartesian_rows {
    cartesian_row row[6 * POE_MAX_CARTESIAN];
    int           count;
} cartesian_rows;

static int applies(const poe_opt_problem *pb)
{
    return pb->ncartesian > 0;
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    cartesian_rows *t = calloc(1, sizeof *t);
    int c, a;
    *self = t;
    if (!t)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (c = 0; c < b->pb->ncartesian; ++c)
        for (a = 0; a < 6; ++a) {
            const poe_cartesian *k = &b->pb->cartesian[c];
            if ((a < 3 ? k->position_axes : k->rotation_axes) & (1 << (a % 3))) {
                t->row[t->count].constraint = c;
                t->row[t->count++].component = a;
            }
        }
    return POE_OK;
}

static void destroy(void *self)
{
    free(self);
}

static int rows(const void *self)
{
    return ((const cartesian_rows *)self)->count;
}

static void row_bounds(const void *self, double *gl, double *gu)
{
    int r;
    for (r = 0; r < rows(self); ++r)
        gl[r] = gu[r] = 0;
}

static void row_entry(const void *self, int r, int *joint, int *entry)
{
    const cartesian_rows *t = self;
    *joint = t->row[r].component;
    *entry = t->row[r].constraint;
}

/* The control point of constraint c's end. */
static int end_point(const opt_view *v, int c)
{
    return v->pb->cartesian[c].at_end ? v->tr->basis.m - 1 : 0;
}

/* Every joint of the end's control point. */
static void row_columns(const void *self, const opt_view *v, int r, opt_columns *c)
{
    const cartesian_rows *t = self;
    const int n = v->tr->n, i = end_point(v, t->row[r].constraint);
    int l;
    for (l = 0; l < n; ++l)
        poei_opt_column(c, v->var[i * n + l]);
}

/* The position error (point - target) and orientation error
 * log(R_target^T R) of constraint c. */
static poe_status error(const opt_view *v, int c, poe_real e[6])
{
    const poe_cartesian *k = &v->pb->cartesian[c];
    const poe_transform *X;
    poe_real Rrel[9];
    poe_status st;
    int a, b;
    if ((st = poe_forward_kinematics(v->model, v->d, v->P + end_point(v, c) * v->tr->n)) !=
        POE_OK)
        return st;
    X = &v->d->X[k->link];
    for (a = 0; a < 3; ++a)
        e[a] = X->p[a] + X->R[a][0] * k->point[0] + X->R[a][1] * k->point[1] +
               X->R[a][2] * k->point[2] - k->target.p[a];
    for (a = 0; a < 3; ++a)
        for (b = 0; b < 3; ++b)
            Rrel[3 * a + b] = k->target.R[0][a] * X->R[0][b] + k->target.R[1][a] * X->R[1][b] +
                              k->target.R[2][a] * X->R[2][b];
    return poe_so3_log(Rrel, e + 3);
}

static poe_status constraints(void *self, const opt_view *v, double *g)
{
    const cartesian_rows *t = self;
    poe_real e[6];
    poe_status st;
    int r, c = -1;
    for (r = 0; r < t->count; ++r) {
        if (t->row[r].constraint != c) {
            c = t->row[r].constraint;
            if ((st = error(v, c, e)) != POE_OK)
                return st;
        }
        g[r] = (double)e[t->row[r].component];
        if (!isfinite(g[r]))
            return POE_ERR_NONFINITE;
    }
    return POE_OK;
}

/* The Jacobian (6 x n) of constraint c's error. */
static poe_status error_jacobian(const opt_view *v, int c, poe_real *Jc)
{
    const poe_cartesian *k = &v->pb->cartesian[c];
    const int n = v->tr->n;
    const poe_real *q = v->P + end_point(v, c) * n;
    poe_real Jw[6 * N], Jb[6 * N], e[6], me[3], Jri[9];
    poe_status st;
    int a, b, l;
    if ((st = error(v, c, e)) != POE_OK ||
        (st = poe_jacobian(v->model, v->d, q, k->link, k->point, POE_FRAME_WORLD, Jw)) !=
            POE_OK ||
        (st = poe_jacobian(v->model, v->d, q, k->link, k->point, POE_FRAME_BODY, Jb)) != POE_OK)
        return st;
    for (a = 0; a < 3; ++a) /* J_r^-1(e) = J_l^-1(-e) */
        me[a] = -e[3 + a];
    poe_so3_left_jacobian_inv(me, Jri);
    for (l = 0; l < n; ++l) {
        for (a = 0; a < 3; ++a) {
            Jc[a * n + l] = Jw[(3 + a) * n + l];
            Jc[(3 + a) * n + l] = 0;
            for (b = 0; b < 3; ++b)
                Jc[(3 + a) * n + l] += Jri[3 * a + b] * Jb[b * n + l];
        }
    }
    return POE_OK;
}

static poe_status jacobian(void *self, const opt_view *v, const opt_structure *s, double *values)
{
    const cartesian_rows *t = self;
    const int n = v->tr->n;
    poe_real Jc[6 * N];
    poe_status st;
    int r, l, c = -1;
    for (r = 0; r < t->count; ++r) {
        const int i = end_point(v, t->row[r].constraint), a = t->row[r].component;
        if (t->row[r].constraint != c) {
            c = t->row[r].constraint;
            if ((st = error_jacobian(v, c, Jc)) != POE_OK)
                return st;
        }
        for (l = 0; l < n; ++l)
            if (v->var[i * n + l] >= 0)
                v->dense[v->var[i * n + l]] += (double)Jc[a * n + l];
        poei_opt_gather(v, s, r, values);
    }
    return POE_OK;
}

const opt_term_ops poei_opt_cartesian_rows = {
    .name = "Cartesian rows",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    .rows = rows,
    .row_bounds = row_bounds,
    .row_entry = row_entry,
    .row_columns = row_columns,
    .constraints = constraints,
    .jacobian = jacobian,
    .curvature = OPT_CURVATURE_LEFT_OUT,
};
