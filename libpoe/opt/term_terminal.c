/* The terminal cost Phi = 1/2 sum_j terminal_weight_j (q_j(T) -
 * terminal_target_j)^2 on the joint B-splines, where q(T) is the last
 * control point: its gradient is terminal_weight_j (p_(m-1),j -
 * terminal_target_j) there, its Hessian terminal_weight_j on that control
 * point's diagonal. (With integrated passive joints q(T) comes from the
 * integration: flight.c's cost has the terminal cost in it.) */
#include "nlp.h"

static int applies(const poe_opt_problem *pb)
{
    int j;
    for (j = 0; j < pb->model->n; ++j)
        if (pb->cost.terminal_weight[j] != 0)
            return 1;
    return 0;
}

static poe_status cost(void *self, const opt_view *v, double *f, poe_real *gP, double *grad)
{
    const poe_opt_cost *c = &v->pb->cost;
    const int n = v->tr->n, last = (v->tr->basis.m - 1) * n;
    poe_real phi = 0;
    int j;
    (void)self;
    (void)grad;
    for (j = 0; j < n; ++j) {
        const poe_real e = v->P[last + j] - c->terminal_target[j];
        phi += c->terminal_weight[j] * e * e / 2;
    }
    *f += (double)phi;
    for (j = 0; gP && j < n; ++j)
        gP[last + j] += c->terminal_weight[j] * (v->P[last + j] - c->terminal_target[j]);
    return POE_OK;
}

static poe_status cost_hessian(void *self, const opt_view *v, const opt_hessian *h,
                               double scale, double *values, double *second)
{
    const int n = v->tr->n, last = (v->tr->basis.m - 1) * n;
    int j;
    (void)self;
    (void)second;
    for (j = 0; j < n; ++j) {
        const int c = v->var[last + j];
        if (c >= 0)
            values[poei_opt_hessian_position(h, c, c)] +=
                scale * v->pb->cost.terminal_weight[j];
    }
    return POE_OK;
}

const opt_term_ops poei_opt_terminal = {
    .name = "terminal cost",
    .applies = applies,
    .cost = cost,
    .curvature = OPT_CURVATURE_EXACT,
    .cost_hessian = cost_hessian,
};
