/* The payload: a rigid body of fixed shape on link payload.link whose
 * inertia is its mass m times payload.unit. The mass is one more variable
 * (within payload.min, payload.max, from payload.mass), the cost gains
 * -cost.payload m, and since RNEA is linear in the inertias the torque
 * model's dtau/dm is the RNEA of a model with payload.unit alone on that
 * link (cfg->dmodel, which the effort and the torque rows use). */
#include <stdlib.h>
#include <string.h>
#include "nlp.h"

typedef struct payload {
    poe_model   unit;   /* the payload's unit inertia alone: tau_unit = dtau/dm */
    poe_inertia link0;  /* the link's own inertia */
    poe_model  *model;  /* the NLP's model, whose link carries the payload */
} payload;

static int applies(const poe_opt_problem *pb)
{
    return pb->payload.link >= 0;
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    const int link = b->pb->payload.link;
    payload *p = malloc(sizeof *p);
    *self = p;
    if (!p)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    p->model = b->model;
    p->link0 = b->model->G[link];
    p->unit = *b->model;
    memset(p->unit.G, 0, sizeof p->unit.G);
    p->unit.G[link] = b->pb->payload.unit;
    b->cfg->dmodel = &p->unit;
    b->v->ixm = poei_opt_add_variable(b);
    return POE_OK;
}

static void destroy(void *self)
{
    free(self);
}

static void bounds(const void *self, const opt_view *v, double *xl, double *xu)
{
    (void)self;
    xl[v->ixm] = v->pb->payload.min;
    xu[v->ixm] = v->pb->payload.max;
}

static void initial(const void *self, const opt_view *v, double *x)
{
    (void)self;
    x[v->ixm] = v->pb->payload.mass;
}

/* The link's inertia with the payload at mass m: link0 + m unit. */
static poe_status unpack(void *self, const double *x, opt_view *v)
{
    payload *p = self;
    poe_inertia G = v->pb->payload.unit;
    int k;
    v->mass = (poe_real)x[v->ixm];
    G.m *= v->mass;
    for (k = 0; k < 3; ++k)
        G.h[k] *= v->mass;
    for (k = 0; k < 6; ++k)
        G.I[k] *= v->mass;
    return poe_inertia_add(&p->link0, &G, &p->model->G[v->pb->payload.link]);
}

static poe_status cost(void *self, const opt_view *v, double *f, poe_real *gP, double *grad)
{
    (void)self;
    *f += (double)-(v->pb->cost.payload * v->mass);
    if (gP)
        grad[v->ixm] += (double)-v->pb->cost.payload;
    return POE_OK;
}

const opt_term_ops poei_opt_payload = {
    .name = "payload",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    .bounds = bounds,
    .initial = initial,
    .unpack = unpack,
    .cost = cost,
    .curvature = OPT_CURVATURE_NONE,
};
