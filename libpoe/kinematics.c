/* Forward kinematics T_{0,i} = T_{0,parent} M_i exp([S_i] q_i) and the
 * base-frame joint screws s_i = Ad_{T_{0,i}} S_i. */
#include "poe/kinematics.h"
#include "internal.h"
#include "lie.h"

poe_status poe_forward_kinematics(const poe_model *m, poe_data *d, const poe_real *q)
{
    poe_status st;
    int i;
    if (!q)
        return POE_ERR_NULL;
    if ((st = poei_check_model(m, d)) != POE_OK)
        return st;
    if (!poei_all_finite(q, m->n))
        return POE_ERR_NONFINITE;
    d->linearized = 0; /* s changes: an earlier linearization is void */
    for (i = 0; i < m->n; ++i)
        joint_pose(m, d, i, q[i]);
    /* far-out positions (a prismatic joint at 1e300 m) overflow */
    for (i = 0; i < m->n; ++i)
        if (!poei_transform_finite(&d->X[i]) || !poei_all_finite(d->s[i], 6))
            return POE_ERR_NONFINITE;
    return POE_OK;
}
