/* Rest-to-rest B-spline trajectories (trajectory.c): the variable map and
 * its round trip, rest at both ends, the convex hull (limits on the control
 * points bound the path), the gradient's chain rule, the straight line,
 * time scaling against central differences, ends in motion, bad input,
 * POE_MAX_JOINTS joints and one more, and NaN and Inf in every input. */
#include <string.h>
#include "check.h"

static void check_trajectory(rng *r, int degree)
{
    const int n = 4, m = 9;
    poe_trajectory tr;
    poe_real q0[4], q1[4], x[64 * 4], P[64 * 4], q[4], qd[4], qdd[4], back[64 * 4];
    poe_real lo[4] = {-1, -2, (poe_real)-0.5, -3}, hi[4] = {1, 2, (poe_real)0.5, 3};
    poe_real xl[64 * 4], xu[64 * 4];
    const poe_real T = (poe_real)2.5;
    const poe_real zero[4] = {0, 0, 0, 0};
    int fs, fe, k, j, nx;
    char what[128];
    for (fs = 0; fs < 2; ++fs)
        for (fe = 0; fe < 2; ++fe) {
            check_status(poe_trajectory_init(&tr, degree, m, n, fs, fe), POE_OK, "init");
            nx = poe_trajectory_num_variables(&tr);
            check_true(nx == (m - 2 * ((degree + 1) / 2) + fs + fe) * n, "variable count %d", nx);
            for (j = 0; j < n; ++j) {
                q0[j] = (poe_real)(lo[j] * 0.9 * rng_uniform(r));
                q1[j] = (poe_real)(hi[j] * 0.9 * rng_uniform(r));
            }
            /* random variables inside the bounds, stretched to the bounds */
            poe_trajectory_bounds(&tr, lo, hi, xl, xu);
            for (k = 0; k < nx; ++k)
                x[k] = xl[k] + (xu[k] - xl[k]) * (poe_real)((rng_uniform(r) + 1) / 2);
            check_status(poe_trajectory_control_points(&tr, x, q0, q1, P), POE_OK, "control points");
            poe_trajectory_variables(&tr, P, back);
            check_near_r("variables(control_points(x)) = x", back, x, nx, 0);
            /* rest at both ends: exactly */
            poe_trajectory_eval(&tr, P, T, 0, q, qd, qdd, NULL);
            snprintf(what, sizeof what, "degree %d: qd(0) = 0", degree);
            check_near_r(what, qd, zero, n, 0);
            if (degree == 5)
                check_near_r("quintic: qdd(0) = 0", qdd, zero, n, TOL_ID);
            check_near_r("q(0) = start", q, fs ? x : q0, n, TOL_ID);
            poe_trajectory_eval(&tr, P, T, T, q, qd, qdd, NULL);
            check_near_r("qd(T) = 0", qd, zero, n, TOL_ID);
            if (degree == 5)
                check_near_r("quintic: qdd(T) = 0", qdd, zero, n, TOL_ID);
            check_near_r("q(T) = end", q, fe ? x + nx - n : q1, n, TOL_ID);
            /* the convex hull: a dense sample stays within the limits */
            {
                int inside = 1;
                for (k = 0; k <= 400; ++k) {
                    poe_trajectory_eval(&tr, P, T, T * (poe_real)k / 400, q, NULL, NULL, NULL);
                    for (j = 0; j < n; ++j)
                        inside &= q[j] >= lo[j] - TOL_ID && q[j] <= hi[j] + TOL_ID;
                }
                check_true(inside, "limits on control points bound the path");
            }
            /* dJ/dx by the chain rule, for J = c . P (linear) */
            {
                poe_real c[64 * 4], dx[64 * 4], fd[64 * 4], xp[64 * 4], Pp[64 * 4];
                rng_fill(r, c, m * n, 1.0);
                poe_trajectory_gradient(&tr, c, dx);
                for (k = 0; k < nx; ++k) {
                    double Jp = 0, Jm = 0;
                    memcpy(xp, x, sizeof(poe_real) * nx);
                    xp[k] += 1;
                    poe_trajectory_control_points(&tr, xp, q0, q1, Pp);
                    for (j = 0; j < m * n; ++j)
                        Jp += (double)(c[j] * Pp[j]);
                    for (j = 0; j < m * n; ++j)
                        Jm += (double)(c[j] * P[j]);
                    fd[k] = (poe_real)(Jp - Jm);
                }
                check_near_r("trajectory gradient chain rule", dx, fd, nx, TOL_ID * 10);
            }
        }
    /* the straight line has evenly spaced control points and ends at rest */
    poe_trajectory_init(&tr, degree, m, n, 0, 0);
    poe_trajectory_straight_line(&tr, q0, q1, x);
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    poe_trajectory_eval(&tr, P, T, T / 2, q, NULL, NULL, NULL);
    for (j = 0; j < n; ++j)
        back[j] = (q0[j] + q1[j]) / 2;
    check_near_r("straight line passes the midpoint at T/2", q, back, n, TOL_ID);
    /* d/dT at fixed s against central differences */
    {
        const double h = FD_STEP;
        poe_real dq[4], dqd[4], dqdd[4], a[3][4], b[3][4], fd[8];
        const poe_real s = (poe_real)0.37;
        poe_trajectory_eval_dT(&tr, P, T, s * T, dq, dqd, dqdd);
        poe_trajectory_eval(&tr, P, (poe_real)(T + h), (poe_real)(s * (T + h)), a[0], a[1], a[2], NULL);
        poe_trajectory_eval(&tr, P, (poe_real)(T - h), (poe_real)(s * (T - h)), b[0], b[1], b[2], NULL);
        for (j = 0; j < n; ++j) {
            fd[j] = (poe_real)((a[1][j] - b[1][j]) / (2 * h));
            fd[4 + j] = (poe_real)((a[2][j] - b[2][j]) / (2 * h));
        }
        check_near_r("dqd/dT at fixed t/T", dqd, fd, n, TOL_FD);
        check_near_r("dqdd/dT at fixed t/T", dqdd, fd + 4, n, TOL_FD);
        check_near_r("dq/dT at fixed t/T", dq, zero, n, 0);
    }
}

/* An end that is not at rest: one control point tied to its configuration,
 * the next r - 1 free, so its velocity follows them. */
static void check_moving_ends(int degree)
{
    const int n = 2, m = 9, r = (degree + 1) / 2;
    poe_trajectory tr;
    poe_real q0[2] = {0, 1}, q1[2] = {2, -1}, x[64], P[64], back[64], q[2], qd[2];
    const poe_real T = 2;
    int k, nx;
    poe_trajectory_init(&tr, degree, m, n, 0, 0);
    check_status(poe_trajectory_set_rest(&tr, 0, 1), POE_OK, "set_rest");
    check_status(poe_trajectory_set_rest(&tr, 2, 1), POE_ERR_ARGUMENT, "set_rest 2");
    poe_trajectory_set_rest(&tr, 0, 1);
    nx = poe_trajectory_num_variables(&tr);
    check_true(nx == (m - 1 - r) * n, "moving start: %d variables", nx);
    check_true(poe_trajectory_variable_index(&tr, 1, 0) == 0, "row 1 is a variable");
    for (k = 0; k < nx; ++k)
        x[k] = (poe_real)(0.5 + 0.1 * k);
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    poe_trajectory_variables(&tr, P, back);
    check_near_r("moving start: variables round trip", back, x, nx, 0);
    poe_trajectory_eval(&tr, P, T, 0, q, qd, NULL, NULL);
    check_near_r("moving start: q(0) = start", q, q0, n, TOL_ID);
    check_true(fabs((double)qd[0]) > 0.1, "moving start: qd(0) = %g is free", (double)qd[0]);
    poe_trajectory_eval(&tr, P, T, T, q, qd, NULL, NULL);
    check_true(fabs((double)qd[0]) < TOL_ID, "the end is still at rest");
    poe_trajectory_straight_line(&tr, q0, q1, x);
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    poe_trajectory_eval(&tr, P, T, T, q, NULL, NULL, NULL);
    check_near_r("moving start: the straight line still ends at the goal", q, q1, n, TOL_ID);
}

static void check_errors(void)
{
    poe_trajectory tr;
    poe_real B[24], P[16] = {0};
    check_status(poe_trajectory_init(&tr, 4, 8, 2, 0, 0), POE_ERR_ARGUMENT, "quartic trajectory");
    check_status(poe_trajectory_init(&tr, 5, 5, 2, 0, 0), POE_ERR_SIZE, "quintic, 5 points");
    poe_trajectory_init(&tr, 3, 6, 2, 0, 0);
    check_status(poe_trajectory_eval(&tr, P, -1, 0, B, NULL, NULL, NULL), POE_ERR_ARGUMENT,
                 "negative duration");
    check_status(poe_trajectory_eval(&tr, P, 1, 2, B, NULL, NULL, NULL), POE_ERR_ARGUMENT,
                 "t after T");
    check_status(poe_trajectory_control_points(&tr, P, NULL, P, B), POE_ERR_NULL,
                 "fixed start not given");
}

/* POE_MAX_JOINTS joints, and one more refused. */
static void check_joint_limit(rng *r)
{
    static poe_real P[POE_MAX_CONTROL_POINTS * (POE_MAX_JOINTS + 1)], q[POE_MAX_JOINTS + 1],
        qd[POE_MAX_JOINTS + 1], qdd[POE_MAX_JOINTS + 1];
    const int n = POE_MAX_JOINTS;
    poe_trajectory tr;
    check_status(poe_trajectory_init(&tr, 3, 8, n, 0, 0), POE_OK, "trajectory of N joints");
    rng_fill(r, P, 8 * n, 1);
    check_status(poe_trajectory_eval(&tr, P, 2, 1, q, qd, qdd, NULL), POE_OK,
                 "trajectory eval of N joints");
    check_status(poe_trajectory_init(&tr, 3, 8, n + 1, 0, 0), POE_ERR_SIZE,
                 "trajectory of N + 1 joints");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static poe_real nP[8 * 3], nx[8 * 3], nq0[3], nq1[3], nlo[3], nhi[3], nT, nt, nout[12],
    nbounds[8 * 3];
static poe_trajectory ntr;

static poe_status c_tr_points(void) { return poe_trajectory_control_points(&ntr, nx, nq0, nq1, nP); }
static poe_status c_tr_vars(void) { return poe_trajectory_variables(&ntr, nP, nout); }
static poe_status c_tr_line(void) { return poe_trajectory_straight_line(&ntr, nq0, nq1, nout); }
static poe_status c_tr_grad(void) { return poe_trajectory_gradient(&ntr, nP, nout); }
static poe_status c_tr_bounds(void) { return poe_trajectory_bounds(&ntr, nlo, nhi, nout, nbounds); }
static poe_status c_tr_eval(void) { return poe_trajectory_eval(&ntr, nP, nT, nt, nout, nout + 3, nout + 6, nout + 9); }
static poe_status c_tr_eval_dT(void) { return poe_trajectory_eval_dT(&ntr, nP, nT, nt, nout, nout + 3, nout + 6); }

static void reset_inputs(rng *r, void *unused)
{
    int i;
    (void)unused;
    rng_fill(r, nP, 24, 1);
    rng_fill(r, nx, 24, 1);
    rng_fill(r, nq0, 3, 1);
    rng_fill(r, nq1, 3, 1);
    nT = 2;
    nt = (poe_real)0.5;
    for (i = 0; i < 3; ++i) {
        nlo[i] = -1;
        nhi[i] = 2;
    }
    poe_trajectory_init(&ntr, 3, 8, 3, 0, 0);
}

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"trajectory x", nx, 6, c_tr_points, 0}, {"trajectory q0", nq0, 3, c_tr_points, 0},
        {"trajectory q1", nq1, 3, c_tr_points, 0}, {"trajectory variables P", nP, 24, c_tr_vars, 0},
        {"straight line q0", nq0, 3, c_tr_line, 0}, {"straight line q1", nq1, 3, c_tr_line, 0},
        {"trajectory gradient dP", nP, 24, c_tr_grad, 0},
        {"trajectory bounds", nlo, 3, c_tr_bounds, NONFINITE_INF_OK},
        {"trajectory eval P", nP, 24, c_tr_eval, 0},
        {"trajectory eval T", &nT, 1, c_tr_eval, 0}, {"trajectory eval t", &nt, 1, c_tr_eval, 0},
        {"trajectory eval_dT P", nP, 24, c_tr_eval_dT, 0},
    };
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), reset_inputs, NULL, r);
}

int main(void)
{
    rng r = {0x9b05688c2b3e6c1fULL};
    check_trajectory(&r, 3);
    check_trajectory(&r, 5);
    check_moving_ends(3);
    check_moving_ends(5);
    check_errors();
    check_joint_limit(&r);
    check_nonfinite_inputs(&r);
    return check_summary("test_trajectory");
}
