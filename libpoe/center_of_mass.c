/* The centre of mass from the mass and first moment h = sum m_i c_i of
 * each subtree in the base frame, added from the leaves to the base. */
#include "poe/center_of_mass.h"
#include "poe/kinematics.h"
#include "internal.h"
#include "lie.h"

poe_status poe_center_of_mass(const poe_model *m, poe_data *d, const poe_real *q, poe_real c[3],
                              poe_real *Jc, poe_real *mass)
{
    poe_real total = 0, moment[3] = {0, 0, 0};
    poe_status st;
    int i, k, n;
    if (!c)
        return POE_ERR_NULL;
    if ((st = poe_forward_kinematics(m, d, q)) != POE_OK)
        return st;
    n = m->n;
    /* each link's mass and first moment m c = R h + m p in the base frame
     * (d->Ic[i].m, .h), then the subtrees' sums, leaves first */
    for (i = 0; i < n; ++i) {
        poe_inertia *S = &d->Ic[i];
        S->m = m->G[i].m;
        rot(&d->X[i], m->G[i].h, S->h);
        for (k = 0; k < 3; ++k)
            S->h[k] += S->m * d->X[i].p[k];
    }
    for (i = n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        poe_real *to_m = p >= 0 ? &d->Ic[p].m : &total, *to_h = p >= 0 ? d->Ic[p].h : moment;
        *to_m += d->Ic[i].m;
        for (k = 0; k < 3; ++k)
            to_h[k] += d->Ic[i].h[k];
    }
    if (mass)
        *mass = total;
    if (!(total > 0))
        return POE_ERR_SINGULAR;
    for (k = 0; k < 3; ++k)
        c[k] = moment[k] / total;
    if (Jc) {
        for (i = 0; i < n; ++i) {
            /* mu_j v_j + w_j x f_j */
            const poe_real *s = d->s[i];
            poe_real col[3];
            for (k = 0; k < 3; ++k)
                col[k] = d->Ic[i].m * s[3 + k];
            v3_cross_add(s, d->Ic[i].h, col);
            for (k = 0; k < 3; ++k)
                Jc[k * n + i] = col[k] / total;
        }
        if (!poei_all_finite(Jc, 3 * n))
            return POE_ERR_NONFINITE;
    }
    return poei_all_finite(c, 3) ? POE_OK : POE_ERR_NONFINITE;
}
