/* Forward dynamics qdd = M^-1 (tau - b) by CRBA, RNEA and Cholesky. */
#include "poe/forward_dynamics.h"
#include "poe/cholesky.h"
#include "poe/crba.h"
#include "poe/rnea.h"
#include "internal.h"

poe_status poe_forward_dynamics_crba(const poe_model *m, poe_data *d, const poe_real *q,
                                     const poe_real *qd, const poe_real *tau,
                                     const poe_real *fext, poe_real *qdd)
{
    const poe_real zero[POE_MAX_JOINTS] = {0};
    poe_status st;
    int i;
    if ((st = poei_check_dynamics(m, d, q, qd, tau, fext, qdd)) != POE_OK ||
        (st = poe_rnea_fext(m, d, q, qd, zero, fext, d->b)) != POE_OK)
        return st;
    if ((st = poe_crba(m, d, q, d->Mq)) != POE_OK)
        return st;
    if ((st = poe_cholesky(m->n, d->Mq)) != POE_OK)
        return st;
    for (i = 0; i < m->n; ++i)
        qdd[i] = tau[i] - d->b[i];
    return poe_cholesky_solve(m->n, d->Mq, qdd);
}
