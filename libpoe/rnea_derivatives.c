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
 * All other entries are zero.
 *
 * Contracted with a weight vector g on the rows, the sums over i and j
 * factor into subtree sums A_j = sum g_i alpha_i, Bv_j = sum g_i beta_i
 * (over i in the subtree of j) and path sums sigma_i = sum g_j s_j (over j
 * from the base to i), which is why g^T dtau/dq costs O(n):
 *   (g^T dtau/dq)_i   = A_i . c_i + Bv_i . g_i + Gq_i . sigma_lambda(i)
 *   (g^T dtau/dqd)_i  = A_i . s_i + 2 Bv_i . c_i + Gv_i . sigma_lambda(i)
 *   (g^T dtau/dqdd)_i = Bv_i . s_i + beta_i . sigma_lambda(i)
 * with Gq_i, Gv_i the vectors in brackets of the strict-ancestor formulas. */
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

/* The mark of a linearization of a model of n joints in d->linearized: a
 * cookie, so that uninitialized scratch is not mistaken for one. */
#define LINEARIZED(m) (0x4c494e00 | (m)->n)

static poe_status check_args(const poe_model *m, const poe_data *d, const poe_real *q,
                             const poe_real *qd, const poe_real *qdd, const poe_real *fext)
{
    poe_status st;
    if (!m || !d || !q || !qd || !qdd)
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

poe_status poe_rnea_linearize(const poe_model *m, poe_data *d, const poe_real *q,
                              const poe_real *qd, const poe_real *qdd, const poe_real *fext,
                              poe_real *tau)
{
    poe_status st;
    int i, k;
    if ((st = check_args(m, d, q, qd, qdd, fext)) != POE_OK)
        return st;
    if ((st = poe_forward_kinematics(m, d, q)) != POE_OK)
        return st;
    forward_pass(m, d, qd, qdd, fext);
    /* Backward pass: when it reaches i, the composites of i are complete. */
    for (i = m->n - 1; i >= 0; --i) {
        const poe_real *s = d->s[i], *c = d->dv[i], *g = d->da[i];
        poe_real *alpha = d->alpha[i], *beta = d->beta[i], *Gq = d->Gq[i], *Gv = d->Gv[i];
        poe_real t1[6], t2[6];
        /* alpha = B s - s x* h; beta = Ic s; Gv = B s + s x* h + 2 Ic c */
        rate_apply(d->Bw[i], d->Bk[i], s, alpha);
        wrench_cross(s, d->h[i], t1);
        inertia_apply(&d->Ic[i], s, beta);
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
        if (m->parent[i] >= 0)
            accumulate(d, i, m->parent[i]);
    }
    if (tau && !all_finite(tau, m->n))
        return POE_ERR_NONFINITE;
    d->linearized = LINEARIZED(m);
    return POE_OK;
}

static poe_status check_linearized(const poe_model *m, const poe_data *d)
{
    poe_status st;
    if (!m || !d)
        return POE_ERR_NULL;
    if ((st = model_check_topology(m)) != POE_OK)
        return st;
    return d->linearized == LINEARIZED(m) ? POE_OK : POE_ERR_ARGUMENT;
}

poe_status poe_rnea_linearization_matrices(const poe_model *m, const poe_data *d,
                                           poe_real *dq, poe_real *dqd, poe_real *dqdd)
{
    poe_status st;
    int i, j, k, n;
    if ((st = check_linearized(m, d)) != POE_OK)
        return st;
    if (!dq || !dqd || !dqdd)
        return POE_ERR_NULL;
    n = m->n;
    for (k = 0; k < n * n; ++k)
        dq[k] = dqd[k] = dqdd[k] = 0;
    for (i = 0; i < n; ++i) {
        const poe_real *alpha = d->alpha[i], *beta = d->beta[i];
        for (j = i; j >= 0; j = m->parent[j]) {
            const poe_real *sj = d->s[j];
            const poe_real Mij = v6_dot(beta, sj);
            dq[i * n + j] = v6_dot(alpha, d->dv[j]) + v6_dot(beta, d->da[j]);
            dqd[i * n + j] = v6_dot(alpha, sj) + 2 * v6_dot(beta, d->dv[j]);
            dqdd[i * n + j] = Mij;
            if (j != i) {
                dq[j * n + i] = v6_dot(sj, d->Gq[i]);
                dqd[j * n + i] = v6_dot(sj, d->Gv[i]);
                dqdd[j * n + i] = Mij;
            }
        }
    }
    return all_finite(dq, n * n) && all_finite(dqd, n * n) && all_finite(dqdd, n * n)
               ? POE_OK
               : POE_ERR_NONFINITE;
}

poe_status poe_rnea_linearization_vjp(const poe_model *m, poe_data *d, const poe_real *g,
                                      poe_real *gq, poe_real *gqd, poe_real *gqdd)
{
    const poe_real zero[6] = {0, 0, 0, 0, 0, 0};
    poe_status st;
    int i, k, n;
    if ((st = check_linearized(m, d)) != POE_OK)
        return st;
    if (!g || !gq || !gqd || !gqdd)
        return POE_ERR_NULL;
    n = m->n;
    if (!all_finite(g, n))
        return POE_ERR_NONFINITE;
    /* subtree sums A (sa), Bv (sb): leaves to base */
    for (i = n - 1; i >= 0; --i)
        for (k = 0; k < 6; ++k) {
            d->sa[i][k] = g[i] * d->alpha[i][k];
            d->sb[i][k] = g[i] * d->beta[i][k];
        }
    for (i = n - 1; i > 0; --i)
        if (m->parent[i] >= 0) {
            v6_add(d->sa[i], d->sa[m->parent[i]]);
            v6_add(d->sb[i], d->sb[m->parent[i]]);
        }
    /* path sums sigma (ps): base to leaves, and the products */
    for (i = 0; i < n; ++i) {
        const int p = m->parent[i];
        const poe_real *sig = p < 0 ? zero : d->ps[p];
        for (k = 0; k < 6; ++k)
            d->ps[i][k] = sig[k] + g[i] * d->s[i][k];
        gq[i] = v6_dot(d->sa[i], d->dv[i]) + v6_dot(d->sb[i], d->da[i]) + v6_dot(d->Gq[i], sig);
        gqd[i] = v6_dot(d->sa[i], d->s[i]) + 2 * v6_dot(d->sb[i], d->dv[i]) +
                 v6_dot(d->Gv[i], sig);
        gqdd[i] = v6_dot(d->sb[i], d->s[i]) + v6_dot(d->beta[i], sig);
    }
    return all_finite(gq, n) && all_finite(gqd, n) && all_finite(gqdd, n) ? POE_OK
                                                                         : POE_ERR_NONFINITE;
}

poe_status poe_rnea_derivatives_fext(const poe_model *m, poe_data *d, const poe_real *q,
                                     const poe_real *qd, const poe_real *qdd,
                                     const poe_real *fext, poe_real *tau, poe_real *dq,
                                     poe_real *dqd, poe_real *dqdd)
{
    poe_status st;
    if (!dq || !dqd || !dqdd)
        return POE_ERR_NULL;
    if ((st = poe_rnea_linearize(m, d, q, qd, qdd, fext, tau)) != POE_OK)
        return st;
    return poe_rnea_linearization_matrices(m, d, dq, dqd, dqdd);
}

poe_status poe_rnea_derivatives(const poe_model *m, poe_data *d, const poe_real *q,
                                const poe_real *qd, const poe_real *qdd, poe_real *dtau_dq,
                                poe_real *dtau_dqd, poe_real *dtau_dqdd)
{
    return poe_rnea_derivatives_fext(m, d, q, qd, qdd, NULL, NULL, dtau_dq, dtau_dqd,
                                     dtau_dqdd);
}
