/* Analytic derivatives of the recursive Newton-Euler algorithm.
 *
 * Figure 3 of Bobrow et al. (2001) differentiates Figure 1 one direction at a
 * time in link frames, O(n^2) recursions for all n directions. Here the same
 * derivatives are taken for all directions in one pass, with every quantity
 * in the base frame, where a change of q_j moves the whole subtree of j
 * rigidly and leaves everything else alone (the idea of Carpentier & Mansard,
 * "Analytical derivatives of rigid body dynamics algorithms", RSS 2018; the
 * expressions below are derived for this library's (w, v) conventions).
 *
 * Base-frame quantities, with lambda = parent[j]:
 *   s_j = Ad_{X_j} S_j,  v_j = v_lambda + s_j qd_j,
 *   a_j = a_lambda + s_j qdd_j + (v_j x s_j) qd_j,   a_{-1} = (0, -g),
 *   f_k = I_k a_k + v_k x* I_k v_k,  W_i = sum of f_k over the subtree of i,
 *   tau_i = s_i . W_i,
 * and the composites over the subtree of i: Ic_i = sum I_k, h_i = sum I_k v_k,
 * B_i = sum dI_k/dt with dI/dt = v x* I - I v x (a symmetric matrix).
 *
 * A change dq_j acts on the subtree of j as a rigid motion along s_j, plus a
 * uniform change of the subtree's base twist by c_j = v_lambda x s_j and of
 * its base acceleration by e_j = a_lambda x s_j. A rigid motion leaves tau_i
 * of a joint inside the subtree unchanged, and a change dV of the base twist
 * changes W_i by D_i(dV) = B_i dV + dV x* h_i + Ic_i (v_lambda x dV). With
 *   alpha_i = B_i s_i - s_i x* h_i,   beta_i = Ic_i s_i,
 *   g_j = v_lambda x c_j + e_j,
 * this gives, for j on the path from the base to i (i in the subtree of j),
 *   d tau_i / d q_j   = alpha_i . c_j + beta_i . g_j
 *   d tau_i / d qd_j  = alpha_i . s_j + 2 beta_i . c_j
 *   d tau_i / d qdd_j = beta_i . s_j
 * and, for j a strict ancestor of i (column i of row j),
 *   d tau_j / d q_i   = s_j . (s_i x* W_i + B_i c_i + c_i x* h_i + Ic_i g_i)
 *   d tau_j / d qd_i  = s_j . (B_i s_i + s_i x* h_i + 2 Ic_i c_i)
 *   d tau_j / d qdd_i = s_j . beta_i.
 * All other entries are zero. */
#include "poe/rnea_derivatives.h"
#include "poe/kinematics.h"
#include "lie.h"

/* dI/dt = v x* I - I v x for I = (m, h, Io), v = (w, u), a symmetric
 * 6x6 matrix with a zero lower right block:
 *   [ [w] Io - Io [w] - h u^T - u h^T + 2 (u.h) 1    [k] ]
 *   [ -[k]                                          0   ],  k = w x h + m u.
 * Bw receives the upper left block (packed), Bk the vector k. */
static void inertia_rate(const poe_inertia *G, const poe_real v[6], poe_real Bw[6],
                         poe_real Bk[3])
{
    const poe_real *w = v, *u = v + 3;
    const poe_real uh2 = 2 * v3_dot(u, G->h);
    poe_real WI[3][3];
    int r, c;
    for (c = 0; c < 3; ++c) { /* column c of [w] Io is w x (column c of Io) */
        const poe_real col[3] = {G->I[SYM[0][c]], G->I[SYM[1][c]], G->I[SYM[2][c]]};
        poe_real x[3];
        v3_cross(w, col, x);
        WI[0][c] = x[0];
        WI[1][c] = x[1];
        WI[2][c] = x[2];
    }
    /* Io [w] = -([w] Io)^T since Io is symmetric */
    for (r = 0; r < 3; ++r)
        for (c = r; c < 3; ++c)
            Bw[SYM[r][c]] = WI[r][c] + WI[c][r] - G->h[r] * u[c] - u[r] * G->h[c] +
                            (r == c ? uh2 : 0);
    v3_cross(w, G->h, Bk);
    for (r = 0; r < 3; ++r)
        Bk[r] += G->m * u[r];
}

/* out = B x for B given by (Bw, Bk) */
static void rate_apply(const poe_real Bw[6], const poe_real Bk[3], const poe_real x[6],
                       poe_real out[6])
{
    sym_apply(Bw, x, out);
    v3_cross_add(Bk, x + 3, out);
    v3_cross(x, Bk, out + 3); /* -k x w */
}

static poe_status check_args(const poe_model *m, const poe_data *d, const poe_real *q,
                             const poe_real *qd, const poe_real *qdd, const poe_real *fext,
                             const poe_real *dq, const poe_real *dqd, const poe_real *dqdd)
{
    poe_status st;
    if (!m || !d || !q || !qd || !qdd || !dq || !dqd || !dqdd)
        return POE_ERR_NULL;
    if ((st = model_check_topology(m)) != POE_OK)
        return st;
    if (!all_finite(qd, m->n) || !all_finite(qdd, m->n) ||
        (fext && !all_finite(fext, 6 * m->n)))
        return POE_ERR_NONFINITE;
    return POE_OK; /* q: poe_forward_kinematics */
}

/* Forward pass: twists, accelerations, link wrenches, inertias and their
 * rates, and the per-joint vectors c_j (d->dv) and g_j (d->da). */
static void forward_pass(const poe_model *m, poe_data *d, const poe_real *qd,
                         const poe_real *qdd, const poe_real *fext)
{
    const poe_real zero[6] = {0, 0, 0, 0, 0, 0};
    const poe_real a0[6] = {0, 0, 0, -m->gravity[0], -m->gravity[1], -m->gravity[2]};
    int i, k;
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        const poe_real *vp = p < 0 ? zero : d->v[p], *ap = p < 0 ? a0 : d->a[p];
        const poe_real *s = d->s[i];
        poe_real *c = d->dv[i], *g = d->da[i], e[6], vc[6], Ia[6];
        twist_ad(vp, s, c);
        twist_ad(ap, s, e);
        twist_ad(vp, c, vc);
        for (k = 0; k < 6; ++k) {
            d->v[i][k] = vp[k] + s[k] * qd[i];
            d->a[i][k] = ap[k] + s[k] * qdd[i] + c[k] * qd[i];
            g[k] = vc[k] + e[k];
        }
        inertia_transform(&d->X[i], &m->G[i], &d->Ic[i]);
        inertia_apply(&d->Ic[i], d->v[i], d->h[i]);
        inertia_apply(&d->Ic[i], d->a[i], Ia);
        wrench_cross(d->v[i], d->h[i], d->f[i]);
        v6_add(Ia, d->f[i]);
        if (fext) {
            poe_real fw[6];
            wrench_to_parent(&d->X[i], fext + 6 * i, fw);
            for (k = 0; k < 6; ++k)
                d->f[i][k] -= fw[k];
        }
        inertia_rate(&d->Ic[i], d->v[i], d->Bw[i], d->Bk[i]);
    }
}

/* Adds the composites of i into its parent's. */
static void accumulate(poe_data *d, int i, int p)
{
    int k;
    inertia_add_to(&d->Ic[i], &d->Ic[p]);
    for (k = 0; k < 3; ++k)
        d->Bk[p][k] += d->Bk[i][k];
    for (k = 0; k < 6; ++k)
        d->Bw[p][k] += d->Bw[i][k];
    v6_add(d->h[i], d->h[p]);
    v6_add(d->f[i], d->f[p]);
}

poe_status poe_rnea_derivatives_fext(const poe_model *m, poe_data *d, const poe_real *q,
                                     const poe_real *qd, const poe_real *qdd,
                                     const poe_real *fext, poe_real *tau, poe_real *dq,
                                     poe_real *dqd, poe_real *dqdd)
{
    poe_status st;
    int i, j, k, n;
    if ((st = check_args(m, d, q, qd, qdd, fext, dq, dqd, dqdd)) != POE_OK)
        return st;
    if ((st = poe_forward_kinematics(m, d, q)) != POE_OK)
        return st;
    n = m->n;
    forward_pass(m, d, qd, qdd, fext);
    for (k = 0; k < n * n; ++k)
        dq[k] = dqd[k] = dqdd[k] = 0;

    for (i = n - 1; i >= 0; --i) {
        const poe_real *s = d->s[i], *c = d->dv[i], *g = d->da[i];
        poe_real alpha[6], beta[6], Gq[6], Gv[6], t1[6], t2[6];
        /* alpha = B s - s x* h; beta = Ic s */
        rate_apply(d->Bw[i], d->Bk[i], s, alpha);
        wrench_cross(s, d->h[i], t1);
        inertia_apply(&d->Ic[i], s, beta);
        /* Gv = B s + s x* h + 2 Ic c */
        inertia_apply(&d->Ic[i], c, t2);
        for (k = 0; k < 6; ++k) {
            Gv[k] = alpha[k] + t1[k] + 2 * t2[k];
            alpha[k] -= t1[k];
        }
        /* Gq = s x* W + B c + c x* h + Ic g */
        wrench_cross(s, d->f[i], Gq);
        rate_apply(d->Bw[i], d->Bk[i], c, t1);
        v6_add(t1, Gq);
        wrench_cross(c, d->h[i], t1);
        v6_add(t1, Gq);
        inertia_apply(&d->Ic[i], g, t1);
        v6_add(t1, Gq);
        if (tau)
            tau[i] = v6_dot(s, d->f[i]);

        for (j = i; j >= 0; j = m->parent[j]) {
            const poe_real *sj = d->s[j];
            const poe_real Mij = v6_dot(beta, sj);
            dq[i * n + j] = v6_dot(alpha, d->dv[j]) + v6_dot(beta, d->da[j]);
            dqd[i * n + j] = v6_dot(alpha, sj) + 2 * v6_dot(beta, d->dv[j]);
            dqdd[i * n + j] = Mij;
            if (j != i) {
                dq[j * n + i] = v6_dot(sj, Gq);
                dqd[j * n + i] = v6_dot(sj, Gv);
                dqdd[j * n + i] = Mij;
            }
        }
        if (m->parent[i] >= 0)
            accumulate(d, i, m->parent[i]);
    }
    if (!all_finite(dq, n * n) || !all_finite(dqd, n * n) || !all_finite(dqdd, n * n) ||
        (tau && !all_finite(tau, n)))
        return POE_ERR_NONFINITE;
    return POE_OK;
}

poe_status poe_rnea_derivatives(const poe_model *m, poe_data *d, const poe_real *q,
                                const poe_real *qd, const poe_real *qdd, poe_real *dtau_dq,
                                poe_real *dtau_dqd, poe_real *dtau_dqdd)
{
    return poe_rnea_derivatives_fext(m, d, q, qd, qdd, NULL, NULL, dtau_dq, dtau_dqd,
                                     dtau_dqdd);
}
