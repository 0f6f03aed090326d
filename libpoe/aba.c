/* Articulated body algorithm (Featherstone, "Rigid Body Dynamics
 * Algorithms", table 7.1) with the quantities of link i in a frame at the
 * origin o_i of link i with the axes of the base (Pinocchio's
 * LOCAL_WORLD_ALIGNED): a child's articulated inertia reaches its parent's
 * frame by a translation, d_i = o_i - o_p, without the rotation that link
 * frames need, and the lever arms stay those of one link, as in link
 * frames, where the base frame's would be those from the base (in float,
 * the articulated inertias of distal links would be differences of terms
 * of the order m |o|^2). Symbols: s_i = (R_i S_w, R_i S_v), the screw at
 * o_i; v_i = X(d_i) v_p + s_i qd_i; a_i = X(d_i) a_p + c_i + s_i qdd_i with
 * the velocity-product acceleration c_i = (v_i x s_i) qd_i and the shift of
 * a twist X(d) (w, v) = (w, v + w x d); gravity enters as the base
 * acceleration a_{-1} = (0, -g). The articulated inertias IA_i are
 * symmetric 6x6 matrices, of which 21 entries are stored. */
#include "poe/aba.h"
#include "internal.h"
#include "lie.h"

/* A symmetric 6x6 matrix [A B; B^T C] is stored in 21 entries: A and C
 * packed symmetric (xx, xy, xz, yy, yz, zz, as SYM), B row-major:
 * A at 0, B at 6, C at 15. */

/* The 6x6 matrix of I on (w, v) twists, [Io [h]; [h]^T m 1]. */
static void inertia_matrix(const poe_inertia *restrict I, poe_real *restrict P)
{
    const poe_real *h = I->h;
    int k;
    for (k = 0; k < 6; ++k)
        P[k] = I->I[k];
    P[6] = 0;
    P[7] = -h[2];
    P[8] = h[1];
    P[9] = h[2];
    P[10] = 0;
    P[11] = -h[0];
    P[12] = -h[1];
    P[13] = h[0];
    P[14] = 0;
    P[15] = P[18] = P[20] = I->m;
    P[16] = P[17] = P[19] = 0;
}

/* out = P x for a symmetric 6x6 P (21 entries). */
static void sym6_apply(const poe_real *restrict P, const poe_real *restrict x,
                       poe_real *restrict out)
{
    const poe_real *B = P + 6;
    int r;
    sym_apply(P, x, out);
    sym_apply(P + 15, x + 3, out + 3);
    for (r = 0; r < 3; ++r) {
        out[r] += B[3 * r] * x[3] + B[3 * r + 1] * x[4] + B[3 * r + 2] * x[5];
        out[3 + r] += B[r] * x[0] + B[3 + r] * x[1] + B[6 + r] * x[2];
    }
}

/* out = P (w, 0) = (A w, B^T w): a screw without a linear part, that of a
 * revolute joint whose axis passes through the frame's origin. */
static void sym6_apply_rotation(const poe_real *restrict P, const poe_real *restrict w,
                                poe_real *restrict out)
{
    const poe_real *B = P + 6;
    int r;
    sym_apply(P, w, out);
    for (r = 0; r < 3; ++r)
        out[3 + r] = B[r] * w[0] + B[3 + r] * w[1] + B[6 + r] * w[2];
}

/* Q -= U (w U)^T: the articulated inertia less its joint's direction
 * (U = IA s, w = 1/D), in the 21-entry layout. */
static void sym6_rank1_sub(const poe_real *restrict U, poe_real w, poe_real *restrict Q)
{
    poe_real wU[6];
    int r, c;
    for (r = 0; r < 6; ++r)
        wU[r] = w * U[r];
    for (r = 0; r < 3; ++r)
        for (c = r; c < 3; ++c) {
            Q[SYM[r][c]] -= wU[r] * U[c];
            Q[15 + SYM[r][c]] -= wU[3 + r] * U[3 + c];
        }
    for (r = 0; r < 3; ++r)
        for (c = 0; c < 3; ++c)
            Q[6 + 3 * r + c] -= wU[r] * U[3 + c];
}

/* out = X(d) V = (w, v + w x d): a twist at o moved to o + d */
static inline void twist_move(const poe_real *restrict V, const poe_real *restrict d,
                              poe_real *restrict out)
{
    out[0] = V[0];
    out[1] = V[1];
    out[2] = V[2];
    v3_cross(V, d, out + 3);
    out[3] += V[3];
    out[4] += V[4];
    out[5] += V[5];
}

/* The screw of joint i at o_i: (s_w, s_v + s_w x o_i) from s = d->s[i], at
 * the base origin. */
static inline void screw_at_origin(const poe_data *restrict d, int i, poe_real *restrict sl)
{
    const poe_real *s = d->s[i];
    twist_move(s, d->X[i].p, sl);
}

/* Q += P moved from o + d to o, P and Q in the 21-entry layout: with
 * X = [1 0; -[d] 1] (a twist at o moved to o + d), X^T P X =
 *   [ A - B[d] - (B[d])^T - [d]C[d]   B + [d]C ]
 *   [ ...                             C        ]                          */
static void sym6_move_add(const poe_real *restrict P, const poe_real *restrict d,
                          poe_real *restrict Q)
{
    const poe_real *A = P, *B = P + 6, *C = P + 15;
    poe_real Bd[3][3], dC[3][3];
    int r, c;
    for (r = 0; r < 3; ++r) {
        const poe_real b[3] = {B[3 * r], B[3 * r + 1], B[3 * r + 2]};
        const poe_real Cr[3] = {C[SYM[r][0]], C[SYM[r][1]], C[SYM[r][2]]};
        poe_real x[3];
        v3_cross(b, d, x); /* (B[d]) row r = b^T [d] = (b x d)^T */
        Bd[r][0] = x[0];
        Bd[r][1] = x[1];
        Bd[r][2] = x[2];
        v3_cross(d, Cr, x); /* column r of [d]C = d x (column r of C) */
        dC[0][r] = x[0];
        dC[1][r] = x[1];
        dC[2][r] = x[2];
    }
    for (r = 0; r < 3; ++r) {
        /* row r of [d]C[d] is (row r of [d]C) x d, as for B[d] */
        const poe_real dCr[3] = {dC[r][0], dC[r][1], dC[r][2]};
        poe_real x[3];
        v3_cross(dCr, d, x);
        for (c = r; c < 3; ++c)
            Q[SYM[r][c]] += A[SYM[r][c]] - Bd[r][c] - Bd[c][r] - x[c];
    }
    for (r = 0; r < 3; ++r)
        for (c = 0; c < 3; ++c)
            Q[6 + 3 * r + c] += B[3 * r + c] + dC[r][c];
    for (r = 0; r < 6; ++r)
        Q[15 + r] += C[r];
}

/* Pass 1, base to leaves: poses, the screws at o_i (in d->U until pass 2),
 * twists, the velocity-product accelerations c_i, the link inertias (d->Ic,
 * the composites' start, and the articulated inertias' start), and the bias
 * wrenches pA_i = v_i x* I_i v_i - fext_i. */
static void velocities(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                       const poe_real *fext)
{
    const poe_real zero[6] = {0, 0, 0, 0, 0, 0};
    int i, k;
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        const poe_transform *X = &d->X[i];
        poe_real *v = d->v[i], *c = d->c[i], sl[6], dp[3], h[6];
        joint_pose(m, d, i, q[i]);
        screw_at_origin(d, i, sl);
        v6_copy(sl, d->U[i]); /* for pass 2, which replaces it by IA s */
        for (k = 0; k < 3; ++k)
            dp[k] = X->p[k] - (p < 0 ? 0 : d->X[p].p[k]);
        twist_move(p < 0 ? zero : d->v[p], dp, v);
        if (sl[3] == 0 && sl[4] == 0 && sl[5] == 0) { /* v x (w_s, 0) = (w x w_s, u x w_s) */
            v3_cross(v, sl, c);
            v3_cross(v + 3, sl, c + 3);
        } else {
            twist_ad(v, sl, c);
        }
        for (k = 0; k < 6; ++k) {
            c[k] *= qd[i];
            v[k] += sl[k] * qd[i];
        }
        /* the link's inertia at o_i in the base's axes: G turned by R_i */
        sym_rotate(X, m->G[i].I, d->Ic[i].I);
        rot(X, m->G[i].h, d->Ic[i].h);
        d->Ic[i].m = m->G[i].m;
        inertia_matrix(&d->Ic[i], d->IA[i]);
        inertia_apply(&d->Ic[i], v, h);
        wrench_cross(v, h, d->pA[i]);
        if (fext) {
            poe_real f[6];
            rot(X, fext + 6 * i, f);
            rot(X, fext + 6 * i + 3, f + 3);
            for (k = 0; k < 6; ++k)
                d->pA[i][k] -= f[k];
        }
    }
}

/* Pass 2, leaves to base: the articulated inertias and bias wrenches, and
 * beside them the composite inertias Ic_i of the subtrees. The pivot
 * D_i = s_i . IA_i s_i is a Schur complement of the mass matrix, and one
 * below POEI_TOL_SINGULAR times its diagonal entry M_ii = s_i . Ic_i s_i is
 * rounding noise (a singular or numerically singular mass matrix: joints
 * that move the same bodies the same way), which would give accelerations
 * without a correct digit. */
static poe_status articulated(const poe_model *m, poe_data *d, const poe_real *tau)
{
    const poe_real tol = POEI_TOL_SINGULAR(m->n);
    int i, k;
    for (i = m->n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        poe_real *U = d->U[i], s[6], D, Mii, IcS[6], Iac[6];
        v6_copy(U, s); /* the screw at o_i, from pass 1 */
        if (s[3] == 0 && s[4] == 0 && s[5] == 0) { /* revolute, the axis through o_i */
            sym6_apply_rotation(d->IA[i], s, U);
            D = v3_dot(s, U);
            sym_apply(d->Ic[i].I, s, IcS);
            Mii = v3_dot(s, IcS);
        } else {
            sym6_apply(d->IA[i], s, U);
            D = v6_dot(s, U);
            inertia_apply(&d->Ic[i], s, IcS);
            Mii = v6_dot(s, IcS);
        }
        sym6_apply(d->IA[i], d->c[i], Iac);
        if (!(D > tol * Mii) || !(D > 0))
            return isfinite(D) && isfinite(Mii) ? POE_ERR_SINGULAR : POE_ERR_NONFINITE;
        d->Dinv[i] = 1 / D;
        d->u[i] = tau[i] - v6_dot(s, d->pA[i]);
        if (p >= 0) {
            /* to the parent's frame, from o_i to o_p = o_i - dp:
             * pA_p += X^T (pA_i + IA^a_i c_i + U_i u_i / D_i), with the
             * articulated inertia less the joint's direction
             * IA^a = IA - U U^T / D, so IA^a c = IA c - U (U . c) / D, and
             * IA_p += X^T IA^a X; a wrench moves as (n + dp x f, f). */
            const poe_real wu = (d->u[i] - v6_dot(U, d->c[i])) * d->Dinv[i];
            poe_real pa[6], Um[6], b[3], dp[3];
            poe_inertia *Icp = &d->Ic[p];
            const poe_inertia *Ic = &d->Ic[i];
            for (k = 0; k < 3; ++k)
                dp[k] = d->X[i].p[k] - d->X[p].p[k];
            for (k = 0; k < 6; ++k)
                pa[k] = d->pA[i][k] + Iac[k] + U[k] * wu;
            v3_cross_add(dp, pa + 3, pa);
            v6_add(pa, d->pA[p]);
            /* X^T (IA - U U^T / D) X = X^T IA X - U' U'^T / D, U' = X^T U */
            v6_copy(U, Um);
            v3_cross_add(dp, U + 3, Um);
            sym6_move_add(d->IA[i], dp, d->IA[p]);
            sym6_rank1_sub(Um, d->Dinv[i], d->IA[p]);
            /* the composite moved by dp (inertia_transform without a turn) */
            for (k = 0; k < 3; ++k) {
                b[k] = Ic->h[k] + Ic->m / 2 * dp[k];
                Icp->h[k] += Ic->h[k] + Ic->m * dp[k];
            }
            for (k = 0; k < 6; ++k)
                Icp->I[k] += Ic->I[k];
            sym_cross_cross(dp, b, 1, Icp->I);
            Icp->m += Ic->m;
        }
    }
    return POE_OK;
}

poe_status poe_aba_fext(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                        const poe_real *tau, const poe_real *fext, poe_real *qdd)
{
    poe_real a0[6] = {0, 0, 0, 0, 0, 0};
    poe_status st;
    int i, k;
    if ((st = poei_check_dynamics(m, d, q, qd, tau, fext, qdd)) != POE_OK)
        return st;
    for (k = 0; k < 3; ++k)
        a0[3 + k] = -m->gravity[k];
    d->linearized = 0; /* s, v, a and Ic change: an earlier linearization is void */
    velocities(m, d, q, qd, fext);
    if ((st = articulated(m, d, tau)) != POE_OK)
        return st;
    /* Pass 3, base to leaves: a_i = X(d_i) a_p + c_i + s_i qdd_i with
     * qdd_i = (u_i - U_i . (X(d_i) a_p + c_i)) / D_i. */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        poe_real *a = d->a[i], s[6], dp[3];
        for (k = 0; k < 3; ++k)
            dp[k] = d->X[i].p[k] - (p < 0 ? 0 : d->X[p].p[k]);
        twist_move(p < 0 ? a0 : d->a[p], dp, a);
        v6_add(d->c[i], a);
        qdd[i] = (d->u[i] - v6_dot(d->U[i], a)) * d->Dinv[i];
        screw_at_origin(d, i, s);
        for (k = 0; k < 6; ++k)
            a[k] += s[k] * qdd[i];
    }
    return poei_all_finite(qdd, m->n) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_aba(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                   const poe_real *tau, poe_real *qdd)
{
    return poe_aba_fext(m, d, q, qd, tau, NULL, qdd);
}
