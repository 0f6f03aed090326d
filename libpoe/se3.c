/* SO(3) and SE(3): exponential, logarithm, adjoints and left Jacobians.
 * Formulas: Lynch & Park, "Modern Robotics" (2017), ch. 3; Barfoot, "State
 * Estimation for Robotics" (2017), sec. 7.1. The scalar coefficients below
 * are evaluated by their Taylor series for angles under 1 rad, where the
 * closed forms lose digits to cancellation. */
#include "poe/se3.h"
#include "internal.h"
#include "lie.h"

#define SERIES_BELOW 1 /* rad */
#define NTERMS 9

/* Taylor coefficients in x = theta^2 (from sympy; see the comments). */
static const poe_real coef_A[NTERMS] = { /* sin t / t */
    1.0, -1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880, -1.0 / 39916800,
    1.0 / 6227020800.0, -1.0 / 1307674368000.0, 1.0 / 355687428096000.0};
static const poe_real coef_B[NTERMS] = { /* (1 - cos t) / t^2 */
    1.0 / 2, -1.0 / 24, 1.0 / 720, -1.0 / 40320, 1.0 / 3628800, -1.0 / 479001600,
    1.0 / 87178291200.0, -1.0 / 20922789888000.0, 1.0 / 6402373705728000.0};
static const poe_real coef_C[NTERMS] = { /* (t - sin t) / t^3 */
    1.0 / 6, -1.0 / 120, 1.0 / 5040, -1.0 / 362880, 1.0 / 39916800,
    -1.0 / 6227020800.0, 1.0 / 1307674368000.0, -1.0 / 355687428096000.0,
    1.0 / 121645100408832000.0};
static const poe_real coef_D[NTERMS] = { /* (1 - t sin t / (2 (1 - cos t))) / t^2 */
    1.0 / 12, 1.0 / 720, 1.0 / 30240, 1.0 / 1209600, 1.0 / 47900160,
    691.0 / 1307674368000.0, 1.0 / 74724249600.0, 3617.0 / 10670622842880000.0,
    43867.0 / 5109094217170944000.0};
static const poe_real coef_E[NTERMS] = { /* (t^2 + 2 cos t - 2) / (2 t^4) */
    1.0 / 24, -1.0 / 720, 1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600,
    -1.0 / 87178291200.0, 1.0 / 20922789888000.0, -1.0 / 6402373705728000.0,
    1.0 / 2432902008176640000.0};
static const poe_real coef_F[NTERMS] = { /* (2 t - 3 sin t + t cos t) / (2 t^5) */
    1.0 / 120, -1.0 / 2520, 1.0 / 120960, -1.0 / 9979200, 1.0 / 1245404160,
    -1.0 / 217945728000.0, 1.0 / 50812489728000.0, -1.0 / 15205637551104000.0,
    1.0 / 5676771352412160000.0};

/* Results are checked too: finite inputs near the limits of poe_real can
 * overflow. */
#define FINITE_OR_ERR(x, count) (poei_all_finite((x), (count)) ? POE_OK : POE_ERR_NONFINITE)

static poe_real series(const poe_real c[NTERMS], poe_real x)
{
    poe_real r = c[NTERMS - 1];
    int k;
    for (k = NTERMS - 2; k >= 0; --k)
        r = r * x + c[k];
    return r;
}

/* A = sin t / t, B = (1 - cos t) / t^2, C = (t - sin t) / t^3 */
typedef struct coefs {
    poe_real A, B, C;
} coefs;

static coefs exp_coefs(poe_real t)
{
    coefs k;
    if (t < SERIES_BELOW) {
        const poe_real x = t * t;
        k.A = series(coef_A, x);
        k.B = series(coef_B, x);
        k.C = series(coef_C, x);
    } else {
        const poe_real s = SIN(t), h = SIN(t / 2);
        k.A = s / t;
        k.B = 2 * h * h / (t * t);
        k.C = (t - s) / (t * t * t);
    }
    return k;
}

/* D = (1 - A / (2 B)) / t^2, the [w]^2 coefficient of J_l^-1 */
static poe_real coef_Dt(poe_real t)
{
    const poe_real h = SIN(t / 2);
    if (t < SERIES_BELOW)
        return series(coef_D, t * t);
    return (1 - t * SIN(t) / (4 * h * h)) / (t * t);
}

/* 3x3 matrices below are row-major poe_real[9]. */
static void skew(const poe_real w[3], poe_real W[9])
{
    W[0] = 0;     W[1] = -w[2]; W[2] = w[1];
    W[3] = w[2];  W[4] = 0;     W[5] = -w[0];
    W[6] = -w[1]; W[7] = w[0];  W[8] = 0;
}

static void mat3_mul(const poe_real A[9], const poe_real B[9], poe_real C[9])
{
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/* out = a 1 + b W + c W^2 with W = [w] */
static void skew_poly(const poe_real w[3], poe_real a, poe_real b, poe_real c, poe_real out[9])
{
    poe_real W[9], W2[9];
    int k;
    skew(w, W);
    mat3_mul(W, W, W2);
    for (k = 0; k < 9; ++k)
        out[k] = (k % 4 == 0 ? a : 0) + b * W[k] + c * W2[k];
}

static void mat3_add_scaled(poe_real A[9], poe_real s, const poe_real B[9])
{
    int k;
    for (k = 0; k < 9; ++k)
        A[k] += s * B[k];
}

static poe_real norm3(const poe_real w[3])
{
    return SQRT(v3_dot(w, w));
}

poe_status poe_transform_to_matrix(const poe_transform *T, poe_real H[16])
{
    int i;
    if (!T || !H)
        return POE_ERR_NULL;
    for (i = 0; i < 3; ++i) {
        H[4 * i] = T->R[i][0];
        H[4 * i + 1] = T->R[i][1];
        H[4 * i + 2] = T->R[i][2];
        H[4 * i + 3] = T->p[i];
    }
    H[12] = H[13] = H[14] = 0;
    H[15] = 1;
    return poei_transform_finite(T) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_transform_from_matrix(const poe_real H[16], poe_transform *T)
{
    int i;
    if (!T || !H)
        return POE_ERR_NULL;
    if (!poei_all_finite(H, 16))
        return POE_ERR_NONFINITE;
    if (H[12] != 0 || H[13] != 0 || H[14] != 0 || H[15] != 1)
        return POE_ERR_TRANSFORM;
    for (i = 0; i < 3; ++i) {
        T->R[i][0] = H[4 * i];
        T->R[i][1] = H[4 * i + 1];
        T->R[i][2] = H[4 * i + 2];
        T->p[i] = H[4 * i + 3];
    }
    return POE_OK;
}

poe_status poe_so3_exp(const poe_real w[3], poe_real R[9])
{
    poe_real wc[3];
    coefs k;
    if (!w || !R)
        return POE_ERR_NULL;
    if (!poei_all_finite(w, 3))
        return POE_ERR_NONFINITE;
    v3_copy(w, wc);
    k = exp_coefs(norm3(wc));
    skew_poly(wc, 1, k.A, k.B, R);
    return FINITE_OR_ERR(R, 9); /* |w|^2 overflows for |w| > 1e154 */
}

/* theta = atan2(|s|, (tr R - 1)/2) with s = vee(R - R^T)/2 = sin(theta) n
 * is accurate at every angle. Away from pi, w = theta s / sin(theta); near
 * pi, sin(theta) is small and n comes instead from the symmetric part
 * (R + R^T)/2 - cos(theta) 1 = (1 - cos(theta)) n n^T, its largest column,
 * with the sign of s. */
static void so3_log(const poe_real R[9], poe_real w[3])
{
    const poe_real s[3] = {(R[7] - R[5]) / 2, (R[2] - R[6]) / 2, (R[3] - R[1]) / 2};
    poe_real c = (R[0] + R[4] + R[8] - 1) / 2, t;
    int i, k;
    c = c > 1 ? 1 : (c < -1 ? -1 : c);
    t = ATAN2(norm3(s), c);
    if (c > (poe_real)-0.5) {
        const poe_real f = t < SERIES_BELOW ? 1 / series(coef_A, t * t) : t / SIN(t);
        for (k = 0; k < 3; ++k)
            w[k] = f * s[k];
        return;
    }
    {
        poe_real n[3], nn;
        int big = 0;
        for (i = 1; i < 3; ++i)
            if (R[4 * i] > R[4 * big])
                big = i;
        for (i = 0; i < 3; ++i)
            n[i] = (R[3 * i + big] + R[3 * big + i]) / 2 - (i == big ? c : 0);
        nn = norm3(n);
        if (v3_dot(n, s) < 0)
            nn = -nn;
        for (k = 0; k < 3; ++k)
            w[k] = t * n[k] / nn;
    }
}

poe_status poe_so3_log(const poe_real R[9], poe_real w[3])
{
    poe_transform T;
    int i;
    if (!R || !w)
        return POE_ERR_NULL;
    if (!poei_all_finite(R, 9))
        return POE_ERR_NONFINITE;
    for (i = 0; i < 9; ++i)
        T.R[i / 3][i % 3] = R[i];
    if (!poei_transform_is_rigid(&T)) /* no logarithm (-1 has none: NaN) */
        return POE_ERR_TRANSFORM;
    so3_log(R, w);
    return FINITE_OR_ERR(w, 3);
}

poe_status poe_so3_left_jacobian(const poe_real w[3], poe_real J[9])
{
    poe_real wc[3];
    coefs k;
    if (!w || !J)
        return POE_ERR_NULL;
    if (!poei_all_finite(w, 3))
        return POE_ERR_NONFINITE;
    v3_copy(w, wc);
    k = exp_coefs(norm3(wc));
    skew_poly(wc, 1, k.B, k.C, J);
    return FINITE_OR_ERR(J, 9);
}

poe_status poe_so3_left_jacobian_inv(const poe_real w[3], poe_real Jinv[9])
{
    poe_real wc[3];
    if (!w || !Jinv)
        return POE_ERR_NULL;
    if (!poei_all_finite(w, 3))
        return POE_ERR_NONFINITE;
    v3_copy(w, wc);
    skew_poly(wc, 1, (poe_real)-0.5, coef_Dt(norm3(wc)), Jinv);
    return FINITE_OR_ERR(Jinv, 9); /* it has poles at |w| = 2 pi k */
}

/* exp([xi]) = [exp([w])  J_l(w) v; 0 1] */
poe_status poe_se3_exp(const poe_real S[6], poe_real theta, poe_transform *T)
{
    poe_real w[3], v[3], R[9], Jl[9];
    coefs k;
    int i;
    if (!S || !T)
        return POE_ERR_NULL;
    if (!poei_all_finite(S, 6) || !isfinite(theta))
        return POE_ERR_NONFINITE;
    for (i = 0; i < 3; ++i) {
        w[i] = S[i] * theta;
        v[i] = S[i + 3] * theta;
    }
    k = exp_coefs(norm3(w));
    skew_poly(w, 1, k.A, k.B, R);
    skew_poly(w, 1, k.B, k.C, Jl);
    for (i = 0; i < 3; ++i) {
        T->R[i][0] = R[3 * i];
        T->R[i][1] = R[3 * i + 1];
        T->R[i][2] = R[3 * i + 2];
        T->p[i] = Jl[3 * i] * v[0] + Jl[3 * i + 1] * v[1] + Jl[3 * i + 2] * v[2];
    }
    return poei_transform_finite(T) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_se3_log(const poe_transform *T, poe_real xi[6])
{
    poe_real R[9], w[3], Jinv[9];
    int i;
    if (!T || !xi)
        return POE_ERR_NULL;
    if (!poei_transform_finite(T))
        return POE_ERR_NONFINITE;
    if (!poei_transform_is_rigid(T))
        return POE_ERR_TRANSFORM;
    for (i = 0; i < 9; ++i)
        R[i] = T->R[i / 3][i % 3];
    so3_log(R, w);
    skew_poly(w, 1, (poe_real)-0.5, coef_Dt(norm3(w)), Jinv);
    for (i = 0; i < 3; ++i) {
        xi[i] = w[i];
        xi[i + 3] = Jinv[3 * i] * T->p[0] + Jinv[3 * i + 1] * T->p[1] + Jinv[3 * i + 2] * T->p[2];
    }
    return FINITE_OR_ERR(xi, 6);
}

poe_status poe_se3_mul(const poe_transform *A, const poe_transform *B, poe_transform *AB)
{
    poe_transform C;
    if (!A || !B || !AB)
        return POE_ERR_NULL;
    if (!poei_transform_finite(A) || !poei_transform_finite(B))
        return POE_ERR_NONFINITE;
    tf_mul(A, B, &C);
    *AB = C;
    return poei_transform_finite(&C) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_se3_inv(const poe_transform *T, poe_transform *Tinv)
{
    poe_transform C;
    int i, j;
    if (!T || !Tinv)
        return POE_ERR_NULL;
    if (!poei_transform_finite(T))
        return POE_ERR_NONFINITE;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            C.R[i][j] = T->R[j][i];
    rot_t(T, T->p, C.p);
    for (i = 0; i < 3; ++i)
        C.p[i] = -C.p[i];
    *Tinv = C;
    return poei_transform_finite(&C) ? POE_OK : POE_ERR_NONFINITE;
}

/* The maps below compute into a temporary so that out may alias an input. */
static poe_status check_tf_vec(const poe_transform *T, const poe_real X[6], const poe_real *out)
{
    if (!T || !X || !out)
        return POE_ERR_NULL;
    return poei_transform_finite(T) && poei_all_finite(X, 6) ? POE_OK : POE_ERR_NONFINITE;
}

static poe_status check_vec_vec(const poe_real V[6], const poe_real X[6], const poe_real *out)
{
    if (!V || !X || !out)
        return POE_ERR_NULL;
    return poei_all_finite(V, 6) && poei_all_finite(X, 6) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_se3_Ad(const poe_transform *T, const poe_real V[6], poe_real out[6])
{
    poe_real r[6];
    const poe_status s = check_tf_vec(T, V, out);
    if (s != POE_OK)
        return s;
    twist_Ad(T, V, r);
    v6_copy(r, out);
    return FINITE_OR_ERR(out, 6);
}

poe_status poe_se3_Ad_inv(const poe_transform *T, const poe_real V[6], poe_real out[6])
{
    poe_real r[6];
    const poe_status s = check_tf_vec(T, V, out);
    if (s != POE_OK)
        return s;
    twist_Ad_inv(T, V, r);
    v6_copy(r, out);
    return FINITE_OR_ERR(out, 6);
}

poe_status poe_se3_Ad_dual(const poe_transform *T, const poe_real F[6], poe_real out[6])
{
    poe_real r[6];
    const poe_status s = check_tf_vec(T, F, out);
    if (s != POE_OK)
        return s;
    wrench_to_child(T, F, r);
    v6_copy(r, out);
    return FINITE_OR_ERR(out, 6);
}

poe_status poe_se3_ad(const poe_real V[6], const poe_real X[6], poe_real out[6])
{
    poe_real r[6];
    const poe_status s = check_vec_vec(V, X, out);
    if (s != POE_OK)
        return s;
    twist_ad(V, X, r);
    v6_copy(r, out);
    return FINITE_OR_ERR(out, 6);
}

poe_status poe_se3_ad_dual(const poe_real V[6], const poe_real F[6], poe_real out[6])
{
    poe_real r[6];
    int k;
    const poe_status s = check_vec_vec(V, F, out);
    if (s != POE_OK)
        return s;
    wrench_cross(V, F, r); /* ad*_V F = -(V x* F) */
    for (k = 0; k < 6; ++k)
        out[k] = -r[k];
    return FINITE_OR_ERR(out, 6);
}

/* Writes the 3x3 block B at row r0, column c0 of the 6x6 A. */
static void put_block(poe_real A[36], int r0, int c0, const poe_real B[9])
{
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            A[6 * (r0 + i) + c0 + j] = B[3 * i + j];
}

/* A 6x6 [P 0; Q P] */
static void block_lower(const poe_real P[9], const poe_real Q[9], poe_real A[36])
{
    int k;
    for (k = 0; k < 36; ++k)
        A[k] = 0;
    put_block(A, 0, 0, P);
    put_block(A, 3, 0, Q);
    put_block(A, 3, 3, P);
}

/* Ad_T = [R 0; [p] R  R] */
poe_status poe_se3_Ad_matrix(const poe_transform *T, poe_real A[36])
{
    poe_real R[9], P[9], PR[9];
    int i;
    if (!T || !A)
        return POE_ERR_NULL;
    if (!poei_transform_finite(T))
        return POE_ERR_NONFINITE;
    for (i = 0; i < 9; ++i)
        R[i] = T->R[i / 3][i % 3];
    skew(T->p, P);
    mat3_mul(P, R, PR);
    block_lower(R, PR, A);
    return FINITE_OR_ERR(A, 36);
}

/* ad_V = [[w] 0; [v] [w]] */
poe_status poe_se3_ad_matrix(const poe_real V[6], poe_real A[36])
{
    poe_real W[9], U[9];
    if (!V || !A)
        return POE_ERR_NULL;
    if (!poei_all_finite(V, 6))
        return POE_ERR_NONFINITE;
    skew(V, W);
    skew(V + 3, U);
    block_lower(W, U, A);
    return FINITE_OR_ERR(A, 36);
}

/* Q(w, v) of Barfoot eq. 7.86c, the coupling block of the SE(3) left
 * Jacobian: Q = 1/2 V + C (WV + VW + WVW) + E (WWV + VWW - 3 WVW)
 *             + F (WVWW + WWVW),  W = [w], V = [v]. */
static void se3_Q(const poe_real w[3], const poe_real v[3], poe_real Q[9])
{
    poe_real W[9], V[9], WV[9], VW[9], WW[9], WVW[9], T1[9];
    const poe_real t = norm3(w);
    poe_real C, E, F;
    int k;
    if (t < SERIES_BELOW) {
        const poe_real x = t * t;
        C = series(coef_C, x);
        E = series(coef_E, x);
        F = series(coef_F, x);
    } else {
        const poe_real s = SIN(t), c = COS(t), t2 = t * t;
        C = (t - s) / (t2 * t);
        E = (t2 + 2 * c - 2) / (2 * t2 * t2);
        F = (2 * t - 3 * s + t * c) / (2 * t2 * t2 * t);
    }
    skew(w, W);
    skew(v, V);
    mat3_mul(W, V, WV);
    mat3_mul(V, W, VW);
    mat3_mul(W, W, WW);
    mat3_mul(WV, W, WVW);
    for (k = 0; k < 9; ++k)
        Q[k] = V[k] / 2 + C * (WV[k] + VW[k] + WVW[k]) - 3 * E * WVW[k];
    mat3_mul(WW, V, T1);
    mat3_add_scaled(Q, E, T1);
    mat3_mul(V, WW, T1);
    mat3_add_scaled(Q, E, T1);
    mat3_mul(WVW, W, T1);
    mat3_add_scaled(Q, F, T1);
    mat3_mul(W, WVW, T1);
    mat3_add_scaled(Q, F, T1);
}

/* In (w, v) order J_l = [J 0; Q J] (Barfoot writes (v, w): [J Q; 0 J]). */
poe_status poe_se3_left_jacobian(const poe_real xi[6], poe_real J[36])
{
    poe_real w[3], v[3], Jw[9], Q[9];
    coefs k;
    if (!xi || !J)
        return POE_ERR_NULL;
    if (!poei_all_finite(xi, 6))
        return POE_ERR_NONFINITE;
    v3_copy(xi, w);
    v3_copy(xi + 3, v);
    k = exp_coefs(norm3(w));
    skew_poly(w, 1, k.B, k.C, Jw);
    se3_Q(w, v, Q);
    block_lower(Jw, Q, J);
    return FINITE_OR_ERR(J, 36);
}

/* J_l^-1 = [J^-1 0; -J^-1 Q J^-1  J^-1] */
poe_status poe_se3_left_jacobian_inv(const poe_real xi[6], poe_real Jinv[36])
{
    poe_real w[3], v[3], Ji[9], Q[9], T1[9], T2[9];
    int i;
    if (!xi || !Jinv)
        return POE_ERR_NULL;
    if (!poei_all_finite(xi, 6))
        return POE_ERR_NONFINITE;
    v3_copy(xi, w);
    v3_copy(xi + 3, v);
    skew_poly(w, 1, (poe_real)-0.5, coef_Dt(norm3(w)), Ji);
    se3_Q(w, v, Q);
    mat3_mul(Ji, Q, T1);
    mat3_mul(T1, Ji, T2);
    for (i = 0; i < 9; ++i)
        T2[i] = -T2[i];
    block_lower(Ji, T2, Jinv);
    return FINITE_OR_ERR(Jinv, 36);
}
