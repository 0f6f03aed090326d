/* The drive terms of poe/actuator.h along N states. */
#include "poepy_internal.h"

poe_status poepy_drive_torque(const poe_actuators *a, int n, int N, const double *qd,
                              const double *qdd, double *tau)
{
    poe_status st;
    int r;
    if (!qd || !qdd || !tau)
        return POE_ERR_NULL;
    for (r = 0; r < N; ++r) {
        const size_t o = (size_t)r * n;
        if ((st = poe_actuator_torque(a, n, qd + o, qdd + o, tau + o)) != POE_OK)
            return st;
    }
    return POE_OK;
}
