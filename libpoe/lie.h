/* lie.h - internal inline kernels on R^3, SO(3), SE(3) and spatial vectors
 * (the tolerances, checks and shared functions are in internal.h). Not
 * installed. Outputs never alias inputs (the restrict qualifiers say so to
 * the compiler, which can then keep operands in registers).
 * Twists are (w, v), wrenches (n, f); see poe/se3.h for the conventions. */
#ifndef POEI_LIE_H
#define POEI_LIE_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include "poe/config.h"
#include "poe/data.h"
#include "poe/model.h"

/* libm in the precision of poe_real (<tgmath.h> would also do this, but it
 * pulls in <complex.h>, whose macro I clashes with inertia fields). */
#ifdef POE_FLOAT
#define SIN(x) sinf(x)
#define COS(x) cosf(x)
#define SQRT(x) sqrtf(x)
#define FABS(x) fabsf(x)
#define FMAX(x, y) fmaxf(x, y)
#define ATAN2(y, x) atan2f(y, x)
#define TANH(x) tanhf(x)
#else
#define SIN(x) sin(x)
#define COS(x) cos(x)
#define SQRT(x) sqrt(x)
#define FABS(x) fabs(x)
#define FMAX(x, y) fmax(x, y)
#define ATAN2(y, x) atan2(y, x)
#define TANH(x) tanh(x)
#endif

/* Index of (r, c) in a packed symmetric 3x3 (xx, xy, xz, yy, yz, zz). */
static const int SYM[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

static inline poe_real v3_dot(const poe_real a[3], const poe_real b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void v3_copy(const poe_real a[3], poe_real out[3])
{
    out[0] = a[0];
    out[1] = a[1];
    out[2] = a[2];
}

/* out = a x b */
static inline void v3_cross(const poe_real *restrict a, const poe_real *restrict b,
                            poe_real *restrict out)
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* out += a x b */
static inline void v3_cross_add(const poe_real *restrict a, const poe_real *restrict b,
                                poe_real *restrict out)
{
    out[0] += a[1] * b[2] - a[2] * b[1];
    out[1] += a[2] * b[0] - a[0] * b[2];
    out[2] += a[0] * b[1] - a[1] * b[0];
}

/* out = R a */
static inline void rot(const poe_transform *restrict T, const poe_real *restrict a,
                       poe_real *restrict out)
{
    out[0] = T->R[0][0] * a[0] + T->R[0][1] * a[1] + T->R[0][2] * a[2];
    out[1] = T->R[1][0] * a[0] + T->R[1][1] * a[1] + T->R[1][2] * a[2];
    out[2] = T->R[2][0] * a[0] + T->R[2][1] * a[1] + T->R[2][2] * a[2];
}

/* out = R^T a */
static inline void rot_t(const poe_transform *restrict T, const poe_real *restrict a,
                         poe_real *restrict out)
{
    out[0] = T->R[0][0] * a[0] + T->R[1][0] * a[1] + T->R[2][0] * a[2];
    out[1] = T->R[0][1] * a[0] + T->R[1][1] * a[1] + T->R[2][1] * a[2];
    out[2] = T->R[0][2] * a[0] + T->R[1][2] * a[1] + T->R[2][2] * a[2];
}

static inline void tf_identity(poe_transform *T)
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j)
            T->R[i][j] = (poe_real)(i == j);
        T->p[i] = 0;
    }
}

/* C = A B (C must not alias A or B) */
static inline void tf_mul(const poe_transform *restrict A, const poe_transform *restrict B,
                          poe_transform *restrict C)
{
    const poe_real(*b)[3] = B->R;
    int i;
    for (i = 0; i < 3; ++i) {
        const poe_real a0 = A->R[i][0], a1 = A->R[i][1], a2 = A->R[i][2];
        C->R[i][0] = a0 * b[0][0] + a1 * b[1][0] + a2 * b[2][0];
        C->R[i][1] = a0 * b[0][1] + a1 * b[1][1] + a2 * b[2][1];
        C->R[i][2] = a0 * b[0][2] + a1 * b[1][2] + a2 * b[2][2];
        C->p[i] = a0 * B->p[0] + a1 * B->p[1] + a2 * B->p[2] + A->p[i];
    }
}

/* T = exp([S] q), given s = sin q and c = cos q, for a unit screw S = (w, v),
 * |w| = 1 or w = 0 (paper,
 * section 2.1; Lynch & Park eq. 3.51 and 3.88):
 *   R = 1 + sin q [w] + (1 - cos q) [w]^2,
 *   p = (q 1 + (1 - cos q) [w] + (q - sin q) [w]^2) v.
 * With w = 0 it reduces to R = 1, p = q v: one formula for revolute and
 * prismatic joints. */
static inline void screw_exp(const poe_real S[6], poe_real q, poe_real s, poe_real c,
                             poe_transform *T)
{
    const poe_real *w = S, *v = S + 3;
    const poe_real c1 = 1 - c, qs = q - s;
    const poe_real ww = v3_dot(w, w); /* [w]^2 = w w^T - |w|^2 1 */
    poe_real wv[3], wwv[3];
    int k;
    T->R[0][0] = 1 + c1 * (w[0] * w[0] - ww);
    T->R[1][1] = 1 + c1 * (w[1] * w[1] - ww);
    T->R[2][2] = 1 + c1 * (w[2] * w[2] - ww);
    T->R[0][1] = c1 * w[0] * w[1] - s * w[2];
    T->R[1][0] = c1 * w[0] * w[1] + s * w[2];
    T->R[0][2] = c1 * w[0] * w[2] + s * w[1];
    T->R[2][0] = c1 * w[0] * w[2] - s * w[1];
    T->R[1][2] = c1 * w[1] * w[2] - s * w[0];
    T->R[2][1] = c1 * w[1] * w[2] + s * w[0];
    v3_cross(w, v, wv);
    v3_cross(w, wv, wwv);
    for (k = 0; k < 3; ++k)
        T->p[k] = q * v[k] + c1 * wv[k] + qs * wwv[k];
}

/* Joint kinds: most joints of real robots turn about a coordinate axis of
 * their frame (S = (+-e_k, 0), kind k = 0, 1, 2), which the kernels below
 * exploit; prismatic joints (S = (0, v)) only translate. */
enum { JOINT_PRISMATIC = -2, JOINT_SCREW = -1 };

static inline int joint_kind(const poe_real S[6])
{
    const poe_real *w = S, *v = S + 3;
    /* the tests of v first: for a revolute joint v = 0 is three, and then
     * each component of w is tested at most once */
    if (v[0] != 0 || v[1] != 0 || v[2] != 0)
        return w[0] == 0 && w[1] == 0 && w[2] == 0 ? JOINT_PRISMATIC : JOINT_SCREW;
    if (w[1] == 0 && w[2] == 0)
        return w[0] == 0 ? JOINT_PRISMATIC : 0;
    if (w[0] != 0)
        return JOINT_SCREW;
    return w[2] == 0 ? 1 : w[1] == 0 ? 2 : JOINT_SCREW;
}

/* R = R_M with its columns a, b = k+1, k+2 (cyclic) turned by the angle
 * whose cosine is c and sine s: R_M Rot_k. */
static inline void turn_columns(const poe_real (*restrict RM)[3], int k, poe_real c, poe_real s,
                                poe_real (*restrict R)[3])
{
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    int i;
    for (i = 0; i < 3; ++i) {
        const poe_real ma = RM[i][a], mb = RM[i][b];
        R[i][k] = RM[i][k];
        R[i][a] = c * ma + s * mb;
        R[i][b] = c * mb - s * ma;
    }
}

/* T_{parent,i}(q) = M exp([S] q) for a joint of the given kind, given
 * sq = sin q and cq = cos q: about +-e_k, exp([S] q) is a plane rotation of
 * two columns of M; a prismatic joint translates M by R_M v q. Both give
 * what screw_exp and tf_mul would, with a fifth of the arithmetic. */
static inline void joint_transform_sc(const poe_transform *restrict M, const poe_real S[6],
                                      int kind, poe_real q, poe_real sq, poe_real cq,
                                      poe_transform *restrict T)
{
    const poe_real *v = S + 3;
    int i;
    if (kind == JOINT_PRISMATIC) { /* R = R_M, p = p_M + R_M v q */
        *T = *M;
        for (i = 0; i < 3; ++i)
            T->p[i] += (M->R[i][0] * v[0] + M->R[i][1] * v[1] + M->R[i][2] * v[2]) * q;
        return;
    }
    if (kind >= 0) {
        turn_columns(M->R, kind, cq, S[kind] * sq, T->R);
        for (i = 0; i < 3; ++i)
            T->p[i] = M->p[i];
        return;
    }
    {
        poe_transform E;
        screw_exp(S, q, sq, cq, &E);
        tf_mul(M, &E, T);
    }
}

/* out = Ad_T V = (R w, p x R w + R v) */
static inline void twist_Ad(const poe_transform *restrict T, const poe_real *restrict V,
                            poe_real *restrict out)
{
    rot(T, V, out);
    rot(T, V + 3, out + 3);
    v3_cross_add(T->p, out, out + 3);
}

/* The bits of x shifted past its sign: 0 if and only if x == 0 (+0 or -0).
 * rotation_is_identity ORs six of them: one test and branch, not six. */
#ifdef POE_FLOAT
typedef uint32_t real_bits;
#else
typedef uint64_t real_bits;
#endif
static inline real_bits nonzero_bits(poe_real x)
{
    real_bits u;
    memcpy(&u, &x, sizeof u);
    return u << 1;
}

static inline int rotation_is_identity(const poe_real (*R)[3])
{
    return R[0][0] == 1 && R[1][1] == 1 && R[2][2] == 1 &&
           (nonzero_bits(R[0][1]) | nonzero_bits(R[0][2]) | nonzero_bits(R[1][0]) |
            nonzero_bits(R[1][2]) | nonzero_bits(R[2][0]) | nonzero_bits(R[2][1])) == 0;
}

/* X = A (Rot_k, p): the columns of R_A turned as by turn_columns, and
 * R_A p + p_A. */
static inline void tf_mul_turn(const poe_transform *restrict A, const poe_real p[3], int k,
                               poe_real c, poe_real s, poe_transform *restrict X)
{
    int r;
    turn_columns(A->R, k, c, s, X->R);
    for (r = 0; r < 3; ++r)
        X->p[r] = A->R[r][0] * p[0] + A->R[r][1] * p[1] + A->R[r][2] * p[2] + A->p[r];
}

/* How the steps of a joint specialize: 2 k + 1 for a joint about +-e_k
 * whose frame has no rotation of its own (R_M = 1, most URDF joints:
 * T_{p,i} = (Rot_k(q), p_M)), 2 k about +-e_k otherwise, JOINT_CODE_SCREW
 * for any other screw. */
enum { JOINT_CODE_SCREW = 6 };

static inline int joint_code(int kind, const poe_transform *M)
{
    return kind < 0 ? JOINT_CODE_SCREW : 2 * kind + rotation_is_identity(M->R);
}

/* R = Rot_k, the rotation about e_k of cosine c and sine s (turn_columns
 * of the identity). */
static inline void rotation_axis(int k, poe_real c, poe_real s, poe_real (*restrict R)[3])
{
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    R[k][k] = 1;
    R[k][a] = R[k][b] = R[a][k] = R[b][k] = 0;
    R[a][a] = R[b][b] = c;
    R[b][a] = s;
    R[a][b] = -s;
}

/* T_{parent,i}(q) = M Rot_k(q) for a joint about +-e_k, given c = cos q
 * and s = sin (+-q) (turn: R_M = 1, so that T = (Rot_k, p_M)). */
static inline void joint_transform_axis(const poe_transform *restrict M, int k, int turn,
                                        poe_real c, poe_real s, poe_transform *restrict T)
{
    if (turn)
        rotation_axis(k, c, s, T->R);
    else
        turn_columns(M->R, k, c, s, T->R);
    T->p[0] = M->p[0];
    T->p[1] = M->p[1];
    T->p[2] = M->p[2];
}

/* joint_pose for a joint about S_k e_k (turn: R_M = 1), sq = sin q and
 * cq = cos q; k and turn are constants where it is inlined (joint_pose's
 * switch), so that the columns a and b are fixed registers. */
static inline void joint_pose_axis(const poe_model *m, poe_data *d, int i, int k, int turn,
                                   poe_real sq, poe_real cq)
{
    const int p = m->parent[i];
    const poe_transform *M = &m->M[i];
    const poe_real sk = m->S[i][k], s = sk * sq;
    poe_transform *T = &d->T[i], *X = &d->X[i];
    poe_real *si = d->s[i];
    joint_transform_axis(M, k, turn, cq, s, T);
    if (p < 0)
        *X = *T;
    else if (turn)
        tf_mul_turn(&d->X[p], M->p, k, cq, s, X);
    else
        tf_mul(&d->X[p], T, X);
    si[0] = sk * X->R[0][k];
    si[1] = sk * X->R[1][k];
    si[2] = sk * X->R[2][k];
    v3_cross(X->p, si, si + 3);
}

/* Forward kinematics of joint i, its parent's done: d->T[i] = M_i exp([S_i] q),
 * d->X[i] = T_{0,i} and d->s[i] = Ad_{X_i} S_i. With R_M = 1 about +-e_k, R_{0,i} = R_{0,p} Rot_k(q) is a plane rotation
 * of two columns of R_{0,p}. */
static inline void joint_pose(const poe_model *m, poe_data *d, int i, poe_real q)
{
    const poe_real sq = SIN(q), cq = COS(q); /* first, before the branches: one sincos */
    const int p = m->parent[i], kind = joint_kind(m->S[i]);
    poe_transform *T = &d->T[i], *X = &d->X[i];
    switch (joint_code(kind, &m->M[i])) { /* axis and turn as constants */
    case 0: joint_pose_axis(m, d, i, 0, 0, sq, cq); return;
    case 1: joint_pose_axis(m, d, i, 0, 1, sq, cq); return;
    case 2: joint_pose_axis(m, d, i, 1, 0, sq, cq); return;
    case 3: joint_pose_axis(m, d, i, 1, 1, sq, cq); return;
    case 4: joint_pose_axis(m, d, i, 2, 0, sq, cq); return;
    case 5: joint_pose_axis(m, d, i, 2, 1, sq, cq); return;
    default: break;
    }
    joint_transform_sc(&m->M[i], m->S[i], kind, q, sq, cq, T);
    if (p < 0)
        *X = *T;
    else
        tf_mul(&d->X[p], T, X);
    twist_Ad(X, m->S[i], d->s[i]);
}

/* out = Ad_{T^-1} V = (R^T w, R^T (v - p x w)) */
static inline void twist_Ad_inv(const poe_transform *restrict T, const poe_real *restrict V,
                                poe_real *restrict out)
{
    poe_real u[3];
    v3_cross(V, T->p, u); /* -p x w */
    u[0] += V[3];
    u[1] += V[4];
    u[2] += V[5];
    rot_t(T, V, out);
    rot_t(T, u, out + 3);
}

/* out = ad_V X = [V, X] = (w x xw, w x xv + v x xw) */
static inline void twist_ad(const poe_real *restrict V, const poe_real *restrict X,
                            poe_real *restrict out)
{
    v3_cross(V, X, out);
    v3_cross(V, X + 3, out + 3);
    v3_cross_add(V + 3, X, out + 3);
}

/* out = (Ad_{T^-1})^T F: a wrench in T's child frame expressed in its parent
 * frame, (R n + p x R f, R f). */
static inline void wrench_to_parent(const poe_transform *restrict T, const poe_real *restrict F,
                                    poe_real *restrict out)
{
    rot(T, F, out);
    rot(T, F + 3, out + 3);
    v3_cross_add(T->p, out + 3, out);
}

/* out = (Ad_{T^-1})^T F for T = (Rot_k, p), Rot_k of cosine c and sine s
 * (rotation_axis), as wrench_to_parent. */
static inline void wrench_to_parent_turn(int k, poe_real c, poe_real s,
                                         const poe_real *restrict p, const poe_real *restrict F,
                                         poe_real *restrict out)
{
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    out[k] = F[k];
    out[a] = c * F[a] - s * F[b];
    out[b] = s * F[a] + c * F[b];
    out[3 + k] = F[3 + k];
    out[3 + a] = c * F[3 + a] - s * F[3 + b];
    out[3 + b] = s * F[3 + a] + c * F[3 + b];
    v3_cross_add(p, out + 3, out);
}

/* wrench_to_parent for T = T_{parent,i} of a joint of the given code
 * (joint_code): for a turn (R_M = 1), T = (Rot_k, p) with the cosine T_aa
 * and sine T_ba, a, b = k+1, k+2 (cyclic). */
static inline void wrench_to_parent_coded(int code, const poe_transform *restrict T,
                                          const poe_real *restrict F, poe_real *restrict out)
{
    switch (code) {
    case 1: wrench_to_parent_turn(0, T->R[1][1], T->R[2][1], T->p, F, out); return;
    case 3: wrench_to_parent_turn(1, T->R[2][2], T->R[0][2], T->p, F, out); return;
    case 5: wrench_to_parent_turn(2, T->R[0][0], T->R[1][0], T->p, F, out); return;
    default: wrench_to_parent(T, F, out); return;
    }
}

/* out = (Ad_T)^T F = (R^T (n - p x f), R^T f): a wrench in T's parent frame
 * expressed in its child frame. */
static inline void wrench_to_child(const poe_transform *restrict T, const poe_real *restrict F,
                                   poe_real *restrict out)
{
    poe_real u[3];
    v3_cross(F + 3, T->p, u); /* -p x f */
    u[0] += F[0];
    u[1] += F[1];
    u[2] += F[2];
    rot_t(T, u, out);
    rot_t(T, F + 3, out + 3);
}

/* out = V x* F = -ad*_V F = (w x n + v x f, w x f): Featherstone's
 * cross-star, the rate of change of a body-fixed wrench. */
static inline void wrench_cross(const poe_real *restrict V, const poe_real *restrict F,
                                poe_real *restrict out)
{
    v3_cross(V, F, out);
    v3_cross_add(V + 3, F + 3, out);
    v3_cross(V, F + 3, out + 3);
}

/* out = I a for a packed symmetric I */
static inline void sym_apply(const poe_real *restrict I, const poe_real *restrict a,
                             poe_real *restrict out)
{
    out[0] = I[0] * a[0] + I[1] * a[1] + I[2] * a[2];
    out[1] = I[1] * a[0] + I[3] * a[1] + I[4] * a[2];
    out[2] = I[2] * a[0] + I[4] * a[1] + I[5] * a[2];
}

/* out = G V = (I w + h x v, m v - h x w) */
static inline void inertia_apply(const poe_inertia *restrict G, const poe_real *restrict V,
                                 poe_real *restrict out)
{
    const poe_real *w = V, *v = V + 3;
    sym_apply(G->I, w, out);
    v3_cross_add(G->h, v, out);
    out[3] = G->m * v[0];
    out[4] = G->m * v[1];
    out[5] = G->m * v[2];
    v3_cross_add(w, G->h, out + 3);
}

/* I += s (-[a][b] - [b][a]) = s (2 (a.b) 1 - a b^T - b a^T), I packed */
static inline void sym_cross_cross(const poe_real a[3], const poe_real b[3], poe_real s,
                                   poe_real I[6])
{
    const poe_real ab2 = 2 * v3_dot(a, b);
    I[0] += s * (ab2 - 2 * a[0] * b[0]);
    I[3] += s * (ab2 - 2 * a[1] * b[1]);
    I[5] += s * (ab2 - 2 * a[2] * b[2]);
    I[1] -= s * (a[0] * b[1] + b[0] * a[1]);
    I[2] -= s * (a[0] * b[2] + b[0] * a[2]);
    I[4] -= s * (a[1] * b[2] + b[1] * a[2]);
}

/* out = R A R^T, A and out packed symmetric (xx, xy, xz, yy, yz, zz) */
static inline void sym_rotate(const poe_transform *restrict T, const poe_real *restrict A,
                              poe_real *restrict out)
{
    const poe_real(*R)[3] = T->R;
    poe_real RA[3][3];
    int i;
    for (i = 0; i < 3; ++i) { /* RA = R A, A symmetric */
        const poe_real r0 = R[i][0], r1 = R[i][1], r2 = R[i][2];
        RA[i][0] = r0 * A[0] + r1 * A[1] + r2 * A[2];
        RA[i][1] = r0 * A[1] + r1 * A[3] + r2 * A[4];
        RA[i][2] = r0 * A[2] + r1 * A[4] + r2 * A[5];
    }
    out[0] = RA[0][0] * R[0][0] + RA[0][1] * R[0][1] + RA[0][2] * R[0][2];
    out[1] = RA[0][0] * R[1][0] + RA[0][1] * R[1][1] + RA[0][2] * R[1][2];
    out[2] = RA[0][0] * R[2][0] + RA[0][1] * R[2][1] + RA[0][2] * R[2][2];
    out[3] = RA[1][0] * R[1][0] + RA[1][1] * R[1][1] + RA[1][2] * R[1][2];
    out[4] = RA[1][0] * R[2][0] + RA[1][1] * R[2][1] + RA[1][2] * R[2][2];
    out[5] = RA[2][0] * R[2][0] + RA[2][1] * R[2][1] + RA[2][2] * R[2][2];
}

/* G (in frame b) expressed in frame a, T = T_{ab} = (R, p):
 * m' = m, h' = R h + m p, I' = R I R^T - [p][R h] - [R h][p] - m [p][p]. */
static inline void inertia_transform(const poe_transform *restrict T,
                                     const poe_inertia *restrict G, poe_inertia *restrict out)
{
    poe_real Rh[3], b[3];
    int k;
    sym_rotate(T, G->I, out->I);
    rot(T, G->h, Rh);
    /* -[p][Rh] - [Rh][p] - m [p][p] = -[p][b] - [b][p] with b = Rh + m p / 2 */
    for (k = 0; k < 3; ++k)
        b[k] = Rh[k] + G->m / 2 * T->p[k];
    sym_cross_cross(T->p, b, 1, out->I);
    out->m = G->m;
    for (k = 0; k < 3; ++k)
        out->h[k] = Rh[k] + G->m * T->p[k];
}

/* P += C (two inertias in one frame: the ten parameters add) */
static inline void inertia_add_to(const poe_inertia *C, poe_inertia *P)
{
    int k;
    P->m += C->m;
    for (k = 0; k < 3; ++k)
        P->h[k] += C->h[k];
    for (k = 0; k < 6; ++k)
        P->I[k] += C->I[k];
}

static inline poe_real v6_dot(const poe_real a[6], const poe_real b[6])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
}

static inline void v6_copy(const poe_real a[6], poe_real out[6])
{
    int k;
    for (k = 0; k < 6; ++k)
        out[k] = a[k];
}

static inline void v6_add(const poe_real a[6], poe_real out[6])
{
    int k;
    for (k = 0; k < 6; ++k)
        out[k] += a[k];
}

#endif
