/* Passive joints held to zero torque at the check times, tau_j(t_k) = 0
 * for every passive joint of the model, when they are B-splines (with
 * POE_PATH_INTEGRATED they are integrated instead, flight.c; with loops the
 * cut wrenches hold their torques at zero at every instant, loop_wrench.h). With the
 * cost's passive weight on Jp the torques stay small between the check
 * times too. The rows' machinery is torque_rows.c's. */
#include <stddef.h>
#include "torque_rows.h"

static int applies(const poe_opt_problem *pb)
{
    int j;
    if (pb->loops.count > 0)
        return 0;
    for (j = 0; j < pb->model->n; ++j)
        if (pb->model->passive[j])
            return 1;
    return 0;
}

static int passive(const poe_opt_problem *pb, int j, double *lo, double *hi)
{
    *lo = *hi = 0;
    return pb->model->passive[j];
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    return poei_opt_torque_rows_create(b, passive, NULL, self, why);
}

const opt_term_ops poei_opt_passive_rows = POEI_OPT_TORQUE_ROWS("passive rows", applies, create);
