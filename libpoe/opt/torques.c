/* The torque model of a problem at given states (poe_opt_torques): the
 * torques of node.h, the loops' cut wrenches included, with the payload
 * mass of a solution, for the samples of a result. */
#include <stdlib.h>
#include "node.h"

poe_status poe_opt_torques(const poe_opt_problem *pb, const poe_real *x, int N, const poe_real *q,
                           const poe_real *qd, const poe_real *qdd, poe_real *tau,
                           poe_real *wrench)
{
    poe_status st;
    poe_nlp *nlp;
    opt_view v;
    double *xd;
    int r, n;
    if (!pb || !x || !q || !qd || !qdd || !tau)
        return POE_ERR_NULL;
    if (pb->path != POE_PATH_SPLINES || N < 0)
        return POE_ERR_ARGUMENT;
    st = poei_opt_nlp_solution(pb, x, &nlp, &xd, &v);
    n = pb->model->n;
    for (r = 0; st == POE_OK && r < N; ++r) {
        const size_t o = (size_t)r * (size_t)n;
        st = poei_opt_node_torque(&v, q + o, qd + o, qdd + o, tau + o,
                                  wrench ? wrench + (size_t)r * 6 * (size_t)pb->loops.count
                                         : NULL);
    }
    free(xd);
    poe_nlp_destroy(nlp);
    return st;
}
