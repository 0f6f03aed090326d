/* poe/aba_derivatives.h - exact partial derivatives of forward dynamics. */
#ifndef POE_ABA_DERIVATIVES_H
#define POE_ABA_DERIVATIVES_H

#include "poe/data.h"

/* The n x n matrices (row-major, entry [i*n + j] = d qdd_i / d x_j) of the
 * partial derivatives of qdd = ABA(q, qd, tau) with respect to q and qd,
 * and M(q)^-1 = d qdd / d tau (symmetric). They are minus M^-1 times the
 * derivatives of inverse dynamics at the accelerations qdd (see
 * aba_derivatives.c). POE_ERR_SINGULAR where poe_aba returns it, or where
 * M's factorization has a pivot at rounding noise (the test of
 * poe_cholesky). Writes d->Mq (the factor of M) and what poe_aba and
 * poe_rnea_derivatives write. */
poe_status poe_aba_derivatives(const poe_model *m, poe_data *d, const poe_real *q,
                               const poe_real *qd, const poe_real *tau, poe_real *dqdd_dq,
                               poe_real *dqdd_dqd, poe_real *Minv);

/* As poe_aba_derivatives with external wrenches fext (n x 6 in link frames,
 * as poe_aba_fext; NULL for none); qdd (n values, may be NULL) receives the
 * accelerations themselves. */
poe_status poe_aba_derivatives_fext(const poe_model *m, poe_data *d, const poe_real *q,
                                    const poe_real *qd, const poe_real *tau,
                                    const poe_real *fext, poe_real *qdd, poe_real *dqdd_dq,
                                    poe_real *dqdd_dqd, poe_real *Minv);

#endif
