/* Closed loops and the constrained forward dynamics (loop.c,
 * constrained_dynamics.c): the closure error's derivative against central
 * differences, the loops' Jacobian against the frames' point Jacobians
 * (jacobian.c), the bias acceleration against central differences of the
 * Jacobian along qd, the cut wrenches' torques and their derivative; the
 * constrained accelerations satisfy the tree's dynamics with the cut
 * wrenches and the loops' acceleration; Baumgarte's stabilization closes
 * an open four-bar; redundant loops, bad loops, bad arguments and NaN or
 * Inf in every input are refused. Pinocchio's constraintDynamics checks
 * the same on real closed chains (tests/python/test_loops.py). */
#include <string.h>
#include "models.h"

#define N POE_MAX_JOINTS
#define ROWS POE_MAX_LOOP_ROWS
static poe_data data;
static poe_loop_data ldata;

/* The pose of frame f at q in the base frame. */
static poe_transform frame_at(const poe_model *m, const poe_loop_frame *f, const poe_real *q)
{
    poe_transform X = f->placement;
    if (f->link >= 0) {
        poe_transform L;
        poe_forward_kinematics(m, &data, q);
        L = data.X[f->link];
        poe_se3_mul(&L, &f->placement, &X);
    }
    return X;
}

/* A loop on the model m, closed at q0: frame A on link a at the placement
 * PA, frame B on link b (-1: the base) placed where A is at q0. */
static void closed_loop(const poe_model *m, int a, int b, int axes, int rot, const poe_real *q0,
                        const poe_transform *PA, poe_loop *l)
{
    poe_transform XA, XB, inv;
    l->frame[0].link = a;
    l->frame[0].placement = *PA;
    l->frame[1].link = b;
    tf_set(NULL, 0, 0, 0, &l->frame[1].placement);
    XA = frame_at(m, &l->frame[0], q0);
    XB = frame_at(m, &l->frame[1], q0); /* the link's pose: B's placement is 1 */
    poe_se3_inv(&XB, &inv);
    poe_se3_mul(&inv, &XA, &l->frame[1].placement);
    l->axes = axes;
    l->rotation_axes = rot;
}

/* The joints from the base to link i. */
static int depth(const poe_model *m, int i)
{
    int k = 0;
    for (; i >= 0; i = m->parent[i])
        ++k;
    return k;
}

/* 1 if the paths from the base to links a and b share a joint. */
static int paths_meet(const poe_model *m, int a, int b)
{
    int i, j;
    for (i = a; i >= 0; i = m->parent[i])
        for (j = b; j >= 0; j = m->parent[j])
            if (i == j)
                return 1;
    return 0;
}

/* The loops of a test model, closed at q0, of full rank: on the planar
 * chain a planar weld (x, z, rotation y) of its last link to its second;
 * on the others the deepest link welded to the base (a spherical cut when
 * fewer than 8 joints move it) and, when a link of depth 3 or more lies on
 * another branch, that link held to the base by a spherical cut, at random
 * placements. */
static int test_loops(const char *name, const poe_model *m, rng *r, const poe_real *q0,
                      poe_loop *loops)
{
    const int n = m->n;
    const double p[3] = {0.1 * rng_uniform(r), 0.1 * rng_uniform(r), 0.1 * rng_uniform(r)};
    poe_transform PA;
    int i, deep = 0;
    if (strncmp(name, "planar", 6) == 0) {
        tf_set(NULL, 0.2, 0, 0, &PA);
        closed_loop(m, n - 1, 1, POE_LOOP_X | POE_LOOP_Z, POE_LOOP_Y, q0, &PA, &loops[0]);
        return 1;
    }
    for (i = 0; i < n; ++i)
        if (depth(m, i) > depth(m, deep))
            deep = i;
    tf_from_axis_angle(r, 1.0, p, &PA);
    closed_loop(m, deep, -1, 7, depth(m, deep) >= 8 ? 7 : 0, q0, &PA, &loops[0]);
    for (i = n - 1; i >= 0; --i)
        if (depth(m, i) >= 3 && !paths_meet(m, i, deep)) {
            tf_from_axis_angle(r, 1.0, p, &PA);
            closed_loop(m, i, -1, 7, 0, q0, &PA, &loops[1]);
            return 2;
        }
    return 1;
}

/* de/dq against central differences of e, near and at the closure; at
 * the closure the rotation rows of de/dq equal those of J_c. */
static void check_error_derivative(const char *name, const poe_model *m, const poe_loop *loops,
                                   int count, const poe_real *q0, rng *r)
{
    const int n = m->n;
    static poe_real q[N], e[ROWS], ep[ROWS], em[ROWS], D[ROWS * N], F[ROWS * N], J[ROWS * N];
    char what[200];
    int rows, j, i, trial;
    poe_loops_check(m, loops, count, &rows);
    for (trial = 0; trial < 2; ++trial) {
        memcpy(q, q0, sizeof(poe_real) * (size_t)n);
        if (trial)
            for (j = 0; j < n; ++j)
                q[j] += (poe_real)(0.3 * rng_uniform(r));
        check_status(poe_loop_error(m, &data, loops, count, q, e, D), POE_OK, "loop error");
        for (j = 0; j < n; ++j) {
            const poe_real keep = q[j];
            q[j] = (poe_real)(keep + FD_STEP);
            poe_loop_error(m, &data, loops, count, q, ep, NULL);
            q[j] = (poe_real)(keep - FD_STEP);
            poe_loop_error(m, &data, loops, count, q, em, NULL);
            q[j] = keep;
            for (i = 0; i < rows; ++i)
                F[i * n + j] = (poe_real)((ep[i] - em[i]) / (2 * FD_STEP));
        }
        snprintf(what, sizeof what, "%s: de/dq vs central differences (%s)", name,
                 trial ? "open" : "closed");
        check_near_r(what, D, F, rows * n, TOL_FD);
        if (!trial) {
            snprintf(what, sizeof what, "%s: closed loops: e = 0", name);
            check_near(what, e, (const double[ROWS]){0}, rows, TOL_ID);
            poe_loop_jacobian(m, &data, loops, count, q, J);
            snprintf(what, sizeof what, "%s: closed loops: de/dq = J_c", name);
            check_near_r(what, D, J, rows * n, TOL_ID * 10);
        }
    }
}

/* J_c against the differences of the frames' world point Jacobians
 * (poe_jacobian), its held rows; nu = J_c qd; e of poe_loop_motion. */
static void check_jacobian(const char *name, const poe_model *m, const poe_loop *loops,
                           int count, const poe_real *q, const poe_real *qd)
{
    const int n = m->n;
    static poe_real J[ROWS * N], Jf[6 * N], ref[ROWS * N], e[ROWS], e2[ROWS], nu[ROWS],
        Jqd[ROWS];
    char what[200];
    int l, f, r, j, row = 0, rows;
    poe_loops_check(m, loops, count, &rows);
    check_status(poe_loop_jacobian(m, &data, loops, count, q, J), POE_OK, "loop jacobian");
    for (l = 0; l < count; ++l) {
        poe_real full[6 * N] = {0};
        for (f = 0; f < 2; ++f) {
            const poe_loop_frame *fr = &loops[l].frame[f];
            if (fr->link < 0)
                continue;
            poe_jacobian(m, &data, q, fr->link, fr->placement.p, POE_FRAME_WORLD, Jf);
            for (j = 0; j < 6 * n; ++j)
                full[j] += (f ? 1 : -1) * Jf[j];
        }
        for (r = 0; r < 6; ++r)
            if ((r < 3 ? loops[l].rotation_axes : loops[l].axes) >> (r % 3) & 1)
                memcpy(ref + (size_t)(row++) * n, full + r * n, sizeof(poe_real) * (size_t)n);
    }
    snprintf(what, sizeof what, "%s: J_c = J_B - J_A (poe_jacobian)", name);
    check_near_r(what, J, ref, rows * n, TOL_ID);
    check_status(poe_loop_motion(m, &data, loops, count, q, qd, e, nu, NULL), POE_OK, "motion");
    for (r = 0; r < rows; ++r) {
        Jqd[r] = 0;
        for (j = 0; j < n; ++j)
            Jqd[r] += J[r * n + j] * qd[j];
    }
    snprintf(what, sizeof what, "%s: nu = J_c qd", name);
    check_near_r(what, nu, Jqd, rows, TOL_ID * 10);
    poe_loop_error(m, &data, loops, count, q, e2, NULL);
    snprintf(what, sizeof what, "%s: e of poe_loop_motion = poe_loop_error", name);
    check_near_r(what, e, e2, rows, TOL_ID);
}

/* dJ_c/dt qd against (J_c(q + h qd) - J_c(q - h qd)) qd / 2h. */
static void check_bias(const char *name, const poe_model *m, const poe_loop *loops, int count,
                       const poe_real *q, const poe_real *qd)
{
    const int n = m->n;
    static poe_real qs[N], Jp[ROWS * N], Jm[ROWS * N], bias[ROWS], fd[ROWS];
    char what[200];
    int rows, j, r;
    poe_loops_check(m, loops, count, &rows);
    check_status(poe_loop_motion(m, &data, loops, count, q, qd, NULL, NULL, bias), POE_OK,
                 "bias");
    for (j = 0; j < n; ++j)
        qs[j] = (poe_real)(q[j] + FD_STEP * qd[j]);
    poe_loop_jacobian(m, &data, loops, count, qs, Jp);
    for (j = 0; j < n; ++j)
        qs[j] = (poe_real)(q[j] - FD_STEP * qd[j]);
    poe_loop_jacobian(m, &data, loops, count, qs, Jm);
    for (r = 0; r < rows; ++r) {
        double s = 0;
        for (j = 0; j < n; ++j)
            s += (double)((Jp[r * n + j] - Jm[r * n + j]) * qd[j]);
        fd[r] = (poe_real)(s / (2 * FD_STEP));
    }
    snprintf(what, sizeof what, "%s: dJ_c/dt qd vs central differences", name);
    check_near_r(what, bias, fd, rows, TOL_FD);
}

/* d(J_c qd)/dq at fixed qd against central differences of nu. */
static void check_velocity_derivative(const char *name, const poe_model *m,
                                      const poe_loop *loops, int count, const poe_real *q0,
                                      const poe_real *qd)
{
    const int n = m->n;
    static poe_real q[N], D[ROWS * N], F[ROWS * N], np[ROWS], nm[ROWS];
    char what[200];
    int rows, j, i;
    poe_loops_check(m, loops, count, &rows);
    memcpy(q, q0, sizeof(poe_real) * (size_t)n);
    check_status(poe_loop_velocity_derivative(m, &data, loops, count, q, qd, D), POE_OK,
                 "velocity derivative");
    for (j = 0; j < n; ++j) {
        const poe_real keep = q[j];
        q[j] = (poe_real)(keep + FD_STEP);
        poe_loop_motion(m, &data, loops, count, q, qd, NULL, np, NULL);
        q[j] = (poe_real)(keep - FD_STEP);
        poe_loop_motion(m, &data, loops, count, q, qd, NULL, nm, NULL);
        q[j] = keep;
        for (i = 0; i < rows; ++i)
            F[i * n + j] = (poe_real)((np[i] - nm[i]) / (2 * FD_STEP));
    }
    snprintf(what, sizeof what, "%s: d(J_c qd)/dq vs central differences", name);
    check_near_r(what, D, F, rows * n, TOL_FD);
}

/* Random cut wrenches, zero where a loop does not hold. */
static void random_wrenches(rng *r, const poe_loop *loops, int count, poe_real *w)
{
    int l, k;
    for (l = 0; l < count; ++l)
        for (k = 0; k < 6; ++k)
            w[6 * l + k] = (k < 3 ? loops[l].rotation_axes : loops[l].axes) >> (k % 3) & 1
                               ? (poe_real)(3 * rng_uniform(r))
                               : 0;
}

/* tau = J_c^T w, and d tau/dq against central differences. */
static void check_wrench_torque(const char *name, const poe_model *m, const poe_loop *loops,
                                int count, const poe_real *q0, rng *r)
{
    const int n = m->n;
    static poe_real q[N], J[ROWS * N], w[6 * POE_MAX_LOOPS], tau[N], ref[N], tp[N], tm[N],
        D[N * N], F[N * N];
    char what[200];
    int l, k, j, row = 0;
    memcpy(q, q0, sizeof(poe_real) * (size_t)n);
    for (j = 0; j < n; ++j)
        q[j] += (poe_real)(0.3 * rng_uniform(r)); /* open loops: A and B apart */
    random_wrenches(r, loops, count, w);
    check_status(poe_loop_wrench_torque(m, &data, loops, count, q, w, tau, D), POE_OK,
                 "wrench torque");
    poe_loop_jacobian(m, &data, loops, count, q, J);
    for (j = 0; j < n; ++j)
        ref[j] = 0;
    for (l = 0; l < count; ++l)
        for (k = 0; k < 6; ++k)
            if ((k < 3 ? loops[l].rotation_axes : loops[l].axes) >> (k % 3) & 1) {
                for (j = 0; j < n; ++j)
                    ref[j] += J[row * n + j] * w[6 * l + k];
                ++row;
            }
    snprintf(what, sizeof what, "%s: poe_loop_wrench_torque = J_c^T w", name);
    check_near_r(what, tau, ref, n, TOL_ID * 10);
    for (j = 0; j < n; ++j) {
        const poe_real keep = q[j];
        q[j] = (poe_real)(keep + FD_STEP);
        poe_loop_wrench_torque(m, &data, loops, count, q, w, tp, NULL);
        q[j] = (poe_real)(keep - FD_STEP);
        poe_loop_wrench_torque(m, &data, loops, count, q, w, tm, NULL);
        q[j] = keep;
        for (k = 0; k < n; ++k)
            F[k * n + j] = (poe_real)((tp[k] - tm[k]) / (2 * FD_STEP));
    }
    snprintf(what, sizeof what, "%s: d(J_c^T w)/dq vs central differences", name);
    check_near_r(what, D, F, n * n, TOL_FD);
}

/* The constrained accelerations and wrenches: RNEA(q, qd, qdd) + J_c^T w =
 * tau and J_c qdd + dJ_c/dt qd = -2 alpha nu - beta^2 e, at an open state
 * with arbitrary velocities. */
static void check_constrained(const char *name, const poe_model *m, const poe_loop *loops,
                              int count, const poe_real *q0, rng *r)
{
    const int n = m->n;
    const poe_real alpha = (poe_real)3, beta = (poe_real)5;
    static poe_real q[N], qd[N], tau[N], qdd[N], w[6 * POE_MAX_LOOPS], t1[N], t2[N], e[ROWS],
        nu[ROWS], bias[ROWS], J[ROWS * N], acc[ROWS], want[ROWS];
    char what[200];
    int rows, j, k;
    poe_loops_check(m, loops, count, &rows);
    memcpy(q, q0, sizeof(poe_real) * (size_t)n);
    for (j = 0; j < n; ++j)
        q[j] += (poe_real)(0.05 * rng_uniform(r));
    rng_fill(r, qd, n, 1);
    rng_fill(r, tau, n, 5);
    check_status(poe_constrained_forward_dynamics(m, &data, &ldata, loops, count, q, qd, tau,
                                                  alpha, beta, qdd, w),
                 POE_OK, "constrained forward dynamics");
    poe_rnea(m, &data, q, qd, qdd, t1);
    poe_loop_wrench_torque(m, &data, loops, count, q, w, t2, NULL);
    for (j = 0; j < n; ++j)
        t1[j] += t2[j];
    snprintf(what, sizeof what, "%s: RNEA(qdd) + J_c^T w = tau", name);
    check_near_r(what, t1, tau, n, TOL_ID * 1e3);
    poe_loop_motion(m, &data, loops, count, q, qd, e, nu, bias);
    poe_loop_jacobian(m, &data, loops, count, q, J);
    for (k = 0; k < rows; ++k) {
        acc[k] = bias[k];
        for (j = 0; j < n; ++j)
            acc[k] += J[k * n + j] * qdd[j];
        want[k] = -2 * alpha * nu[k] - beta * beta * e[k];
    }
    snprintf(what, sizeof what, "%s: J_c qdd + dJ_c/dt qd = -2 alpha nu - beta^2 e", name);
    check_near_r(what, acc, want, rows, TOL_ID * 1e3);
    /* no loops: the tree's forward dynamics */
    check_status(poe_constrained_forward_dynamics(m, &data, &ldata, loops, 0, q, qd, tau, alpha,
                                                  beta, qdd, NULL),
                 POE_OK, "no loops");
    poe_forward_dynamics_crba(m, &data, q, qd, tau, NULL, t1);
    snprintf(what, sizeof what, "%s: no loops = poe_forward_dynamics_crba", name);
    check_near_r(what, qdd, t1, n, TOL_ID);
}

static void check_model(const char *name, const poe_model *m, rng *r, int with_fext)
{
    static poe_real q0[N], qd[N];
    poe_loop loops[2];
    int count;
    (void)with_fext;
    rng_fill(r, q0, m->n, 1.5);
    rng_fill(r, qd, m->n, 1.5);
    count = test_loops(name, m, r, q0, loops);
    check_error_derivative(name, m, loops, count, q0, r);
    check_jacobian(name, m, loops, count, q0, qd);
    check_bias(name, m, loops, count, q0, qd);
    check_velocity_derivative(name, m, loops, count, q0, qd);
    check_wrench_torque(name, m, loops, count, q0, r);
    check_constrained(name, m, loops, count, q0, r);
}

/* The four-bar of the tests below: the 3-joint planar chain (links of
 * 0.4 m along x, joints about y) whose tip is pinned to the base at
 * (0.9, 0, 0) (a revolute cut: x and z held), and a closed q near qs by
 * Gauss-Newton steps q -= J^T (J J^T)^-1 e. */
static void four_bar(poe_model *m, poe_loop *l, poe_real *q)
{
    int it, j;
    planar_chain(3, m);
    l->frame[0].link = 2;
    tf_set(NULL, 0.4, 0, 0, &l->frame[0].placement);
    l->frame[1].link = -1;
    tf_set(NULL, 0.9, 0, 0, &l->frame[1].placement);
    l->axes = POE_LOOP_X | POE_LOOP_Z;
    l->rotation_axes = 0;
    q[0] = (poe_real)0.6;
    q[1] = (poe_real)-0.9;
    q[2] = (poe_real)-0.6;
    for (it = 0; it < 30; ++it) {
        poe_real e[2], J[6], A[3], det, y[2];
        poe_loop_error(m, &data, l, 1, q, e, J);
        A[0] = J[0] * J[0] + J[1] * J[1] + J[2] * J[2];
        A[1] = J[0] * J[3] + J[1] * J[4] + J[2] * J[5];
        A[2] = J[3] * J[3] + J[4] * J[4] + J[5] * J[5];
        det = A[0] * A[2] - A[1] * A[1];
        y[0] = (A[2] * e[0] - A[1] * e[1]) / det;
        y[1] = (A[0] * e[1] - A[1] * e[0]) / det;
        for (j = 0; j < 3; ++j)
            q[j] -= J[j] * y[0] + J[3 + j] * y[1];
    }
}

/* The largest closure error of the four-bar started 1e-3 rad open, at rest,
 * after 2 s of falling under gravity (RK4, 1 ms steps) with the rates
 * alpha, beta. */
static double four_bar_drift(poe_real alpha, poe_real beta)
{
    static poe_model m;
    poe_loop l;
    poe_real x[6], k[4][6], xs[6], w[6], e[2];
    const poe_real tau[3] = {0, 0, 0}, dt = (poe_real)1e-3;
    int step, s, j;
    four_bar(&m, &l, x);
    x[0] += (poe_real)1e-3;
    x[3] = x[4] = x[5] = 0;
    for (step = 0; step < 2000; ++step) {
        for (s = 0; s < 4; ++s) {
            const poe_real h = s == 0 ? 0 : (s == 3 ? dt : dt / 2);
            for (j = 0; j < 6; ++j)
                xs[j] = x[j] + (s ? h * k[s - 1][j] : 0);
            for (j = 0; j < 3; ++j)
                k[s][j] = xs[3 + j];
            poe_constrained_forward_dynamics(&m, &data, &ldata, &l, 1, xs, xs + 3, tau, alpha,
                                             beta, k[s] + 3, w);
        }
        for (j = 0; j < 6; ++j)
            x[j] += dt / 6 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
    }
    poe_loop_error(&m, &data, &l, 1, x, e, NULL);
    return fmax(fabs((double)e[0]), fabs((double)e[1]));
}

/* Baumgarte's stabilization closes the opened four-bar (its error decays
 * as e^(-20 t)); without it the gap stays. */
static void check_baumgarte(void)
{
#ifdef POE_FLOAT
    const double closed = 1e-4;
#else
    const double closed = 1e-9;
#endif
    const double with = four_bar_drift(20, 20), without = four_bar_drift(0, 0);
    check_true(with < closed, "four-bar, Baumgarte 20/s: gap %.3g after 2 s (want < %.3g)", with,
               closed);
    check_true(without > 1e-4, "four-bar, no stabilization: gap %.3g after 2 s (want > 1e-4)",
               without);
}

/* Redundant rows, bad loops and bad arguments are refused. */
static void check_refused(void)
{
    static poe_model m;
    poe_loop l, bad;
    poe_real q[3], qd[3] = {0, 0, 0}, tau[3] = {0, 0, 0}, qdd[3], w[12], e[6];
    four_bar(&m, &l, q);
    check_status(poe_constrained_forward_dynamics(&m, &data, &ldata, &l, 1, q, qd, tau, 1, 1,
                                                  qdd, w),
                 POE_OK, "four-bar");
    bad = l; /* y is no joint's direction: the row is 0 */
    bad.axes = 7;
    check_status(poe_constrained_forward_dynamics(&m, &data, &ldata, &bad, 1, q, qd, tau, 1, 1,
                                                  qdd, w),
                 POE_ERR_SINGULAR, "planar loop holding y");
    bad.axes = 5;
    bad.rotation_axes = 7; /* 5 rows, 3 joints */
    check_status(poe_constrained_forward_dynamics(&m, &data, &ldata, &bad, 1, q, qd, tau, 1, 1,
                                                  qdd, w),
                 POE_ERR_SINGULAR, "more rows than joints");
    {
        const poe_loop two[2] = {l, l}; /* the same loop twice */
        check_status(poe_constrained_forward_dynamics(&m, &data, &ldata, two, 2, q, qd, tau, 1,
                                                      1, qdd, w),
                     POE_ERR_SINGULAR, "a loop twice");
    }
    bad = l;
    bad.frame[1].link = 3;
    check_status(poe_loop_error(&m, &data, &bad, 1, q, e, NULL), POE_ERR_SIZE, "link 3 of 3");
    bad.frame[1].link = -2;
    check_status(poe_loop_error(&m, &data, &bad, 1, q, e, NULL), POE_ERR_SIZE, "link -2");
    bad = l;
    bad.axes = 8;
    check_status(poe_loop_error(&m, &data, &bad, 1, q, e, NULL), POE_ERR_ARGUMENT, "axes 8");
    bad.axes = 0;
    check_status(poe_loop_error(&m, &data, &bad, 1, q, e, NULL), POE_ERR_ARGUMENT, "holds none");
    bad = l;
    bad.frame[0].placement.R[0][1] = (poe_real)0.5;
    check_status(poe_loop_error(&m, &data, &bad, 1, q, e, NULL), POE_ERR_TRANSFORM,
                 "placement not rigid");
    check_status(poe_loops_check(&m, &l, POE_MAX_LOOPS + 1, NULL), POE_ERR_SIZE,
                 "POE_MAX_LOOPS + 1 loops");
    check_status(poe_loops_check(&m, &l, -1, NULL), POE_ERR_SIZE, "-1 loops");
    check_status(poe_loops_check(&m, NULL, 1, NULL), POE_ERR_NULL, "loops NULL");
    check_status(poe_loops_check(&m, NULL, 0, NULL), POE_OK, "no loops, NULL");
    check_status(poe_loop_error(&m, &data, &l, 1, q, NULL, NULL), POE_ERR_NULL, "e NULL");
    check_status(poe_loop_jacobian(&m, &data, &l, 1, q, NULL), POE_ERR_NULL, "J NULL");
    check_status(poe_loop_motion(&m, &data, &l, 1, q, NULL, e, NULL, NULL), POE_ERR_NULL,
                 "qd NULL");
    check_status(poe_loop_wrench_torque(&m, &data, &l, 1, q, NULL, tau, NULL), POE_ERR_NULL,
                 "w NULL");
    check_status(poe_loop_velocity_derivative(&m, &data, &l, 1, q, qd, NULL), POE_ERR_NULL,
                 "dnu_dq NULL");
    check_status(poe_loop_error(&m, NULL, &l, 1, q, e, NULL), POE_ERR_NULL, "data NULL");
    check_status(poe_constrained_forward_dynamics(&m, &data, NULL, &l, 1, q, qd, tau, 1, 1, qdd,
                                                  w),
                 POE_ERR_NULL, "loop data NULL");
    check_status(poe_constrained_forward_dynamics(&m, &data, &ldata, &l, 1, q, qd, tau, 1, 1,
                                                  qdd, NULL),
                 POE_ERR_NULL, "w NULL");
    check_status(poe_constrained_forward_dynamics(&m, &data, &ldata, &l, 1, q, qd, tau, -1, 1,
                                                  qdd, w),
                 POE_ERR_ARGUMENT, "alpha < 0");
    check_status(poe_constrained_forward_dynamics(&m, &data, &ldata, &l, 1, q, qd, tau, 1,
                                                  (poe_real)NAN, qdd, w),
                 POE_ERR_NONFINITE, "beta NaN");
    w[0] = w[1] = w[2] = w[4] = 0;
    w[3] = w[5] = 1;
    w[1] = 1; /* a moment about y: not held */
    check_status(poe_loop_wrench_torque(&m, &data, &l, 1, q, w, tau, NULL), POE_ERR_ARGUMENT,
                 "a wrench component the loop does not hold");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static test_inputs in; /* x: tau */
static poe_loop nl;
static poe_real nw[6], nout[18], nalpha[2];

static poe_status c_cfd(void)
{
    return poe_constrained_forward_dynamics(&in.m, &data, &ldata, &nl, 1, in.q, in.qd, in.x,
                                            nalpha[0], nalpha[1], nout, nout + 3);
}
static poe_status c_error(void) { return poe_loop_error(&in.m, &data, &nl, 1, in.q, nout, nout + 2); }
static poe_status c_motion(void)
{
    return poe_loop_motion(&in.m, &data, &nl, 1, in.q, in.qd, nout, nout + 2, nout + 4);
}
static poe_status c_velocity(void)
{
    return poe_loop_velocity_derivative(&in.m, &data, &nl, 1, in.q, in.qd, nout);
}
static poe_status c_torque(void)
{
    return poe_loop_wrench_torque(&in.m, &data, &nl, 1, in.q, nw, nout, nout + 3);
}

static void reset_inputs(rng *r, void *inputs)
{
    test_inputs_reset(r, inputs);
    four_bar(&in.m, &nl, nout);
    nw[0] = nw[1] = nw[2] = nw[4] = 0;
    nw[3] = 1;
    nw[5] = -2;
    nalpha[0] = nalpha[1] = 2;
}

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"constrained fd q", in.q, 3, c_cfd, 0},
        {"constrained fd qd", in.qd, 3, c_cfd, 0},
        {"constrained fd tau", in.x, 3, c_cfd, 0},
        {"constrained fd alpha, beta", nalpha, 2, c_cfd, 0},
        {"constrained fd placement", &nl.frame[0].placement.R[0][0], 12, c_cfd, 0},
        {"loop error q", in.q, 3, c_error, 0},
        {"loop error placement", &nl.frame[1].placement.R[0][0], 12, c_error, 0},
        {"loop motion qd", in.qd, 3, c_motion, 0},
        {"loop velocity derivative q", in.q, 3, c_velocity, 0},
        {"loop velocity derivative qd", in.qd, 3, c_velocity, 0},
        {"loop wrench torque w", nw, 6, c_torque, 0},
    };
    test_inputs_init(&in);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), reset_inputs, &in, r);
}

int main(void)
{
    rng r = {0x9e3779b97f4a7c15ULL};
    for_each_test_model(&r, check_model);
    check_baumgarte();
    check_refused();
    check_nonfinite_inputs(&r);
    return check_summary("test_loops");
}
