/* Composite rigid body algorithm (Featherstone, "Rigid Body Dynamics
 * Algorithms", 6.2) with the composite inertias in the base frame, where
 * adding a child's inertia to its parent's is a sum of ten parameters:
 *   Ic_i = sum of I_k over the subtree of i,  M_ij = s_j . (Ic_i s_i)
 * for j on the path from the base to i. */
#include "poe/crba.h"
#include "internal.h"
#include "lie.h"

poe_status poe_crba(const poe_model *m, poe_data *d, const poe_real *q, poe_real *M)
{
    poe_real(*s)[6] = d->s;
    poe_status st;
    int i, j, k, n;
    if (!q || !M)
        return POE_ERR_NULL;
    if ((st = poei_check_model(m, d)) != POE_OK)
        return st;
    n = m->n;
    if (!poei_all_finite(q, n))
        return POE_ERR_NONFINITE;
    d->linearized = 0; /* s changes: an earlier linearization is void */
    for (i = 0; i < n; ++i) {
        joint_pose(m, d, i, q[i]);
        inertia_transform(&d->X[i], &m->G[i], &d->Ic[i]);
    }
    for (k = 0; k < n * n; ++k)
        M[k] = 0;
    for (i = n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        poe_real F[6], *row = M + i * n, *col = M + i;
        inertia_apply(&d->Ic[i], s[i], F);
        for (j = i; j >= 0; j = m->parent[j]) {
            const poe_real Mij = v6_dot(F, s[j]);
            row[j] = Mij;
            col[(size_t)j * (size_t)n] = Mij;
        }
        if (p >= 0)
            inertia_add_to(&d->Ic[i], &d->Ic[p]);
    }
    /* A NaN or Inf anywhere in M, or in a pose (a prismatic joint at
     * 1e300 m overflows), shows on its diagonal: it comes from some s_j or
     * Ic_i, and M_jj = s_j . Ic_j s_j or M_ii = F_i . s_i carries it (x * 0
     * is NaN for x = Inf or NaN). */
    for (k = 0; k < n; ++k)
        if (!isfinite(M[k * n + k]))
            return POE_ERR_NONFINITE;
    return POE_OK;
}
