/* Armature and smoothed friction of the joint drives. */
#include "poe/actuator.h"
#include "internal.h"
#include "lie.h"

static poe_status check(const poe_actuators *a, int n, const poe_real *qd)
{
    if (!a || !qd)
        return POE_ERR_NULL;
    if (n < 1 || n > POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    if (!poei_all_finite(qd, n) || (a->armature && !poei_all_finite(a->armature, n)) ||
        (a->viscous && !poei_all_finite(a->viscous, n)) || (a->coulomb && !poei_all_finite(a->coulomb, n)))
        return POE_ERR_NONFINITE;
    return a->coulomb && !(a->eps > 0) ? POE_ERR_ARGUMENT : POE_OK;
}

poe_status poe_actuator_torque(const poe_actuators *a, int n, const poe_real *qd,
                               const poe_real *qdd, poe_real *tau)
{
    poe_status st;
    int j;
    if ((st = check(a, n, qd)) != POE_OK)
        return st;
    if (!qdd || !tau)
        return POE_ERR_NULL;
    for (j = 0; j < n; ++j) {
        if (a->armature)
            tau[j] += a->armature[j] * qdd[j];
        if (a->viscous)
            tau[j] += a->viscous[j] * qd[j];
        if (a->coulomb)
            tau[j] += a->coulomb[j] * TANH(qd[j] / a->eps);
    }
    return poei_all_finite(tau, n) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_actuator_derivatives(const poe_actuators *a, int n, const poe_real *qd,
                                    poe_real *dqd, poe_real *dqdd)
{
    poe_status st;
    int j;
    if ((st = check(a, n, qd)) != POE_OK)
        return st;
    if (!dqd || !dqdd)
        return POE_ERR_NULL;
    for (j = 0; j < n; ++j) {
        dqdd[j] = a->armature ? a->armature[j] : 0;
        dqd[j] = a->viscous ? a->viscous[j] : 0;
        if (a->coulomb) { /* d tanh(x) / dx = 1 - tanh^2 */
            const poe_real th = TANH(qd[j] / a->eps);
            dqd[j] += a->coulomb[j] * (1 - th * th) / a->eps;
        }
    }
    return POE_OK;
}
