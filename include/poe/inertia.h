/* poe/inertia.h - spatial inertias: construction, change of frame, checks.
 * Every function returns POE_ERR_NULL for a NULL pointer and
 * POE_ERR_NONFINITE for NaN or Inf in an input or a result. */
#ifndef POE_INERTIA_H
#define POE_INERTIA_H

#include "poe/model.h"

/* The spatial inertia, in a link frame, of a body of mass m [kg] whose
 * centre of mass and principal-or-not inertia axes form the frame `com`
 * (pose in the link frame: com->p the centre of mass [m], com->R the axes;
 * NULL for the link frame itself), and whose rotational inertia about the
 * centre of mass in those axes is Ic = (Ixx, Ixy, Ixz, Iyy, Iyz, Izz)
 * [kg m^2], as URDF's <inertial> gives them. The result is checked with
 * poe_inertia_check(). */
poe_status poe_inertia_from_com(poe_real m, const poe_transform *com, const poe_real Ic[6],
                                poe_inertia *G);

/* G expressed in frame a, from G in frame b, T = T_{ab} the pose of b in a:
 * m' = m, h' = R h + m p, I' = R I R^T - [p][R h] - [R h][p] - m [p][p]. */
poe_status poe_inertia_transform(const poe_transform *T, const poe_inertia *G,
                                 poe_inertia *out);

/* out = A + B (two bodies rigidly joined, both in the same frame). */
poe_status poe_inertia_add(const poe_inertia *A, const poe_inertia *B, poe_inertia *out);

/* The centre of mass c [m] and the rotational inertia about it, Ic (packed
 * as in poe_inertia). For a massless inertia, c = 0 and Ic = 0. */
poe_status poe_inertia_com(const poe_inertia *G, poe_real c[3], poe_real Ic[6]);

/* POE_OK if G is physical: finite, m >= 0, Ic positive semidefinite
 * (POE_ERR_INERTIA otherwise) with principal moments obeying the triangle
 * inequality (POE_ERR_TRIANGLE); a massless G must be all zero. Both tests
 * are one in disguise: the second moment of the mass distribution,
 * Sigma = tr(Ic)/2 1 - Ic, must be positive semidefinite (Wensing, Kim &
 * Slotine, "Linear matrix inequalities for physically consistent inertial
 * parameter identification", RA-L 2017). */
poe_status poe_inertia_check(const poe_inertia *G);

/* The 6x6 matrix of G on (w, v) twists, row-major (written even when G is
 * not finite, with POE_ERR_NONFINITE). */
poe_status poe_inertia_matrix(const poe_inertia *G, poe_real out[36]);

#endif
