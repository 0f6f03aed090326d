/* Torque limits at the check times: -L_j <= tau_j(t_k) <= L_j for every
 * actuated joint with a torque limit L_j (limits.torque), refined on a
 * dense grid (nlp.h, opt_dense: rows added where a torque exceeds its
 * limit between them by more than 1e-4 of it). The rows' machinery is
 * torque_rows.c's. */
#include "torque_rows.h"

static int limited(const poe_opt_problem *pb, int j, double *lo, double *hi)
{
    const poe_real L = pb->limits.torque[j];
    if (pb->model->passive[j] || !poei_opt_limited(L))
        return 0;
    *lo = -L;
    *hi = L;
    return 1;
}

static int applies(const poe_opt_problem *pb)
{
    double lo, hi;
    int j;
    for (j = 0; j < pb->model->n; ++j)
        if (limited(pb, j, &lo, &hi))
            return 1;
    return 0;
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    return poei_opt_torque_rows_create(b, limited, "torque", self, why);
}

const opt_term_ops poei_opt_torque_rows = POEI_OPT_TORQUE_ROWS("torque rows", applies, create);
