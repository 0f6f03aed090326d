/* Forward dynamics by the articulated body algorithm (aba.c): ABA undoes
 * RNEA on random trees with external wrenches, on a wrist whose links have
 * length 0, massless intermediate links, prismatic chains and a tree of
 * POE_MAX_JOINTS joints; a free-swinging arm conserves energy;
 * accelerations against Pinocchio (data/golden); singular and
 * near-singular mass matrices (refused, never garbage); units (masses,
 * lengths and time scaled by powers of two scale the accelerations
 * exactly); overflow; bad arguments; and NaN and Inf in every input. */
#include <string.h>
#include "golden.h"
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;
static poe_real M[N * N];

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

/* ABA(RNEA(qdd)) = qdd at random states, with external wrenches. */
static void check_model(const char *name, const poe_model *m, rng *r, int with_fext)
{
    const int n = m->n;
    poe_real q[N], qd[N], qdd[N], tau[N], qdd2[N], fext[6 * N];
    char what[160];
    int s;
    for (s = 0; s < 3; ++s) {
        random_motion(r, n, q, qd, qdd, fext, with_fext);
        poe_rnea_fext(m, &data, q, qd, qdd, fext, tau);
        check_status(poe_aba_fext(m, &data, q, qd, tau, fext, qdd2), POE_OK, "aba");
        snprintf(what, sizeof what, "%s: ABA(RNEA(qdd)) = qdd", name);
        check_near_r(what, qdd2, qdd, n, TOL_ID * 1e3);
    }
}

static void check_golden(const char *name, const poe_model *m, const golden_state *s)
{
    poe_real q[N], qd[N], tau[N], qdd[N];
    golden_to_real(&s->q, q);
    golden_to_real(&s->qd, qd);
    golden_to_real(&s->aba_tau, tau);
    check_status(poe_aba(m, &data, q, qd, tau, qdd), POE_OK, "aba");
    golden_compare(name, &s->aba_qdd, qdd);
}

/* ABA(RNEA(qdd)) = qdd on a model unlike the random ones. */
static void check_undoes_rnea(const char *name, const poe_model *m, rng *r, double tol)
{
    const int n = m->n;
    static poe_real q[N], qd[N], qdd[N], tau[N], back[N];
    char what[160];
    rng_fill(r, q, n, 2);
    rng_fill(r, qd, n, 1);
    rng_fill(r, qdd, n, 1);
    check_status(poe_rnea(m, &data, q, qd, qdd, tau), POE_OK, "rnea");
    check_status(poe_aba(m, &data, q, qd, tau, back), POE_OK, "aba");
    snprintf(what, sizeof what, "%s: ABA(RNEA(qdd)) = qdd", name);
    check_near_r(what, back, qdd, n, tol);
}

static void check_joint_limit(rng *r)
{
    static poe_model big;
    static poe_real q[N + 1], qd[N + 1], tau[N + 1], qdd[N + 1];
    random_tree(r, N, &big);
    check_undoes_rnea("random tree of POE_MAX_JOINTS", &big, r, TOL_ID * 1e4);
    big.n = N + 1;
    check_status(poe_aba(&big, &data, q, qd, tau, qdd), POE_ERR_SIZE, "aba n = N + 1");
}

/* Ill-conditioned but not singular: a light last link, cond(M) ~ 1/e;
 * ABA stays backward stable (a small residual). */
static void check_ill_conditioned(void)
{
#ifdef POE_FLOAT
    const double garbage = 0.1;
#else
    const double garbage = 1e-3;
#endif
    int k;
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
        check_true(rnea_residual(&arm, &data, q2, qd2, tau2, out) < garbage,
                   "light last link (x %g): ABA residual %g", e,
                   rnea_residual(&arm, &data, q2, qd2, tau2, out));
    }
}

/* Units change nothing: masses x 2^a, lengths x 2^b and time x 2^-c scale
 * the accelerations by 2^(2c) (models.h, scale_units); finite inputs whose
 * accelerations overflow give a status. */
static void check_magnitudes(rng *r)
{
    static poe_model base, scaled;
    poe_real q[6], qd[6], qdd[6], tau[6], tau2[6], qdd2[6];
    int a, b, i;
    puma_like(&base);
    rng_fill(r, q, 6, 2);
    rng_fill(r, qd, 6, 1);
    rng_fill(r, qdd, 6, 1);
    for (a = 0; a < 4; ++a)
        for (b = 0; b < 4; ++b) {
            const units u = scale_units(&base, a, b, &scaled);
            poe_real qd2[6], qdd3[6];
            for (i = 0; i < 6; ++i) {
                qd2[i] = (poe_real)(qd[i] * u.st);
                qdd3[i] = (poe_real)(qdd[i] * u.st * u.st);
            }
            poe_rnea(&scaled, &data, q, qd2, qdd3, tau2);
            check_status(poe_aba(&scaled, &data, q, qd2, tau2, qdd2), POE_OK, "aba, scaled");
            check_near_r("aba in scaled units", qdd2, qdd3, 6, TOL_ID * 1e3);
        }
    for (i = 0; i < 6; ++i)
        qd[i] = (poe_real)HUGE_REAL;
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
        tau[i] = (poe_real)HUGE_REAL;
    check_status(poe_aba(&scaled, &data, q, qd, tau, qdd2), POE_ERR_NONFINITE,
                 "aba, accelerations overflow");
}

/* NULLs, NaN in each input, a broken tree, a massless end link. */
static void check_bad_inputs(void)
{
    static poe_model m;
    poe_real q[2] = {0, 0}, qd[2] = {0, 0}, tau[2] = {0, 0}, out[2], fext[12] = {0};
    poe_real *const inputs[3] = {q, qd, tau};
    int k;
    m = *two_link();
    check_status(poe_aba(&m, &data, NULL, qd, tau, out), POE_ERR_NULL, "aba NULL q");
    for (k = 0; k < 3; ++k) {
        inputs[k][1] = (poe_real)NAN;
        check_status(poe_aba(&m, &data, q, qd, tau, out), POE_ERR_NONFINITE, "aba NaN input");
        inputs[k][1] = 0;
    }
    fext[4] = (poe_real)NAN;
    check_status(poe_aba_fext(&m, &data, q, qd, tau, fext, out), POE_ERR_NONFINITE,
                 "aba NaN fext");
    m.parent[1] = 5;
    check_status(poe_aba(&m, &data, q, qd, tau, out), POE_ERR_PARENT, "aba bad parent");
    m = *two_link();
    m.n = -3;
    check_status(poe_aba(&m, &data, q, qd, tau, out), POE_ERR_SIZE, "aba n < 0");
    /* a massless end link: its articulated inertia about the axis is zero */
    m = *two_link();
    memset(&m.G[1], 0, sizeof m.G[1]);
    check_status(poe_aba(&m, &data, q, qd, tau, out), POE_ERR_SINGULAR, "aba massless end");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static test_inputs in; /* x: tau */
static poe_real nout[3];

static poe_status c_aba(void) { return poe_aba_fext(&in.m, &data, in.q, in.qd, in.x, in.fext, nout); }

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"aba q", in.q, 3, c_aba, 0}, {"aba qd", in.qd, 3, c_aba, 0},
        {"aba tau", in.x, 3, c_aba, 0}, {"aba fext", in.fext, 18, c_aba, 0},
        {"aba, model G m", &in.m.G[2].m, 1, c_aba, 0},
    };
    test_inputs_init(&in);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), test_inputs_reset, &in, r);
}

int main(int argc, char **argv)
{
    static poe_model m;
    rng r = {0xbb67ae8584caa73bULL};
    for_each_test_model(&r, check_model);
    puma_like(&m);
    check_energy(&m, &r);
    random_tree(&r, 20, &m);
    check_energy(&m, &r);
    golden_check_all(argc > 1 ? argv[1] : "data/golden", check_golden);
    spherical_wrist(&m, 0, 0);
    check_undoes_rnea("wrist, zero-length links", &m, &r, TOL_ID * 100);
    spherical_wrist(&m, 0, 1);
    check_undoes_rnea("wrist, massless zero-length links", &m, &r, TOL_ID * 100);
    massless_chain(&r, &m);
    check_undoes_rnea("massless intermediate links", &m, &r, TOL_ID * 1e3);
    prismatic_chain(&r, &m);
    check_undoes_rnea("prismatic chain", &m, &r, TOL_ID * 100);
    check_joint_limit(&r);
    check_singular_solver("ABA", poe_aba, &data, &r);
    check_ill_conditioned();
    check_magnitudes(&r);
    check_bad_inputs();
    check_nonfinite_inputs(&r);
    return check_summary("test_aba");
}
