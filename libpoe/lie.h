/* lie.h - internal inline kernels on R^3, SO(3), SE(3) and spatial vectors.
 * Not installed. No aliasing between inputs and outputs unless stated.
 * Twists are (w, v), wrenches (n, f); see poe/se3.h for the conventions. */
#ifndef POE_LIE_H
#define POE_LIE_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include "poe/config.h"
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
#define POE_EPS FLT_EPSILON
#define POE_TOL_UNIT 1e-5f /* |axis| - 1, R^T R - 1 */
#else
#define SIN(x) sin(x)
#define COS(x) cos(x)
#define SQRT(x) sqrt(x)
#define FABS(x) fabs(x)
#define FMAX(x, y) fmax(x, y)
#define ATAN2(y, x) atan2(y, x)
#define TANH(x) tanh(x)
#define POE_EPS DBL_EPSILON
#define POE_TOL_UNIT 1e-9
#endif

/* Index of (r, c) in a packed symmetric 3x3 (xx, xy, xz, yy, yz, zz). */
static const int SYM[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

static inline poe_real v3_dot(const poe_real a[3], const poe_real b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* out = a x b */
static inline void v3_cross(const poe_real a[3], const poe_real b[3], poe_real out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* out += a x b */
static inline void v3_cross_add(const poe_real a[3], const poe_real b[3], poe_real out[3])
{
    out[0] += a[1] * b[2] - a[2] * b[1];
    out[1] += a[2] * b[0] - a[0] * b[2];
    out[2] += a[0] * b[1] - a[1] * b[0];
}

/* out = R a */
static inline void rot(const poe_transform *T, const poe_real a[3], poe_real out[3])
{
    out[0] = T->R[0][0] * a[0] + T->R[0][1] * a[1] + T->R[0][2] * a[2];
    out[1] = T->R[1][0] * a[0] + T->R[1][1] * a[1] + T->R[1][2] * a[2];
    out[2] = T->R[2][0] * a[0] + T->R[2][1] * a[1] + T->R[2][2] * a[2];
}

/* out = R^T a */
static inline void rot_t(const poe_transform *T, const poe_real a[3], poe_real out[3])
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

/* C = A B */
static inline void tf_mul(const poe_transform *A, const poe_transform *B, poe_transform *C)
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j)
            C->R[i][j] = A->R[i][0] * B->R[0][j] + A->R[i][1] * B->R[1][j] +
                         A->R[i][2] * B->R[2][j];
        C->p[i] = A->R[i][0] * B->p[0] + A->R[i][1] * B->p[1] + A->R[i][2] * B->p[2] + A->p[i];
    }
}

static inline int tf_finite(const poe_transform *T)
{
    int i;
    for (i = 0; i < 3; ++i)
        if (!isfinite(T->R[i][0]) || !isfinite(T->R[i][1]) || !isfinite(T->R[i][2]) ||
            !isfinite(T->p[i]))
            return 0;
    return 1;
}

/* T = exp([S] q) for a unit screw S = (w, v), |w| = 1 or w = 0 (paper,
 * section 2.1; Lynch & Park eq. 3.51 and 3.88):
 *   R = 1 + sin q [w] + (1 - cos q) [w]^2,
 *   p = (q 1 + (1 - cos q) [w] + (q - sin q) [w]^2) v.
 * With w = 0 it reduces to R = 1, p = q v: one formula for revolute and
 * prismatic joints. */
static inline void screw_exp(const poe_real S[6], poe_real q, poe_transform *T)
{
    const poe_real *w = S, *v = S + 3;
    const poe_real s = SIN(q), c1 = 1 - COS(q), qs = q - s;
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

/* T_{parent,i}(q) = M exp([S] q) */
static inline void joint_transform(const poe_transform *M, const poe_real S[6], poe_real q,
                                   poe_transform *T)
{
    poe_transform E;
    screw_exp(S, q, &E);
    tf_mul(M, &E, T);
}

/* out = Ad_T V = (R w, p x R w + R v) */
static inline void twist_Ad(const poe_transform *T, const poe_real V[6], poe_real out[6])
{
    rot(T, V, out);
    rot(T, V + 3, out + 3);
    v3_cross_add(T->p, out, out + 3);
}

/* out = Ad_{T^-1} V = (R^T w, R^T (v - p x w)) */
static inline void twist_Ad_inv(const poe_transform *T, const poe_real V[6], poe_real out[6])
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
static inline void twist_ad(const poe_real V[6], const poe_real X[6], poe_real out[6])
{
    v3_cross(V, X, out);
    v3_cross(V, X + 3, out + 3);
    v3_cross_add(V + 3, X, out + 3);
}

/* out = (Ad_{T^-1})^T F: a wrench in T's child frame expressed in its parent
 * frame, (R n + p x R f, R f). */
static inline void wrench_to_parent(const poe_transform *T, const poe_real F[6], poe_real out[6])
{
    rot(T, F, out);
    rot(T, F + 3, out + 3);
    v3_cross_add(T->p, out + 3, out);
}

/* out = (Ad_T)^T F = (R^T (n - p x f), R^T f): a wrench in T's parent frame
 * expressed in its child frame. */
static inline void wrench_to_child(const poe_transform *T, const poe_real F[6], poe_real out[6])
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
static inline void wrench_cross(const poe_real V[6], const poe_real F[6], poe_real out[6])
{
    v3_cross(V, F, out);
    v3_cross_add(V + 3, F + 3, out);
    v3_cross(V, F + 3, out + 3);
}

/* out = I a for a packed symmetric I */
static inline void sym_apply(const poe_real I[6], const poe_real a[3], poe_real out[3])
{
    out[0] = I[0] * a[0] + I[1] * a[1] + I[2] * a[2];
    out[1] = I[1] * a[0] + I[3] * a[1] + I[4] * a[2];
    out[2] = I[2] * a[0] + I[4] * a[1] + I[5] * a[2];
}

/* out = G V = (I w + h x v, m v - h x w) */
static inline void inertia_apply(const poe_inertia *G, const poe_real V[6], poe_real out[6])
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

/* out = R A R^T, A and out packed symmetric */
static inline void sym_rotate(const poe_transform *T, const poe_real A[6], poe_real out[6])
{
    poe_real RA[3][3];
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            RA[i][j] = T->R[i][0] * A[SYM[0][j]] + T->R[i][1] * A[SYM[1][j]] +
                       T->R[i][2] * A[SYM[2][j]];
    for (i = 0; i < 3; ++i)
        for (j = i; j < 3; ++j)
            out[SYM[i][j]] = RA[i][0] * T->R[j][0] + RA[i][1] * T->R[j][1] + RA[i][2] * T->R[j][2];
}

/* G (in frame b) expressed in frame a, T = T_{ab} = (R, p):
 * m' = m, h' = R h + m p, I' = R I R^T - [p][R h] - [R h][p] - m [p][p]. */
static inline void inertia_transform(const poe_transform *T, const poe_inertia *G,
                                     poe_inertia *out)
{
    poe_real Rh[3];
    int k;
    sym_rotate(T, G->I, out->I);
    rot(T, G->h, Rh);
    sym_cross_cross(T->p, Rh, 1, out->I);
    sym_cross_cross(T->p, T->p, G->m / 2, out->I);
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

static inline int all_finite(const poe_real *x, int count)
{
    int k;
    for (k = 0; k < count; ++k)
        if (!isfinite(x[k]))
            return 0;
    return 1;
}

/* The checks every algorithm makes on entry: the sizes and the tree, cheap
 * enough for each call (the numbers are poe_model_validate()'s job). */
static inline poe_status model_check_topology(const poe_model *m)
{
    int i;
    if (m->n < 1 || m->n > POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    for (i = 0; i < m->n; ++i)
        if (m->parent[i] < -1 || m->parent[i] >= i)
            return POE_ERR_PARENT;
    return POE_OK;
}

#endif
