/* The derivatives of forward dynamics (aba_derivatives.c): dqdd/dq, dqdd/dqd
 * and M^-1 against central differences of poe_aba on random trees (not in
 * depth-first order, with off-origin screws, prismatic joints and external
 * wrenches), M^-1 against CRBA's M, the accelerations against poe_aba, all
 * three against Pinocchio's computeABADerivatives (data/golden), a tree of
 * POE_MAX_JOINTS joints, singular mass matrices, bad arguments, and NaN and
 * Inf in every input. */
#include <string.h>
#include "golden.h"
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;
static poe_real dq[N * N], dqd[N * N], Minv[N * N], fd[N * N], M[N * N], I[N * N];

/* max |a - b| / max |b| over n values */
static double rel_error(const poe_real *a, const poe_real *b, int n)
{
    double e = 0, s = 0;
    int i;
    for (i = 0; i < n; ++i) {
        e = fmax(e, fabs((double)a[i] - (double)b[i]));
        s = fmax(s, fabs((double)b[i]));
    }
    return e / s;
}

/* The three matrices against central differences of ABA, M^-1 M = 1, and
 * the accelerations against poe_aba; tau from RNEA of a random motion, so
 * that the accelerations are of order one. Central differences of a
 * function computed with relative error e carry an error of up to e / h
 * (h the step), which adds to the tolerance; e is measured as poe_aba's
 * round trip ABA(RNEA(qdd)) - qdd. In double that is negligible; in float it
 * leaves the comparison as strict as the precision allows, loose on the
 * Puma-like arm (whose light wrist makes M ill-conditioned: e / h ~ 1),
 * which the golden states check against Pinocchio instead. */
static void check_model(const char *name, const poe_model *m, rng *r, int with_fext)
{
    const int n = m->n;
    poe_real q[N], qd[N], qdd[N], tau[N], qdd2[N], fext[6 * N];
    char what[160];
    int s, i, j, k, w;
    check_status(poe_model_validate(m), POE_OK, name);
    for (s = 0; s < 3; ++s) {
        double noise;
        random_motion(r, n, q, qd, qdd, fext, with_fext);
        poe_rnea_fext(m, &data, q, qd, qdd, fext, tau);
        check_status(poe_aba_derivatives_fext(m, &data, q, qd, tau, fext, qdd2, dq, dqd, Minv),
                     POE_OK, "aba_derivatives_fext");
        snprintf(what, sizeof what, "%s: derivative pass qdd = ABA(RNEA(qdd))", name);
        check_near_r(what, qdd2, qdd, n, TOL_ID * 1e3);
        poe_aba_fext(m, &data, q, qd, tau, fext, qdd2);
        noise = rel_error(qdd2, qdd, n) / FD_STEP;
        for (w = 0; w < 3; ++w) {
            static const char *const of[3] = {"dqdd/dq", "dqdd/dqd", "M^-1 (dqdd/dtau)"};
            central_differences(poe_aba_fext, m, &data, q, qd, tau, fext, w, fd);
            snprintf(what, sizeof what, "%s: %s vs central differences", name, of[w]);
            check_near_r(what, w == 0 ? dq : w == 1 ? dqd : Minv, fd, n * n, TOL_FD + noise);
        }
        check_status(poe_crba(m, &data, q, M), POE_OK, "crba");
        for (i = 0; i < n; ++i)
            for (j = 0; j < n; ++j) {
                double sum = 0;
                for (k = 0; k < n; ++k)
                    sum += (double)(Minv[i * n + k] * M[k * n + j]);
                fd[i * n + j] = (poe_real)sum;
                I[i * n + j] = (poe_real)(i == j);
            }
        snprintf(what, sizeof what, "%s: M^-1 M = 1", name);
        check_near_r(what, fd, I, n * n, TOL_ID * 1e3);
    }
}

static void check_golden(const char *name, const poe_model *m, const golden_state *s)
{
    poe_real q[N], qd[N], tau[N];
    golden_to_real(&s->q, q);
    golden_to_real(&s->qd, qd);
    golden_to_real(&s->aba_tau, tau);
    check_status(poe_aba_derivatives(m, &data, q, qd, tau, dq, dqd, Minv), POE_OK,
                 "aba_derivatives");
    golden_compare(name, &s->aba_dqdd_dq, dq);
    golden_compare(name, &s->aba_dqdd_dqd, dqd);
    golden_compare(name, &s->aba_minv, Minv);
}

/* POE_MAX_JOINTS joints (M^-1 against poe_cholesky's solves), and one more
 * refused. */
static void check_joint_limit(rng *r)
{
    static poe_model big;
    static poe_real q[N + 1], qd[N + 1], tau[N + 1], col[N];
    int i, j;
    random_tree(r, N, &big);
    rng_fill(r, q, N, 1);
    rng_fill(r, qd, N, 1);
    rng_fill(r, tau, N, 1);
    check_status(poe_aba_derivatives(&big, &data, q, qd, tau, dq, dqd, Minv), POE_OK,
                 "aba_derivatives at POE_MAX_JOINTS");
    poe_crba(&big, &data, q, M);
    check_status(poe_cholesky(N, M), POE_OK, "cholesky at POE_MAX_JOINTS");
    for (j = 0; j < N; ++j) {
        for (i = 0; i < N; ++i)
            col[i] = (poe_real)(i == j);
        poe_cholesky_solve(N, M, col);
        for (i = 0; i < N; ++i)
            fd[i * N + j] = col[i];
    }
    check_near_r("M^-1 = Cholesky solves at POE_MAX_JOINTS", Minv, fd, N * N, TOL_ID * 1e3);
    big.n = N + 1;
    check_status(poe_aba_derivatives(&big, &data, q, qd, tau, dq, dqd, Minv), POE_ERR_SIZE,
                 "aba_derivatives n = N + 1");
}

/* The derivatives as a forward dynamics solver, for check_singular_solver:
 * its accelerations, or its refusal. */
static poe_status solve_by_derivatives(const poe_model *m, poe_data *d, const poe_real *q,
                                       const poe_real *qd, const poe_real *tau, poe_real *qdd)
{
    return poe_aba_derivatives_fext(m, d, q, qd, tau, NULL, qdd, dq, dqd, Minv);
}

/* NULLs, a broken tree, a massless end link. */
static void check_bad_inputs(void)
{
    static poe_model m;
    poe_real q[2] = {0, 0}, qd[2] = {0, 0}, tau[2] = {0, 0}, d1[4], d2[4], d3[4];
    m = *two_link();
    check_status(poe_aba_derivatives(&m, &data, q, qd, tau, d1, NULL, d3), POE_ERR_NULL,
                 "aba_derivatives NULL output");
    check_status(poe_aba_derivatives(&m, &data, q, qd, tau, d1, d2, NULL), POE_ERR_NULL,
                 "aba_derivatives NULL Minv");
    check_status(poe_aba_derivatives(&m, &data, NULL, qd, tau, d1, d2, d3), POE_ERR_NULL,
                 "aba_derivatives NULL q");
    check_status(poe_aba_derivatives(NULL, &data, q, qd, tau, d1, d2, d3), POE_ERR_NULL,
                 "aba_derivatives NULL model");
    m.parent[1] = 5;
    check_status(poe_aba_derivatives(&m, &data, q, qd, tau, d1, d2, d3), POE_ERR_PARENT,
                 "aba_derivatives bad parent");
    m = *two_link();
    memset(&m.G[1], 0, sizeof m.G[1]);
    check_status(poe_aba_derivatives(&m, &data, q, qd, tau, d1, d2, d3), POE_ERR_SINGULAR,
                 "aba_derivatives massless end");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static test_inputs in; /* x: tau */
static poe_real nout[3];

static poe_status c_deriv(void)
{
    return poe_aba_derivatives_fext(&in.m, &data, in.q, in.qd, in.x, in.fext, nout, dq, dqd, Minv);
}

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"aba_derivatives q", in.q, 3, c_deriv, 0},
        {"aba_derivatives qd", in.qd, 3, c_deriv, 0},
        {"aba_derivatives tau", in.x, 3, c_deriv, 0},
        {"aba_derivatives fext", in.fext, 18, c_deriv, 0},
        {"aba_derivatives, model G m", &in.m.G[2].m, 1, c_deriv, 0},
    };
    test_inputs_init(&in);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), test_inputs_reset, &in, r);
}

int main(int argc, char **argv)
{
    rng r = {0x3c6ef372fe94f82bULL};
    for_each_test_model(&r, check_model);
    golden_check_all(argc > 1 ? argv[1] : "data/golden", check_golden);
    check_joint_limit(&r);
    check_singular_solver("ABA derivatives", solve_by_derivatives, &data, &r);
    check_bad_inputs();
    check_nonfinite_inputs(&r);
    return check_summary("test_aba_derivatives");
}
