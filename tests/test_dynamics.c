/* Dynamics identities and finite differences on models unlike the golden
 * ones: random trees in non-depth-first order with off-origin screws and
 * prismatic joints, a planar chain, a Puma-like arm. */
#include <string.h>
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;
static poe_real dq[N * N], dqd[N * N], dqdd[N * N], fd[N * N], M[N * N];

/* d tau / d x by central differences of poe_rnea_fext; x is q, qd or qdd. */
static void fd_rnea(const poe_model *m, const poe_real *q, const poe_real *qd,
                    const poe_real *qdd, const poe_real *fext, int which, poe_real *out)
{
    const int n = m->n;
    poe_real x[3][N], tp[N], tm[N];
    int i, j;
    for (j = 0; j < n; ++j) {
        const double h = FD_STEP;
        memcpy(x[0], q, sizeof(poe_real) * n);
        memcpy(x[1], qd, sizeof(poe_real) * n);
        memcpy(x[2], qdd, sizeof(poe_real) * n);
        x[which][j] = (poe_real)(x[which][j] + h);
        poe_rnea_fext(m, &data, x[0], x[1], x[2], fext, tp);
        x[which][j] = (poe_real)(x[which][j] - 2 * h);
        poe_rnea_fext(m, &data, x[0], x[1], x[2], fext, tm);
        for (i = 0; i < n; ++i)
            out[i * n + j] = (poe_real)((tp[i] - tm[i]) / (2 * h));
    }
}

static void check_model(const char *name, const poe_model *m, rng *r, int with_fext)
{
    const int n = m->n;
    poe_real q[N], qd[N], qdd[N], tau[N], tau2[N], qdd2[N], qdd3[N], fext[6 * N], g[N];
    const poe_real zero[N] = {0};
    char what[160];
    int s, k;
    check_status(poe_model_validate(m), POE_OK, name);
    for (s = 0; s < 3; ++s) {
        rng_fill(r, q, n, 2.0);
        rng_fill(r, qd, n, 1.5);
        rng_fill(r, qdd, n, 1.5);
        rng_fill(r, fext, 6 * n, with_fext ? 2.0 : 0.0);

        check_status(poe_rnea_derivatives_fext(m, &data, q, qd, qdd, fext, tau2, dq, dqd, dqdd),
                     POE_OK, "rnea_derivatives_fext");
        poe_rnea_fext(m, &data, q, qd, qdd, fext, tau);
        snprintf(what, sizeof what, "%s: derivative pass tau = rnea", name);
        check_near_r(what, tau2, tau, n, TOL_ID * 10);
        fd_rnea(m, q, qd, qdd, fext, 0, fd);
        snprintf(what, sizeof what, "%s: dtau/dq vs central differences", name);
        check_near_r(what, dq, fd, n * n, TOL_FD);
        fd_rnea(m, q, qd, qdd, fext, 1, fd);
        snprintf(what, sizeof what, "%s: dtau/dqd vs central differences", name);
        check_near_r(what, dqd, fd, n * n, TOL_FD);
        fd_rnea(m, q, qd, qdd, fext, 2, fd);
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
                ref[0][j] = (poe_real)a, ref[1][j] = (poe_real)b, ref[2][j] = (poe_real)c;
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
        check_status(poe_crba(m, &data, q, M), POE_OK, "crba");
        snprintf(what, sizeof what, "%s: CRBA = dtau/dqdd", name);
        check_near_r(what, M, dqdd, n * n, TOL_ID * 10);
        for (k = 0; k < n * n; ++k)
            fd[k] = M[(k % n) * n + k / n];
        snprintf(what, sizeof what, "%s: M symmetric", name);
        check_near_r(what, M, fd, n * n, TOL_ID);

        /* ABA undoes RNEA, and agrees with the Cholesky route */
        check_status(poe_aba_fext(m, &data, q, qd, tau, fext, qdd2), POE_OK, "aba");
        snprintf(what, sizeof what, "%s: ABA(RNEA(qdd)) = qdd", name);
        check_near_r(what, qdd2, qdd, n, TOL_ID * 1e3);
        rng_fill(r, tau, n, 5.0);
        poe_aba_fext(m, &data, q, qd, tau, fext, qdd2);
        check_status(poe_forward_dynamics_crba(m, &data, q, qd, tau, fext, qdd3), POE_OK,
                     "forward_dynamics_crba");
        snprintf(what, sizeof what, "%s: ABA = CRBA + Cholesky", name);
        check_near_r(what, qdd2, qdd3, n, TOL_ID * 1e3);

        poe_gravity_torque(m, &data, q, g);
        poe_rnea(m, &data, q, zero, zero, tau);
        snprintf(what, sizeof what, "%s: gravity torque = rnea(q, 0, 0)", name);
        check_near_r(what, g, tau, n, TOL_ID);
    }
}

/* Point Jacobian in the world frame against central differences of forward
 * kinematics: linear rows d p / dq, angular rows vee(dR/dq R^T). */
static void check_jacobian(const char *name, const poe_model *m, rng *r)
{
    const int n = m->n, link = n - 1;
    const poe_real point[3] = {(poe_real)0.1, (poe_real)-0.05, (poe_real)0.2};
    poe_real q[N] = {0}, J[6 * N], F[6 * N] = {0}, Jb[6 * N], Js[6 * N];
    poe_transform Xp, Xm;
    char what[160];
    int i, j;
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
            Vsw[0] = Vs[0], Vsw[1] = Vs[1], Vsw[2] = Vs[2];
            Vsw[3] = Vs[3] + Vs[1] * pw[2] - Vs[2] * pw[1];
            Vsw[4] = Vs[4] + Vs[2] * pw[0] - Vs[0] * pw[2];
            Vsw[5] = Vs[5] + Vs[0] * pw[1] - Vs[1] * pw[0];
            snprintf(what, sizeof what, "%s: spatial Jacobian, shifted, = world Jacobian", name);
            check_near_r(what, Vsw, Vw, 6, TOL_ID * 10);
        }
    }
}

/* Total energy 1/2 qd^T M qd - sum m_i g . c_i of an unactuated arm under
 * gravity, integrated by RK4 with ABA. */
static double energy(const poe_model *m, const poe_real *q, const poe_real *qd)
{
    double ke = 0, pe = 0;
    int i, j;
    poe_crba(m, &data, q, M); /* also leaves the link poses in data.X */
    for (i = 0; i < m->n; ++i) {
        const poe_transform *X = &data.X[i];
        const poe_inertia *G = &m->G[i];
        for (j = 0; j < m->n; ++j)
            ke += 0.5 * (double)(qd[i] * M[i * m->n + j] * qd[j]);
        for (j = 0; j < 3; ++j) /* world first moment R h + m p */
            pe -= (double)m->gravity[j] *
                  (double)(X->R[j][0] * G->h[0] + X->R[j][1] * G->h[1] + X->R[j][2] * G->h[2] +
                           G->m * X->p[j]);
    }
    return ke + pe;
}

static void check_energy(const poe_model *m, rng *r)
{
    const int n = m->n, steps = 2000;
    const double dt = 1e-3;
    const poe_real zero[N] = {0};
    poe_real q[N], qd[N], k[4][2][N], qs[N], qds[N];
    double e0, e1, worst = 0, scale;
    int s, stage, i;
    rng_fill(r, q, n, 1.0);
    rng_fill(r, qd, n, 1.0);
    e0 = energy(m, q, qd);
    scale = fabs(e0) + 1;
    for (s = 0; s < steps; ++s) {
        for (stage = 0; stage < 4; ++stage) {
            const double c = stage == 0 ? 0 : (stage == 3 ? dt : dt / 2);
            for (i = 0; i < n; ++i) {
                qs[i] = (poe_real)(q[i] + c * (stage ? k[stage - 1][0][i] : 0));
                qds[i] = (poe_real)(qd[i] + c * (stage ? k[stage - 1][1][i] : 0));
            }
            for (i = 0; i < n; ++i)
                k[stage][0][i] = qds[i];
            poe_aba(m, &data, qs, qds, zero, k[stage][1]);
        }
        for (i = 0; i < n; ++i) {
            q[i] = (poe_real)(q[i] + dt / 6 * (k[0][0][i] + 2 * k[1][0][i] + 2 * k[2][0][i] + k[3][0][i]));
            qd[i] = (poe_real)(qd[i] + dt / 6 * (k[0][1][i] + 2 * k[1][1][i] + 2 * k[2][1][i] + k[3][1][i]));
        }
        if (s % 100 == 99) {
            e1 = energy(m, q, qd);
            worst = fmax(worst, fabs(e1 - e0));
        }
    }
#ifdef POE_FLOAT
    check_true(worst < 1e-2 * scale, "energy drift %.3g J over 2 s (E0 %.6g J)", worst, e0);
#else
    check_true(worst < 1e-7 * scale, "energy drift %.3g J over 2 s (E0 %.6g J)", worst, e0);
#endif
}

int main(void)
{
    static poe_model m;
    rng r = {0x1234567887654321ULL};
    planar_chain(5, &m);
    check_model("planar 5R", &m, &r, 1);
    check_jacobian("planar 5R", &m, &r);
    puma_like(&m);
    check_model("Puma-like 6R", &m, &r, 1);
    check_jacobian("Puma-like 6R", &m, &r);
    check_energy(&m, &r);
    random_tree(&r, 20, &m);
    check_model("random tree 20", &m, &r, 1);
    check_jacobian("random tree 20", &m, &r);
    check_energy(&m, &r);
    random_tree(&r, 40, &m);
    check_model("random tree 40", &m, &r, 0);
    return check_summary("test_dynamics");
}
