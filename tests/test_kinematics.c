/* Forward kinematics and Jacobians (kinematics.c, jacobian.c): the point
 * Jacobian against central differences of forward kinematics, its body,
 * spatial and world forms describing one motion, poses and Jacobians
 * against Pinocchio (data/golden), a wrist whose links have length 0, the
 * POE_MAX_JOINTS limit and one over it, positions that overflow, bad
 * arguments, and NaN and Inf in every input. */
#include <float.h>
#include "golden.h"
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;

/* Point Jacobian in the world frame against central differences of forward
 * kinematics: linear rows d p / dq, angular rows vee(dR/dq R^T). */
static void check_jacobian(const char *name, const poe_model *m, rng *r, int with_fext)
{
    const int n = m->n, link = n - 1;
    const poe_real point[3] = {(poe_real)0.1, (poe_real)-0.05, (poe_real)0.2};
    poe_real q[N] = {0}, J[6 * N], F[6 * N] = {0}, Jb[6 * N], Js[6 * N];
    poe_transform Xp, Xm;
    char what[160];
    int i, j;
    (void)with_fext;
    rng_fill(r, q, n, 2.0);
    check_status(poe_jacobian(m, &data, q, link, point, POE_FRAME_WORLD, J), POE_OK, "jacobian");
    for (j = 0; j < n; ++j) {
        const double h = FD_STEP;
        poe_real pp[3], pm[3];
        q[j] = (poe_real)(q[j] + h);
        poe_forward_kinematics(m, &data, q);
        Xp = data.X[link];
        q[j] = (poe_real)(q[j] - 2 * h);
        poe_forward_kinematics(m, &data, q);
        Xm = data.X[link];
        q[j] = (poe_real)(q[j] + h);
        for (i = 0; i < 3; ++i) {
            pp[i] = Xp.p[i] + Xp.R[i][0] * point[0] + Xp.R[i][1] * point[1] + Xp.R[i][2] * point[2];
            pm[i] = Xm.p[i] + Xm.R[i][0] * point[0] + Xm.R[i][1] * point[1] + Xm.R[i][2] * point[2];
            F[(3 + i) * n + j] = (poe_real)((pp[i] - pm[i]) / (2 * h));
        }
        { /* dR R^T ~ (Rp - Rm) Rm^T / 2h, its skew part */
            double W[3][3];
            int a, b, c;
            for (a = 0; a < 3; ++a)
                for (b = 0; b < 3; ++b) {
                    W[a][b] = 0;
                    for (c = 0; c < 3; ++c)
                        W[a][b] += (double)((Xp.R[a][c] - Xm.R[a][c]) * (Xp.R[b][c] + Xm.R[b][c])) / 2;
                    W[a][b] /= 2 * h;
                }
            F[0 * n + j] = (poe_real)((W[2][1] - W[1][2]) / 2);
            F[1 * n + j] = (poe_real)((W[0][2] - W[2][0]) / 2);
            F[2 * n + j] = (poe_real)((W[1][0] - W[0][1]) / 2);
        }
    }
    snprintf(what, sizeof what, "%s: world point Jacobian vs central differences of FK", name);
    check_near_r(what, J, F, 6 * n, TOL_FD);
    /* The three frames describe one motion: for a random qd, the body twist
     * expressed in the world frame at the point equals the world rows. */
    poe_jacobian(m, &data, q, link, point, POE_FRAME_BODY, Jb);
    poe_jacobian(m, &data, q, link, point, POE_FRAME_SPATIAL, Js);
    {
        poe_real qd[N], Vb[6] = {0}, Vs[6] = {0}, Vw[6] = {0}, Vbw[6], Vsw[6];
        poe_transform Fr = data.X[link];
        rng_fill(r, qd, n, 1.0);
        for (i = 0; i < 6; ++i)
            for (j = 0; j < n; ++j) {
                Vb[i] += Jb[i * n + j] * qd[j];
                Vs[i] += Js[i * n + j] * qd[j];
                Vw[i] += J[i * n + j] * qd[j];
            }
        /* world-aligned twist at the point from the body twist: rotate both parts */
        for (i = 0; i < 3; ++i) {
            Vbw[i] = Fr.R[i][0] * Vb[0] + Fr.R[i][1] * Vb[1] + Fr.R[i][2] * Vb[2];
            Vbw[i + 3] = Fr.R[i][0] * Vb[3] + Fr.R[i][1] * Vb[4] + Fr.R[i][2] * Vb[5];
        }
        snprintf(what, sizeof what, "%s: body Jacobian, rotated, = world Jacobian", name);
        check_near_r(what, Vbw, Vw, 6, TOL_ID * 10);
        { /* point velocity from the spatial twist: v + w x p */
            poe_real pw[3];
            for (i = 0; i < 3; ++i)
                pw[i] = Fr.p[i] + Fr.R[i][0] * point[0] + Fr.R[i][1] * point[1] + Fr.R[i][2] * point[2];
            Vsw[0] = Vs[0];
            Vsw[1] = Vs[1];
            Vsw[2] = Vs[2];
            Vsw[3] = Vs[3] + Vs[1] * pw[2] - Vs[2] * pw[1];
            Vsw[4] = Vs[4] + Vs[2] * pw[0] - Vs[0] * pw[2];
            Vsw[5] = Vs[5] + Vs[0] * pw[1] - Vs[1] * pw[0];
            snprintf(what, sizeof what, "%s: spatial Jacobian, shifted, = world Jacobian", name);
            check_near_r(what, Vsw, Vw, 6, TOL_ID * 10);
        }
    }
}

static void check_golden(const char *name, const poe_model *m, const golden_state *s)
{
    static poe_real q[N], poses[N * 12], J[6 * N];
    const poe_frame frames[3] = {POE_FRAME_SPATIAL, POE_FRAME_BODY, POE_FRAME_WORLD};
    const int link = (int)s->jacobian_link.v[0];
    int i, k;
    golden_to_real(&s->q, q);
    check_status(poe_forward_kinematics(m, &data, q), POE_OK, "fk");
    for (i = 0; i < m->n; ++i)
        for (k = 0; k < 3; ++k) {
            poses[12 * i + 3 * k] = data.X[i].R[k][0];
            poses[12 * i + 3 * k + 1] = data.X[i].R[k][1];
            poses[12 * i + 3 * k + 2] = data.X[i].R[k][2];
            poses[12 * i + 9 + k] = data.X[i].p[k];
        }
    golden_compare(name, &s->poses, poses);
    for (k = 0; k < 3; ++k) {
        check_status(poe_jacobian(m, &data, q, link, NULL, frames[k], J), POE_OK, "jacobian");
        golden_compare(name, &s->jac[k], J);
    }
}

/* A spherical wrist (three joints at one point): the common point does not
 * move, and the three frames coincide. */
static void check_zero_length(void)
{
    static poe_model m;
    poe_real q[3] = {(poe_real)0.3, (poe_real)-0.4, (poe_real)1.1}, J[18];
    const double zero[9] = {0};
    int k;
    spherical_wrist(&m, 0, 0);
    check_status(poe_jacobian(&m, &data, q, 2, NULL, POE_FRAME_WORLD, J), POE_OK, "jacobian");
    check_near("wrist centre does not move", J + 9, zero, 9, TOL_ID);
    for (k = 0; k < 3; ++k) {
        poe_real a[3], b[3];
        int i;
        for (i = 0; i < 3; ++i) {
            a[i] = data.X[k].p[i];
            b[i] = data.X[0].p[i];
        }
        check_near_r("wrist frames coincide", a, b, 3, TOL_ID);
    }
}

/* POE_MAX_JOINTS joints, and one more refused. */
static void check_joint_limit(rng *r)
{
    static poe_model big;
    static poe_real q[N + 1], J[6 * (N + 1)];
    random_tree(r, N, &big);
    rng_fill(r, q, N, 1);
    check_status(poe_jacobian(&big, &data, q, N - 1, NULL, POE_FRAME_BODY, J), POE_OK,
                 "jacobian of link POE_MAX_JOINTS - 1");
    big.n = N + 1;
    check_status(poe_forward_kinematics(&big, &data, q), POE_ERR_SIZE, "fk n = N + 1");
    check_status(poe_jacobian(&big, &data, q, 0, NULL, POE_FRAME_WORLD, J), POE_ERR_SIZE,
                 "jacobian n = N + 1");
}

/* A prismatic chain driven far out: the positions overflow, a status. */
static void check_overflow(void)
{
#ifdef POE_FLOAT
    const double real_max = FLT_MAX;
#else
    const double real_max = DBL_MAX;
#endif
    static poe_model far;
    poe_builder bb;
    poe_transform M;
    const poe_real x[3] = {1, 0, 0};
    poe_real qp[2] = {0, 0}, J[12];
    int body = 0;
    tf_set(NULL, 0.75 * real_max, 0, 0, &M);
    poe_builder_init(&bb, &far, NULL);
    poe_builder_add(&bb, 0, POE_JOINT_PRISMATIC, &M, x, NULL, &body);
    poe_builder_add(&bb, body, POE_JOINT_PRISMATIC, &M, x, NULL, &body);
    check_status(poe_builder_finish(&bb), POE_OK, "links of 0.75 DBL_MAX (FLT_MAX)");
    check_status(poe_forward_kinematics(&far, &data, qp), POE_ERR_NONFINITE,
                 "fk, positions overflow");
    check_status(poe_jacobian(&far, &data, qp, 1, NULL, POE_FRAME_WORLD, J), POE_ERR_NONFINITE,
                 "jacobian, positions overflow");
}

static void check_bad_inputs(void)
{
    static poe_model m;
    poe_real q[2] = {0, 0}, J[12];
    m = *two_link();
    check_status(poe_jacobian(&m, &data, q, 0, NULL, POE_FRAME_WORLD, NULL), POE_ERR_NULL,
                 "jacobian NULL J");
    check_status(poe_jacobian(&m, &data, q, 2, NULL, POE_FRAME_WORLD, J), POE_ERR_SIZE,
                 "jacobian of link n");
    check_status(poe_jacobian(&m, &data, q, 0, NULL, (poe_frame)9, J), POE_ERR_ARGUMENT,
                 "jacobian unknown frame");
    q[0] = (poe_real)NAN;
    check_status(poe_forward_kinematics(&m, &data, q), POE_ERR_NONFINITE, "fk NaN q");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static test_inputs in; /* x: the point */
static poe_real nout[18];

static poe_status c_fk(void) { return poe_forward_kinematics(&in.m, &data, in.q); }
static poe_status c_jac(void) { return poe_jacobian(&in.m, &data, in.q, 1, in.x, POE_FRAME_BODY, nout); }

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"fk q", in.q, 3, c_fk, 0}, {"jacobian q", in.q, 3, c_jac, 0},
        {"jacobian point", in.x, 3, c_jac, 0},
    };
    test_inputs_init(&in);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), test_inputs_reset, &in, r);
}

int main(int argc, char **argv)
{
    rng r = {0x2545f4914f6cdd1dULL};
    for_each_test_model(&r, check_jacobian);
    golden_check_all(argc > 1 ? argv[1] : "data/golden", check_golden);
    check_zero_length();
    check_joint_limit(&r);
    check_overflow();
    check_bad_inputs();
    check_nonfinite_inputs(&r);
    return check_summary("test_kinematics");
}
