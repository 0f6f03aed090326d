/* Articulated body algorithm (Featherstone, "Rigid Body Dynamics
 * Algorithms", table 7.1) with every quantity in the base frame, as
 * Featherstone's section 7.3 allows and Pinocchio's Convention::WORLD does:
 * the articulated inertia of a child then adds to its parent's without a
 * change of frame, which in link frames is the most expensive step.
 * Base-frame symbols as in rnea_derivatives.c: s_i = Ad_{X_i} S_i,
 * v_i = v_p + s_i qd_i, and a_i = a_p + c_i + s_i qdd_i with the
 * velocity-product acceleration c_i = (v_p x s_i) qd_i; gravity enters as
 * the base acceleration a_{-1} = (0, -g). The articulated inertias IA_i are
 * symmetric 6x6 matrices, stored in full (row-major) so that their
 * products run over contiguous rows. */
#include "poe/aba.h"
#include "internal.h"
#include "lie.h"

/* A = the 6x6 matrix of I on (w, v) twists, [Io [h]; [h]^T m 1]. */
static void inertia_matrix(const poe_inertia *restrict I, poe_real *restrict A)
{
    int r, c;
    for (r = 0; r < 3; ++r) {
        for (c = 0; c < 3; ++c) {
            A[6 * r + c] = I->I[SYM[r][c]];
            A[6 * (r + 3) + c + 3] = r == c ? I->m : 0;
        }
    }
    A[6 * 0 + 3] = A[6 * 1 + 4] = A[6 * 2 + 5] = 0;
    A[6 * 0 + 4] = -I->h[2];
    A[6 * 0 + 5] = I->h[1];
    A[6 * 1 + 3] = I->h[2];
    A[6 * 1 + 5] = -I->h[0];
    A[6 * 2 + 3] = -I->h[1];
    A[6 * 2 + 4] = I->h[0];
    for (r = 0; r < 3; ++r)
        for (c = 0; c < 3; ++c)
            A[6 * (c + 3) + r] = A[6 * r + c + 3];
}

/* out = A x for a symmetric 6x6 A: the sum of its rows weighted by x (its
 * rows are its columns). */
static void sym6_apply(const poe_real *restrict A, const poe_real *restrict x,
                       poe_real *restrict out)
{
    int r, c;
    for (r = 0; r < 6; ++r)
        out[r] = A[r] * x[0];
    for (c = 1; c < 6; ++c)
        for (r = 0; r < 6; ++r)
            out[r] += A[6 * c + r] * x[c];
}

/* P += A - U (w U)^T: the articulated inertia A of a child, less its
 * joint's direction (U = A s, w = 1/D), added to its parent's P. */
static void sym6_project_add(const poe_real *restrict A, const poe_real *restrict U, poe_real w,
                             poe_real *restrict P)
{
    int r, c;
    for (r = 0; r < 6; ++r) {
        const poe_real wU = w * U[r];
        for (c = 0; c < 6; ++c)
            P[6 * r + c] += A[6 * r + c] - wU * U[c];
    }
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
        poe_real *U = d->U[i], D, Mii, IcS[6];
        sym6_apply(d->IA[i], s, U);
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
            poe_real Iac[6], wu;
            sym6_apply(d->IA[i], d->c[i], Iac);
            wu = (d->u[i] - v6_dot(U, d->c[i])) * d->Dinv[i];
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
    const poe_real a0[6] = {0, 0, 0, -m->gravity[0], -m->gravity[1], -m->gravity[2]};
    poe_status st;
    int i, k;
    if ((st = poei_check_dynamics(m, d, q, qd, tau, fext, qdd)) != POE_OK)
        return st;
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
