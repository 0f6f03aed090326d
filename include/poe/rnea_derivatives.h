/* poe/rnea_derivatives.h - exact partial derivatives of inverse dynamics. */
#ifndef POE_RNEA_DERIVATIVES_H
#define POE_RNEA_DERIVATIVES_H

#include "poe/data.h"

/* The n x n matrices (row-major, entry [i*n + j] = d tau_i / d x_j) of the
 * partial derivatives of tau = RNEA(q, qd, qdd) with respect to q, qd and
 * qdd; dtau_dqdd is the mass matrix M(q). This is the paper's Figure 3 for
 * every direction at once, in the base frame (see rnea_derivatives.c), in
 * O(n d) for a tree of depth d. */
poe_status poe_rnea_derivatives(const poe_model *m, poe_data *d, const poe_real *q,
                                const poe_real *qd, const poe_real *qdd, poe_real *dtau_dq,
                                poe_real *dtau_dqd, poe_real *dtau_dqdd);

/* As poe_rnea_derivatives with external wrenches fext (n x 6 in link frames,
 * as poe_rnea_fext; NULL for none); tau (n values, may be NULL) receives the
 * torques themselves. */
poe_status poe_rnea_derivatives_fext(const poe_model *m, poe_data *d, const poe_real *q,
                                     const poe_real *qd, const poe_real *qdd,
                                     const poe_real *fext, poe_real *tau, poe_real *dtau_dq,
                                     poe_real *dtau_dqd, poe_real *dtau_dqdd);

/* The two halves of poe_rnea_derivatives_fext. poe_rnea_linearize computes
 * tau (may be NULL) and leaves in d the linearization of RNEA at (q, qd,
 * qdd, fext); then poe_rnea_linearization_matrices gives the three n x n
 * matrices, O(n d), and poe_rnea_linearization_vjp gives the products
 * gq = g^T dtau/dq, gqd = g^T dtau/dqd, gqdd = g^T dtau/dqdd for any weight
 * vector g (n values), O(n): the gradient of a cost on tau (paper, eq. 8)
 * without forming a matrix. Both return POE_ERR_ARGUMENT unless d holds a
 * linearization of this model (another call on d that takes q voids it). */
poe_status poe_rnea_linearize(const poe_model *m, poe_data *d, const poe_real *q,
                              const poe_real *qd, const poe_real *qdd, const poe_real *fext,
                              poe_real *tau);
poe_status poe_rnea_linearization_matrices(const poe_model *m, const poe_data *d,
                                           poe_real *dtau_dq, poe_real *dtau_dqd,
                                           poe_real *dtau_dqdd);
poe_status poe_rnea_linearization_vjp(const poe_model *m, poe_data *d, const poe_real *g,
                                      poe_real *gq, poe_real *gqd, poe_real *gqdd);

/* The products gq = g^T dtau/dq, gqd = g^T dtau/dqd, gqdd = g^T dtau/dqdd
 * at (q, qd, qdd, fext) in one call, and tau (may be NULL): what
 * poe_rnea_linearize then poe_rnea_linearization_vjp give, without the
 * composite inertias only the matrices need (the gradient of a cost on tau
 * at a new state). d holds no linearization afterwards. */
poe_status poe_rnea_vjp(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                        const poe_real *qdd, const poe_real *fext, const poe_real *g,
                        poe_real *tau, poe_real *gq, poe_real *gqd, poe_real *gqdd);

#endif
