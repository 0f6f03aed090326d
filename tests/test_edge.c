/* Numerical edge cases: log at and near pi (and of matrices that are no
 * rotation), zero-length links, massless intermediate links,
 * prismatic-only chains, the POE_MAX_JOINTS limit and one over it,
 * singular and near-singular mass matrices, huge and tiny magnitudes, and
 * NaN or Inf in every input of every public function (a status, never a
 * result).
 *
 * The references are independent of the code under test: closed forms
 * (prismatic chains), the mass matrix assembled from point Jacobians,
 * M = sum_k J_vk^T m_k J_vk + J_wk^T I_k J_wk, and identities (ABA undoes
 * RNEA; scaling mass, length and time by powers of two scales the torques
 * exactly). */
#include <float.h>
#include <string.h>
#include "models.h"

#ifdef POE_FLOAT
#define REAL_EPS FLT_EPSILON
#define REAL_MAX FLT_MAX
#else
#define REAL_EPS DBL_EPSILON
#define REAL_MAX DBL_MAX
#endif

#define N POE_MAX_JOINTS
#define PI 3.14159265358979323846

static poe_data data;
static poe_model m;
static poe_real M1[N * N], M2[N * N], M3[N * N];

static void transform(const poe_real R[9], double x, double y, double z, poe_transform *T)
{
    int k;
    for (k = 0; k < 9; ++k)
        T->R[k / 3][k % 3] = R ? R[k] : (poe_real)(k % 4 == 0);
    T->p[0] = (poe_real)x, T->p[1] = (poe_real)y, T->p[2] = (poe_real)z;
}

static void inertia(double mass, double cx, double cy, double cz, double a, double b, double c,
                    poe_inertia *G)
{
    poe_transform C;
    const poe_real Ic[6] = {(poe_real)a, 0, 0, (poe_real)b, 0, (poe_real)c};
    transform(NULL, cx, cy, cz, &C);
    check_status(poe_inertia_from_com((poe_real)mass, &C, Ic, G), POE_OK, "test inertia");
}

/* ------------------------------------------------------------ log at pi */

static void check_log_at(const poe_real R[9], const double want[3], double tol, const char *what)
{
    poe_real w[3], E[9];
    double t, dot;
    char msg[160];
    check_status(poe_so3_log(R, w), POE_OK, what);
    t = sqrt((double)(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
    check_true(t <= PI + tol, "%s: |log R| = %.17g above pi", what, t);
    poe_so3_exp(w, E);
    snprintf(msg, sizeof msg, "%s: exp(log(R)) = R", what);
    check_near_r(msg, E, R, 9, tol);
    if (want) {
        const double tw = sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]);
        dot = ((double)w[0] * want[0] + (double)w[1] * want[1] + (double)w[2] * want[2]) / tw;
        check_true(fabs(t - tw) <= tol && fabs(fabs(dot) - tw) <= tol * 10,
                   "%s: log R = %g (%g %g %g), want %g about +-(%g %g %g)", what, t,
                   (double)w[0], (double)w[1], (double)w[2], tw, want[0], want[1], want[2]);
    }
}

/* Half-turns built exactly, R = 2 n n^T - 1: the axis comes back up to
 * sign (both signs are logarithms), the angle is pi. */
static void check_log_exact_pi(void)
{
    static const double axes[][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.48, 0.6, 0.64},
                                     {0, 0.6, 0.8}, {-0.6, 0, 0.8}, {0.8, -0.6, 0},
                                     {0.70710678118654752, 0.70710678118654752, 0},
                                     {0.57735026918962576, 0.57735026918962576, -0.57735026918962576}};
    int a, k;
    for (a = 0; a < (int)(sizeof axes / sizeof axes[0]); ++a) {
        poe_real R[9], xi[6];
        double want[3];
        poe_transform T, E;
        for (k = 0; k < 9; ++k)
            R[k] = (poe_real)(2 * axes[a][k / 3] * axes[a][k % 3] - (k % 4 == 0));
        for (k = 0; k < 3; ++k)
            want[k] = PI * axes[a][k];
        check_log_at(R, want, TOL_ID * 10, "so3_log of an exact half-turn");
        /* se3: translation along and across the axis */
        transform(R, 0.3 + axes[a][0], -0.2, 0.5 * axes[a][2], &T);
        check_status(poe_se3_log(&T, xi), POE_OK, "se3_log of a half-turn");
        poe_se3_exp(xi, 1, &E);
        {
            poe_real a12[12], b12[12];
            for (k = 0; k < 9; ++k)
                a12[k] = E.R[k / 3][k % 3], b12[k] = T.R[k / 3][k % 3];
            for (k = 0; k < 3; ++k)
                a12[9 + k] = E.p[k], b12[9 + k] = T.p[k];
            check_near_r("se3: exp(log(T)) = T at a half-turn", a12, b12, 12, TOL_ID * 10);
        }
    }
}

/* Angles pi - delta, from 1e-2 down to 0 and past pi: while delta is
 * resolvable the logarithm is the rotation vector itself (its sign
 * included); below that, any of the two; above pi it wraps to the other
 * side. */
static void check_log_near_pi(void)
{
    static const double deltas[] = {1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14, 1e-16, 0,
                                    -1e-12, -1e-8, -1e-4, -1e-2};
#ifdef POE_FLOAT
    const double resolvable = 1e-3, tol = 2e-5;
#else
    const double resolvable = 1e-10, tol = 1e-12;
#endif
    static const double n[3] = {0.48, 0.6, 0.64};
    int i, k;
    for (i = 0; i < (int)(sizeof deltas / sizeof deltas[0]); ++i) {
        const double d = deltas[i], angle = PI - d;
        poe_real w[3], R[9];
        double want[3];
        char what[96];
        for (k = 0; k < 3; ++k)
            w[k] = (poe_real)(n[k] * angle);
        poe_so3_exp(w, R);
        /* above pi the same rotation is (2 pi - angle) about -n */
        for (k = 0; k < 3; ++k)
            want[k] = d >= 0 ? n[k] * angle : -n[k] * (PI + d);
        snprintf(what, sizeof what, "so3_log at pi - (%g)", d);
        check_log_at(R, want, tol * (fabs(d) >= resolvable ? 1 : 10), what);
        if (fabs(d) >= resolvable) { /* the sign is determined: compare vectors */
            poe_real back[3], wv[3];
            poe_so3_log(R, back);
            for (k = 0; k < 3; ++k)
                wv[k] = (poe_real)want[k];
            snprintf(what, sizeof what, "so3_log at pi - (%g) = the rotation vector", d);
            check_near_r(what, back, wv, 3, tol / fmax(fabs(d), 1e-3) + tol);
        }
    }
}

/* Matrices that are no rotation have no logarithm (-1: the formula gives
 * NaN); NaN or Inf entries are refused as such. */
static void check_log_refused(void)
{
    static const double bad[][9] = {
        {-1, 0, 0, 0, -1, 0, 0, 0, -1},  /* det -1: a point reflection */
        {1, 0, 0, 0, 1, 0, 0, 0, -1},    /* a mirror */
        {0, 0, 0, 0, 0, 0, 0, 0, 0},
        {2, 0, 0, 0, 2, 0, 0, 0, 2},
        {1, 1e-3, 0, 0, 1, 0, 0, 0, 1},  /* sheared */
    };
    poe_real R[9], w[3], xi[6];
    poe_transform T;
    int a, k;
    for (a = 0; a < (int)(sizeof bad / sizeof bad[0]); ++a) {
        for (k = 0; k < 9; ++k)
            R[k] = (poe_real)bad[a][k];
        check_status(poe_so3_log(R, w), POE_ERR_TRANSFORM, "so3_log of no rotation");
        transform(R, 0, 0, 0, &T);
        check_status(poe_se3_log(&T, xi), POE_ERR_TRANSFORM, "se3_log of no rotation");
    }
}

/* ------------------------------------------ independent mass matrix */

/* M = sum over links of J_v^T m J_v + J_w^T (R Ic R^T) J_w, the Jacobians
 * of each link's centre of mass in the world frame (poe_jacobian). */
static void mass_matrix_by_jacobians(const poe_model *mm, const poe_real *q, double *Mref)
{
    static poe_real J[6 * N];
    const int n = mm->n;
    int i, j, k, a, b;
    for (k = 0; k < n * n; ++k)
        Mref[k] = 0;
    for (k = 0; k < n; ++k) {
        poe_real c[3], Ic[6];
        double Iw[3][3], RI[3][3];
        poe_real(*R)[3];
        if (!(mm->G[k].m > 0))
            continue;
        poe_inertia_com(&mm->G[k], c, Ic);
        check_status(poe_jacobian(mm, &data, q, k, c, POE_FRAME_WORLD, J), POE_OK,
                     "jacobian at a centre of mass");
        R = data.X[k].R;
        for (a = 0; a < 3; ++a) /* Iw = R Ic R^T */
            for (b = 0; b < 3; ++b) {
                static const int S[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
                RI[a][b] = 0;
                for (i = 0; i < 3; ++i)
                    RI[a][b] += (double)R[a][i] * (double)Ic[S[i][b]];
            }
        for (a = 0; a < 3; ++a)
            for (b = 0; b < 3; ++b) {
                Iw[a][b] = 0;
                for (i = 0; i < 3; ++i)
                    Iw[a][b] += RI[a][i] * (double)R[b][i];
            }
        for (i = 0; i < n; ++i)
            for (j = 0; j < n; ++j) {
                double s = 0;
                for (a = 0; a < 3; ++a) {
                    s += (double)mm->G[k].m * (double)J[(3 + a) * n + i] * (double)J[(3 + a) * n + j];
                    for (b = 0; b < 3; ++b)
                        s += (double)J[a * n + i] * Iw[a][b] * (double)J[b * n + j];
                }
                Mref[i * n + j] += s;
            }
    }
}

/* CRBA against the Jacobian assembly; ABA undoes RNEA; ABA agrees with the
 * Cholesky route. */
static void check_dynamics(const char *name, const poe_model *mm, rng *r, double tol_solve)
{
    static double Mref[N * N];
    const int n = mm->n;
    poe_real q[N], qd[N], qdd[N], tau[N], back[N], fd[N];
    char what[160];
    check_status(poe_model_validate(mm), POE_OK, name);
    rng_fill(r, q, n, 2);
    rng_fill(r, qd, n, 1);
    rng_fill(r, qdd, n, 1);
    check_status(poe_crba(mm, &data, q, M1), POE_OK, "crba");
    mass_matrix_by_jacobians(mm, q, Mref);
    snprintf(what, sizeof what, "%s: CRBA = sum of J^T G J over links", name);
    check_near(what, M1, Mref, n * n, TOL_ID * 10);
    check_status(poe_rnea(mm, &data, q, qd, qdd, tau), POE_OK, "rnea");
    check_status(poe_aba(mm, &data, q, qd, tau, back), POE_OK, "aba");
    snprintf(what, sizeof what, "%s: ABA(RNEA(qdd)) = qdd", name);
    check_near_r(what, back, qdd, n, tol_solve);
    check_status(poe_forward_dynamics_crba(mm, &data, q, qd, tau, NULL, fd), POE_OK, "fd crba");
    snprintf(what, sizeof what, "%s: CRBA + Cholesky = ABA", name);
    check_near_r(what, fd, back, n, tol_solve);
}

/* --------------------------------------------------- zero-length links */

/* A spherical wrist: three revolute joints about z, y, x (or z, y, z) at
 * one point (M = 1: links of length 0), the inner links massless or not,
 * the outer one carrying a body off the centre. */
static void wrist(poe_model *mm, int zyz, int massless_inner)
{
    const poe_real z[3] = {0, 0, 1}, y[3] = {0, 1, 0}, x[3] = {1, 0, 0};
    poe_builder b;
    poe_transform I, base;
    poe_inertia Gin, Gout;
    int body = 0;
    transform(NULL, 0, 0, 0, &I);
    transform(NULL, 0.1, -0.2, 0.4, &base);
    inertia(0.3, 0, 0, 0, 1e-3, 2e-3, 2.5e-3, &Gin);
    inertia(2.0, 0.1, 0.05, 0.3, 0.01, 0.02, 0.025, &Gout);
    poe_builder_init(&b, mm, NULL);
    poe_builder_add(&b, 0, POE_JOINT_REVOLUTE, &base, z, massless_inner ? NULL : &Gin, &body);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &I, y, massless_inner ? NULL : &Gin, &body);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &I, zyz ? z : x, &Gout, &body);
    check_status(poe_builder_finish(&b), POE_OK, "spherical wrist");
}

static void check_zero_length(rng *r)
{
    poe_real q[3] = {(poe_real)0.3, (poe_real)-0.4, (poe_real)1.1}, J[18];
    int k;
    wrist(&m, 0, 0);
    check_dynamics("wrist, zero-length links", &m, r, TOL_ID * 100);
    /* the common point does not move: the linear rows at it are zero */
    check_status(poe_jacobian(&m, &data, q, 2, NULL, POE_FRAME_WORLD, J), POE_OK, "jacobian");
    {
        const double zero[9] = {0};
        check_near("wrist centre does not move", J + 9, zero, 9, TOL_ID);
    }
    for (k = 0; k < 3; ++k) { /* the three frames coincide */
        poe_real a[3], b[3];
        int i;
        for (i = 0; i < 3; ++i)
            a[i] = data.X[k].p[i], b[i] = data.X[0].p[i];
        check_near_r("wrist frames coincide", a, b, 3, TOL_ID);
    }
    wrist(&m, 0, 1);
    check_dynamics("wrist, massless zero-length links", &m, r, TOL_ID * 100);
}

/* --------------------------------------------- massless intermediates */

static void check_massless(rng *r)
{
    const poe_real z[3] = {0, 0, 1}, y[3] = {0, 1, 0};
    poe_real ax[3];
    poe_builder b;
    poe_transform M;
    poe_inertia G;
    int body = 0, i;
    poe_real q[5] = {0}, qd[5] = {0}, qdd[5] = {0}, tau[5], out[5];
    /* massive, massless (0.3 m long), massive, massless (zero length), massive */
    poe_builder_init(&b, &m, NULL);
    for (i = 0; i < 5; ++i) {
        double p[3] = {0.2, 0.1 * (i % 2), 0.3};
        if (i == 3)
            p[0] = p[1] = p[2] = 0;
        tf_from_axis_angle(r, 1.0, p, &M);
        random_inertia(r, &G);
        unit3(r, ax);
        poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &M, i == 0 ? z : (i == 2 ? y : ax),
                        i % 2 ? NULL : &G, &body);
    }
    check_status(poe_builder_finish(&b), POE_OK, "massless intermediate links");
    check_dynamics("massless intermediate links", &m, r, TOL_ID * 1e3);
    /* with every link massless nothing resists: tau = 0 exactly, and the
     * accelerations are undetermined */
    for (i = 0; i < m.n; ++i)
        memset(&m.G[i], 0, sizeof m.G[i]);
    check_status(poe_model_validate(&m), POE_OK, "massless model is valid");
    rng_fill(r, q, 5, 1);
    rng_fill(r, qd, 5, 1);
    rng_fill(r, qdd, 5, 1);
    check_status(poe_rnea(&m, &data, q, qd, qdd, tau), POE_OK, "rnea, massless model");
    {
        const double zero[5] = {0};
        check_near("massless model: tau = 0", tau, zero, 5, 0);
    }
    check_status(poe_aba(&m, &data, q, qd, tau, out), POE_ERR_SINGULAR, "aba, massless model");
    check_status(poe_forward_dynamics_crba(&m, &data, q, qd, tau, NULL, out), POE_ERR_SINGULAR,
                 "fd crba, massless model");
}

/* ------------------------------------------------ prismatic-only chains */

/* With only prismatic joints nothing rotates: M_ij = (a_i . a_j) times the
 * mass beyond both joints, g_i = -a_i . g times the mass beyond i (a_i the
 * unit axes in the base frame), no velocity terms, and no dependence on q. */
static void check_prismatic(rng *r)
{
    const int n = 5;
    static double Mref[N * N];
    poe_builder b;
    poe_real q[5], qd[5], qdd[5], tau[5], g[5], zero[5] = {0}, back[5];
    double a[5][3], beyond[5], gref[5];
    int i, j, k, body = 0;
    poe_builder_init(&b, &m, NULL);
    for (i = 0; i < n; ++i) {
        const double p[3] = {0.3 * rng_uniform(r), 0.2, 0.4 * rng_uniform(r)};
        poe_transform M;
        poe_inertia G;
        poe_real ax[3];
        tf_from_axis_angle(r, 1.5, p, &M);
        random_inertia(r, &G);
        unit3(r, ax);
        if (i == 2) /* one parallel to the joint before */
            ax[0] = 0, ax[1] = 0, ax[2] = 1;
        check_status(poe_builder_add(&b, body, POE_JOINT_PRISMATIC, &M, ax, &G, &body), POE_OK,
                     "prismatic joint");
    }
    check_status(poe_builder_finish(&b), POE_OK, "prismatic chain");
    rng_fill(r, q, n, 2);
    poe_forward_kinematics(&m, &data, q);
    for (i = 0; i < n; ++i)
        for (k = 0; k < 3; ++k)
            a[i][k] = (double)data.s[i][3 + k];
    for (i = n - 1; i >= 0; --i)
        beyond[i] = (double)m.G[i].m + (i + 1 < n ? beyond[i + 1] : 0);
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j)
            Mref[i * n + j] = beyond[i > j ? i : j] *
                              (a[i][0] * a[j][0] + a[i][1] * a[j][1] + a[i][2] * a[j][2]);
        gref[i] = -beyond[i] * (a[i][0] * m.gravity[0] + a[i][1] * m.gravity[1] +
                                a[i][2] * m.gravity[2]);
    }
    check_status(poe_crba(&m, &data, q, M1), POE_OK, "crba");
    check_near("prismatic chain: M closed form", M1, Mref, n * n, TOL_ID);
    check_status(poe_gravity_torque(&m, &data, q, g), POE_OK, "gravity torque");
    check_near("prismatic chain: gravity closed form", g, gref, n, TOL_ID);
    rng_fill(r, qd, n, 3);
    poe_rnea(&m, &data, q, qd, zero, tau);
    check_near_r("prismatic chain: no velocity terms", tau, g, n, TOL_ID);
    rng_fill(r, q, n, 2); /* elsewhere, the same M */
    poe_crba(&m, &data, q, M2);
    check_near_r("prismatic chain: M independent of q", M2, M1, n * n, TOL_ID);
    rng_fill(r, qdd, n, 2);
    check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, M1, M2, M3), POE_OK, "derivatives");
    {
        static const double zeros[N * N] = {0};
        check_near("prismatic chain: dtau/dq = 0", M1, zeros, n * n, TOL_ID);
        check_near("prismatic chain: dtau/dqd = 0", M2, zeros, n * n, TOL_ID);
        check_near("prismatic chain: dtau/dqdd = M", M3, Mref, n * n, TOL_ID);
    }
    poe_rnea(&m, &data, q, qd, qdd, tau);
    check_status(poe_aba(&m, &data, q, qd, tau, back), POE_OK, "aba");
    check_near_r("prismatic chain: ABA(RNEA(qdd)) = qdd", back, qdd, n, TOL_ID * 100);
}

/* ---------------------------------------------- POE_MAX_JOINTS and one more */

static void check_joint_limit(rng *r)
{
    static poe_real q[N + 1], qd[N + 1], qdd[N + 1], tau[N + 1], back[N + 1], J[6 * (N + 1)];
    static poe_real P[POE_MAX_CONTROL_POINTS * (N + 1)];
    static poe_model big;
    poe_trajectory tr;
    poe_bspline bs;
    poe_builder b;
    poe_transform M;
    int i, body = 0;
    poe_status s = POE_OK;
    random_tree(r, N, &big);
    check_dynamics("random tree of POE_MAX_JOINTS", &big, r, TOL_ID * 1e4);
    rng_fill(r, q, N, 1);
    rng_fill(r, qd, N, 1);
    rng_fill(r, qdd, N, 1);
    check_status(poe_jacobian(&big, &data, q, N - 1, NULL, POE_FRAME_BODY, J), POE_OK,
                 "jacobian of link POE_MAX_JOINTS - 1");
    check_status(poe_rnea_derivatives(&big, &data, q, qd, qdd, M1, M2, M3), POE_OK,
                 "derivatives at POE_MAX_JOINTS");
    poe_crba(&big, &data, q, M1);
    check_near_r("dtau/dqdd = CRBA at POE_MAX_JOINTS", M3, M1, N * N, TOL_ID * 100);
    check_status(poe_trajectory_init(&tr, 3, 8, N, 0, 0), POE_OK, "trajectory of N joints");
    rng_fill(r, P, 8 * N, 1);
    check_status(poe_trajectory_eval(&tr, P, 2, 1, q, qd, qdd, NULL), POE_OK,
                 "trajectory eval of N joints");

    /* one over: every entry point refuses it */
    big.n = N + 1;
    check_status(poe_model_validate(&big), POE_ERR_SIZE, "validate n = N + 1");
    check_status(poe_rnea(&big, &data, q, qd, qdd, tau), POE_ERR_SIZE, "rnea n = N + 1");
    check_status(poe_aba(&big, &data, q, qd, tau, back), POE_ERR_SIZE, "aba n = N + 1");
    check_status(poe_crba(&big, &data, q, M1), POE_ERR_SIZE, "crba n = N + 1");
    check_status(poe_forward_kinematics(&big, &data, q), POE_ERR_SIZE, "fk n = N + 1");
    check_status(poe_jacobian(&big, &data, q, 0, NULL, POE_FRAME_WORLD, J), POE_ERR_SIZE,
                 "jacobian n = N + 1");
    check_status(poe_rnea_derivatives(&big, &data, q, qd, qdd, M1, M2, M3), POE_ERR_SIZE,
                 "derivatives n = N + 1");
    check_status(poe_rnea_linearize(&big, &data, q, qd, qdd, NULL, tau), POE_ERR_SIZE,
                 "linearize n = N + 1");
    check_status(poe_forward_dynamics_crba(&big, &data, q, qd, tau, NULL, back), POE_ERR_SIZE,
                 "fd crba n = N + 1");
    check_status(poe_cholesky(N + 1, M1), POE_ERR_SIZE, "cholesky n = N + 1");
    check_status(poe_trajectory_init(&tr, 3, 8, N + 1, 0, 0), POE_ERR_SIZE,
                 "trajectory of N + 1 joints");
    poe_bspline_uniform(&bs, 3, 8, 0, 1);
    check_status(poe_bspline_eval(&bs, P, N + 1, (poe_real)0.5, q, NULL, NULL, NULL),
                 POE_ERR_SIZE, "bspline eval of N + 1 curves");
    check_status(poe_bspline_uniform(&bs, 3, POE_MAX_CONTROL_POINTS + 1, 0, 1), POE_ERR_SIZE,
                 "POE_MAX_CONTROL_POINTS + 1 control points");

    /* bodies: N links and N fixed frames fill POE_MAX_BODIES - 1 after the base */
    transform(NULL, 0, 0, 0.1, &M);
    poe_builder_init(&b, &big, NULL);
    for (i = 0; i < POE_MAX_BODIES - 1 && s == POE_OK; ++i) {
        const poe_real x[3] = {1, 0, 0};
        s = poe_builder_add(&b, body, i < N ? POE_JOINT_REVOLUTE : POE_JOINT_FIXED, &M, x, NULL,
                            &body);
    }
    check_status(s, POE_OK, "POE_MAX_BODIES bodies");
    check_status(poe_builder_add(&b, body, POE_JOINT_FIXED, &M, NULL, NULL, &body), POE_ERR_SIZE,
                 "one body over POE_MAX_BODIES");
    check_true(big.n == N, "the full builder has %d joints", big.n);
}

/* ------------------------------------------ singular and near-singular M */

static void coincident_axes(rng *r, poe_model *mm)
{
    poe_real a[3], w[3], R[9], a2[3];
    poe_transform F, base;
    poe_inertia G;
    poe_builder b;
    const double t = 0.3 + 0.4 * (rng_uniform(r) + 1) / 2;
    int body = 0, k;
    unit3(r, a);
    rng_fill(r, w, 3, 2);
    poe_so3_exp(w, R);
    /* frame 2 on axis 1, rotated; axis 2 = axis 1 seen from frame 2 */
    transform(R, t * a[0], t * a[1], t * a[2], &F);
    for (k = 0; k < 3; ++k)
        a2[k] = R[k] * a[0] + R[3 + k] * a[1] + R[6 + k] * a[2];
    transform(NULL, 0.1, 0.2, 0.3, &base);
    random_inertia(r, &G);
    poe_builder_init(&b, mm, NULL);
    poe_builder_add(&b, 0, POE_JOINT_REVOLUTE, &base, a, NULL, &body);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &F, a2, &G, &body);
    check_status(poe_builder_finish(&b), POE_OK, "two joints on one axis");
}

/* The residual |RNEA(ABA(tau)) - tau| relative to |tau|: small unless the
 * accelerations are garbage. */
static double residual(const poe_model *mm, const poe_real *q, const poe_real *qd,
                       const poe_real *tau, const poe_real *qdd)
{
    poe_real t2[N];
    double e = 0, s = 0;
    int i;
    poe_rnea(mm, &data, q, qd, qdd, t2);
    for (i = 0; i < mm->n; ++i) {
        e = fmax(e, fabs((double)t2[i] - (double)tau[i]));
        s = fmax(s, fabs((double)tau[i]));
    }
    return e / s;
}

static void check_singular(rng *r)
{
#ifdef POE_FLOAT
    const double near = 0.2, refused = 1e-3, garbage = 0.1;
#else
    const double near = 1e-4, refused = 1e-8, garbage = 1e-3;
#endif
    poe_real q[3], qd[3] = {(poe_real)0.1, (poe_real)0.2, (poe_real)0.3},
                   tau[3] = {1, (poe_real)0.5, (poe_real)0.2}, qdd[3], t2[3];
    int trial, k, singular = 0, ok_garbage = 0;
    /* two joints on one axis, a massless link between: M is singular; in
     * rounding its last pivot is noise, which must not pass for a pivot */
    for (trial = 0; trial < 50; ++trial) {
        coincident_axes(r, &m);
        rng_fill(r, q, 2, 3);
        singular += poe_aba(&m, &data, q, qd, tau, qdd) == POE_ERR_SINGULAR;
        singular += poe_forward_dynamics_crba(&m, &data, q, qd, tau, NULL, qdd) == POE_ERR_SINGULAR;
        poe_crba(&m, &data, q, M1);
        singular += poe_cholesky(2, M1) == POE_ERR_SINGULAR;
        check_status(poe_rnea(&m, &data, q, qd, tau, t2), POE_OK, "rnea on one axis");
    }
    check_true(singular == 150, "two joints on one axis: %d of 150 solves say singular",
               singular);

    /* a ZYZ wrist with massless inner links towards gimbal lock (q2 -> 0):
     * M gets as singular as q2^2; every answer is right or refused */
    wrist(&m, 1, 1);
    for (k = 0; k <= 12; ++k) {
        const double q2 = k == 12 ? 0 : pow(10, -k);
        poe_status st;
        q[0] = (poe_real)0.3, q[1] = (poe_real)q2, q[2] = (poe_real)-0.2;
        st = poe_aba(&m, &data, q, qd, tau, qdd);
        if (st == POE_OK && residual(&m, q, qd, tau, qdd) > garbage) {
            ++ok_garbage;
            printf("FAIL: gimbal lock q2 = %g: ABA gave accelerations with residual %g\n", q2,
                   residual(&m, q, qd, tau, qdd));
        }
        check_true(st == POE_OK || st == POE_ERR_SINGULAR, "gimbal q2 = %g: status %s", q2,
                   poe_status_string(st));
        if (q2 >= near)
            check_status(st, POE_OK, "aba away from gimbal lock");
        if (q2 <= refused)
            check_status(st, POE_ERR_SINGULAR, "aba at gimbal lock");
        st = poe_forward_dynamics_crba(&m, &data, q, qd, tau, NULL, qdd);
        if (st == POE_OK && residual(&m, q, qd, tau, qdd) > garbage) {
            ++ok_garbage;
            printf("FAIL: gimbal lock q2 = %g: CRBA + Cholesky gave residual %g\n", q2,
                   residual(&m, q, qd, tau, qdd));
        }
        if (q2 <= refused)
            check_status(st, POE_ERR_SINGULAR, "fd crba at gimbal lock");
    }
    check_true(ok_garbage == 0, "near gimbal lock: %d garbage answers", ok_garbage);

    /* Cholesky on [[1, 1], [1, 1 + e]]: a pivot e is kept while it is above
     * rounding, refused below */
    for (k = 2; k <= 16; k += 2) {
        const double e = pow(10, -k);
        poe_real A[4];
        poe_status st;
        A[0] = A[1] = A[2] = 1;
        A[3] = (poe_real)(1 + e);
        st = poe_cholesky(2, A);
        if ((double)(poe_real)(1 + e) - 1 > 400 * REAL_EPS)
            check_status(st, POE_OK, "cholesky, pivot above rounding");
        else if ((double)(poe_real)(1 + e) - 1 < 100 * REAL_EPS)
            check_status(st, POE_ERR_SINGULAR, "cholesky, pivot at rounding");
    }

    /* ill-conditioned but not singular: a light last link, cond(M) ~ 1/e;
     * ABA stays backward stable (a small residual) */
    for (k = 1; k <= 4; ++k) {
        static poe_model arm;
        const double e = pow(10, -3.0 * k);
        int i;
        poe_real q2[2] = {(poe_real)0.4, (poe_real)-0.3}, qd2[2] = {(poe_real)0.5, 1},
                 tau2[2] = {2, (poe_real)1e-3}, out[2];
        planar_chain(2, &arm);
        for (i = 0; i < 6; ++i)
            arm.G[1].I[i] *= (poe_real)e;
        arm.G[1].m *= (poe_real)e;
        for (i = 0; i < 3; ++i)
            arm.G[1].h[i] *= (poe_real)e;
        check_status(poe_aba(&arm, &data, q2, qd2, tau2, out), POE_OK, "aba, light last link");
        check_true(residual(&arm, q2, qd2, tau2, out) < garbage,
                   "light last link (x %g): ABA residual %g", e,
                   residual(&arm, q2, qd2, tau2, out));
    }
}

/* -------------------------------------------- huge and tiny magnitudes */

static void scale_model(poe_model *mm, double mass, double length)
{
    int i, k;
    for (i = 0; i < mm->n; ++i) {
        for (k = 0; k < 3; ++k) {
            mm->M[i].p[k] = (poe_real)(mm->M[i].p[k] * length);
            mm->G[i].h[k] = (poe_real)(mm->G[i].h[k] * mass * length);
            mm->S[i][3 + k] = (poe_real)(mm->S[i][3 + k] * length); /* v = -w x r */
        }
        mm->G[i].m = (poe_real)(mm->G[i].m * mass);
        for (k = 0; k < 6; ++k)
            mm->G[i].I[k] = (poe_real)(mm->G[i].I[k] * mass * length * length);
    }
}

/* Units change nothing: masses x 2^a, lengths x 2^b and time x 2^-c scale
 * tau by 2^(a + 2b + 2c), accelerations by 2^(2c), and the mass matrix by
 * 2^(a + 2b), exactly up to rounding, from 2^-100 to 2^100 (float: 2^-20
 * to 2^20). Far beyond the range of poe_real the results overflow: a
 * status, not an Inf. */
static void check_magnitudes(rng *r)
{
#ifdef POE_FLOAT
    static const int ex[] = {-20, -7, 7, 20};
    const double huge = 1e25;
#else
    static const int ex[] = {-100, -30, 30, 100};
    const double huge = 1e200;
#endif
    static poe_model base, scaled;
    poe_real q[6], qd[6], qdd[6], tau[6], tau2[6], qdd2[6], tref[6];
    int a, b, i;
    puma_like(&base);
    rng_fill(r, q, 6, 2);
    rng_fill(r, qd, 6, 1);
    rng_fill(r, qdd, 6, 1);
    poe_rnea(&base, &data, q, qd, qdd, tau);
    poe_crba(&base, &data, q, M1);
    for (a = 0; a < 4; ++a)
        for (b = 0; b < 4; ++b) {
            const double sm = ldexp(1, ex[a]), sl = ldexp(1, ex[b] / 2), st = ldexp(1, ex[b] / 4);
            double Mref[36];
            poe_real qd2[6], qdd3[6];
            scaled = base;
            scale_model(&scaled, sm, sl);
            for (i = 0; i < 3; ++i)
                scaled.gravity[i] = (poe_real)(base.gravity[i] * sl * st * st);
            for (i = 0; i < 6; ++i) {
                qd2[i] = (poe_real)(qd[i] * st);
                qdd3[i] = (poe_real)(qdd[i] * st * st);
                tref[i] = (poe_real)(tau[i] * sm * sl * sl * st * st);
            }
            check_status(poe_model_validate(&scaled), POE_OK, "scaled model");
            check_status(poe_rnea(&scaled, &data, q, qd2, qdd3, tau2), POE_OK, "rnea, scaled");
            check_near_r("rnea in scaled units", tau2, tref, 6, TOL_ID * 10);
            check_status(poe_aba(&scaled, &data, q, qd2, tau2, qdd2), POE_OK, "aba, scaled");
            check_near_r("aba in scaled units", qdd2, qdd3, 6, TOL_ID * 1e3);
            check_status(poe_crba(&scaled, &data, q, M2), POE_OK, "crba, scaled");
            for (i = 0; i < 36; ++i)
                Mref[i] = (double)M1[i] * sm * sl * sl;
            check_near("crba in scaled units", M2, Mref, 36, TOL_ID * 10);
        }

    /* overflow from finite inputs is reported */
    for (i = 0; i < 6; ++i)
        qd[i] = (poe_real)huge;
    check_status(poe_rnea(&base, &data, q, qd, qdd, tau), POE_ERR_NONFINITE, "rnea, huge qd");
    check_status(poe_rnea_derivatives(&base, &data, q, qd, qdd, M1, M2, M3), POE_ERR_NONFINITE,
                 "derivatives, huge qd");
    check_status(poe_aba(&base, &data, q, qd, qdd, tau), POE_ERR_NONFINITE, "aba, huge qd");
    rng_fill(r, qd, 6, 1);
    scaled = base; /* a speck of mass pushed hard: the accelerations overflow */
#ifdef POE_FLOAT
    scale_model(&scaled, ldexp(1, -60), 1);
#else
    scale_model(&scaled, ldexp(1, -600), 1);
#endif
    check_status(poe_model_validate(&scaled), POE_OK, "a speck of mass");
    for (i = 0; i < 6; ++i)
        tau[i] = (poe_real)huge;
    check_status(poe_aba(&scaled, &data, q, qd, tau, qdd2), POE_ERR_NONFINITE,
                 "aba, accelerations overflow");
    /* huge angles are only angles */
    for (i = 0; i < 6; ++i)
        q[i] = (poe_real)(huge * (i + 1));
    check_status(poe_rnea(&base, &data, q, qd, qdd, tau), POE_OK, "rnea, huge angles");
    check_true(isfinite(tau[0]) && isfinite(tau[5]), "rnea, huge angles: finite");
    { /* a prismatic chain driven far out: the positions overflow */
        poe_builder bb;
        poe_transform M;
        const poe_real x[3] = {1, 0, 0};
        poe_real qp[2] = {0, 0}, J[12];
        int body = 0;
        transform(NULL, 0.75 * (double)REAL_MAX, 0, 0, &M);
        poe_builder_init(&bb, &scaled, NULL);
        poe_builder_add(&bb, 0, POE_JOINT_PRISMATIC, &M, x, NULL, &body);
        poe_builder_add(&bb, body, POE_JOINT_PRISMATIC, &M, x, NULL, &body);
        check_status(poe_builder_finish(&bb), POE_OK, "links of 0.75 DBL_MAX (FLT_MAX)");
        check_status(poe_forward_kinematics(&scaled, &data, qp), POE_ERR_NONFINITE,
                     "fk, positions overflow");
        check_status(poe_jacobian(&scaled, &data, qp, 1, NULL, POE_FRAME_WORLD, J),
                     POE_ERR_NONFINITE, "jacobian, positions overflow");
    }
}

/* ----------------------------------------- NaN and Inf in every input */

/* Inputs of the calls below, valid until a case poisons one entry. */
static poe_real nq[N], nqd[N], nqdd[N], ntau[N], nfext[6 * N], ng[N], npoint[3], nout[6 * N],
    nA[N * N], nb[N], nw[3], nR[9], nxi[6], nV[6], nX[6], nH[16], nIc[6], ngrav[3], naxis[3],
    nknots[12], nP[8 * 3], nx[8 * 3], nq0[3], nq1[3], nlo[3], nhi[3], nT, nt, ntheta, nmass,
    nlim[4], narm[3], nvisc[3], ncoul[3];
static poe_transform nTf, nTf2;
static poe_inertia nG, nG2;
static poe_model nm;
static poe_trajectory ntr;
static poe_bspline nbs;

static poe_status c_rnea(void) { return poe_rnea(&nm, &data, nq, nqd, nqdd, nout); }
static poe_status c_rnea_fext(void) { return poe_rnea_fext(&nm, &data, nq, nqd, nqdd, nfext, nout); }
static poe_status c_gravity(void) { return poe_gravity_torque(&nm, &data, nq, nout); }
static poe_status c_deriv(void)
{
    return poe_rnea_derivatives_fext(&nm, &data, nq, nqd, nqdd, nfext, nout, M1, M2, M3);
}
static poe_status c_linearize(void) { return poe_rnea_linearize(&nm, &data, nq, nqd, nqdd, nfext, nout); }
static poe_status c_vjp(void)
{
    poe_rnea_linearize(&nm, &data, nq, nqd, nqdd, NULL, nout);
    return poe_rnea_linearization_vjp(&nm, &data, ng, M1, M2, M3);
}
static poe_status c_crba(void) { return poe_crba(&nm, &data, nq, M1); }
static poe_status c_aba(void) { return poe_aba_fext(&nm, &data, nq, nqd, ntau, nfext, nout); }
static poe_status c_fd(void) { return poe_forward_dynamics_crba(&nm, &data, nq, nqd, ntau, nfext, nout); }
static poe_status c_fk(void) { return poe_forward_kinematics(&nm, &data, nq); }
static poe_status c_jac(void) { return poe_jacobian(&nm, &data, nq, 1, npoint, POE_FRAME_BODY, nout); }
static poe_status c_validate(void) { return poe_model_validate(&nm); }
static poe_status c_chol(void) { return poe_cholesky(3, nA); }
static poe_status c_chol_solve(void) { return poe_cholesky_solve(3, nA, nb); }
static poe_status c_so3_exp(void) { return poe_so3_exp(nw, nout); }
static poe_status c_so3_log(void) { return poe_so3_log(nR, nout); }
static poe_status c_so3_jl(void) { return poe_so3_left_jacobian(nw, nout); }
static poe_status c_so3_jli(void) { return poe_so3_left_jacobian_inv(nw, nout); }
static poe_status c_se3_exp(void) { return poe_se3_exp(nxi, ntheta, &nTf2); }
static poe_status c_se3_log(void) { return poe_se3_log(&nTf, nout); }
static poe_status c_se3_mul(void) { return poe_se3_mul(&nTf, &nTf, &nTf2); }
static poe_status c_se3_inv(void) { return poe_se3_inv(&nTf, &nTf2); }
static poe_status c_Ad(void) { return poe_se3_Ad(&nTf, nV, nout); }
static poe_status c_Ad_inv(void) { return poe_se3_Ad_inv(&nTf, nV, nout); }
static poe_status c_Ad_dual(void) { return poe_se3_Ad_dual(&nTf, nV, nout); }
static poe_status c_ad(void) { return poe_se3_ad(nV, nX, nout); }
static poe_status c_ad_dual(void) { return poe_se3_ad_dual(nV, nX, nout); }
static poe_status c_Ad_matrix(void) { return poe_se3_Ad_matrix(&nTf, nA); }
static poe_status c_ad_matrix(void) { return poe_se3_ad_matrix(nV, nA); }
static poe_status c_se3_jl(void) { return poe_se3_left_jacobian(nxi, nA); }
static poe_status c_se3_jli(void) { return poe_se3_left_jacobian_inv(nxi, nA); }
static poe_status c_to_matrix(void) { return poe_transform_to_matrix(&nTf, nH); }
static poe_status c_from_matrix(void) { return poe_transform_from_matrix(nH, &nTf2); }
static poe_status c_from_com(void) { return poe_inertia_from_com(nmass, &nTf, nIc, &nG2); }
static poe_status c_in_transform(void) { return poe_inertia_transform(&nTf, &nG, &nG2); }
static poe_status c_in_add(void) { return poe_inertia_add(&nG, &nG, &nG2); }
static poe_status c_in_com(void) { return poe_inertia_com(&nG, nw, nIc); }
static poe_status c_in_check(void) { return poe_inertia_check(&nG); }
static poe_status c_in_matrix(void) { return poe_inertia_matrix(&nG, nA); }
static poe_status c_builder_init(void)
{
    static poe_builder b;
    static poe_model tmp;
    return poe_builder_init(&b, &tmp, ngrav);
}
static poe_status c_builder_add(void)
{
    static poe_builder b;
    static poe_model tmp;
    poe_builder_init(&b, &tmp, NULL);
    return poe_builder_add(&b, 0, POE_JOINT_REVOLUTE, &nTf, naxis, &nG, NULL);
}
static poe_status c_builder_limits(void)
{
    static poe_builder b;
    static poe_model tmp;
    const poe_real z[3] = {0, 0, 1};
    int body;
    poe_builder_init(&b, &tmp, NULL);
    poe_builder_add(&b, 0, POE_JOINT_REVOLUTE, &nTf2, z, NULL, &body);
    return poe_builder_set_limits(&b, body, nlim[0], nlim[1], nlim[2], nlim[3]);
}
static poe_status c_bs_uniform(void) { return poe_bspline_uniform(&nbs, 3, 8, nlo[0], nhi[0]); }
static poe_status c_bs_init(void) { return poe_bspline_init(&nbs, 3, 8, nknots); }
static poe_status c_bs_basis(void)
{
    int first;
    poe_bspline_uniform(&nbs, 3, 8, 0, 1);
    return poe_bspline_basis(&nbs, nt, 2, &first, nout);
}
static poe_status c_bs_eval(void)
{
    poe_bspline_uniform(&nbs, 3, 8, 0, 1);
    return poe_bspline_eval(&nbs, nP, 3, nt, nout, nout + 3, nout + 6, nout + 9);
}
static poe_status c_tr_points(void) { return poe_trajectory_control_points(&ntr, nx, nq0, nq1, nP); }
static poe_status c_tr_vars(void) { return poe_trajectory_variables(&ntr, nP, nout); }
static poe_status c_tr_line(void) { return poe_trajectory_straight_line(&ntr, nq0, nq1, nout); }
static poe_status c_tr_grad(void) { return poe_trajectory_gradient(&ntr, nP, nout); }
static poe_status c_tr_bounds(void) { return poe_trajectory_bounds(&ntr, nlo, nhi, nout, M1); }
static poe_status c_tr_eval(void) { return poe_trajectory_eval(&ntr, nP, nT, nt, nout, nout + 3, nout + 6, nout + 9); }
static poe_status c_tr_eval_dT(void) { return poe_trajectory_eval_dT(&ntr, nP, nT, nt, nout, nout + 3, nout + 6); }
static poe_status c_effort(void)
{
    poe_effort_config cfg;
    poe_effort_value v;
    poe_actuators act;
    act.armature = narm, act.viscous = nvisc, act.coulomb = ncoul, act.eps = (poe_real)0.1;
    memset(&cfg, 0, sizeof cfg);
    cfg.points = 4, cfg.weight = ng, cfg.fext = nfext, cfg.actuators = &act;
    return poe_effort(&nm, &data, &ntr.basis, nP, nT, &cfg, &v, M1, NULL);
}
static poe_status c_actuator(void)
{
    poe_actuators act;
    act.armature = narm, act.viscous = nvisc, act.coulomb = ncoul, act.eps = (poe_real)0.1;
    memcpy(nout, ntau, sizeof(poe_real) * 3);
    return poe_actuator_torque(&act, 3, nqd, nqdd, nout);
}
static poe_status c_actuator_d(void)
{
    poe_actuators act;
    act.armature = narm, act.viscous = nvisc, act.coulomb = ncoul, act.eps = (poe_real)0.1;
    return poe_actuator_derivatives(&act, 3, nqd, nout, nout + 3);
}

typedef struct nf_case {
    const char *what;
    poe_real *x;
    int count;
    poe_status (*call)(void);
    int flags;
} nf_case;
#define INF_OK 1 /* +-Inf is a value here (a missing limit) */
#define LOWER 2  /* a 3x3 of which only the lower triangle is read */

/* Every value of an input is tried as NaN, +Inf and -Inf, one at a time. */
static void check_nonfinite(rng *r)
{
    nf_case cases[] = {
        {"rnea q", nq, 3, c_rnea, 0}, {"rnea qd", nqd, 3, c_rnea, 0},
        {"rnea qdd", nqdd, 3, c_rnea, 0}, {"rnea fext", nfext, 18, c_rnea_fext, 0},
        {"gravity q", nq, 3, c_gravity, 0}, {"derivatives q", nq, 3, c_deriv, 0},
        {"derivatives qd", nqd, 3, c_deriv, 0}, {"derivatives qdd", nqdd, 3, c_deriv, 0},
        {"derivatives fext", nfext, 18, c_deriv, 0}, {"linearize q", nq, 3, c_linearize, 0},
        {"linearize fext", nfext, 18, c_linearize, 0}, {"vjp g", ng, 3, c_vjp, 0},
        {"crba q", nq, 3, c_crba, 0}, {"aba q", nq, 3, c_aba, 0}, {"aba qd", nqd, 3, c_aba, 0},
        {"aba tau", ntau, 3, c_aba, 0}, {"aba fext", nfext, 18, c_aba, 0},
        {"fd crba q", nq, 3, c_fd, 0}, {"fd crba qd", nqd, 3, c_fd, 0},
        {"fd crba tau", ntau, 3, c_fd, 0}, {"fd crba fext", nfext, 18, c_fd, 0},
        {"fk q", nq, 3, c_fk, 0}, {"jacobian q", nq, 3, c_jac, 0},
        {"jacobian point", npoint, 3, c_jac, 0},
        {"model M R", nm.M[1].R[1], 3, c_validate, 0}, {"model M p", nm.M[2].p, 3, c_validate, 0},
        {"model S", nm.S[0], 6, c_validate, 0}, {"model G m", &nm.G[1].m, 1, c_validate, 0},
        {"model G h", nm.G[2].h, 3, c_validate, 0}, {"model G I", nm.G[0].I, 6, c_validate, 0},
        {"model gravity", nm.gravity, 3, c_validate, 0},
        {"model lower", nm.lower, 3, c_validate, INF_OK}, {"model upper", nm.upper, 3, c_validate, INF_OK},
        {"model velocity", nm.velocity, 3, c_validate, INF_OK},
        {"model effort", nm.effort, 3, c_validate, INF_OK},
        {"rnea, model G I", nm.G[1].I, 6, c_rnea, 0}, {"rnea, model M p", nm.M[1].p, 3, c_rnea, 0},
        {"aba, model G m", &nm.G[2].m, 1, c_aba, 0}, {"crba, model S", nm.S[1], 6, c_crba, 0},
        {"cholesky A", nA, 9, c_chol, 0}, {"cholesky solve b", nb, 3, c_chol_solve, 0},
        {"cholesky solve L", nA, 9, c_chol_solve, LOWER},
        {"so3_exp w", nw, 3, c_so3_exp, 0}, {"so3_log R", nR, 9, c_so3_log, 0},
        {"so3 left Jacobian w", nw, 3, c_so3_jl, 0},
        {"so3 left Jacobian inverse w", nw, 3, c_so3_jli, 0},
        {"se3_exp S", nxi, 6, c_se3_exp, 0}, {"se3_exp theta", &ntheta, 1, c_se3_exp, 0},
        {"se3_log R", nTf.R[2], 3, c_se3_log, 0}, {"se3_log p", nTf.p, 3, c_se3_log, 0},
        {"se3_mul R", nTf.R[0], 3, c_se3_mul, 0}, {"se3_inv p", nTf.p, 3, c_se3_inv, 0},
        {"Ad T", nTf.R[1], 3, c_Ad, 0}, {"Ad V", nV, 6, c_Ad, 0},
        {"Ad_inv V", nV, 6, c_Ad_inv, 0}, {"Ad_dual F", nV, 6, c_Ad_dual, 0},
        {"Ad_dual T", nTf.p, 3, c_Ad_dual, 0}, {"ad V", nV, 6, c_ad, 0}, {"ad X", nX, 6, c_ad, 0},
        {"ad_dual F", nX, 6, c_ad_dual, 0}, {"Ad matrix T", nTf.p, 3, c_Ad_matrix, 0},
        {"ad matrix V", nV, 6, c_ad_matrix, 0}, {"se3 left Jacobian", nxi, 6, c_se3_jl, 0},
        {"se3 left Jacobian inverse", nxi, 6, c_se3_jli, 0},
        {"transform to matrix", nTf.R[0], 3, c_to_matrix, 0},
        {"transform from matrix", nH, 16, c_from_matrix, 0},
        {"inertia from com m", &nmass, 1, c_from_com, 0},
        {"inertia from com Ic", nIc, 6, c_from_com, 0},
        {"inertia from com frame", nTf.p, 3, c_from_com, 0},
        {"inertia transform T", nTf.R[2], 3, c_in_transform, 0},
        {"inertia transform G", nG.I, 6, c_in_transform, 0},
        {"inertia add", nG.h, 3, c_in_add, 0}, {"inertia com m", &nG.m, 1, c_in_com, 0},
        {"inertia com h", nG.h, 3, c_in_com, 0}, {"inertia check", nG.I, 6, c_in_check, 0},
        {"inertia matrix", nG.h, 3, c_in_matrix, 0},
        {"builder gravity", ngrav, 3, c_builder_init, 0},
        {"builder M", nTf.R[1], 3, c_builder_add, 0}, {"builder axis", naxis, 3, c_builder_add, 0},
        {"builder G", nG.I, 6, c_builder_add, 0},
        {"builder limits", nlim, 4, c_builder_limits, INF_OK},
        {"bspline uniform t0", nlo, 1, c_bs_uniform, 0},
        {"bspline uniform t1", nhi, 1, c_bs_uniform, 0},
        {"bspline knots", nknots, 12, c_bs_init, 0}, {"bspline basis t", &nt, 1, c_bs_basis, 0},
        {"bspline eval P", nP, 24, c_bs_eval, 0}, {"bspline eval t", &nt, 1, c_bs_eval, 0},
        {"trajectory x", nx, 6, c_tr_points, 0}, {"trajectory q0", nq0, 3, c_tr_points, 0},
        {"trajectory q1", nq1, 3, c_tr_points, 0}, {"trajectory variables P", nP, 24, c_tr_vars, 0},
        {"straight line q0", nq0, 3, c_tr_line, 0}, {"straight line q1", nq1, 3, c_tr_line, 0},
        {"trajectory gradient dP", nP, 24, c_tr_grad, 0},
        {"trajectory bounds", nlo, 3, c_tr_bounds, INF_OK},
        {"trajectory eval P", nP, 24, c_tr_eval, 0},
        {"trajectory eval T", &nT, 1, c_tr_eval, 0}, {"trajectory eval t", &nt, 1, c_tr_eval, 0},
        {"trajectory eval_dT P", nP, 24, c_tr_eval_dT, 0},
        {"effort P", nP, 24, c_effort, 0}, {"effort T", &nT, 1, c_effort, 0},
        {"effort weight", ng, 3, c_effort, 0}, {"effort fext", nfext, 18, c_effort, 0},
        {"effort armature", narm, 3, c_effort, 0}, {"effort viscous", nvisc, 3, c_effort, 0},
        {"effort coulomb", ncoul, 3, c_effort, 0}, {"actuator qd", nqd, 3, c_actuator, 0},
        {"actuator armature", narm, 3, c_actuator, 0},
        {"actuator coulomb", ncoul, 3, c_actuator, 0},
        {"actuator derivatives qd", nqd, 3, c_actuator_d, 0},
    };
    const poe_real bad[3] = {(poe_real)NAN, (poe_real)INFINITY, (poe_real)-INFINITY};
    static const double offset[3] = {0.1, 0.2, 0.3};
    static poe_model chain;
    int c, k, v, tried = 0, wrong = 0;
    planar_chain(3, &chain);
    for (c = 0; c < (int)(sizeof cases / sizeof cases[0]); ++c) {
        const nf_case *cs = &cases[c];
        for (k = 0; k < cs->count; ++k)
            for (v = 0; v < 3 && !(cs->flags & LOWER && k % 3 > k / 3); ++v) {
                poe_status st;
                poe_real keep;
                /* fresh valid inputs */
                nm = chain;
                rng_fill(r, nq, 3, 1), rng_fill(r, nqd, 3, 1), rng_fill(r, nqdd, 3, 1);
                rng_fill(r, ntau, 3, 1), rng_fill(r, nfext, 18, 1), rng_fill(r, ng, 3, 1);
                rng_fill(r, npoint, 3, 1), rng_fill(r, nw, 3, 1), rng_fill(r, nxi, 6, 1);
                rng_fill(r, nV, 6, 1), rng_fill(r, nX, 6, 1), rng_fill(r, nb, 3, 1);
                rng_fill(r, nP, 24, 1), rng_fill(r, nx, 24, 1), rng_fill(r, nq0, 3, 1);
                rng_fill(r, nq1, 3, 1), rng_fill(r, narm, 3, 0.1), rng_fill(r, nvisc, 3, 0.1);
                rng_fill(r, ncoul, 3, 0.1);
                ntheta = (poe_real)0.7, nT = 2, nt = (poe_real)0.5, nmass = 2;
                nlo[0] = nlo[1] = nlo[2] = -1, nhi[0] = nhi[1] = nhi[2] = 2;
                nlim[0] = -1, nlim[1] = 1, nlim[2] = 2, nlim[3] = 3;
                ngrav[0] = 0, ngrav[1] = 0, ngrav[2] = (poe_real)-9.81;
                naxis[0] = 0, naxis[1] = (poe_real)0.6, naxis[2] = (poe_real)0.8;
                tf_from_axis_angle(r, 2.0, offset, &nTf);
                nTf2 = nTf;
                random_inertia(r, &nG);
                poe_transform_to_matrix(&nTf, nH);
                { /* rotation of nTf as nR, an SPD 3x3 as nA, knots */
                    int i;
                    for (i = 0; i < 9; ++i)
                        nR[i] = nTf.R[i / 3][i % 3];
                    for (i = 0; i < 9; ++i)
                        nA[i] = (poe_real)(i % 4 == 0 ? 2 : 0.5);
                    for (i = 0; i < 12; ++i)
                        nknots[i] = (poe_real)(i < 4 ? 0 : (i >= 8 ? 1 : (i - 3) * 0.2));
                    for (i = 0; i < 6; ++i)
                        nIc[i] = (poe_real)(i == 0 || i == 3 || i == 5 ? 0.02 : 0);
                }
                poe_trajectory_init(&ntr, 3, 8, 3, 0, 0);
                check_status(cs->call(), POE_OK, cs->what); /* valid as set */
                keep = cs->x[k];
                cs->x[k] = bad[v];
                st = cs->call();
                ++tried;
                if (cs->flags & INF_OK && v > 0) {
                    /* Inf is a value: it may be accepted or refused as a
                     * limit, never turned into a NaN result */
                    check_true(st == POE_OK || st == POE_ERR_LIMITS || st == POE_ERR_NONFINITE,
                               "%s[%d] = %g: status %s", cs->what, k, (double)bad[v],
                               poe_status_string(st));
                } else if (st != POE_ERR_NONFINITE) {
                    ++wrong;
                    check_true(0, "%s[%d] = %g: status %s, want %s", cs->what, k,
                               (double)bad[v], poe_status_string(st),
                               poe_status_string(POE_ERR_NONFINITE));
                }
                cs->x[k] = keep;
            }
    }
    check_true(wrong == 0, "NaN and Inf in %d inputs: %d not refused as non-finite", tried, wrong);
}

int main(void)
{
    rng r = {0x5eedc0ffee123457ULL};
    check_log_exact_pi();
    check_log_near_pi();
    check_log_refused();
    check_zero_length(&r);
    check_massless(&r);
    check_prismatic(&r);
    check_joint_limit(&r);
    check_singular(&r);
    check_magnitudes(&r);
    check_nonfinite(&r);
    return check_summary("test_edge");
}
