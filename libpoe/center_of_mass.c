/* The centre of mass from the subtrees' composite inertias in the base
 * frame (as the CRBA sums them): the mass and first moment h = sum m_i c_i
 * of each subtree, added from the leaves to the base. */
#include "poe/center_of_mass.h"
#include "poe/kinematics.h"
#include "internal.h"
#include "lie.h"

poe_status poe_center_of_mass(const poe_model *m, poe_data *d, const poe_real *q, poe_real c[3],
                              poe_real *Jc, poe_real *mass)
{
    poe_inertia total = {0, {0, 0, 0}, {0, 0, 0, 0, 0, 0}};
    poe_status st;
    int i, k, n;
    if (!m || !d || !q || !c)
        return POE_ERR_NULL;
    if ((st = poe_forward_kinematics(m, d, q)) != POE_OK)
        return st;
    n = m->n;
    for (i = 0; i < n; ++i)
        inertia_transform(&d->X[i], &m->G[i], &d->Ic[i]);
    for (i = n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        inertia_add_to(&d->Ic[i], p >= 0 ? &d->Ic[p] : &total);
    }
    if (mass)
        *mass = total.m;
    if (!(total.m > 0))
        return POE_ERR_SINGULAR;
    for (k = 0; k < 3; ++k)
        c[k] = total.h[k] / total.m;
    if (Jc) {
        for (i = 0; i < n; ++i) {
            /* mu_j v_j + w_j x f_j */
            const poe_real *s = d->s[i];
            poe_real col[3];
            for (k = 0; k < 3; ++k)
                col[k] = d->Ic[i].m * s[3 + k];
            v3_cross_add(s, d->Ic[i].h, col);
            for (k = 0; k < 3; ++k)
                Jc[k * n + i] = col[k] / total.m;
        }
        if (!poei_all_finite(Jc, 3 * n))
            return POE_ERR_NONFINITE;
    }
    return poei_all_finite(c, 3) ? POE_OK : POE_ERR_NONFINITE;
}
