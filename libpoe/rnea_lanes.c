/* poe_rnea on POE_LANES states at once (see poe/rnea_lanes.h): the forward
 * and backward recursions of rnea.c (Bobrow et al. 2001, Figure 1, on
 * trees), each step written out as one loop over the lanes so that the
 * compiler vectorizes it. The arithmetic of every lane is poe_rnea's, in the
 * same order (the kernels of lie.h expanded by hand), so the results agree
 * to rounding; where the compiler contracts a * b + c into a fused
 * multiply-add they can differ in the last bits. */
#include "poe/rnea_lanes.h"
#include "internal.h"
#include "lie.h"

#define L POE_LANES

typedef poe_real lanes[L]; /* one value per state */

/* sin q and cos q for every lane. In double, a polynomial that the compiler
 * vectorizes (libm's sin and cos are scalar calls, which would take half of the
 * time): q reduced to r in [-pi/4, pi/4] by the nearest multiple n pi/2 of
 * q, in two rounds of pi/2 split in 33-bit parts (exact products for |n| <
 * 2^20), then the kernels of fdlibm (musl's __sin, __cos), whose error is
 * below 1 ulp; if far, the lanes with |q| >= 2^20 go to libm. In float, and
 * where double arithmetic runs in a wider format (FLT_EVAL_METHOD != 0, e.g.
 * the x87), whose rounding the reduction cannot rely on: libm. */
#if defined(POE_FLOAT) || !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#define LANES_SINCOS_MAX INFINITY
static void lanes_sincos(const poe_real *restrict q, int far, poe_real *restrict s,
                         poe_real *restrict c)
{
    int l;
    (void)far;
    for (l = 0; l < L; ++l) {
        s[l] = SIN(q[l]);
        c[l] = COS(q[l]);
    }
}
#else
#define LANES_SINCOS_MAX 0x1p20 /* |q| from which lanes_sincos calls libm */
static void lanes_sincos(const poe_real *restrict q, int far, poe_real *restrict s,
                         poe_real *restrict c)
{
    const double toint = 0x1.8p52, invpio2 = 6.36619772367581382433e-01,
                 pio2_1 = 1.57079632673412561417e+00,  /* first 33 bits of pi/2 */
                 pio2_2 = 6.07710050630396597660e-11,  /* next 33 bits */
                 pio2_2t = 2.02226624879595063154e-21, /* pi/2 - pio2_1 - pio2_2 */
                 S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                 S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                 S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10,
                 C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                 C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                 C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
    int l;
    for (l = 0; l < L; ++l) {
        const double x = q[l];
        const double fn = x * invpio2 + toint - toint; /* nearest integer n to x / (pi/2) */
        const double k = fn - 4 * (fn * 0.25 + toint - toint); /* n mod 4, in -2..2 */
        const double t = x - fn * pio2_1;                       /* exact */
        const double w1 = fn * pio2_2;
        const double r0 = t - w1;
        const double w2 = fn * pio2_2t - ((t - r0) - w1);
        const double r = r0 - w2, y = (r0 - r) - w2; /* r + y = x - n pi/2 */
        const double z = r * r, zz = z * z, v = z * r;
        const double ps = S2 + z * (S3 + z * S4) + z * zz * (S5 + z * S6);
        const double sr = r - ((z * (0.5 * y - v * ps) - y) - v * S1);
        const double pc = z * (C1 + z * (C2 + z * C3)) + zz * zz * (C4 + z * (C5 + z * C6));
        const double hz = 0.5 * z, one_hz = 1.0 - hz;
        const double cr = one_hz + (((1.0 - one_hz) - hz) + (z * pc - r * y));
        /* quadrant n mod 4 = 0, 1, 2 (k = +-2), 3 (k = -1):
         * (sin, cos) = (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr) */
        const int odd = k == 1 || k == -1;
        const double a = odd ? cr : sr, b = odd ? sr : cr;
        s[l] = k > 1.5 || k < -0.5 ? -a : a;
        c[l] = k > 0.5 || k < -1.5 ? -b : b;
    }
    for (l = 0; far && l < L; ++l)
        if (!(FABS(q[l]) < LANES_SINCOS_MAX)) {
            s[l] = SIN(q[l]);
            c[l] = COS(q[l]);
        }
}
#endif

/* A joint about +-e_k (w_k = +-1): columns a, b = k+1, k+2 (cyclic) of M
 * turn by w_k q, as in joint_transform_sc. */
static inline void lanes_turn(const poe_transform *restrict M, poe_real wk,
                              const poe_real *restrict sq, const poe_real *restrict cq, int k,
                              int a, int b, lanes *restrict R, lanes *restrict p)
{
    poe_real mk[3], ma[3], mb[3], pm[3]; /* out of the loop: the stores cannot alias them */
    int i, l;
    for (i = 0; i < 3; ++i) {
        mk[i] = M->R[i][k];
        ma[i] = M->R[i][a];
        mb[i] = M->R[i][b];
        pm[i] = M->p[i];
    }
    for (l = 0; l < L; ++l) {
        const poe_real c = cq[l], s = wk * sq[l];
        for (i = 0; i < 3; ++i) {
            R[3 * i + k][l] = mk[i];
            R[3 * i + a][l] = c * ma[i] + s * mb[i];
            R[3 * i + b][l] = c * mb[i] - s * ma[i];
            p[i][l] = pm[i];
        }
    }
}

/* T_{parent,i}(q) = M exp([S] q) for every lane, as joint_transform_sc. */
static void lanes_joint_transform(const poe_transform *restrict M, const poe_real S[6],
                                  const poe_real *restrict q, int far, lanes *restrict R,
                                  lanes *restrict p)
{
    const poe_real *w = S, *v = S + 3;
    const int kind = joint_kind(S);
    lanes sq, cq;
    int i, j, l;
    if (kind == JOINT_PRISMATIC) { /* R = R_M, p = p_M + R_M v q */
        for (i = 0; i < 3; ++i) {
            const poe_real Rv = M->R[i][0] * v[0] + M->R[i][1] * v[1] + M->R[i][2] * v[2];
            const poe_real r0 = M->R[i][0], r1 = M->R[i][1], r2 = M->R[i][2], pi = M->p[i];
            for (l = 0; l < L; ++l) {
                R[3 * i][l] = r0;
                R[3 * i + 1][l] = r1;
                R[3 * i + 2][l] = r2;
                p[i][l] = pi + Rv * q[l];
            }
        }
        return;
    }
    lanes_sincos(q, far, sq, cq);
    switch (kind) { /* the column indices as constants, for the vectorizer */
    case 0: lanes_turn(M, w[0], sq, cq, 0, 1, 2, R, p); return;
    case 1: lanes_turn(M, w[1], sq, cq, 1, 2, 0, R, p); return;
    case 2: lanes_turn(M, w[2], sq, cq, 2, 0, 1, R, p); return;
    default: break;
    }
    {
        /* screw_exp, then T = M E (tf_mul) */
        const poe_real ww = v3_dot(w, w);
        poe_real wv[3], wwv[3], MR[3][3], Mp[3]; /* M out of the loop, as in lanes_turn */
        v3_cross(w, v, wv);
        v3_cross(w, wv, wwv);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j)
                MR[i][j] = M->R[i][j];
            Mp[i] = M->p[i];
        }
        for (l = 0; l < L; ++l) {
            const poe_real s = sq[l], c1 = 1 - cq[l], ql = q[l], qs = ql - s;
            poe_real E[3][3], Ep[3];
            E[0][0] = 1 + c1 * (w[0] * w[0] - ww);
            E[1][1] = 1 + c1 * (w[1] * w[1] - ww);
            E[2][2] = 1 + c1 * (w[2] * w[2] - ww);
            E[0][1] = c1 * w[0] * w[1] - s * w[2];
            E[1][0] = c1 * w[0] * w[1] + s * w[2];
            E[0][2] = c1 * w[0] * w[2] + s * w[1];
            E[2][0] = c1 * w[0] * w[2] - s * w[1];
            E[1][2] = c1 * w[1] * w[2] - s * w[0];
            E[2][1] = c1 * w[1] * w[2] + s * w[0];
            for (i = 0; i < 3; ++i)
                Ep[i] = ql * v[i] + c1 * wv[i] + qs * wwv[i];
            for (i = 0; i < 3; ++i) {
                const poe_real a0 = MR[i][0], a1 = MR[i][1], a2 = MR[i][2];
                R[3 * i][l] = a0 * E[0][0] + a1 * E[1][0] + a2 * E[2][0];
                R[3 * i + 1][l] = a0 * E[0][1] + a1 * E[1][1] + a2 * E[2][1];
                R[3 * i + 2][l] = a0 * E[0][2] + a1 * E[1][2] + a2 * E[2][2];
                p[i][l] = a0 * Ep[0] + a1 * Ep[1] + a2 * Ep[2] + Mp[i];
            }
        }
    }
}

/* out = Ad_{T^-1} X = (R^T w, R^T (v + w x p)) per lane, as twist_Ad_inv */
static void lanes_twist_Ad_inv(lanes *restrict R, lanes *restrict p, lanes *restrict X,
                               lanes *restrict out)
{
    int l;
    for (l = 0; l < L; ++l) {
        const poe_real w0 = X[0][l], w1 = X[1][l], w2 = X[2][l];
        const poe_real u0 = w1 * p[2][l] - w2 * p[1][l] + X[3][l];
        const poe_real u1 = w2 * p[0][l] - w0 * p[2][l] + X[4][l];
        const poe_real u2 = w0 * p[1][l] - w1 * p[0][l] + X[5][l];
        out[0][l] = R[0][l] * w0 + R[3][l] * w1 + R[6][l] * w2;
        out[1][l] = R[1][l] * w0 + R[4][l] * w1 + R[7][l] * w2;
        out[2][l] = R[2][l] * w0 + R[5][l] * w1 + R[8][l] * w2;
        out[3][l] = R[0][l] * u0 + R[3][l] * u1 + R[6][l] * u2;
        out[4][l] = R[1][l] * u0 + R[4][l] * u1 + R[7][l] * u2;
        out[5][l] = R[2][l] * u0 + R[5][l] * u1 + R[8][l] * u2;
    }
}

/* The rest of the forward step of joint i, V and Vd holding Ad_{T^-1} of the
 * parent's: V += S qd, Vd += S qdd + [V, S qd], then the body's own wrench
 * W = G Vd - ad*_V (G V), as rnea.c (twist_ad, inertia_apply, v3_cross_add). */
static void lanes_body(const poe_real S[6], const poe_inertia *restrict G,
                       const poe_real *restrict qd, const poe_real *restrict qdd,
                       lanes *restrict V, lanes *restrict Vd, lanes *restrict W)
{
    const poe_real *I = G->I, *h = G->h;
    const poe_real mass = G->m;
    int l, k;
    for (l = 0; l < L; ++l) {
        poe_real X[6], b[6], Vl[6], A[6], GV[6], Wl[6];
        for (k = 0; k < 6; ++k)
            X[k] = S[k] * qd[l];
        /* bracket = [V, S qd] (twist_ad) */
        b[0] = V[1][l] * X[2] - V[2][l] * X[1];
        b[1] = V[2][l] * X[0] - V[0][l] * X[2];
        b[2] = V[0][l] * X[1] - V[1][l] * X[0];
        b[3] = V[1][l] * X[5] - V[2][l] * X[4];
        b[4] = V[2][l] * X[3] - V[0][l] * X[5];
        b[5] = V[0][l] * X[4] - V[1][l] * X[3];
        b[3] += V[4][l] * X[2] - V[5][l] * X[1];
        b[4] += V[5][l] * X[0] - V[3][l] * X[2];
        b[5] += V[3][l] * X[1] - V[4][l] * X[0];
        for (k = 0; k < 6; ++k) {
            Vl[k] = V[k][l] + X[k];
            A[k] = Vd[k][l] + (S[k] * qdd[l] + b[k]);
            V[k][l] = Vl[k];
            Vd[k][l] = A[k];
        }
        /* W = G Vd (inertia_apply), GV = G V */
        Wl[0] = I[0] * A[0] + I[1] * A[1] + I[2] * A[2];
        Wl[1] = I[1] * A[0] + I[3] * A[1] + I[4] * A[2];
        Wl[2] = I[2] * A[0] + I[4] * A[1] + I[5] * A[2];
        Wl[0] += h[1] * A[5] - h[2] * A[4];
        Wl[1] += h[2] * A[3] - h[0] * A[5];
        Wl[2] += h[0] * A[4] - h[1] * A[3];
        Wl[3] = mass * A[3];
        Wl[4] = mass * A[4];
        Wl[5] = mass * A[5];
        Wl[3] += A[1] * h[2] - A[2] * h[1];
        Wl[4] += A[2] * h[0] - A[0] * h[2];
        Wl[5] += A[0] * h[1] - A[1] * h[0];
        GV[0] = I[0] * Vl[0] + I[1] * Vl[1] + I[2] * Vl[2];
        GV[1] = I[1] * Vl[0] + I[3] * Vl[1] + I[4] * Vl[2];
        GV[2] = I[2] * Vl[0] + I[4] * Vl[1] + I[5] * Vl[2];
        GV[0] += h[1] * Vl[5] - h[2] * Vl[4];
        GV[1] += h[2] * Vl[3] - h[0] * Vl[5];
        GV[2] += h[0] * Vl[4] - h[1] * Vl[3];
        GV[3] = mass * Vl[3];
        GV[4] = mass * Vl[4];
        GV[5] = mass * Vl[5];
        GV[3] += Vl[1] * h[2] - Vl[2] * h[1];
        GV[4] += Vl[2] * h[0] - Vl[0] * h[2];
        GV[5] += Vl[0] * h[1] - Vl[1] * h[0];
        /* W += w x (G V)_w + v x (G V)_v ; W_v += w x (G V)_v */
        Wl[0] += Vl[1] * GV[2] - Vl[2] * GV[1];
        Wl[1] += Vl[2] * GV[0] - Vl[0] * GV[2];
        Wl[2] += Vl[0] * GV[1] - Vl[1] * GV[0];
        Wl[0] += Vl[4] * GV[5] - Vl[5] * GV[4];
        Wl[1] += Vl[5] * GV[3] - Vl[3] * GV[5];
        Wl[2] += Vl[3] * GV[4] - Vl[4] * GV[3];
        Wl[3] += Vl[1] * GV[5] - Vl[2] * GV[4];
        Wl[4] += Vl[2] * GV[3] - Vl[0] * GV[5];
        Wl[5] += Vl[0] * GV[4] - Vl[1] * GV[3];
        for (k = 0; k < 6; ++k)
            W[k][l] = Wl[k];
    }
}

/* tau_i = S^T W */
static void lanes_torque(const poe_real S[6], lanes *restrict W, poe_real *restrict tau)
{
    int l;
    for (l = 0; l < L; ++l)
        tau[l] = S[0] * W[0][l] + S[1] * W[1][l] + S[2] * W[2][l] + S[3] * W[3][l] +
                 S[4] * W[4][l] + S[5] * W[5][l];
}

/* Wp += (Ad_{T^-1})^T W = (R n + p x R f, R f), as wrench_to_parent */
static void lanes_wrench_to_parent(lanes *restrict R, lanes *restrict p, lanes *restrict W,
                                   lanes *restrict Wp)
{
    int l;
    for (l = 0; l < L; ++l) {
        const poe_real n0 = W[0][l], n1 = W[1][l], n2 = W[2][l];
        const poe_real f0 = W[3][l], f1 = W[4][l], f2 = W[5][l];
        const poe_real F0 = R[0][l] * f0 + R[1][l] * f1 + R[2][l] * f2;
        const poe_real F1 = R[3][l] * f0 + R[4][l] * f1 + R[5][l] * f2;
        const poe_real F2 = R[6][l] * f0 + R[7][l] * f1 + R[8][l] * f2;
        poe_real N0 = R[0][l] * n0 + R[1][l] * n1 + R[2][l] * n2;
        poe_real N1 = R[3][l] * n0 + R[4][l] * n1 + R[5][l] * n2;
        poe_real N2 = R[6][l] * n0 + R[7][l] * n1 + R[8][l] * n2;
        N0 += p[1][l] * F2 - p[2][l] * F1;
        N1 += p[2][l] * F0 - p[0][l] * F2;
        N2 += p[0][l] * F1 - p[1][l] * F0;
        Wp[0][l] += N0;
        Wp[1][l] += N1;
        Wp[2][l] += N2;
        Wp[3][l] += F0;
        Wp[4][l] += F1;
        Wp[5][l] += F2;
    }
}

poe_status poe_rnea_lanes(const poe_model *m, poe_lanes_data *d, int count, const poe_real *q,
                          const poe_real *qd, const poe_real *qdd, poe_real *tau)
{
    lanes bad, qmax;
    poe_status st;
    int n, i, k, l, far = 0;
    if (!m || !d || !q || !qd || !qdd || !tau)
        return POE_ERR_NULL;
    if ((st = poei_check_topology(m)) != POE_OK)
        return st;
    if (count < 1 || count > L)
        return POE_ERR_SIZE;
    n = m->n;
    /* The states into lanes; spare lanes repeat the last state. */
    for (l = 0; l < count; ++l)
        for (i = 0; i < n; ++i) {
            d->q[i][l] = q[l * n + i];
            d->qd[i][l] = qd[l * n + i];
            d->qdd[i][l] = qdd[l * n + i];
        }
    for (l = count; l < L; ++l)
        for (i = 0; i < n; ++i) {
            d->q[i][l] = d->q[i][count - 1];
            d->qd[i][l] = d->qd[i][count - 1];
            d->qdd[i][l] = d->qdd[i][count - 1];
        }
    /* x * 0 is 0 for finite x and NaN for NaN or +-Inf (unless the compiler
     * is told -ffinite-math-only): bad[l] is 0 iff lane l's inputs are
     * finite. qmax: the largest |q| of each lane, for lanes_sincos. */
    for (l = 0; l < L; ++l)
        bad[l] = qmax[l] = 0;
    for (i = 0; i < n; ++i)
        for (l = 0; l < L; ++l) {
            const poe_real a = FABS(d->q[i][l]);
            bad[l] += d->q[i][l] * 0 + d->qd[i][l] * 0 + d->qdd[i][l] * 0;
            qmax[l] = a > qmax[l] ? a : qmax[l];
        }
    for (l = 0; l < L; ++l) {
        if (bad[l] != 0)
            return POE_ERR_NONFINITE;
        far |= !(qmax[l] < LANES_SINCOS_MAX);
    }
    for (k = 0; k < 6; ++k)
        for (l = 0; l < L; ++l) {
            d->V0[k][l] = 0;
            d->Vd0[k][l] = k < 3 ? 0 : -m->gravity[k - 3];
        }

    /* Forward recursion: T_{i-1,i} = M_i e^{[S_i] q_i},
     * V_i = Ad_{T^-1} V_{i-1} + S_i qd_i,
     * Vd_i = S_i qdd_i + Ad_{T^-1} Vd_{i-1} + [Ad_{T^-1} V_{i-1}, S_i qd_i],
     * W_i = J_i Vd_i - ad*_{V_i} (J_i V_i). */
    for (i = 0; i < n; ++i) {
        const int p = m->parent[i];
        lanes_joint_transform(&m->M[i], m->S[i], d->q[i], far, d->R[i], d->p[i]);
        lanes_twist_Ad_inv(d->R[i], d->p[i], p < 0 ? d->V0 : d->V[p], d->V[i]);
        lanes_twist_Ad_inv(d->R[i], d->p[i], p < 0 ? d->Vd0 : d->Vd[p], d->Vd[i]);
        lanes_body(m->S[i], &m->G[i], d->qd[i], d->qdd[i], d->V[i], d->Vd[i], d->W[i]);
    }
    /* Backward recursion: tau_i = S_i^T W_i, W_p += Ad*_{T_{i,p}} W_i;
     * children come after their parent. */
    for (i = n - 1; i >= 0; --i) {
        const int p = m->parent[i];
        lanes_torque(m->S[i], d->W[i], d->tau[i]);
        if (p >= 0)
            lanes_wrench_to_parent(d->R[i], d->p[i], d->W[i], d->W[p]);
    }
    for (l = 0; l < L; ++l)
        bad[l] = 0;
    for (i = 0; i < n; ++i)
        for (l = 0; l < L; ++l)
            bad[l] += d->tau[i][l] * 0;
    for (l = 0; l < count; ++l)
        for (i = 0; i < n; ++i)
            tau[l * n + i] = d->tau[i][l];
    for (l = 0; l < count; ++l)
        if (bad[l] != 0)
            return POE_ERR_NONFINITE;
    return POE_OK;
}
