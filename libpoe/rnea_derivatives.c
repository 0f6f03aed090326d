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
 * All other entries are zero. poe_rnea_linearization_matrices evaluates
 * these. Two identities save work there: the coupling vector k of dI/dt
 * (see inertia_rate) is the force part of the momentum I v, so that of B_i
 * is the force part of h_i; and then alpha_i has no force part.
 *
 * poe_rnea_linearization_vjp, g^T dtau/dx for a weight vector g, is the
 * reverse mode of the same recursion, which needs no composites. With the
 * path sums sigma_k = sum g_j s_j over j from the base to k,
 *   g . tau = sum_i g_i s_i . W_i = sum_k sigma_k . f_k,
 * a sum over links. Let h_k = I_k v_k,
 *   y_k = I_k sigma_k,   z_k = v_k x* y_k - sigma_k x* h_k + I_k (sigma_k x v_k),
 * and Y_j, Z_j their sums over the subtree of j; when v_k changes by x and
 * a_k by e + x x v_k, sigma_k . f_k changes by x . z_k + e . y_k. A change
 * dqdd_j changes a_k (k in the subtree of j) by s_j; dqd_j changes v_k by
 * s_j and a_k by 2 c_j + s_j x v_k; dq_j moves the subtree rigidly, which
 * leaves the sum of sigma_k . f_k over it unchanged, except that sigma_lambda,
 * v_lambda and a_lambda stay: relative to that motion, sigma_k changes by
 * sigma_lambda x s_j = sigma_j x s_j, v_k by c_j and a_k by g_j + c_j x v_k.
 * Hence
 *   (g^T dtau/dqdd)_j = s_j . Y_j
 *   (g^T dtau/dqd)_j  = s_j . Z_j + 2 c_j . Y_j
 *   (g^T dtau/dq)_j   = (sigma_j x s_j) . W_j + c_j . Z_j + g_j . Y_j.
 * z_k = (dI_k/dt) sigma_k - sigma_k x* h_k has no force part (as alpha),
 * and with I_k = (m, c, Io), v_k = (w, u), sigma_k = (sw, su), p the force
 * part of h_k and (S a) x b + a x (S b) = (tr(S) 1 - S)(a x b) for a
 * symmetric S, its moment part is
 *   (tr(Io) 1 - 2 Io)(w x sw) + 2 (u x (sw x c) + p x su). */
#include "poe/rnea_derivatives.h"
#include "internal.h"
#include "lie.h"

/* dI/dt = v x* I - I v x for I = (m, h, Io), v = (w, u), a symmetric
 * 6x6 matrix with a zero lower right block:
 *   [ [w] Io - Io [w] - h u^T - u h^T + 2 (u.h) 1    [k] ]
 *   [ -[k]                                          0   ],  k = w x h + m u,
 * k being the force part of the momentum I v. Bw receives the upper left
 * block (packed). */
static void inertia_rate(const poe_inertia *restrict G, const poe_real *restrict v,
                         poe_real *restrict Bw)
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
}

/* The mark of a linearization of a model of n joints in d->linearized: a
 * cookie, so that uninitialized scratch is not mistaken for one. */
#define LINEARIZED(m) (0x4c494e00 | (m)->n)

/* The motion of link i from its parent's twist vp and acceleration ap:
 * c = vp x s, v = vp + s qd, a = ap + s qdd + c qd, g = vp x c + ap x s. */
static void link_motion(const poe_real *restrict vp, const poe_real *restrict ap,
                        const poe_real *restrict s, poe_real qd, poe_real qdd,
                        poe_real *restrict c, poe_real *restrict v, poe_real *restrict a,
                        poe_real *restrict g)
{
    poe_real e[6];
    int k;
    twist_ad(vp, s, c);
    twist_ad(ap, s, e);
    twist_ad(vp, c, g);
    for (k = 0; k < 6; ++k) {
        v[k] = vp[k] + s[k] * qd;
        a[k] = ap[k] + s[k] * qdd + c[k] * qd;
        g[k] += e[k];
    }
}

/* Link i's inertia I in the base frame (X its pose, G its own), momentum
 * h = I v and wrench f = I a + v x* h - fext (fext in its frame, may be NULL). */
static void link_wrench(const poe_transform *restrict X, const poe_inertia *restrict G,
                        const poe_real *restrict v, const poe_real *restrict a,
                        const poe_real *restrict fext, poe_inertia *restrict I,
                        poe_real *restrict h, poe_real *restrict f)
{
    poe_real t[6];
    int k;
    inertia_transform(X, G, I);
    inertia_apply(I, v, h);
    inertia_apply(I, a, t);
    wrench_cross(v, h, f);
    v6_add(t, f);
    if (fext) {
        wrench_to_parent(X, fext, t);
        for (k = 0; k < 6; ++k)
            f[k] -= t[k];
    }
}

/* Adds the composites of i (Ic, h, Bw) into its parent's. */
static void accumulate(poe_data *d, int i, int p)
{
    int k;
    inertia_add_to(&d->Ic[i], &d->Ic[p]);
    for (k = 0; k < 6; ++k)
        d->Bw[p][k] += d->Bw[i][k];
    v6_add(d->h[i], d->h[p]);
}

/* The linearization. Base to leaves: poses, twists, accelerations, the
 * link inertias, momenta and wrenches, the per-joint vectors c_j (d->dv)
 * and g_j (d->da); leaves to base: W_i (in d->f) and tau (may be NULL),
 * and, if composites, Ic_i, h_i and Bw_i of every subtree (the matrices need
 * them, the vjp does not). When the second loop reaches i, every child of i
 * has added its own into those of i. */
static void linearize(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                      const poe_real *qdd, const poe_real *fext, poe_real *tau, int composites)
{
    const poe_real zero[6] = {0, 0, 0, 0, 0, 0};
    const poe_real a0[6] = {0, 0, 0, -m->gravity[0], -m->gravity[1], -m->gravity[2]};
    int i;
    d->linearized = 0; /* s changes: an earlier linearization is void */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        joint_pose(m, d, i, q[i]);
        link_motion(p < 0 ? zero : d->v[p], p < 0 ? a0 : d->a[p], d->s[i], qd[i], qdd[i],
                    d->dv[i], d->v[i], d->a[i], d->da[i]);
        link_wrench(&d->X[i], &m->G[i], d->v[i], d->a[i], fext ? fext + 6 * i : NULL,
                    &d->Il[i], d->hl[i], d->f[i]);
        if (composites) {
            d->Ic[i] = d->Il[i];
            v6_copy(d->hl[i], d->h[i]);
            inertia_rate(&d->Il[i], d->v[i], d->Bw[i]);
        }
    }
    for (i = m->n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        if (tau)
            tau[i] = v6_dot(d->s[i], d->f[i]);
        if (p < 0)
            continue;
        v6_add(d->f[i], d->f[p]);
        if (composites)
            accumulate(d, i, p);
    }
}

void poei_rnea_linearize_core(const poe_model *m, poe_data *d, const poe_real *q,
                             const poe_real *qd, const poe_real *qdd, const poe_real *fext,
                             poe_real *tau)
{
    linearize(m, d, q, qd, qdd, fext, tau, 0);
}

poe_status poe_rnea_linearize(const poe_model *m, poe_data *d, const poe_real *q,
                              const poe_real *qd, const poe_real *qdd, const poe_real *fext,
                              poe_real *tau)
{
    poe_status st;
    if ((st = poei_check_dynamics(m, d, q, qd, qdd, fext, qdd)) != POE_OK)
        return st;
    linearize(m, d, q, qd, qdd, fext, tau, 1);
    if (tau && !poei_all_finite(tau, m->n))
        return POE_ERR_NONFINITE;
    d->linearized = LINEARIZED(m);
    return POE_OK;
}

void poei_rnea_linearization_add_qdd(const poe_model *m, poe_data *d, const poe_real *dqdd)
{
    const poe_real zero[6] = {0, 0, 0, 0, 0, 0};
    int i, k;
    /* base to leaves: Delta a_i = Delta a_p + s_i dqdd_i (in d->sigma),
     * g_i = v_p x c_i + a_p x s_i, and the links' Delta f_i = I_i Delta a_i
     * (in d->Y) */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        const poe_real *dap = p < 0 ? zero : d->sigma[p];
        poe_real *da = d->sigma[i], t[6];
        for (k = 0; k < 6; ++k)
            da[k] = dap[k] + d->s[i][k] * dqdd[i];
        v6_add(da, d->a[i]);
        twist_ad(dap, d->s[i], t);
        v6_add(t, d->da[i]);
        inertia_apply(&d->Il[i], da, d->Y[i]);
    }
    /* leaves to base: the subtree sums W_i (d->f) */
    for (i = m->n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        v6_add(d->Y[i], d->f[i]);
        if (p >= 0)
            v6_add(d->Y[i], d->Y[p]);
    }
}

static poe_status check_linearized(const poe_model *m, const poe_data *d)
{
    poe_status st;
    if ((st = poei_check_model(m, d)) != POE_OK)
        return st;
    return d->linearized == LINEARIZED(m) ? POE_OK : POE_ERR_ARGUMENT;
}

/* The vectors of joint i in the entries of the matrices, from the
 * composites of its subtree: beta = Ic s and, with s = (sw, su),
 * c = (cw, cu), h = (hn, hf) and B = [Bw [hf]; -[hf] 0] (the coupling
 * vector of every link's dI/dt is its linear momentum, so that of their sum
 * is hf),
 *   alpha = B s - s x* h          = (Bw sw - sw x hn + 2 hf x su, 0),
 *   Gv = B s + s x* h + 2 Ic c    = (Bw sw + sw x hn, 2 sw x hf) + 2 Ic c,
 *   Gq = s x* W + B c + c x* h + Ic g
 *      = s x* W + (Bw cw + cw x hn, 2 cw x hf) + Ic g.
 * alpha, with no force part, receives its moment part only. */
static void joint_vectors(const poe_data *restrict d, int i, poe_real *restrict alpha,
                          poe_real *restrict beta, poe_real *restrict Gq,
                          poe_real *restrict Gv)
{
    const poe_real *s = d->s[i], *c = d->dv[i], *h = d->h[i], *Bw = d->Bw[i];
    poe_real Bs[3], sh[3], t[6];
    int k;
    sym_apply(Bw, s, Bs);
    v3_cross(s, h, sh);
    v3_cross(h + 3, s + 3, alpha);
    inertia_apply(&d->Ic[i], s, beta);
    inertia_apply(&d->Ic[i], c, Gv);
    v3_cross(s, h + 3, t);
    for (k = 0; k < 3; ++k) {
        alpha[k] = Bs[k] - sh[k] + 2 * alpha[k];
        Gv[k] = Bs[k] + sh[k] + 2 * Gv[k];
        Gv[3 + k] = 2 * (t[k] + Gv[3 + k]);
    }
    wrench_cross(s, d->f[i], Gq);
    inertia_apply(&d->Ic[i], d->da[i], t);
    v6_add(t, Gq);
    sym_apply(Bw, c, t);
    v3_cross_add(c, h, t);
    v3_cross(c, h + 3, t + 3);
    for (k = 0; k < 3; ++k) {
        Gq[k] += t[k];
        Gq[3 + k] += 2 * t[3 + k];
    }
}

int poei_rnea_matrices(const poe_model *m, const poe_data *d, poe_real *dq, poe_real *dqd,
                       poe_real *dqdd)
{
    const int n = m->n;
    poe_real sum = 0; /* of the entries written: NaN or Inf if one is (poei_all_finite) */
    int i, j, k;
    for (k = 0; k < n * n; ++k)
        dq[k] = dqd[k] = dqdd[k] = 0;
    for (i = 0; i < n; ++i) {
        poe_real alpha[3], beta[6], Gq[6], Gv[6];
        joint_vectors(d, i, alpha, beta, Gq, Gv);
        for (j = i; j >= 0; j = m->parent[j]) {
            const poe_real *sj = d->s[j];
            const poe_real Mij = v6_dot(beta, sj);
            const poe_real a = v3_dot(alpha, d->dv[j]) + v6_dot(beta, d->da[j]);
            const poe_real b = v3_dot(alpha, sj) + 2 * v6_dot(beta, d->dv[j]);
            dq[i * n + j] = a;
            dqd[i * n + j] = b;
            dqdd[i * n + j] = Mij;
            sum += a + b + Mij;
            if (j != i) {
                const poe_real c = v6_dot(sj, Gq), e = v6_dot(sj, Gv);
                dq[j * n + i] = c;
                dqd[j * n + i] = e;
                dqdd[j * n + i] = Mij;
                sum += c + e;
            }
        }
    }
    return isfinite(sum);
}

poe_status poe_rnea_linearization_matrices(const poe_model *m, const poe_data *d,
                                           poe_real *dq, poe_real *dqd, poe_real *dqdd)
{
    poe_status st;
    if ((st = check_linearized(m, d)) != POE_OK)
        return st;
    if (!dq || !dqd || !dqdd)
        return POE_ERR_NULL;
    return poei_rnea_matrices(m, d, dq, dqd, dqdd) ? POE_OK : POE_ERR_NONFINITE;
}

/* The adjoint wrenches of link k (see the top): y = I sigma, and z, which
 * has no force part; for I = (m, c, Io), v = (w, u), sigma = (sw, su) and
 * p = the force part of h,
 *   z = (tr(Io) 1 - 2 Io)(w x sw) + 2 (u x (sw x c) + p x su). */
static void link_adjoint(const poe_inertia *restrict I, const poe_real *restrict v,
                         const poe_real *restrict h, const poe_real *restrict sigma,
                         poe_real *restrict y, poe_real *restrict z)
{
    const poe_real trI = I->I[0] + I->I[3] + I->I[5];
    poe_real x[3], Ix[3], sc[3];
    int k;
    inertia_apply(I, sigma, y);
    v3_cross(v, sigma, x);
    sym_apply(I->I, x, Ix);
    v3_cross(sigma, I->h, sc);
    v3_cross(v + 3, sc, z);
    v3_cross_add(h + 3, sigma + 3, z);
    for (k = 0; k < 3; ++k)
        z[k] = trI * x[k] - 2 * Ix[k] + 2 * z[k];
}

/* sigma = sp + g s, and (sigma x s) . W */
static poe_real path_sum(const poe_real *restrict sp, const poe_real *restrict s, poe_real g,
                         const poe_real *restrict W, poe_real *restrict sigma)
{
    poe_real t[6];
    int k;
    for (k = 0; k < 6; ++k)
        sigma[k] = sp[k] + g * s[k];
    twist_ad(sigma, s, t);
    return v6_dot(t, W);
}

void poei_rnea_vjp_core(const poe_model *m, poe_data *d, const poe_real *g, poe_real *gq,
                       poe_real *gqd, poe_real *gqdd)
{
    const poe_real zero[6] = {0, 0, 0, 0, 0, 0};
    int i, k;
    /* base to leaves: sigma, the W term of gq, the adjoint wrenches */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        gq[i] = path_sum(p < 0 ? zero : d->sigma[p], d->s[i], g[i], d->f[i], d->sigma[i]);
        link_adjoint(&d->Il[i], d->v[i], d->hl[i], d->sigma[i], d->Y[i], d->Z[i]);
    }
    /* leaves to base: the subtree sums Y, Z and the products */
    for (i = m->n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        const poe_real *s = d->s[i], *c = d->dv[i], *Y = d->Y[i], *Z = d->Z[i];
        gq[i] += v3_dot(c, Z) + v6_dot(d->da[i], Y);
        gqd[i] = v3_dot(s, Z) + 2 * v6_dot(c, Y);
        gqdd[i] = v6_dot(s, Y);
        if (p >= 0) {
            v6_add(Y, d->Y[p]);
            for (k = 0; k < 3; ++k)
                d->Z[p][k] += Z[k];
        }
    }
}

/* The vector-Jacobian product's own arguments: g (n values) and the three
 * outputs. */
static poe_status check_vjp_args(int n, const poe_real *g, const poe_real *gq,
                                 const poe_real *gqd, const poe_real *gqdd)
{
    if (!g || !gq || !gqd || !gqdd)
        return POE_ERR_NULL;
    return poei_all_finite(g, n) ? POE_OK : POE_ERR_NONFINITE;
}

/* Its outputs all finite (POE_OK) or not (POE_ERR_NONFINITE). */
static poe_status vjp_result(int n, const poe_real *gq, const poe_real *gqd,
                             const poe_real *gqdd)
{
    return poei_all_finite(gq, n) && poei_all_finite(gqd, n) && poei_all_finite(gqdd, n) ? POE_OK
                                                                         : POE_ERR_NONFINITE;
}

poe_status poe_rnea_linearization_vjp(const poe_model *m, poe_data *d, const poe_real *g,
                                      poe_real *gq, poe_real *gqd, poe_real *gqdd)
{
    poe_status st;
    if ((st = check_linearized(m, d)) != POE_OK ||
        (st = check_vjp_args(m->n, g, gq, gqd, gqdd)) != POE_OK)
        return st;
    poei_rnea_vjp_core(m, d, g, gq, gqd, gqdd);
    return vjp_result(m->n, gq, gqd, gqdd);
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

poe_status poe_rnea_vjp(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                        const poe_real *qdd, const poe_real *fext, const poe_real *g,
                        poe_real *tau, poe_real *gq, poe_real *gqd, poe_real *gqdd)
{
    poe_status st;
    if ((st = poei_check_dynamics(m, d, q, qd, qdd, fext, qdd)) != POE_OK ||
        (st = check_vjp_args(m->n, g, gq, gqd, gqdd)) != POE_OK)
        return st;
    linearize(m, d, q, qd, qdd, fext, tau, 0); /* no composites: voids a linearization */
    poei_rnea_vjp_core(m, d, g, gq, gqd, gqdd);
    if (tau && !poei_all_finite(tau, m->n))
        return POE_ERR_NONFINITE;
    return vjp_result(m->n, gq, gqd, gqdd);
}
