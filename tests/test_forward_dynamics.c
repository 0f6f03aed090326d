/* Forward dynamics by CRBA and Cholesky (forward_dynamics.c, cholesky.c):
 * the same accelerations as ABA on random trees with external wrenches, on
 * a wrist whose links have length 0, massless intermediate links and a
 * tree of POE_MAX_JOINTS joints; singular and near-singular mass matrices
 * (refused, never garbage) and Cholesky's pivots at rounding; the size
 * limits; bad arguments; and NaN and Inf in every input. */
#include <float.h>
#include <string.h>
#include "models.h"

#ifdef POE_FLOAT
#define REAL_EPS FLT_EPSILON
#else
#define REAL_EPS DBL_EPSILON
#endif

#define N POE_MAX_JOINTS
static poe_data data;
static poe_real M1[N * N];

/* CRBA + Cholesky = ABA at random states and torques, with external
 * wrenches. */
static void check_model(const char *name, const poe_model *m, rng *r, int with_fext)
{
    const int n = m->n;
    poe_real q[N], qd[N], qdd[N], tau[N], qdd2[N], qdd3[N], fext[6 * N];
    char what[160];
    int s;
    for (s = 0; s < 3; ++s) {
        rng_fill(r, q, n, 2.0);
        rng_fill(r, qd, n, 1.5);
        rng_fill(r, qdd, n, 1.5);
        rng_fill(r, fext, 6 * n, with_fext ? 2.0 : 0.0);
        rng_fill(r, tau, n, 5.0);
        poe_aba_fext(m, &data, q, qd, tau, fext, qdd2);
        check_status(poe_forward_dynamics_crba(m, &data, q, qd, tau, fext, qdd3), POE_OK,
                     "forward_dynamics_crba");
        snprintf(what, sizeof what, "%s: ABA = CRBA + Cholesky", name);
        check_near_r(what, qdd2, qdd3, n, TOL_ID * 1e3);
    }
}

/* CRBA + Cholesky = ABA on a model unlike the random ones. */
static void check_agrees_with_aba(const char *name, const poe_model *m, rng *r, double tol)
{
    const int n = m->n;
    static poe_real q[N], qd[N], qdd[N], tau[N], back[N], fd[N];
    char what[160];
    rng_fill(r, q, n, 2);
    rng_fill(r, qd, n, 1);
    rng_fill(r, qdd, n, 1);
    poe_rnea(m, &data, q, qd, qdd, tau);
    poe_aba(m, &data, q, qd, tau, back);
    check_status(poe_forward_dynamics_crba(m, &data, q, qd, tau, NULL, fd), POE_OK, "fd crba");
    snprintf(what, sizeof what, "%s: CRBA + Cholesky = ABA", name);
    check_near_r(what, fd, back, n, tol);
}

/* With every link massless nothing resists: the accelerations are
 * undetermined. */
static void check_massless(rng *r)
{
    static poe_model m;
    poe_real q[5], qd[5], tau[5] = {0}, out[5];
    int i;
    massless_chain(r, &m);
    check_agrees_with_aba("massless intermediate links", &m, r, TOL_ID * 1e3);
    for (i = 0; i < m.n; ++i)
        memset(&m.G[i], 0, sizeof m.G[i]);
    rng_fill(r, q, 5, 1);
    rng_fill(r, qd, 5, 1);
    check_status(poe_forward_dynamics_crba(&m, &data, q, qd, tau, NULL, out), POE_ERR_SINGULAR,
                 "fd crba, massless model");
}

static void check_joint_limit(rng *r)
{
    static poe_model big;
    static poe_real q[N + 1], qd[N + 1], tau[N + 1], qdd[N + 1];
    random_tree(r, N, &big);
    check_agrees_with_aba("random tree of POE_MAX_JOINTS", &big, r, TOL_ID * 1e4);
    big.n = N + 1;
    check_status(poe_forward_dynamics_crba(&big, &data, q, qd, tau, NULL, qdd), POE_ERR_SIZE,
                 "fd crba n = N + 1");
    check_status(poe_cholesky(N + 1, M1), POE_ERR_SIZE, "cholesky n = N + 1");
}

/* Singular and near-singular mass matrices: refused, or answered with a
 * small residual |RNEA(qdd) - tau|, never garbage. */
static void check_singular(rng *r)
{
#ifdef POE_FLOAT
    const double refused = 1e-3, garbage = 0.1;
#else
    const double refused = 1e-8, garbage = 1e-3;
#endif
    static poe_model m;
    poe_real q[3], qd[3] = {(poe_real)0.1, (poe_real)0.2, (poe_real)0.3},
                   tau[3] = {1, (poe_real)0.5, (poe_real)0.2}, qdd[3];
    int trial, k, singular = 0, ok_garbage = 0;
    /* two joints on one axis, a massless link between: M is singular; in
     * rounding its last pivot is noise, which must not pass for a pivot */
    for (trial = 0; trial < 50; ++trial) {
        coincident_axes(r, &m);
        rng_fill(r, q, 2, 3);
        singular += poe_forward_dynamics_crba(&m, &data, q, qd, tau, NULL, qdd) == POE_ERR_SINGULAR;
        poe_crba(&m, &data, q, M1);
        singular += poe_cholesky(2, M1) == POE_ERR_SINGULAR;
    }
    check_true(singular == 100,
               "two joints on one axis: %d of 100 solves (CRBA + Cholesky, Cholesky of M) say "
               "singular", singular);

    /* a ZYZ wrist with massless inner links towards gimbal lock (q2 -> 0):
     * M gets as singular as q2^2; every answer is right or refused */
    spherical_wrist(&m, 1, 1);
    for (k = 0; k <= 12; ++k) {
        const double q2 = k == 12 ? 0 : pow(10, -k);
        poe_status st;
        q[0] = (poe_real)0.3;
        q[1] = (poe_real)q2;
        q[2] = (poe_real)-0.2;
        st = poe_forward_dynamics_crba(&m, &data, q, qd, tau, NULL, qdd);
        if (st == POE_OK && rnea_residual(&m, &data, q, qd, tau, qdd) > garbage) {
            ++ok_garbage;
            printf("FAIL: gimbal lock q2 = %g: CRBA + Cholesky gave residual %g\n", q2,
                   rnea_residual(&m, &data, q, qd, tau, qdd));
        }
        if (q2 <= refused)
            check_status(st, POE_ERR_SINGULAR, "fd crba at gimbal lock");
    }
    check_true(ok_garbage == 0, "near gimbal lock: %d garbage answers from CRBA + Cholesky",
               ok_garbage);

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
}

/* NaN in each input, a massless end link. */
static void check_bad_inputs(void)
{
    static poe_model m;
    poe_real q[2] = {0, 0}, qd[2] = {0, 0}, tau[2] = {0, 0}, out[2];
    poe_real *inputs[3];
    int k;
    inputs[0] = q;
    inputs[1] = qd;
    inputs[2] = tau;
    m = *two_link();
    for (k = 0; k < 3; ++k) {
        inputs[k][1] = (poe_real)NAN;
        check_status(poe_forward_dynamics_crba(&m, &data, q, qd, tau, NULL, out),
                     POE_ERR_NONFINITE, "fd_crba NaN input");
        inputs[k][1] = 0;
    }
    memset(&m.G[1], 0, sizeof m.G[1]);
    check_status(poe_forward_dynamics_crba(&m, &data, q, qd, tau, NULL, out), POE_ERR_SINGULAR,
                 "fd_crba massless end");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static poe_real nq[3], nqd[3], ntau[3], nfext[18], nA[9], nb[3], nout[3];
static poe_model nm, chain;

static poe_status c_fd(void) { return poe_forward_dynamics_crba(&nm, &data, nq, nqd, ntau, nfext, nout); }
static poe_status c_chol(void) { return poe_cholesky(3, nA); }
static poe_status c_chol_solve(void) { return poe_cholesky_solve(3, nA, nb); }

static void reset_inputs(rng *r)
{
    int i;
    nm = chain;
    rng_fill(r, nq, 3, 1);
    rng_fill(r, nqd, 3, 1);
    rng_fill(r, ntau, 3, 1);
    rng_fill(r, nfext, 18, 1);
    rng_fill(r, nb, 3, 1);
    for (i = 0; i < 9; ++i) /* symmetric positive definite */
        nA[i] = (poe_real)(i % 4 == 0 ? 2 : 0.5);
}

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"fd crba q", nq, 3, c_fd, 0}, {"fd crba qd", nqd, 3, c_fd, 0},
        {"fd crba tau", ntau, 3, c_fd, 0}, {"fd crba fext", nfext, 18, c_fd, 0},
        {"cholesky A", nA, 9, c_chol, 0}, {"cholesky solve b", nb, 3, c_chol_solve, 0},
        {"cholesky solve L", nA, 9, c_chol_solve, NONFINITE_LOWER},
    };
    planar_chain(3, &chain);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), reset_inputs, r);
}

int main(void)
{
    static poe_model m;
    rng r = {0xa54ff53a5f1d36f1ULL};
    planar_chain(5, &m);
    check_model("planar 5R", &m, &r, 1);
    puma_like(&m);
    check_model("Puma-like 6R", &m, &r, 1);
    random_tree(&r, 20, &m);
    check_model("random tree 20", &m, &r, 1);
    random_tree(&r, 40, &m);
    check_model("random tree 40", &m, &r, 0);
    spherical_wrist(&m, 0, 0);
    check_agrees_with_aba("wrist, zero-length links", &m, &r, TOL_ID * 100);
    spherical_wrist(&m, 0, 1);
    check_agrees_with_aba("wrist, massless zero-length links", &m, &r, TOL_ID * 100);
    check_massless(&r);
    check_joint_limit(&r);
    check_singular(&r);
    check_bad_inputs();
    check_nonfinite_inputs(&r);
    return check_summary("test_forward_dynamics");
}
