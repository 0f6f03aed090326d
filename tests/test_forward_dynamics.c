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
        random_motion(r, n, q, qd, qdd, fext, with_fext);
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

/* poe_forward_dynamics_crba as an fd_solver (models.h). */
static poe_status crba_cholesky(const poe_model *m, poe_data *d, const poe_real *q,
                                const poe_real *qd, const poe_real *tau, poe_real *qdd)
{
    return poe_forward_dynamics_crba(m, d, q, qd, tau, NULL, qdd);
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

/* Cholesky of a singular CRBA matrix (two joints on one axis, a massless
 * link between them: 50 random poses) and of [[1, 1], [1, 1 + e]]: a pivot
 * is kept while it is above rounding, refused below. */
static void check_cholesky_pivots(rng *r)
{
    static poe_model m;
    poe_real q[2];
    int trial, k, singular = 0;
    for (trial = 0; trial < 50; ++trial) {
        coincident_axes(r, &m);
        rng_fill(r, q, 2, 3);
        poe_crba(&m, &data, q, M1);
        singular += poe_cholesky(2, M1) == POE_ERR_SINGULAR;
    }
    check_true(singular == 50, "two joints on one axis: %d of 50 CRBA matrices singular", singular);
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
    poe_real *const inputs[3] = {q, qd, tau};
    int k;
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
static test_inputs in; /* x: tau, g: the right-hand side of the solve */
static poe_real nA[9], nout[3];

static poe_status c_fd(void)
{
    return poe_forward_dynamics_crba(&in.m, &data, in.q, in.qd, in.x, in.fext, nout);
}
static poe_status c_chol(void) { return poe_cholesky(3, nA); }
static poe_status c_chol_solve(void) { return poe_cholesky_solve(3, nA, in.g); }

static void reset_inputs(rng *r, void *inputs)
{
    int i;
    test_inputs_reset(r, inputs);
    for (i = 0; i < 9; ++i) /* symmetric positive definite */
        nA[i] = (poe_real)(i % 4 == 0 ? 2 : 0.5);
}

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"fd crba q", in.q, 3, c_fd, 0}, {"fd crba qd", in.qd, 3, c_fd, 0},
        {"fd crba tau", in.x, 3, c_fd, 0}, {"fd crba fext", in.fext, 18, c_fd, 0},
        {"cholesky A", nA, 9, c_chol, 0}, {"cholesky solve b", in.g, 3, c_chol_solve, 0},
        {"cholesky solve L", nA, 9, c_chol_solve, NONFINITE_LOWER},
    };
    test_inputs_init(&in);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), reset_inputs, &in, r);
}

int main(void)
{
    static poe_model m;
    rng r = {0xa54ff53a5f1d36f1ULL};
    for_each_test_model(&r, check_model);
    spherical_wrist(&m, 0, 0);
    check_agrees_with_aba("wrist, zero-length links", &m, &r, TOL_ID * 100);
    spherical_wrist(&m, 0, 1);
    check_agrees_with_aba("wrist, massless zero-length links", &m, &r, TOL_ID * 100);
    massless_chain(&r, &m);
    check_agrees_with_aba("massless intermediate links", &m, &r, TOL_ID * 1e3);
    check_joint_limit(&r);
    check_singular_solver("CRBA + Cholesky", crba_cholesky, &data, &r);
    check_cholesky_pivots(&r);
    check_bad_inputs();
    check_nonfinite_inputs(&r);
    return check_summary("test_forward_dynamics");
}
