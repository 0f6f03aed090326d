/* The POE recursive Newton-Euler inverse dynamics (Bobrow et al. 2001,
 * Figure 1), extended to trees as in their section 3.3: i-1 becomes
 * parent[i], and the backward recursion adds the wrench of every child.
 * Gravity enters as the base acceleration Vd_0 = (0, -g); Figure 1 starts
 * from Vd_0 = 0. T_{i,i-1} there is T_{parent,i}^-1 here: the recursions
 * apply Ad_{T^-1} without forming the inverse. */
#include "poe/rnea.h"
#include "internal.h"
#include "lie.h"

/* out = Ad_{T^-1} V for T = (Rot_k, p), Rot_k the rotation about e_k of
 * cosine c and sine s: (Rot_k^T w, Rot_k^T (v - p x w)), where Rot_k^T
 * turns components a, b = k+1, k+2 (cyclic) by -s. */
static inline void twist_Ad_inv_turn(int k, poe_real c, poe_real s, const poe_real *restrict p,
                                     const poe_real *restrict V, poe_real *restrict out)
{
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    poe_real u[3];
    v3_cross(V, p, u); /* -p x w */
    u[0] += V[3];
    u[1] += V[4];
    u[2] += V[5];
    out[k] = V[k];
    out[a] = c * V[a] + s * V[b];
    out[b] = c * V[b] - s * V[a];
    out[3 + k] = u[k];
    out[3 + a] = c * u[a] + s * u[b];
    out[3 + b] = c * u[b] - s * u[a];
}

/* V += S qd and Vd += S qdd + [V, S qd] (V before its update: [S qd, S qd]
 * = 0) for S = (sk e_k, 0): [V, e_k] = (w x e_k, v x e_k), and
 * x x e_k = (x_b, -x_a) in components a, b = k+1, k+2 (cyclic). */
static inline void joint_rates_axis(int k, poe_real sk, poe_real qd, poe_real qdd,
                                    poe_real *restrict V, poe_real *restrict Vd)
{
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    const poe_real w = sk * qd;
    Vd[a] += w * V[b];
    Vd[b] -= w * V[a];
    Vd[3 + a] += w * V[3 + b];
    Vd[3 + b] -= w * V[3 + a];
    Vd[k] += sk * qdd;
    V[k] += w;
}

/* The forward step of a joint about sk e_k (turn: R_M = 1, so that T's
 * rotation is Rot_k): T = T_{parent,i}(q) from sq = sin q and cq = cos q,
 * then V_i and Vd_i from the parent's Vp and Vdp. k and turn are constants
 * where it is inlined (the switch of poe_rnea_fext). */
static inline void forward_axis(int k, int turn, const poe_transform *restrict M, poe_real sk,
                                poe_real sq, poe_real cq, const poe_real *restrict Vp,
                                const poe_real *restrict Vdp, poe_real qd, poe_real qdd,
                                poe_transform *restrict T, poe_real *restrict V,
                                poe_real *restrict Vd)
{
    const poe_real s = sk * sq;
    joint_transform_axis(M, k, turn, cq, s, T);
    if (turn) {
        twist_Ad_inv_turn(k, cq, s, M->p, Vp, V);
        twist_Ad_inv_turn(k, cq, s, M->p, Vdp, Vd);
    } else {
        twist_Ad_inv(T, Vp, V);
        twist_Ad_inv(T, Vdp, Vd);
    }
    joint_rates_axis(k, sk, qd, qdd, V, Vd);
}

/* The same for any screw S. */
static inline void forward_screw(const poe_transform *restrict T, const poe_real *restrict S,
                                 const poe_real *restrict Vp, const poe_real *restrict Vdp,
                                 poe_real qd, poe_real qdd, poe_real *restrict V,
                                 poe_real *restrict Vd)
{
    poe_real Sqd[6], bracket[6];
    int k;
    twist_Ad_inv(T, Vp, V);
    twist_Ad_inv(T, Vdp, Vd);
    for (k = 0; k < 6; ++k)
        Sqd[k] = S[k] * qd;
    twist_ad(V, Sqd, bracket);
    for (k = 0; k < 6; ++k) {
        V[k] += Sqd[k];
        Vd[k] += S[k] * qdd + bracket[k];
    }
}

poe_status poe_rnea_fext(const poe_model *m, poe_data *d, const poe_real *q,
                         const poe_real *qd, const poe_real *qdd, const poe_real *fext,
                         poe_real *tau)
{
    const poe_real V0[6] = {0, 0, 0, 0, 0, 0};
    poe_real Vd0[6], GV[6];
    int code[POE_MAX_JOINTS];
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
        const poe_real *S = m->S[i], *Vp = p < 0 ? V0 : d->V[p], *Vdp = p < 0 ? Vd0 : d->Vd[p];
        const poe_transform *M = &m->M[i];
        const int kind = joint_kind(S);
        poe_transform *T = &d->T[i];
        poe_real *V = d->V[i], *Vd = d->Vd[i];
        const poe_real sq = SIN(q[i]), cq = COS(q[i]); /* before the switch: see joint_pose */
        switch (code[i] = joint_code(kind, M)) { /* axis and turn as constants */
        case 0: forward_axis(0, 0, M, S[0], sq, cq, Vp, Vdp, qd[i], qdd[i], T, V, Vd); break;
        case 1: forward_axis(0, 1, M, S[0], sq, cq, Vp, Vdp, qd[i], qdd[i], T, V, Vd); break;
        case 2: forward_axis(1, 0, M, S[1], sq, cq, Vp, Vdp, qd[i], qdd[i], T, V, Vd); break;
        case 3: forward_axis(1, 1, M, S[1], sq, cq, Vp, Vdp, qd[i], qdd[i], T, V, Vd); break;
        case 4: forward_axis(2, 0, M, S[2], sq, cq, Vp, Vdp, qd[i], qdd[i], T, V, Vd); break;
        case 5: forward_axis(2, 1, M, S[2], sq, cq, Vp, Vdp, qd[i], qdd[i], T, V, Vd); break;
        default:
            joint_transform_sc(M, S, kind, q[i], sq, cq, T);
            forward_screw(T, S, Vp, Vdp, qd[i], qdd[i], V, Vd);
            break;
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
        const poe_transform *T = &d->T[i];
        const poe_real *S = m->S[i], *W = d->W[i];
        poe_real F[6];
        tau[i] = code[i] == JOINT_CODE_SCREW ? v6_dot(S, W) : S[code[i] / 2] * W[code[i] / 2];
        if (p < 0)
            continue;
        wrench_to_parent_coded(code[i], T, W, F);
        v6_add(F, d->W[p]);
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
