/* Path constraints: the [[cartesian]] entries over an interval
 * (POE_CARTESIAN_DURING, _DURING_FRACTION), bounds on a point's base-frame
 * coordinates and on the tilt of a link axis from up (up . R axis >=
 * cos(tilt)), as rows at the interval's ends and at the check times inside
 * it (cartesian_rows.h: exact Jacobians and curvature), refined on the
 * dense grid (nlp.h, opt_dense): each entry's violation, in m for the
 * bounds and in rad for the tilt (the angle beyond it), is checked on the
 * grid's times inside the interval and its ends, and rows are added at its
 * local maxima above OPT_CARTESIAN_TOLERANCE. A time at a fixed end has no
 * rows: poe_opt_check made sure the bounds hold there. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cartesian_rows.h"
#include "node.h"

#define OPT_CARTESIAN_TOLERANCE 1e-5 /* m or rad */

/* The rows, then the entries they are of (their indices in pb->cartesian). */
typedef struct path_rows {
    opt_cartesian_rows rows;
    int                entries, *entry;
} path_rows;

static int applies(const poe_opt_problem *pb)
{
    return poei_opt_cartesian_count(pb, 0) > 0;
}

static void destroy(void *self)
{
    path_rows *t = self;
    if (!t)
        return;
    poei_opt_cartesian_rows_free(&t->rows);
    free(t->entry);
    free(t);
}

/* Entry k bounds component c (an axis of the point, or the tilt). */
static int bounded(const poe_cartesian *k, int c)
{
    return c == OPT_TILT ? k->tilt > 0 : ((k->lower_axes | k->upper_axes) >> c) & 1;
}

/* Entry e's row on component c at time `point`. */
static poe_status component_row(opt_cartesian_rows *c, const opt_view *v, int point, int e,
                                int comp)
{
    const poe_cartesian *k = &v->pb->cartesian[e];
    const int a = comp - OPT_POINT_X;
    if (comp == OPT_TILT)
        return poei_opt_cartesian_row(c, point, e, OPT_TILT, cos((double)k->tilt), OPT_INF);
    return poei_opt_cartesian_row(c, point, e, comp,
                                  (k->lower_axes >> a) & 1 ? (double)k->lower[a] : -OPT_INF,
                                  (k->upper_axes >> a) & 1 ? (double)k->upper[a] : OPT_INF);
}

/* The rows of entry e at time s: a row per bounded axis and the tilt. */
static poe_status rows_at(opt_cartesian_rows *c, const opt_view *v, int e, poe_real s)
{
    const poe_cartesian *k = &v->pb->cartesian[e];
    poe_status st;
    int point, comp;
    if (poei_opt_cartesian_fixed(v->pb, s))
        return POE_OK;
    if ((st = poei_opt_cartesian_time(c, &v->tr->basis, s, &point)) != POE_OK)
        return st;
    for (comp = OPT_POINT_X; comp <= OPT_TILT && st == POE_OK; ++comp)
        if (comp < OPT_ROTATION || comp == OPT_TILT)
            if (bounded(k, comp))
                st = component_row(c, v, point, e, comp);
    return st;
}

/* Entry e's rows: at s0, the check times strictly inside (s0, s1), s1. */
static poe_status rows_of(opt_cartesian_rows *c, const opt_view *v, int e)
{
    const int K = v->pb->limits.check_points;
    poe_real s0, s1;
    poe_status st;
    int k;
    poei_opt_cartesian_interval(v->pb, &v->pb->cartesian[e], &s0, &s1);
    if ((st = rows_at(c, v, e, s0)) != POE_OK)
        return st;
    for (k = 0; k < K && st == POE_OK; ++k) {
        const poe_real s = (poe_real)k / (poe_real)(K - 1);
        if (s > s0 && s < s1)
            st = rows_at(c, v, e, s);
    }
    return st == POE_OK ? rows_at(c, v, e, s1) : st;
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    const poe_opt_problem *pb = b->pb;
    path_rows *t = calloc(1, sizeof *t);
    int e;
    *self = t;
    if (!t || poei_opt_cartesian_rows_init(&t->rows, b->v) != POE_OK ||
        !(t->entry = malloc(sizeof(int) * (size_t)pb->ncartesian)))
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (e = 0; e < pb->ncartesian; ++e) {
        if (poei_opt_cartesian_is_instant(&pb->cartesian[e]))
            continue;
        t->entry[t->entries++] = e;
        if (rows_of(&t->rows, b->v, e) != POE_OK)
            return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    }
    return POE_OK;
}

static int dense_entries(const void *self)
{
    return ((const path_rows *)self)->entries;
}

/* How far component c of entry k's values is beyond its bound (m, rad). */
static double excess(const poe_cartesian *k, const poe_real *value, int c)
{
    const double x = (double)value[c];
    double e = -INFINITY;
    if (c == OPT_TILT)
        return acos(fmax(-1, fmin(1, x))) - (double)k->tilt;
    if ((k->lower_axes >> c) & 1)
        e = (double)k->lower[c] - x;
    if ((k->upper_axes >> c) & 1)
        e = fmax(e, x - (double)k->upper[c]);
    return e;
}

/* Entry e's check (out) at the grid's times inside its interval and its
 * ends (the grid's s in increasing order). */
static poe_status check_entry(const opt_view *v, int e, const poe_real *s, int count,
                              opt_dense *out)
{
    const poe_cartesian *k = &v->pb->cartesian[e];
    const int n = v->tr->n, p = v->tr->basis.degree;
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[POE_MAX_JOINTS], qd[POE_MAX_JOINTS];
    poe_real qdd[POE_MAX_JOINTS], value[OPT_COMPONENTS], s0, s1, u;
    opt_peaks peak[OPT_COMPONENTS];
    poe_status st;
    int i, c, first;
    poei_opt_cartesian_interval(v->pb, k, &s0, &s1);
    out->label = "cartesian";
    out->item = e;
    out->tolerance = OPT_CARTESIAN_TOLERANCE;
    memset(peak, 0, sizeof peak);
    for (i = -1; i <= count; ++i) {
        u = i < 0 ? s0 : (i == count ? s1 : s[i]);
        if (i >= 0 && i < count && !(u > s0 && u < s1))
            continue;
        if ((st = poe_bspline_basis(&v->tr->basis, u, 0, &first, B)) != POE_OK)
            return st;
        poei_opt_node_state(v->P, n, p, first, B, 1, q, qd, qdd);
        if ((st = poei_opt_cartesian_values(v->model, v->d, k, q, value)) != POE_OK)
            return st;
        for (c = 0; c < OPT_COMPONENTS; ++c)
            if ((c < OPT_ROTATION || c == OPT_TILT) && bounded(k, c))
                poei_opt_peaks_feed(&peak[c], u, excess(k, value, c),
                                    poei_opt_kink(&v->tr->basis, first, u, 0), c, out);
    }
    for (c = 0; c < OPT_COMPONENTS; ++c)
        if ((c < OPT_ROTATION || c == OPT_TILT) && bounded(k, c))
            poei_opt_peaks_end(&peak[c], c, out);
    return POE_OK;
}

static poe_status dense(void *self, const opt_view *v, const poe_real *s, int count,
                        opt_dense *out)
{
    const path_rows *t = self;
    poe_status st;
    int e;
    for (e = 0; e < t->entries; ++e)
        if ((st = check_entry(v, t->entry[e], s, count, out + e)) != POE_OK)
            return st;
    return POE_OK;
}

/* Entry e has a row on component c within OPT_REFINE_APART of s. */
static int has_row_near(const opt_cartesian_rows *c, int e, int comp, poe_real s)
{
    int r;
    for (r = 0; r < c->count; ++r)
        if (c->row[r].entry == e && c->row[r].component == comp &&
            fabs((double)(c->pt.s[c->row[r].point] - s)) < OPT_REFINE_APART)
            return 1;
    return 0;
}

/* The times of entry e's rows on component comp nearest s on either side
 * into *left and *right (-1, 2: none). */
static void neighbours(const opt_cartesian_rows *c, int e, int comp, poe_real s, double *left,
                       double *right)
{
    int r;
    *left = -1;
    *right = 2;
    for (r = 0; r < c->count; ++r)
        if (c->row[r].entry == e && c->row[r].component == comp) {
            const double u = (double)c->pt.s[c->row[r].point];
            if (u < (double)s && u > *left)
                *left = u;
            if (u > (double)s && u < *right)
                *right = u;
        }
}

/* Entry e's row on component comp at time s, unless it has one there. */
static poe_status row_at(path_rows *t, const opt_view *v, int e, int comp, poe_real s)
{
    poe_status st;
    int point;
    if (poei_opt_cartesian_fixed(v->pb, s) || has_row_near(&t->rows, e, comp, s))
        return POE_OK;
    if ((st = poei_opt_cartesian_time(&t->rows, &v->tr->basis, s, &point)) != POE_OK)
        return st;
    return component_row(&t->rows, v, point, e, comp);
}

/* At each maximum found, a row for its entry and component, and rows
 * halfway to that component's nearest rows on either side: as for the
 * torque rows (torque_rows.c), a bound active along an arc bulges between
 * its rows, and a row at the peak alone moves the bulge beside it. */
static poe_status refine(void *self, const opt_view *v, const opt_dense *found)
{
    path_rows *t = self;
    poe_status st = POE_OK;
    int e, i;
    for (e = 0; e < t->entries; ++e) {
        const opt_dense *f = &found[e];
        const int count = f->count < f->max ? f->count : f->max, k = t->entry[e];
        for (i = 0; i < count && st == POE_OK; ++i) {
            const int comp = f->index[i];
            const poe_real s = f->s[i];
            double left, right;
            if (!(comp >= 0 && comp < OPT_COMPONENTS && (comp < OPT_ROTATION || comp == OPT_TILT) &&
                  bounded(&v->pb->cartesian[k], comp)) ||
                poei_opt_cartesian_fixed(v->pb, s) || has_row_near(&t->rows, k, comp, s))
                continue;
            neighbours(&t->rows, k, comp, s, &left, &right);
            st = row_at(t, v, k, comp, s);
            if (st == POE_OK && left >= 0)
                st = row_at(t, v, k, comp, (poe_real)((left + (double)s) / 2));
            if (st == POE_OK && right <= 1)
                st = row_at(t, v, k, comp, (poe_real)(((double)s + right) / 2));
        }
    }
    return st;
}

const opt_term_ops poei_opt_cartesian_path = {
    .name = "Cartesian path constraints",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    POEI_OPT_CARTESIAN_ROWS_OPS,
    .dense_entries = dense_entries,
    .dense = dense,
    .refine = refine,
};
