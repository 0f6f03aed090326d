/* The POE recursive Newton-Euler inverse dynamics (Bobrow et al. 2001,
 * Figure 1), extended to trees as in their section 3.3: i-1 becomes
 * parent[i], and the backward recursion adds the wrench of every child.
 * Gravity enters as the base acceleration Vd_0 = (0, -g); Figure 1 starts
 * from Vd_0 = 0. T_{i,i-1} there is T_{parent,i}^-1 here: the recursions
 * apply Ad_{T^-1} without forming the inverse. */
#include "poe/rnea.h"
#include "internal.h"
#include "lie.h"

poe_status poe_rnea_fext(const poe_model *m, poe_data *d, const poe_real *q,
                         const poe_real *qd, const poe_real *qdd, const poe_real *fext,
                         poe_real *tau)
{
    const poe_real V0[6] = {0, 0, 0, 0, 0, 0};
    poe_real Vd0[6], GV[6];
    poe_status st;
    int i, k;
    if ((st = poei_check_dynamics(m, d, q, qd, qdd, fext, tau)) != POE_OK)
        return st;
    Vd0[0] = Vd0[1] = Vd0[2] = 0;
    for (k = 0; k < 3; ++k)
        Vd0[3 + k] = -m->gravity[k];

    /* Forward recursion: T_{i-1,i} = M_i e^{[S_i] q_i},
     * V_i = Ad_{T^-1} V_{i-1} + S_i qd_i,
     * Vd_i = S_i qdd_i + Ad_{T^-1} Vd_{i-1} + [Ad_{T^-1} V_{i-1}, S_i qd_i]. */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        const poe_real *S = m->S[i];
        poe_real *V = d->V[i], *Vd = d->Vd[i], Sqd[6], bracket[6];
        joint_transform(&m->M[i], S, q[i], &d->T[i]);
        twist_Ad_inv(&d->T[i], p < 0 ? V0 : d->V[p], V);
        twist_Ad_inv(&d->T[i], p < 0 ? Vd0 : d->Vd[p], Vd);
        for (k = 0; k < 6; ++k)
            Sqd[k] = S[k] * qd[i];
        twist_ad(V, Sqd, bracket); /* [Ad V_{i-1}, S qd] = [V_i, S qd]: S qd commutes with itself */
        for (k = 0; k < 6; ++k) {
            V[k] += Sqd[k];
            Vd[k] += S[k] * qdd[i] + bracket[k];
        }
        /* W_i starts as the body's own wrench J_i Vd_i - ad*_{V_i} (J_i V_i) */
        inertia_apply(&m->G[i], Vd, d->W[i]);
        inertia_apply(&m->G[i], V, GV);
        v3_cross_add(V, GV, d->W[i]);
        v3_cross_add(V + 3, GV + 3, d->W[i]);
        v3_cross_add(V, GV + 3, d->W[i] + 3);
        if (fext)
            for (k = 0; k < 6; ++k)
                d->W[i][k] -= fext[6 * i + k];
    }
    /* Backward recursion: W_i += sum over children c of Ad*_{T_{c,i}} W_c,
     * tau_i = S_i^T W_i. Children come after their parent, so when the loop
     * reaches i, all of W_i is in. */
    for (i = m->n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        tau[i] = v6_dot(m->S[i], d->W[i]);
        if (p >= 0) {
            poe_real Wp[6];
            wrench_to_parent(&d->T[i], d->W[i], Wp);
            v6_add(Wp, d->W[p]);
        }
    }
    return poei_all_finite(tau, m->n) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_rnea(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                    const poe_real *qdd, poe_real *tau)
{
    return poe_rnea_fext(m, d, q, qd, qdd, NULL, tau);
}

poe_status poe_gravity_torque(const poe_model *m, poe_data *d, const poe_real *q, poe_real *tau)
{
    const poe_real zero[POE_MAX_JOINTS] = {0};
    return poe_rnea_fext(m, d, q, zero, zero, NULL, tau);
}
