/* poe/aba.h - forward dynamics by the articulated body algorithm, O(n). */
#ifndef POE_ABA_H
#define POE_ABA_H

#include "poe/data.h"

/* qdd = M(q)^-1 (tau - C(q, qd) qd - g(q)): the accelerations that the
 * torques tau produce. POE_ERR_SINGULAR if an articulated inertia about a
 * joint axis, S_i^T IA_i S_i, is not above 100 n eps times the composite
 * one, S_i^T Ic_i S_i (the diagonal entry M_ii): M(q) is singular to working
 * precision, as with a massless end of a chain, two joints on one axis with
 * only massless links between them, or a ZYZ wrist of three joints with
 * massless inner links within about 2e-7 rad (double; 4e-3 rad in float)
 * of gimbal lock. Uses d->Ic as scratch (which voids a linearization by
 * poe_rnea_linearize). */
poe_status poe_aba(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                   const poe_real *tau, poe_real *qdd);

/* As poe_aba, with external wrenches fext (n x 6 in link frames, as
 * poe_rnea_fext; NULL for none). */
poe_status poe_aba_fext(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                        const poe_real *tau, const poe_real *fext, poe_real *qdd);

#endif
