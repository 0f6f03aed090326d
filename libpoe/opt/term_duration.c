/* The duration T as a variable, when the problem gives it bounds
 * (trajectory.duration_min < duration_max): one more variable after the
 * path's, within the bounds, starting at trajectory.duration, and its cost
 * cost.duration T (linear). The terms whose values depend on T read it from
 * the view and give their own derivatives with respect to it. */
#include <stddef.h>
#include "nlp.h"

static int applies(const poe_opt_problem *pb)
{
    return pb->trajectory.duration_min < pb->trajectory.duration_max;
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    (void)why;
    *self = NULL;
    b->v->ixT = poei_opt_add_variable(b);
    return POE_OK;
}

static void bounds(const void *self, const opt_view *v, double *xl, double *xu)
{
    (void)self;
    xl[v->ixT] = v->pb->trajectory.duration_min;
    xu[v->ixT] = v->pb->trajectory.duration_max;
}

static void initial(const void *self, const opt_view *v, double *x)
{
    (void)self;
    x[v->ixT] = v->pb->trajectory.duration;
}

static poe_status unpack(void *self, const double *x, opt_view *v)
{
    (void)self;
    v->T = (poe_real)x[v->ixT];
    return v->T > 0 ? POE_OK : POE_ERR_ARGUMENT;
}

static poe_status cost(void *self, const opt_view *v, double *f, poe_real *gP, double *grad)
{
    (void)self;
    (void)gP;
    *f += (double)(v->pb->cost.duration * v->T);
    if (grad)
        grad[v->ixT] += (double)v->pb->cost.duration;
    return POE_OK;
}

const opt_term_ops poei_opt_duration = {
    .name = "duration",
    .applies = applies,
    .create = create,
    .bounds = bounds,
    .initial = initial,
    .unpack = unpack,
    .cost = cost,
    .curvature = OPT_CURVATURE_NONE,
};
