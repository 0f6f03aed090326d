/* The derivatives of RNEA (rnea_derivatives.c): dtau/dq, dtau/dqd and
 * dtau/dqdd against central differences on random trees (not in
 * depth-first order, with off-origin screws, prismatic joints and external
 * wrenches), the vector-Jacobian products and the linearization's life
 * cycle, the derivatives against Pinocchio (data/golden), prismatic chains
 * (dtau/dq = dtau/dqd = 0, dtau/dqdd = M in closed form), dtau/dqdd
 * against CRBA at POE_MAX_JOINTS and one over it, overflow, bad
 * arguments, and NaN and Inf in every input. */
#include <string.h>
#include "golden.h"
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;
static poe_real dq[N * N], dqd[N * N], dqdd[N * N], fd[N * N], M[N * N];

/* dtau/dq, dtau/dqd and dtau/dqdd against central differences of RNEA,
 * and the vector-Jacobian products against g^T times them. */
static void check_model(const char *name, const poe_model *m, rng *r, int with_fext)
{
    const int n = m->n;
    poe_real q[N], qd[N], qdd[N], tau[N], tau2[N], fext[6 * N];
    char what[160];
    int s;
    check_status(poe_model_validate(m), POE_OK, name);
    for (s = 0; s < 3; ++s) {
        random_motion(r, n, q, qd, qdd, fext, with_fext);

        check_status(poe_rnea_derivatives_fext(m, &data, q, qd, qdd, fext, tau2, dq, dqd, dqdd),
                     POE_OK, "rnea_derivatives_fext");
        poe_rnea_fext(m, &data, q, qd, qdd, fext, tau);
        snprintf(what, sizeof what, "%s: derivative pass tau = rnea", name);
        check_near_r(what, tau2, tau, n, TOL_ID * 10);
        central_differences(poe_rnea_fext, m, &data, q, qd, qdd, fext, 0, fd);
        snprintf(what, sizeof what, "%s: dtau/dq vs central differences", name);
        check_near_r(what, dq, fd, n * n, TOL_FD);
        central_differences(poe_rnea_fext, m, &data, q, qd, qdd, fext, 1, fd);
        snprintf(what, sizeof what, "%s: dtau/dqd vs central differences", name);
        check_near_r(what, dqd, fd, n * n, TOL_FD);
        central_differences(poe_rnea_fext, m, &data, q, qd, qdd, fext, 2, fd);
        snprintf(what, sizeof what, "%s: dtau/dqdd vs central differences", name);
        check_near_r(what, dqdd, fd, n * n, TOL_FD);

        { /* g^T dtau/dx without the matrices */
            poe_real gw[N], gq[N], gqd[N], gqdd[N], ref[3][N];
            int i, j;
            rng_fill(r, gw, n, 1.0);
            check_status(poe_rnea_linearize(m, &data, q, qd, qdd, fext, tau2), POE_OK, "linearize");
            check_status(poe_rnea_linearization_vjp(m, &data, gw, gq, gqd, gqdd), POE_OK, "vjp");
            for (j = 0; j < n; ++j) {
                double a = 0, b = 0, c = 0;
                for (i = 0; i < n; ++i) {
                    a += (double)(gw[i] * dq[i * n + j]);
                    b += (double)(gw[i] * dqd[i * n + j]);
                    c += (double)(gw[i] * dqdd[i * n + j]);
                }
                ref[0][j] = (poe_real)a;
                ref[1][j] = (poe_real)b;
                ref[2][j] = (poe_real)c;
            }
            snprintf(what, sizeof what, "%s: vjp = g^T dtau/dq", name);
            check_near_r(what, gq, ref[0], n, TOL_ID * 100);
            snprintf(what, sizeof what, "%s: vjp = g^T dtau/dqd", name);
            check_near_r(what, gqd, ref[1], n, TOL_ID * 100);
            snprintf(what, sizeof what, "%s: vjp = g^T dtau/dqdd", name);
            check_near_r(what, gqdd, ref[2], n, TOL_ID * 100);
            { /* in one call, without the composites */
                poe_real t1[N], a1[N], b1[N], c1[N];
                check_status(poe_rnea_vjp(m, &data, q, qd, qdd, fext, gw, t1, a1, b1, c1),
                             POE_OK, "rnea_vjp");
                snprintf(what, sizeof what, "%s: rnea_vjp tau = rnea", name);
                check_near_r(what, t1, tau, n, TOL_ID * 10);
                snprintf(what, sizeof what, "%s: rnea_vjp = g^T dtau/dq, dqd, dqdd", name);
                check_near_r(what, a1, ref[0], n, TOL_ID * 100);
                check_near_r(what, b1, ref[1], n, TOL_ID * 100);
                check_near_r(what, c1, ref[2], n, TOL_ID * 100);
                check_status(poe_rnea_linearization_vjp(m, &data, gw, gq, gqd, gqdd),
                             POE_ERR_ARGUMENT, "rnea_vjp leaves no linearization");
                check_status(poe_rnea_linearize(m, &data, q, qd, qdd, fext, tau2), POE_OK,
                             "linearize again");
            }
            poe_jacobian(m, &data, q, 0, NULL, POE_FRAME_WORLD, fd);
            check_status(poe_rnea_linearization_vjp(m, &data, gw, gq, gqd, gqdd), POE_ERR_ARGUMENT,
                         "vjp after another call voids the linearization");
        }
    }
}

static void check_golden(const char *name, const poe_model *m, const golden_state *s)
{
    poe_real q[N], qd[N], qdd[N];
    golden_to_real(&s->q, q);
    golden_to_real(&s->qd, qd);
    golden_to_real(&s->qdd, qdd);
    check_status(poe_rnea_derivatives(m, &data, q, qd, qdd, dq, dqd, M), POE_OK,
                 "rnea_derivatives");
    golden_compare(name, &s->dtau_dq, dq);
    golden_compare(name, &s->dtau_dqd, dqd);
    check_near("rnea_derivatives dtau/dqdd vs mass", M, s->mass.v, m->n * m->n, TOL_GOLDEN);
}

/* With only prismatic joints nothing rotates (models.h,
 * prismatic_closed_form): dtau/dq = dtau/dqd = 0, dtau/dqdd = M. */
static void check_prismatic(rng *r)
{
    static poe_model m;
    static double Mref[N * N];
    static const double zeros[N * N] = {0};
    const int n = 5;
    poe_real q[5], qd[5], qdd[5];
    double gref[5];
    prismatic_chain(r, &m);
    rng_fill(r, q, n, 2);
    prismatic_closed_form(&m, &data, q, Mref, gref);
    rng_fill(r, qd, n, 3);
    rng_fill(r, qdd, n, 2);
    check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, dq, dqd, dqdd), POE_OK,
                 "derivatives");
    check_near("prismatic chain: dtau/dq = 0", dq, zeros, n * n, TOL_ID);
    check_near("prismatic chain: dtau/dqd = 0", dqd, zeros, n * n, TOL_ID);
    check_near("prismatic chain: dtau/dqdd = M", dqdd, Mref, n * n, TOL_ID);
}

/* POE_MAX_JOINTS joints, and one more refused. */
static void check_joint_limit(rng *r)
{
    static poe_model big;
    static poe_real q[N + 1], qd[N + 1], qdd[N + 1], tau[N + 1];
    random_tree(r, N, &big);
    rng_fill(r, q, N, 1);
    rng_fill(r, qd, N, 1);
    rng_fill(r, qdd, N, 1);
    check_status(poe_rnea_derivatives(&big, &data, q, qd, qdd, dq, dqd, dqdd), POE_OK,
                 "derivatives at POE_MAX_JOINTS");
    poe_crba(&big, &data, q, M);
    check_near_r("dtau/dqdd = CRBA at POE_MAX_JOINTS", dqdd, M, N * N, TOL_ID * 100);
    big.n = N + 1;
    check_status(poe_rnea_derivatives(&big, &data, q, qd, qdd, dq, dqd, dqdd), POE_ERR_SIZE,
                 "derivatives n = N + 1");
    check_status(poe_rnea_linearize(&big, &data, q, qd, qdd, NULL, tau), POE_ERR_SIZE,
                 "linearize n = N + 1");
}

/* Finite inputs whose derivatives overflow: a status. */
static void check_overflow(rng *r)
{
    static poe_model m;
    poe_real q[6], qd[6], qdd[6];
    int i;
    puma_like(&m);
    rng_fill(r, q, 6, 2);
    rng_fill(r, qdd, 6, 1);
    for (i = 0; i < 6; ++i)
        qd[i] = (poe_real)HUGE_REAL;
    check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, dq, dqd, dqdd), POE_ERR_NONFINITE,
                 "derivatives, huge qd");
}

/* A NULL output, NaN in each state vector, a broken tree. */
static void check_bad_inputs(void)
{
    static poe_model m;
    poe_real q[2] = {0, 0}, qd[2] = {0, 0}, qdd[2] = {0, 0}, d1[4], d2[4], d3[4];
    poe_real *const inputs[3] = {q, qd, qdd};
    int k;
    m = *two_link();
    check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, d1, NULL, d3), POE_ERR_NULL,
                 "derivatives NULL output");
    for (k = 0; k < 3; ++k) {
        inputs[k][1] = (poe_real)NAN;
        check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, d1, d2, d3), POE_ERR_NONFINITE,
                     "derivatives NaN input");
        inputs[k][1] = 0;
    }
    m.parent[1] = 5;
    check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, d1, d2, d3), POE_ERR_PARENT,
                 "derivatives bad parent");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static test_inputs in; /* x: qdd */
static poe_real nout[3];

static poe_status c_deriv(void)
{
    return poe_rnea_derivatives_fext(&in.m, &data, in.q, in.qd, in.x, in.fext, nout, dq, dqd, dqdd);
}
static poe_status c_linearize(void)
{
    return poe_rnea_linearize(&in.m, &data, in.q, in.qd, in.x, in.fext, nout);
}
static poe_status c_vjp(void)
{
    poe_rnea_linearize(&in.m, &data, in.q, in.qd, in.x, NULL, nout);
    return poe_rnea_linearization_vjp(&in.m, &data, in.g, dq, dqd, dqdd);
}

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"derivatives q", in.q, 3, c_deriv, 0}, {"derivatives qd", in.qd, 3, c_deriv, 0},
        {"derivatives qdd", in.x, 3, c_deriv, 0}, {"derivatives fext", in.fext, 18, c_deriv, 0},
        {"linearize q", in.q, 3, c_linearize, 0}, {"linearize fext", in.fext, 18, c_linearize, 0},
        {"vjp g", in.g, 3, c_vjp, 0},
    };
    test_inputs_init(&in);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), test_inputs_reset, &in, r);
}

int main(int argc, char **argv)
{
    rng r = {0x1234567887654321ULL};
    for_each_test_model(&r, check_model);
    golden_check_all(argc > 1 ? argv[1] : "data/golden", check_golden);
    check_prismatic(&r);
    check_joint_limit(&r);
    check_overflow(&r);
    check_bad_inputs();
    check_nonfinite_inputs(&r);
    return check_summary("test_rnea_derivatives");
}
