/* Inverse dynamics by the recursive Newton-Euler algorithm (rnea.c): the
 * gravity torque as RNEA at rest, torques against Pinocchio (data/golden),
 * an all-massless model (tau = 0 exactly), prismatic chains against their
 * closed form, units (masses, lengths and time scaled by powers of two
 * scale the torques exactly), overflow from finite inputs, the
 * POE_MAX_JOINTS limit, bad arguments, and NaN and Inf in every input. */
#include "golden.h"
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;

/* The gravity torque is RNEA at rest. */
static void check_gravity(const char *name, const poe_model *m, rng *r, int with_fext)
{
    const poe_real zero[N] = {0};
    poe_real q[N], g[N], tau[N];
    char what[160];
    int s;
    (void)with_fext;
    for (s = 0; s < 3; ++s) {
        rng_fill(r, q, m->n, 2.0);
        poe_gravity_torque(m, &data, q, g);
        poe_rnea(m, &data, q, zero, zero, tau);
        snprintf(what, sizeof what, "%s: gravity torque = rnea(q, 0, 0)", name);
        check_near_r(what, g, tau, m->n, TOL_ID);
    }
}

static void check_golden(const char *name, const poe_model *m, const golden_state *s)
{
    poe_real q[N], qd[N], qdd[N], tau[N];
    golden_to_real(&s->q, q);
    golden_to_real(&s->qd, qd);
    golden_to_real(&s->qdd, qdd);
    check_status(poe_rnea(m, &data, q, qd, qdd, tau), POE_OK, "rnea");
    golden_compare(name, &s->tau, tau);
}

/* With every link massless nothing resists: tau = 0 exactly. */
static void check_massless(rng *r)
{
    static poe_model m;
    poe_real q[5], qd[5], qdd[5], tau[5];
    const double zero[5] = {0};
    massless_chain(r, &m);
    remove_masses(&m);
    check_status(poe_model_validate(&m), POE_OK, "massless model is valid");
    rng_fill(r, q, 5, 1);
    rng_fill(r, qd, 5, 1);
    rng_fill(r, qdd, 5, 1);
    check_status(poe_rnea(&m, &data, q, qd, qdd, tau), POE_OK, "rnea, massless model");
    check_near("massless model: tau = 0", tau, zero, 5, 0);
}

/* With only prismatic joints nothing rotates: gravity in closed form, no
 * velocity terms (models.h, prismatic_closed_form). */
static void check_prismatic(rng *r)
{
    static poe_model m;
    static double Mref[N * N];
    const int n = 5;
    poe_real q[5], qd[5], tau[5], g[5], zero[5] = {0};
    double gref[5];
    prismatic_chain(r, &m);
    rng_fill(r, q, n, 2);
    prismatic_closed_form(&m, &data, q, Mref, gref);
    check_status(poe_gravity_torque(&m, &data, q, g), POE_OK, "gravity torque");
    check_near("prismatic chain: gravity closed form", g, gref, n, TOL_ID);
    rng_fill(r, qd, n, 3);
    poe_rnea(&m, &data, q, qd, zero, tau);
    check_near_r("prismatic chain: no velocity terms", tau, g, n, TOL_ID);
}

/* Units change nothing: masses x 2^a, lengths x 2^b and time x 2^-c scale
 * tau by 2^(a + 2b + 2c), exactly up to rounding, from 2^-100 to 2^100
 * (float: 2^-20 to 2^20; models.h, scale_units). Far beyond the range of
 * poe_real the results overflow: a status, not an Inf. Huge angles are
 * only angles. */
static void check_magnitudes(rng *r)
{
    static poe_model base, scaled;
    poe_real q[6], qd[6], qdd[6], tau[6], tau2[6], tref[6];
    int a, b, i;
    puma_like(&base);
    rng_fill(r, q, 6, 2);
    rng_fill(r, qd, 6, 1);
    rng_fill(r, qdd, 6, 1);
    poe_rnea(&base, &data, q, qd, qdd, tau);
    for (a = 0; a < 4; ++a)
        for (b = 0; b < 4; ++b) {
            const units u = scale_units(&base, a, b, &scaled);
            poe_real qd2[6], qdd3[6];
            for (i = 0; i < 6; ++i) {
                qd2[i] = (poe_real)(qd[i] * u.st);
                qdd3[i] = (poe_real)(qdd[i] * u.st * u.st);
                tref[i] = (poe_real)(tau[i] * u.sm * u.sl * u.sl * u.st * u.st);
            }
            check_status(poe_model_validate(&scaled), POE_OK, "scaled model");
            check_status(poe_rnea(&scaled, &data, q, qd2, qdd3, tau2), POE_OK, "rnea, scaled");
            check_near_r("rnea in scaled units", tau2, tref, 6, TOL_ID * 10);
        }
    for (i = 0; i < 6; ++i)
        qd[i] = (poe_real)HUGE_REAL;
    check_status(poe_rnea(&base, &data, q, qd, qdd, tau), POE_ERR_NONFINITE, "rnea, huge qd");
    rng_fill(r, qd, 6, 1);
    for (i = 0; i < 6; ++i)
        q[i] = (poe_real)(HUGE_REAL * (i + 1));
    check_status(poe_rnea(&base, &data, q, qd, qdd, tau), POE_OK, "rnea, huge angles");
    check_true(isfinite(tau[0]) && isfinite(tau[5]), "rnea, huge angles: finite");
}

static void check_joint_limit(rng *r)
{
    static poe_model big;
    static poe_real q[N + 1], qd[N + 1], qdd[N + 1], tau[N + 1];
    random_tree(r, N, &big);
    rng_fill(r, q, N, 1);
    rng_fill(r, qd, N, 1);
    rng_fill(r, qdd, N, 1);
    big.n = N + 1;
    check_status(poe_rnea(&big, &data, q, qd, qdd, tau), POE_ERR_SIZE, "rnea n = N + 1");
}

/* NULLs, NaN and Inf in each state vector, a NaN model, a broken tree. */
static void check_bad_inputs(void)
{
    static poe_model m;
    poe_real q[2] = {0, 0}, qd[2] = {0, 0}, qdd[2] = {0, 0}, out[2], fext[12] = {0};
    poe_real *const inputs[3] = {q, qd, qdd};
    int k;
    m = *two_link();
    check_status(poe_rnea(NULL, &data, q, qd, qdd, out), POE_ERR_NULL, "rnea NULL model");
    check_status(poe_rnea(&m, NULL, q, qd, qdd, out), POE_ERR_NULL, "rnea NULL data");
    check_status(poe_rnea(&m, &data, q, qd, qdd, NULL), POE_ERR_NULL, "rnea NULL tau");
    for (k = 0; k < 3; ++k) {
        inputs[k][1] = (poe_real)NAN;
        check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_ERR_NONFINITE, "rnea NaN input");
        inputs[k][1] = (poe_real)INFINITY;
        check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_ERR_NONFINITE, "rnea Inf input");
        inputs[k][1] = 0;
    }
    fext[4] = (poe_real)NAN;
    check_status(poe_rnea_fext(&m, &data, q, qd, qdd, fext, out), POE_ERR_NONFINITE,
                 "rnea NaN fext");
    /* an unvalidated model with NaN inertia: the result is flagged, not returned */
    m.G[1].m = (poe_real)NAN;
    check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_ERR_NONFINITE, "rnea NaN model");
    m = *two_link();
    m.parent[1] = 5;
    check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_ERR_PARENT, "rnea bad parent");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static test_inputs in; /* x: qdd */
static poe_real nout[3];

static poe_status c_rnea(void) { return poe_rnea(&in.m, &data, in.q, in.qd, in.x, nout); }
static poe_status c_rnea_fext(void) { return poe_rnea_fext(&in.m, &data, in.q, in.qd, in.x, in.fext, nout); }
static poe_status c_gravity(void) { return poe_gravity_torque(&in.m, &data, in.q, nout); }

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"rnea q", in.q, 3, c_rnea, 0}, {"rnea qd", in.qd, 3, c_rnea, 0},
        {"rnea qdd", in.x, 3, c_rnea, 0}, {"rnea fext", in.fext, 18, c_rnea_fext, 0},
        {"gravity q", in.q, 3, c_gravity, 0}, {"rnea, model G I", in.m.G[1].I, 6, c_rnea, 0},
        {"rnea, model M p", in.m.M[1].p, 3, c_rnea, 0},
    };
    test_inputs_init(&in);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), test_inputs_reset, &in, r);
}

int main(int argc, char **argv)
{
    rng r = {0x3c6ef372fe94f82bULL};
    for_each_test_model(&r, check_gravity);
    golden_check_all(argc > 1 ? argv[1] : "data/golden", check_golden);
    check_massless(&r);
    check_prismatic(&r);
    check_magnitudes(&r);
    check_joint_limit(&r);
    check_bad_inputs();
    check_nonfinite_inputs(&r);
    return check_summary("test_rnea");
}
