/* poe/forward_dynamics.h - forward dynamics through the mass matrix, the
 * O(n^3) cross-check of poe_aba. */
#ifndef POE_FORWARD_DYNAMICS_H
#define POE_FORWARD_DYNAMICS_H

#include "poe/data.h"

/* Solves M(q) qdd = tau - b(q, qd) with M from poe_crba, the bias b from
 * poe_rnea(q, qd, 0) and a Cholesky factorization. fext as in poe_rnea_fext
 * (NULL for none). Writes d->Mq (the factor) and d->b. */
poe_status poe_forward_dynamics_crba(const poe_model *m, poe_data *d, const poe_real *q,
                                     const poe_real *qd, const poe_real *tau,
                                     const poe_real *fext, poe_real *qdd);

#endif
