/* The glue of the Python package (bindings/python/glue) without Python:
 * each loop over N states against the core function it calls, row by row;
 * the batch kernels and the shared batches against poe_rnea; the failure
 * codes of non-finite inputs; the spline sampling against poe_bspline_eval
 * and central differences; the drive terms and the payload against their
 * formulas; external wrenches and the centre of mass against their core
 * calls. Built by the Makefile in double (make test, make sanitize,
 * make memcheck). */
#include <stdlib.h>
#include <string.h>
#include "check.h"
#include "models.h"
#include "poepy.h"

#define ROWS 1100 /* more than POEPY_SHARE_ROWS: shared with the helper thread */
#define N_MAX 6

static double q[ROWS * N_MAX], qd[ROWS * N_MAX], qdd[ROWS * N_MAX];

/* The failure code's fields (poepy.h). */
static void decode(long long code, int *st, int *arg, int *col, int *row)
{
    *st = (int)(code & 0xFF);
    *arg = (int)((code >> 8) & 0xFF) - 1;
    *col = (int)((code >> 16) & 0xFFFF) - 1;
    *row = (int)(code >> 32) - 1;
}

static void check_code(long long code, int st, int arg, int col, int row, const char *what)
{
    int s, a, c, r;
    decode(code, &s, &a, &c, &r);
    check_true(s == st && a == arg && c == col && r == row,
               "%s: code status %d arg %d col %d row %d, want %d %d %d %d", what, s, a, c, r,
               st, arg, col, row);
}

/* tau of every row by poe_rnea, the reference of the batch forms. */
static void rnea_reference(const poe_model *m, poe_data *d, int N, double *tau)
{
    int r;
    for (r = 0; r < N; ++r) {
        const size_t o = (size_t)r * m->n;
        poe_rnea(m, d, q + o, qd + o, qdd + o, tau + o);
    }
}

static void test_rnea(const poe_model *m, poepy_lock *l, poe_data *d)
{
    static double tau[ROWS * N_MAX], want[ROWS * N_MAX];
    const int n = m->n, best = poepy_set_batch_isa(2);
    const int sizes[4] = {1, 2, 37, ROWS};
    char what[96];
    int cap, k, threads;
    rnea_reference(m, d, ROWS, want);
    for (cap = -1; cap <= best; ++cap)
        for (threads = 1; threads <= 2; ++threads)
            for (k = 0; k < 4; ++k) {
                check_true(poepy_set_batch_isa(cap) == cap, "batch build %d runs", cap);
                poepy_set_threads(threads);
                sprintf(what, "poepy_rnea, %d states, %s, %d thread(s)", sizes[k],
                        poepy_batch_kernel(), threads);
                memset(tau, 0, sizeof tau);
                check_true(poepy_rnea(l, m, d, sizes[k], q, qd, qdd, tau) == 0, "%s: ok", what);
                check_near(what, tau, want, sizes[k] * n, 1e-12);
            }
    poepy_set_threads(2);
    check_true(poepy_set_batch_isa(2) == best, "the cap restored");
    /* a non-finite input: the first bad row, whichever pass or thread saw it */
    for (threads = 1; threads <= 2; ++threads) {
        poepy_set_threads(threads);
        qd[700 * n + 2] = NAN;
        qdd[900 * n + 1] = INFINITY;
        check_code(poepy_rnea(l, m, d, ROWS, q, qd, qdd, tau), POE_ERR_NONFINITE, 1, 2, 700,
                   "poepy_rnea, NaN in qd[700][2]");
        check_code(poepy_rnea(l, m, d, 1, q + 900 * n, qd, qdd + 900 * n, tau),
                   POE_ERR_NONFINITE, 2, 1, 0, "poepy_rnea, one state, Inf in qdd[1]");
        qd[700 * n + 2] = want[0];
        qdd[900 * n + 1] = want[1];
    }
    rnea_reference(m, d, ROWS, want); /* the rows changed */
    check_true(poepy_rnea(l, m, d, ROWS, q, qd, qdd, tau) == 0, "poepy_rnea after the repair");
    check_near("poepy_rnea after the repair", tau, want, ROWS * n, 1e-12);
}

/* A glue loop of three n x n matrices per state (the derivatives) against
 * the core's call on each of N states of q, qd, qdd. */
typedef long long (*glue_matrices_fn)(poepy_lock *, const poe_model *, poe_data *, int,
                                      const double *, const double *, const double *, double *,
                                      double *, double *);
typedef poe_status (*core_matrices_fn)(const poe_model *, poe_data *, const poe_real *,
                                       const poe_real *, const poe_real *, poe_real *,
                                       poe_real *, poe_real *);

static void test_matrices(const char *what, glue_matrices_fn glue, core_matrices_fn core,
                          const poe_model *m, poepy_lock *l, poe_data *d)
{
    enum { N = 5 };
    const int n = m->n, nn = n * n;
    static double got[N * N_MAX * N_MAX * 3], want[N * N_MAX * N_MAX * 3];
    int r;
    check_true(glue(l, m, d, N, q, qd, qdd, got, got + N * nn, got + 2 * N * nn) == 0, what);
    for (r = 0; r < N; ++r)
        core(m, d, q + r * n, qd + r * n, qdd + r * n, want + r * nn, want + (N + r) * nn,
             want + (2 * N + r) * nn);
    check_near(what, got, want, 3 * N * nn, 0);
}

static void test_rows(const poe_model *m, poepy_lock *l, poe_data *d)
{
    enum { N = 5 };
    const int n = m->n;
    static double got[N * N_MAX * N_MAX * 3], want[N * N_MAX * N_MAX * 3];
    poe_transform offset, T;
    double point[3] = {0.1, -0.2, 0.05};
    int r, i;
    check_true(poepy_gravity_torque(l, m, d, N, q, got) == 0, "poepy_gravity_torque ok");
    for (r = 0; r < N; ++r)
        poe_gravity_torque(m, d, q + r * n, want + r * n);
    check_near("poepy_gravity_torque", got, want, N * n, 0);

    test_matrices("poepy_rnea_derivatives", poepy_rnea_derivatives, poe_rnea_derivatives, m, l,
                  d);

    check_true(poepy_crba(l, m, d, N, q, got) == 0, "poepy_crba ok");
    for (r = 0; r < N; ++r)
        poe_crba(m, d, q + r * n, want + r * n * n);
    check_near("poepy_crba", got, want, N * n * n, 0);

    /* forward dynamics undoes inverse dynamics */
    poepy_rnea(l, m, d, N, q, qd, qdd, want);
    check_true(poepy_aba(l, m, d, N, q, qd, want, got) == 0, "poepy_aba ok");
    check_near("poepy_aba undoes poepy_rnea", got, qdd, N * n, 1e-9);
    test_matrices("poepy_aba_derivatives", poepy_aba_derivatives, poe_aba_derivatives, m, l, d);

    tf_from_axis_angle(&(rng){7}, 1.0, point, &offset);
    check_true(poepy_frame_pose(l, m, d, N, q, -1, &offset, got) == 0, "poepy_frame_pose ok");
    poe_transform_to_matrix(&offset, want);
    check_near("a frame on the base does not move", got + 16 * (N - 1), want, 16, 0);
    check_true(poepy_frame_pose(l, m, d, N, q, n - 1, &offset, got) == 0, "poepy_frame_pose");
    for (r = 0; r < N; ++r) {
        poe_forward_kinematics(m, d, q + r * n);
        poe_se3_mul(&d->X[n - 1], &offset, &T);
        poe_transform_to_matrix(&T, want + 16 * r);
    }
    check_near("poepy_frame_pose of the last link", got, want, 16 * N, 0);

    /* the body Jacobian is the world one in the frame's axes */
    check_true(poepy_jacobian(l, m, d, N, q, n - 1, &offset, point, POE_FRAME_WORLD, want) == 0,
               "poepy_jacobian (world) ok");
    check_true(poepy_jacobian(l, m, d, N, q, n - 1, &offset, point, POE_FRAME_BODY, got) == 0,
               "poepy_jacobian (body) ok");
    for (r = 0; r < N; ++r) {
        double *W = want + (size_t)r * 6 * n, R[9], c[6];
        int j, k;
        poe_forward_kinematics(m, d, q + r * n);
        poe_se3_mul(&d->X[n - 1], &offset, &T);
        for (k = 0; k < 9; ++k)
            R[k] = T.R[k / 3][k % 3];
        for (j = 0; j < n; ++j) { /* R^T (w, v) */
            for (i = 0; i < 6; ++i)
                c[i] = W[i * n + j];
            for (i = 0; i < 6; ++i)
                W[i * n + j] = R[i % 3] * c[i / 3 * 3] + R[3 + i % 3] * c[i / 3 * 3 + 1] +
                               R[6 + i % 3] * c[i / 3 * 3 + 2];
        }
    }
    check_near("poepy_jacobian (body) = R^T (world)", got, want, 6 * n * N, 1e-12);
    check_true(poepy_jacobian(l, m, d, 2, q, -1, &offset, NULL, POE_FRAME_WORLD, got) == 0,
               "poepy_jacobian on the base ok");
    memset(want, 0, sizeof(double) * 12 * n);
    check_near("a frame on the base has no Jacobian", got, want, 12 * n, 0);

    /* non-finite inputs: argument, row and column */
    q[3 * n + 1] = NAN;
    check_code(poepy_gravity_torque(l, m, d, N, q, got), POE_ERR_NONFINITE, 0, 1, 3,
               "poepy_gravity_torque, NaN in q[3][1]");
    check_code(poepy_jacobian(l, m, d, N, q, -1, &offset, NULL, POE_FRAME_WORLD, got),
               POE_ERR_NONFINITE, 0, 1, 3, "poepy_jacobian, NaN in q[3][1]");
    q[3 * n + 1] = 0.25;
    qdd[2 * n] = INFINITY;
    check_code(poepy_rnea_derivatives(l, m, d, N, q, qd, qdd, got, got, got), POE_ERR_NONFINITE,
               2, 0, 2, "poepy_rnea_derivatives, Inf in qdd[2][0]");
    qdd[2 * n] = 0.5;
    qd[4 * n + n - 1] = NAN;
    check_code(poepy_aba(l, m, d, N, q, qd, want, got), POE_ERR_NONFINITE, 1, n - 1, 4,
               "poepy_aba, NaN in qd[4][n-1]");
    qd[4 * n + n - 1] = -0.5;
}

/* The closed-chain loops: each row the core's call; a loop over the
 * last link's tip held to the base (a spherical cut), NaN in tau. */
static void test_loops(const poe_model *m, poepy_lock *l, poe_data *d)
{
    enum { N = 3 };
    const int n = m->n;
    static poe_loop_data ld;
    static double got[N * N_MAX * 6], want[N * N_MAX * 6], w[N * 6], w1[6];
    poe_loop loop;
    int r, rows;
    loop.frame[0].link = n - 1;
    tf_set(NULL, 0.1, 0.0, 0.2, &loop.frame[0].placement);
    loop.frame[1].link = -1;
    tf_set(NULL, 0.3, 0.2, 0.5, &loop.frame[1].placement);
    loop.axes = 7;
    loop.rotation_axes = 0;
    poe_loops_check(m, &loop, 1, &rows);
    check_true(poepy_constrained_fd(l, m, d, &loop, 1, N, q, qd, qdd, 1.0, 2.0, got, w) == 0,
               "poepy_constrained_fd ok");
    for (r = 0; r < N; ++r) {
        poe_constrained_forward_dynamics(m, d, &ld, &loop, 1, q + r * n, qd + r * n,
                                         qdd + r * n, 1.0, 2.0, want + r * n, w1);
        check_near("poepy_constrained_fd wrenches", w + 6 * r, w1, 6, 0);
    }
    check_near("poepy_constrained_fd", got, want, N * n, 0);
    check_true(poepy_loop_error(l, m, d, &loop, 1, N, q, got, got + N * rows) == 0,
               "poepy_loop_error ok");
    for (r = 0; r < N; ++r)
        poe_loop_error(m, d, &loop, 1, q + r * n, want + r * rows,
                       want + N * rows + r * rows * n);
    check_near("poepy_loop_error", got, want, N * rows * (n + 1), 0);
    check_true(poepy_loop_jacobian(l, m, d, &loop, 1, N, q, got) == 0, "poepy_loop_jacobian ok");
    for (r = 0; r < N; ++r)
        poe_loop_jacobian(m, d, &loop, 1, q + r * n, want + r * rows * n);
    check_near("poepy_loop_jacobian", got, want, N * rows * n, 0);
    qdd[2 * n + 1] = NAN; /* tau, the third argument */
    check_code(poepy_constrained_fd(l, m, d, &loop, 1, N, q, qd, qdd, 1.0, 2.0, got, w),
               POE_ERR_NONFINITE, 2, 1, 2, "poepy_constrained_fd, NaN in tau[2][1]");
    qdd[2 * n + 1] = 0.5;
    loop.axes = 9;
    check_code(poepy_loop_error(l, m, d, &loop, 1, N, q, got, NULL), POE_ERR_ARGUMENT, -1, -1,
               -1, "poepy_loop_error, a bad loop");
}

/* poepy_rnea_fext and poepy_center_of_mass against their core calls, row
 * by row, and the codes of a non-finite wrench and of a massless model. */
static void test_fext_com(const poe_model *m, poepy_lock *l, poe_data *d)
{
    enum { N = 4 };
    static double fext[N * 6 * N_MAX], got[N * 3 * N_MAX], want[N * 3 * N_MAX];
    static poe_model massless;
    const int n = m->n;
    double c[3 * N], cref[3 * N];
    int r;
    rng_fill(&(rng){11}, fext, N * 6 * n, 4.0);
    check_true(poepy_rnea_fext(l, m, d, N, q, qd, qdd, fext, got) == 0, "poepy_rnea_fext ok");
    for (r = 0; r < N; ++r)
        poe_rnea_fext(m, d, q + r * n, qd + r * n, qdd + r * n, fext + r * 6 * n, want + r * n);
    check_near("poepy_rnea_fext", got, want, N * n, 0);
    fext[2 * 6 * n + 7] = NAN;
    check_code(poepy_rnea_fext(l, m, d, N, q, qd, qdd, fext, got), POE_ERR_NONFINITE, 3, 7, 2,
               "poepy_rnea_fext, NaN in fext[2][7]");

    check_true(poepy_center_of_mass(l, m, d, N, q, c, got) == 0, "poepy_center_of_mass ok");
    for (r = 0; r < N; ++r)
        poe_center_of_mass(m, d, q + r * n, cref + 3 * r, want + r * 3 * n, NULL);
    check_near("poepy_center_of_mass c", c, cref, 3 * N, 0);
    check_near("poepy_center_of_mass Jc", got, want, 3 * n * N, 0);
    check_true(poepy_center_of_mass(l, m, d, N, q, c, NULL) == 0, "no Jacobian asked");
    massless = *m;
    remove_masses(&massless);
    check_code(poepy_center_of_mass(l, &massless, d, N, q, c, NULL), POE_ERR_SINGULAR, -1, -1, 0,
               "poepy_center_of_mass of a massless model");
}

static void test_spline(void)
{
    enum { M = 7, J = 2, K = 9 };
    const double T = 2.5, h = 1e-5;
    double P[M * J], t[K], out[4][K * J], plus[K * J], minus[K * J], u[K * J];
    poe_bspline b;
    int k, j, d;
    rng r = {11};
    rng_fill(&r, P, M * J, 1.0);
    check_status(poe_bspline_uniform(&b, 5, M, 0, 1), POE_OK, "a quintic spline");
    for (k = 0; k < K; ++k)
        t[k] = T * k / (K - 1);
    check_status(poepy_spline_sample(&b, P, J, T, K, t, out[0], out[1], out[2], out[3]),
                 POE_OK, "poepy_spline_sample");
    for (k = 0; k < K; ++k)
        poe_bspline_eval(&b, P, J, t[k] / T, u + k * J, NULL, NULL, NULL);
    check_near("poepy_spline_sample q = q(t / T)", out[0], u, K * J, 1e-15);
    for (d = 1; d < 4; ++d) { /* each derivative by central differences of the one before */
        double tp[K], tm[K];
        double *o[4] = {NULL, NULL, NULL, NULL};
        for (k = 1; k < K - 1; ++k) {
            tp[k - 1] = t[k] + h;
            tm[k - 1] = t[k] - h;
        }
        o[d - 1] = plus;
        poepy_spline_sample(&b, P, J, T, K - 2, tp, o[0], o[1], o[2], o[3]);
        o[d - 1] = minus;
        poepy_spline_sample(&b, P, J, T, K - 2, tm, o[0], o[1], o[2], o[3]);
        for (k = 0; k < (K - 2) * J; ++k)
            u[k] = (plus[k] - minus[k]) / (2 * h);
        check_near(d == 1 ? "qd by differences" : d == 2 ? "qdd by differences"
                                                         : "qddd by differences",
                   out[d] + J, u, (K - 2) * J, 1e-6);
    }
    t[3] = T * 1.01;
    check_status(poepy_spline_sample(&b, P, J, T, K, t, out[0], NULL, NULL, NULL),
                 POE_ERR_ARGUMENT, "a time after T");
    t[3] = NAN;
    check_status(poepy_spline_sample(&b, P, J, T, K, t, out[0], NULL, NULL, NULL),
                 POE_ERR_NONFINITE, "a NaN time");
    for (j = 0; j < 2; ++j) {
        t[3] = 0;
        check_status(poepy_spline_sample(&b, P, J, j ? 0.0 : -1.0, K, t, out[0], NULL, NULL,
                                         NULL), POE_ERR_ARGUMENT, "a duration not positive");
    }
}

static void test_drives(int n)
{
    enum { N = 4 };
    double arm[N_MAX], vis[N_MAX], cou[N_MAX], tau[N * N_MAX], want[N * N_MAX];
    poe_actuators a;
    int r, j;
    rng g = {5};
    rng_fill(&g, arm, n, 0.5);
    rng_fill(&g, vis, n, 2.0);
    rng_fill(&g, cou, n, 3.0);
    rng_fill(&g, tau, N * n, 10.0);
    a.armature = arm;
    a.viscous = vis;
    a.coulomb = cou;
    a.eps = 0.05;
    for (r = 0; r < N; ++r)
        for (j = 0; j < n; ++j) {
            const int k = r * n + j;
            want[k] = tau[k] + arm[j] * qdd[k] + vis[j] * qd[k] + cou[j] * tanh(qd[k] / a.eps);
        }
    check_status(poepy_drive_torque(&a, n, N, qd, qdd, tau), POE_OK, "poepy_drive_torque");
    check_near("poepy_drive_torque", tau, want, N * n, 1e-14);
    a.eps = 0;
    check_status(poepy_drive_torque(&a, n, N, qd, qdd, tau), POE_ERR_ARGUMENT,
                 "Coulomb friction without a speed");
    check_status(poepy_drive_torque(&a, n, N, qd, NULL, tau), POE_ERR_NULL, "no qdd");
}

static void test_model(poe_model *m, poepy_lock *l)
{
    const double g[3] = {0.5, -1.0, -9.0};
    poe_inertia unit, before = m->G[2];
    const poe_real Ic[6] = {0.01, 0, 0, 0.02, 0, 0.03};
    poe_transform com = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0.1, 0.0, -0.2}};
    double got[10], want[10];
    int k;
    poepy_set_gravity(l, m, g);
    check_near("poepy_set_gravity", m->gravity, g, 3, 0);
    check_status(poe_inertia_from_com(1, &com, Ic, &unit), POE_OK, "a unit payload");
    check_status(poepy_add_payload(l, m, 2, &unit, 4.0), POE_OK, "poepy_add_payload");
    got[0] = m->G[2].m;
    want[0] = before.m + 4.0 * unit.m;
    for (k = 0; k < 3; ++k) {
        got[1 + k] = m->G[2].h[k];
        want[1 + k] = before.h[k] + 4.0 * unit.h[k];
    }
    for (k = 0; k < 6; ++k) {
        got[4 + k] = m->G[2].I[k];
        want[4 + k] = before.I[k] + 4.0 * unit.I[k];
    }
    check_near("poepy_add_payload: G + m unit", got, want, 10, 0);
    check_status(poepy_add_payload(l, m, m->n, &unit, 1.0), POE_ERR_ARGUMENT,
                 "a payload on no joint's link");
    check_status(poe_model_validate(m), POE_OK, "the model stays valid");
}

int main(void)
{
    static poe_model m;
    static poe_data d;
    poepy_lock *l = poepy_lock_new();
    rng r = {3};
    check_true(l != NULL, "poepy_lock_new");
    puma_like(&m);
    rng_fill(&r, q, ROWS * m.n, 2.0);
    rng_fill(&r, qd, ROWS * m.n, 3.0);
    rng_fill(&r, qdd, ROWS * m.n, 5.0);
    test_rnea(&m, l, &d);
    test_rows(&m, l, &d);
    test_loops(&m, l, &d);
    test_fext_com(&m, l, &d);
    test_spline();
    test_drives(m.n);
    test_model(&m, l);
    poepy_lock_free(l);
    poepy_lock_free(NULL);
    return check_summary("test_glue");
}
