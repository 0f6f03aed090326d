/* poe/rnea.h - inverse dynamics by the recursive Newton-Euler algorithm in
 * its Lie-group form (paper, Figure 1), on trees, O(n). */
#ifndef POE_RNEA_H
#define POE_RNEA_H

#include "poe/data.h"

/* tau = M(q) qdd + C(q, qd) qd + g(q): the joint torques [N m] and forces
 * [N] that produce the accelerations qdd under gravity m->gravity.
 * q, qd, qdd, tau: n values each. Writes d->T, d->V, d->Vd, d->W. */
poe_status poe_rnea(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                    const poe_real *qdd, poe_real *tau);

/* As poe_rnea, with external wrenches fext (n x 6, row i the wrench (n, f)
 * [N m, N] that the environment applies to link i, in frame i; NULL for
 * none): tau = M qdd + C qd + g - sum_i J_i^T fext_i. */
poe_status poe_rnea_fext(const poe_model *m, poe_data *d, const poe_real *q,
                         const poe_real *qd, const poe_real *qdd, const poe_real *fext,
                         poe_real *tau);

/* g(q): the torques that hold the robot still against gravity. */
poe_status poe_gravity_torque(const poe_model *m, poe_data *d, const poe_real *q, poe_real *tau);

#endif
