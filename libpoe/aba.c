/* Articulated body algorithm (Featherstone, "Rigid Body Dynamics
 * Algorithms", table 7.1) with every quantity in the base frame, as
 * Featherstone's section 7.3 allows and Pinocchio's Convention::WORLD does:
 * the articulated inertia of a child then adds to its parent's without a
 * change of frame, which in link frames is the most expensive step.
 * Base-frame symbols as in rnea_derivatives.c: s_i = Ad_{X_i} S_i,
 * v_i = v_p + s_i qd_i, and a_i = a_p + c_i + s_i qdd_i with the
 * velocity-product acceleration c_i = (v_p x s_i) qd_i; gravity enters as
 * the base acceleration a_{-1} = (0, -g). The articulated inertias IA_i are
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

/* out = P x and out2 = P x2 for a symmetric 6x6 P (21 entries). */
static void sym6_apply2(const poe_real *restrict P, const poe_real *restrict x,
                        const poe_real *restrict x2, poe_real *restrict out,
                        poe_real *restrict out2)
{
    const poe_real *B = P + 6;
    int r;
    sym_apply(P, x, out);
    sym_apply(P, x2, out2);
    sym_apply(P + 15, x + 3, out + 3);
    sym_apply(P + 15, x2 + 3, out2 + 3);
    for (r = 0; r < 3; ++r) {
        out[r] += B[3 * r] * x[3] + B[3 * r + 1] * x[4] + B[3 * r + 2] * x[5];
        out2[r] += B[3 * r] * x2[3] + B[3 * r + 1] * x2[4] + B[3 * r + 2] * x2[5];
        out[3 + r] += B[r] * x[0] + B[3 + r] * x[1] + B[6 + r] * x[2];
        out2[3 + r] += B[r] * x2[0] + B[3 + r] * x2[1] + B[6 + r] * x2[2];
    }
}

/* Q += P - U (w U)^T: the articulated inertia P of a child, less its
 * joint's direction (U = P s, w = 1/D), added to its parent's Q. */
static void sym6_project_add(const poe_real *restrict P, const poe_real *restrict U, poe_real w,
                             poe_real *restrict Q)
{
    poe_real wU[6];
    int r, c;
    for (r = 0; r < 6; ++r)
        wU[r] = w * U[r];
    for (r = 0; r < 3; ++r)
        for (c = r; c < 3; ++c) {
            Q[SYM[r][c]] += P[SYM[r][c]] - wU[r] * U[c];
            Q[15 + SYM[r][c]] += P[15 + SYM[r][c]] - wU[3 + r] * U[3 + c];
        }
    for (r = 0; r < 3; ++r)
        for (c = 0; c < 3; ++c)
            Q[6 + 3 * r + c] += P[6 + 3 * r + c] - wU[r] * U[3 + c];
}

/* Pass 1, base to leaves: poses, screws, twists, the velocity-product
 * accelerations c_i, the link inertias in the base frame (d->Ic, the
 * composites' start) and as the articulated inertias' start, and the bias
 * wrenches pA_i = v_i x* I_i v_i - fext_i. */
static void velocities(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                       const poe_real *fext)
{
    const poe_real zero[6] = {0, 0, 0, 0, 0, 0};
    int i, k;
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        const poe_real *vp = p < 0 ? zero : d->v[p], *s;
        poe_real *v = d->v[i], *c = d->c[i], h[6];
        joint_pose(m, d, i, q[i]);
        s = d->s[i];
        twist_ad(vp, s, c);
        for (k = 0; k < 6; ++k) {
            c[k] *= qd[i];
            v[k] = vp[k] + s[k] * qd[i];
        }
        inertia_transform(&d->X[i], &m->G[i], &d->Ic[i]);
        inertia_matrix(&d->Ic[i], d->IA[i]);
        inertia_apply(&d->Ic[i], v, h);
        wrench_cross(v, h, d->pA[i]);
        if (fext) {
            poe_real f[6];
            wrench_to_parent(&d->X[i], fext + 6 * i, f);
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
        const poe_real *s = d->s[i];
        poe_real *U = d->U[i], D, Mii, IcS[6], Iac[6];
        sym6_apply2(d->IA[i], s, d->c[i], U, Iac);
        D = v6_dot(s, U);
        inertia_apply(&d->Ic[i], s, IcS);
        Mii = v6_dot(s, IcS);
        if (!(D > tol * Mii) || !(D > 0))
            return isfinite(D) && isfinite(Mii) ? POE_ERR_SINGULAR : POE_ERR_NONFINITE;
        d->Dinv[i] = 1 / D;
        d->u[i] = tau[i] - v6_dot(s, d->pA[i]);
        if (p >= 0) {
            /* pA_p += pA_i + IA^a_i c_i + U_i u_i / D_i, with the articulated
             * inertia less the joint's direction IA^a = IA - U U^T / D, so
             * IA^a c = IA c - U (U . c) / D. */
            const poe_real wu = (d->u[i] - v6_dot(U, d->c[i])) * d->Dinv[i];
            for (k = 0; k < 6; ++k)
                d->pA[p][k] += d->pA[i][k] + Iac[k] + U[k] * wu;
            sym6_project_add(d->IA[i], U, d->Dinv[i], d->IA[p]);
            inertia_add_to(&d->Ic[i], &d->Ic[p]);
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
    /* Pass 3, base to leaves: a_i = a_p + c_i + s_i qdd_i with
     * qdd_i = (u_i - U_i . (a_p + c_i)) / D_i. */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        const poe_real *ap = p < 0 ? a0 : d->a[p];
        poe_real *a = d->a[i];
        for (k = 0; k < 6; ++k)
            a[k] = ap[k] + d->c[i][k];
        qdd[i] = (d->u[i] - v6_dot(d->U[i], a)) * d->Dinv[i];
        for (k = 0; k < 6; ++k)
            a[k] += d->s[i][k] * qdd[i];
    }
    return poei_all_finite(qdd, m->n) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_aba(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                   const poe_real *tau, poe_real *qdd)
{
    return poe_aba_fext(m, d, q, qd, tau, NULL, qdd);
}
