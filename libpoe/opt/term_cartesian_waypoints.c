/* Waypoints: the [[cartesian]] entries at an instant (POE_CARTESIAN_START,
 * _END, _TIME, _FRACTION), each a point of a link at a target position
 * (the components position_axes) and the link's orientation at a target
 * (the components rotation_axes of log(R_target^T R)), as equalities at
 * that instant s = t / T (cartesian_rows.h: exact Jacobians, the curvature
 * exact for the position, by differences of the exact lambda^T J for the
 * orientation). An instant at a fixed end has no rows: poe_opt_check made
 * sure the fixed configuration meets it. */
#include <stdlib.h>
#include "cartesian_rows.h"

static int applies(const poe_opt_problem *pb)
{
    return poei_opt_cartesian_count(pb, 1) > 0;
}

static void destroy(void *self)
{
    if (!self)
        return;
    poei_opt_cartesian_rows_free(self);
    free(self);
}

/* The rows of entry k at its instant s. */
static poe_status rows_of(opt_cartesian_rows *c, const opt_view *v, int e, poe_real s)
{
    const poe_cartesian *k = &v->pb->cartesian[e];
    poe_status st;
    int point, a;
    if ((st = poei_opt_cartesian_time(c, &v->tr->basis, s, &point)) != POE_OK)
        return st;
    for (a = 0; a < 3 && st == POE_OK; ++a)
        if (k->position_axes & (1 << a))
            st = poei_opt_cartesian_row(c, point, e, OPT_POINT_X + a, (double)k->target.p[a],
                                        (double)k->target.p[a]);
    for (a = 0; a < 3 && st == POE_OK; ++a)
        if (k->rotation_axes & (1 << a))
            st = poei_opt_cartesian_row(c, point, e, OPT_ROTATION + a, 0, 0);
    return st;
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    const poe_opt_problem *pb = b->pb;
    opt_cartesian_rows *c = calloc(1, sizeof *c);
    poe_status st;
    int e;
    *self = c;
    if (!c || poei_opt_cartesian_rows_init(c, b->v) != POE_OK)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (e = 0; e < pb->ncartesian; ++e) {
        const poe_real s = poei_opt_cartesian_instant(pb, &pb->cartesian[e]);
        if (!poei_opt_cartesian_is_instant(&pb->cartesian[e]) || poei_opt_cartesian_fixed(pb, s))
            continue;
        if ((st = rows_of(c, b->v, e, s)) != POE_OK)
            return poei_opt_refuse(why, "out of memory", st);
    }
    return POE_OK;
}

const opt_term_ops poei_opt_cartesian_waypoints = {
    .name = "Cartesian waypoints",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    POEI_OPT_CARTESIAN_ROWS_OPS,
};
