/* Articulated body algorithm (Featherstone, "Rigid Body Dynamics
 * Algorithms", table 7.1) in link frames with (w, v) twists. The transform
 * from parent p to link i is X = Ad_{T^-1}, T = T_{p,i}; wrenches go back
 * with X^T. Gravity enters as the base acceleration (0, -g). */
#include "poe/aba.h"
#include "poe/inertia.h"
#include "internal.h"
#include "lie.h"

/* 3x3 blocks below are row-major poe_real[9]. */
static void m3_mul(const poe_real A[9], const poe_real B[9], poe_real C[9])
{
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/* C = R A R^T */
static void m3_rotate(const poe_transform *T, const poe_real A[9], poe_real C[9])
{
    poe_real RA[9];
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            RA[3 * i + j] = T->R[i][0] * A[j] + T->R[i][1] * A[3 + j] + T->R[i][2] * A[6 + j];
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            C[3 * i + j] = RA[3 * i] * T->R[j][0] + RA[3 * i + 1] * T->R[j][1] +
                           RA[3 * i + 2] * T->R[j][2];
}

/* P += X^T Ia X, X = Ad_{T^-1}. With Ia = [A B; B^T C] and its blocks
 * rotated by R (A' = R A R^T, ...), X^T Ia X = L^T Ia' L, L = [1 0; -[p] 1]:
 *   [ A' - B'[p] + [p]B'^T - [p]C'[p]    B' + [p]C' ]
 *   [ B'^T - C'[p]                       C'         ]                      */
static void congruence_add(const poe_transform *T, const poe_real Ia[36], poe_real P[36])
{
    poe_real A[9], B[9], C[9], Ar[9], Br[9], Cr[9], Px[9], BP[9], PC[9], PCP[9];
    const poe_real *p = T->p;
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            A[3 * i + j] = Ia[6 * i + j];
            B[3 * i + j] = Ia[6 * i + j + 3];
            C[3 * i + j] = Ia[6 * (i + 3) + j + 3];
        }
    m3_rotate(T, A, Ar);
    m3_rotate(T, B, Br);
    m3_rotate(T, C, Cr);
    Px[0] = 0;     Px[1] = -p[2]; Px[2] = p[1];
    Px[3] = p[2];  Px[4] = 0;     Px[5] = -p[0];
    Px[6] = -p[1]; Px[7] = p[0];  Px[8] = 0;
    m3_mul(Br, Px, BP);
    m3_mul(Px, Cr, PC);
    m3_mul(PC, Px, PCP);
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            /* [p] B'^T = -(B' [p])^T */
            P[6 * i + j] += Ar[3 * i + j] - BP[3 * i + j] - BP[3 * j + i] - PCP[3 * i + j];
            P[6 * i + j + 3] += Br[3 * i + j] + PC[3 * i + j];
            P[6 * (i + 3) + j] += Br[3 * j + i] + PC[3 * j + i];
            P[6 * (i + 3) + j + 3] += Cr[3 * i + j];
        }
}

static void m6_apply(const poe_real A[36], const poe_real x[6], poe_real out[6])
{
    int i;
    for (i = 0; i < 6; ++i)
        out[i] = v6_dot(A + 6 * i, x);
}

poe_status poe_aba_fext(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                        const poe_real *tau, const poe_real *fext, poe_real *qdd)
{
    const poe_real zero[6] = {0, 0, 0, 0, 0, 0};
    poe_real a0[6] = {0, 0, 0, 0, 0, 0};
    poe_status st;
    int i, k, r;
    if ((st = poei_check_dynamics(m, d, q, qd, tau, fext, qdd)) != POE_OK)
        return st;
    for (k = 0; k < 3; ++k)
        a0[3 + k] = -m->gravity[k];
    d->linearized = 0; /* d->Ic below: an earlier linearization is void */

    /* Pass 1: twists, velocity-product accelerations c_i, and the isolated
     * bodies' inertias and bias wrenches pA_i = V_i x* G_i V_i - fext_i. */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        poe_real Sqd[6], GV[6];
        joint_transform(&m->M[i], m->S[i], q[i], &d->T[i]);
        twist_Ad_inv(&d->T[i], p < 0 ? zero : d->V[p], d->V[i]);
        for (k = 0; k < 6; ++k)
            Sqd[k] = m->S[i][k] * qd[i];
        twist_ad(d->V[i], Sqd, d->c[i]);
        v6_add(Sqd, d->V[i]);
        poe_inertia_matrix(&m->G[i], d->IA[i]);
        d->Ic[i] = m->G[i];
        inertia_apply(&m->G[i], d->V[i], GV);
        wrench_cross(d->V[i], GV, d->pA[i]);
        if (fext)
            for (k = 0; k < 6; ++k)
                d->pA[i][k] -= fext[6 * i + k];
    }
    /* Pass 2: articulated inertias, leaves to base. Beside them, the
     * composite inertias Ic_i of the subtrees in link frames: the pivot
     * D_i = S_i^T IA_i S_i is a Schur complement of the mass matrix, and
     * one below POEI_TOL_SINGULAR times its diagonal entry
     * M_ii = S_i^T Ic_i S_i is rounding noise (a singular or numerically
     * singular mass matrix: joints that move the same bodies the same way),
     * which would give accelerations without a correct digit. */
    for (i = m->n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        const poe_real *S = m->S[i];
        poe_real D, Mii, IcS[6];
        m6_apply(d->IA[i], S, d->U[i]);
        D = v6_dot(S, d->U[i]);
        inertia_apply(&d->Ic[i], S, IcS);
        Mii = v6_dot(S, IcS);
        if (!(D > POEI_TOL_SINGULAR(m->n) * Mii) || !(D > 0))
            return isfinite(D) && isfinite(Mii) ? POE_ERR_SINGULAR : POE_ERR_NONFINITE;
        if (p >= 0) {
            poe_inertia Icp;
            inertia_transform(&d->T[i], &d->Ic[i], &Icp);
            inertia_add_to(&Icp, &d->Ic[p]);
        }
        d->Dinv[i] = 1 / D;
        d->u[i] = tau[i] - v6_dot(S, d->pA[i]);
        if (p >= 0) {
            poe_real pa[6], Iac[6], Wp[6];
            const poe_real *U = d->U[i];
            for (k = 0; k < 6; ++k)
                for (r = 0; r < 6; ++r)
                    d->IA[i][6 * k + r] -= U[k] * U[r] * d->Dinv[i];
            m6_apply(d->IA[i], d->c[i], Iac);
            for (k = 0; k < 6; ++k)
                pa[k] = d->pA[i][k] + Iac[k] + U[k] * d->u[i] * d->Dinv[i];
            congruence_add(&d->T[i], d->IA[i], d->IA[p]);
            wrench_to_parent(&d->T[i], pa, Wp);
            v6_add(Wp, d->pA[p]);
        }
    }
    /* Pass 3: accelerations, base to leaves. */
    for (i = 0; i < m->n; ++i) {
        const int p = m->parent[i];
        poe_real *A = d->Vd[i];
        twist_Ad_inv(&d->T[i], p < 0 ? a0 : d->Vd[p], A);
        v6_add(d->c[i], A);
        qdd[i] = (d->u[i] - v6_dot(d->U[i], A)) * d->Dinv[i];
        for (k = 0; k < 6; ++k)
            A[k] += m->S[i][k] * qdd[i];
    }
    return poei_all_finite(qdd, m->n) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_aba(const poe_model *m, poe_data *d, const poe_real *q, const poe_real *qd,
                   const poe_real *tau, poe_real *qdd)
{
    return poe_aba_fext(m, d, q, qd, tau, NULL, qdd);
}
