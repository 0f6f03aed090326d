/* Forward kinematics T_{0,i} = T_{0,parent} M_i exp([S_i] q_i) and the
 * base-frame joint screws s_i = Ad_{T_{0,i}} S_i. */
#include "poe/kinematics.h"
#include "lie.h"

/* s = Ad_X S; for a revolute joint about +-e_k through the origin,
 * R w = +-(column k of R) and s = (R w, p x R w) needs no product. */
static void screw_to_base(const poe_transform *X, const poe_real S[6], poe_real s[6])
{
    const poe_real *w = S, *v = S + 3;
    int k = -1;
    if (v[0] == 0 && v[1] == 0 && v[2] == 0)
        k = w[1] == 0 && w[2] == 0 ? 0 : (w[0] == 0 && w[2] == 0 ? 1 : (w[0] == 0 && w[1] == 0 ? 2 : -1));
    if (k < 0) {
        twist_Ad(X, S, s);
        return;
    }
    s[0] = w[k] * X->R[0][k];
    s[1] = w[k] * X->R[1][k];
    s[2] = w[k] * X->R[2][k];
    v3_cross(X->p, s, s + 3);
}

poe_status poe_forward_kinematics(const poe_model *m, poe_data *d, const poe_real *q)
{
    poe_status st;
    int i;
    if (!m || !d || !q)
        return POE_ERR_NULL;
    if ((st = model_check_topology(m)) != POE_OK)
        return st;
    if (!all_finite(q, m->n))
        return POE_ERR_NONFINITE;
    d->linearized = 0; /* s changes: an earlier linearization is void */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        joint_transform(&m->M[i], m->S[i], q[i], &d->T[i]);
        if (p < 0)
            d->X[i] = d->T[i];
        else
            tf_mul(&d->X[p], &d->T[i], &d->X[i]);
        screw_to_base(&d->X[i], m->S[i], d->s[i]);
    }
    return POE_OK;
}
