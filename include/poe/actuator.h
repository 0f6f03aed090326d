/* poe/actuator.h - joint drive terms added to the rigid-body torque:
 *
 *   tau_j += armature_j qdd_j + viscous_j qd_j + coulomb_j tanh(qd_j / eps)
 *
 * armature: the rotor inertia reflected through the gear, G^2 J_m [kg m^2]
 * (it adds to the diagonal of the mass matrix); viscous [N m s/rad] and
 * Coulomb [N m] friction, the latter smoothed by tanh over the speed eps
 * [rad/s] so that the torque, and every gradient through it, is smooth. Any
 * of the three arrays may be NULL. */
#ifndef POE_ACTUATOR_H
#define POE_ACTUATOR_H

#include "poe/config.h"
#include "poe/status.h"

typedef struct poe_actuators {
    const poe_real *armature; /* n values or NULL */
    const poe_real *viscous;
    const poe_real *coulomb;
    poe_real        eps;      /* > 0 when coulomb is given */
} poe_actuators;

/* Adds the drive terms at (qd, qdd) to tau (n values). */
poe_status poe_actuator_torque(const poe_actuators *a, int n, const poe_real *qd,
                               const poe_real *qdd, poe_real *tau);

/* The derivatives of the added terms, which are diagonal: dqd[j] =
 * d/dqd_j, dqdd[j] = d/dqdd_j (n values each). */
poe_status poe_actuator_derivatives(const poe_actuators *a, int n, const poe_real *qd,
                                    poe_real *dqd, poe_real *dqdd);

#endif
