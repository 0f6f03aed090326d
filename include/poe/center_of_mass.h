/* poe/center_of_mass.h - the centre of mass of a robot's links and its
 * Jacobian. */
#ifndef POE_CENTER_OF_MASS_H
#define POE_CENTER_OF_MASS_H

#include "poe/data.h"

/* The centre of mass c [m] of all links at q, in the base frame,
 * c = sum_i m_i c_i / mass, with mass = sum_i m_i [kg] (may be NULL), and
 * its Jacobian Jc = dc/dq (3 x n, row-major; NULL: not computed): with the
 * subtree of joint j holding the mass mu_j and the first moment
 * f_j = sum m_i c_i, and s_j = (w_j, v_j) the joint's screw in the base
 * frame, column j is (mu_j v_j + w_j x f_j) / mass, the velocity the
 * joint gives the subtree's centre, weighted by its share of the mass.
 * POE_ERR_SINGULAR if the links have no mass. Writes d->T, d->X, d->s and,
 * of d->Ic, the subtrees' masses and first moments in the base frame. */
poe_status poe_center_of_mass(const poe_model *m, poe_data *d, const poe_real *q, poe_real c[3],
                              poe_real *Jc, poe_real *mass);

#endif
