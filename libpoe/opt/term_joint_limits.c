/* Joint position limits as bounds on the control points: the basis is a
 * partition of unity with nonnegative functions, so a joint's curve stays
 * in the box of its control points (the convex hull property), and the
 * model's lower[j] <= q_j(t) <= upper[j] at every instant follows from the
 * same bounds on the variables of joint j (poe_trajectory_bounds). */
#include <math.h>
#include <stdlib.h>
#include "nlp.h"

typedef struct joint_limits {
    poe_real *lo, *hi; /* the bounds of the path's variables */
} joint_limits;

static int applies(const poe_opt_problem *pb)
{
    return pb->limits.position;
}

static void destroy(void *self)
{
    joint_limits *l = self;
    if (!l)
        return;
    free(l->lo);
    free(l->hi);
    free(l);
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    joint_limits *l = calloc(1, sizeof *l);
    const size_t nxt = (size_t)b->v->nxt + 1;
    *self = l;
    if (!l || !(l->lo = malloc(sizeof(poe_real) * nxt)) || !(l->hi = malloc(sizeof(poe_real) * nxt)))
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    return POE_OK;
}

/* Narrows the path's bounds to the limits where they are finite. */
static void bounds(const void *self, const opt_view *v, double *xl, double *xu)
{
    const joint_limits *l = self;
    int c;
    if (poe_trajectory_bounds(v->tr, v->model->lower, v->model->upper, l->lo, l->hi) != POE_OK)
        return; /* the model is validated: lower <= upper */
    for (c = 0; c < v->nxt; ++c) {
        if (isfinite(l->lo[c]))
            xl[c] = fmax(xl[c], (double)l->lo[c]);
        if (isfinite(l->hi[c]))
            xu[c] = fmin(xu[c], (double)l->hi[c]);
    }
}

const opt_term_ops poei_opt_joint_limits = {
    .name = "joint limits",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    .bounds = bounds,
    .curvature = OPT_CURVATURE_NONE,
};
