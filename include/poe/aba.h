/* poe/aba.h - forward dynamics by the articulated body algorithm, O(n). */
#ifndef POE_ABA_H
#define POE_ABA_H

#include "poe/data.h"

/* qdd = M(q)^-1 (tau - C(q, qd) qd - g(q)): the accelerations that the
 * torques tau produce. POE_ERR_SINGULAR if an articulated inertia about a
 * joint axis is not positive (a massless end of a chain). */
poe_status poe_aba(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                   const poe_real *tau, poe_real *qdd);

/* As poe_aba, with external wrenches fext (n x 6 in link frames, as
 * poe_rnea_fext; NULL for none). */
poe_status poe_aba_fext(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                        const poe_real *tau, const poe_real *fext, poe_real *qdd);

#endif
