/* Path constraints: the [[cartesian]] entries over an interval
 * (POE_CARTESIAN_DURING, _DURING_FRACTION), bounds on a point's base-frame
 * coordinates and on the tilt of a link axis from up (up . R axis >=
 * cos(tilt)), as rows at the interval's ends and at the check times inside
 * it (cartesian_rows.h: exact Jacobians and curvature). A time at a fixed
 * end has no rows: poe_opt_check made sure the bounds hold there. */
#include <math.h>
#include <stdlib.h>
#include "cartesian_rows.h"

static int interval(const poe_cartesian *k)
{
    return k->when >= POE_CARTESIAN_DURING;
}

static int applies(const poe_opt_problem *pb)
{
    int k;
    for (k = 0; k < pb->ncartesian; ++k)
        if (interval(&pb->cartesian[k]))
            return 1;
    return 0;
}

static void destroy(void *self)
{
    if (!self)
        return;
    poei_opt_cartesian_rows_free(self);
    free(self);
}

/* The rows of entry e at time s: a row per bounded axis and the tilt. */
static poe_status rows_at(opt_cartesian_rows *c, const opt_view *v, int e, poe_real s)
{
    const poe_cartesian *k = &v->pb->cartesian[e];
    poe_status st;
    int point, a;
    if (poei_opt_cartesian_fixed(v->pb, s))
        return POE_OK;
    if ((st = poei_opt_cartesian_time(c, &v->tr->basis, s, &point)) != POE_OK)
        return st;
    for (a = 0; a < 3 && st == POE_OK; ++a)
        if ((k->lower_axes | k->upper_axes) & (1 << a))
            st = poei_opt_cartesian_row(c, point, e, OPT_POINT_X + a,
                                        k->lower_axes & (1 << a) ? (double)k->lower[a] : -OPT_INF,
                                        k->upper_axes & (1 << a) ? (double)k->upper[a] : OPT_INF);
    if (st == POE_OK && k->tilt > 0)
        st = poei_opt_cartesian_row(c, point, e, OPT_TILT, cos((double)k->tilt), OPT_INF);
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
    opt_cartesian_rows *c = calloc(1, sizeof *c);
    int e;
    *self = c;
    if (!c || poei_opt_cartesian_rows_init(c, b->v) != POE_OK)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (e = 0; e < pb->ncartesian; ++e)
        if (interval(&pb->cartesian[e]) && rows_of(c, b->v, e) != POE_OK)
            return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    return POE_OK;
}

const opt_term_ops poei_opt_cartesian_path = {
    .name = "Cartesian path constraints",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    .rows = poei_opt_cartesian_rows_count,
    .row_time = poei_opt_cartesian_rows_time,
    .row_bounds = poei_opt_cartesian_rows_bounds,
    .row_columns = poei_opt_cartesian_rows_columns,
    .constraints = poei_opt_cartesian_rows_values,
    .jacobian = poei_opt_cartesian_rows_jacobian,
    .curvature = OPT_CURVATURE_EXACT,
    .row_hessian = poei_opt_cartesian_rows_hessian,
    .rows_done = poei_opt_cartesian_rows_done,
};
