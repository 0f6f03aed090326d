/* Torque limits at the check times: -effort_j <= tau_j(t_k) <= effort_j
 * for every actuated joint with a finite effort limit in the model
 * (limits.torque). The rows' machinery is torque_rows.c's. */
#include <math.h>
#include "torque_rows.h"

static int applies(const poe_opt_problem *pb)
{
    return pb->limits.torque;
}

static int limited(const poe_opt_problem *pb, int j, double *lo, double *hi)
{
    const poe_model *m = pb->model;
    if (m->passive[j] || !isfinite(m->effort[j]))
        return 0;
    *lo = -m->effort[j];
    *hi = m->effort[j];
    return 1;
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    return poei_opt_torque_rows_create(b, limited, self, why);
}

const opt_term_ops poei_opt_torque_rows = POEI_OPT_TORQUE_ROWS("torque rows", applies, create);
