/* The joint-space mass matrix by the composite rigid body algorithm
 * (crba.c): against dtau/dqdd and symmetric, against Pinocchio
 * (data/golden), against M = sum_k J_vk^T m_k J_vk + J_wk^T I_k J_wk
 * assembled from point Jacobians (on a wrist whose links have length 0,
 * massless intermediate links and a tree of POE_MAX_JOINTS joints),
 * prismatic chains against their closed form, units (masses and lengths
 * scaled by powers of two scale M exactly), the size limit, bad arguments,
 * and NaN and Inf in every input. */
#include "golden.h"
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;
static poe_real M1[N * N], M2[N * N], M3[N * N];

/* CRBA = dtau/dqdd of RNEA at random states; M symmetric. */
static void check_model(const char *name, const poe_model *m, rng *r, int with_fext)
{
    const int n = m->n;
    poe_real q[N], qd[N], qdd[N];
    char what[160];
    int s, k;
    (void)with_fext;
    for (s = 0; s < 3; ++s) {
        random_motion(r, n, q, qd, qdd, NULL, 0);
        poe_rnea_derivatives(m, &data, q, qd, qdd, M1, M2, M3);
        check_status(poe_crba(m, &data, q, M1), POE_OK, "crba");
        snprintf(what, sizeof what, "%s: CRBA = dtau/dqdd", name);
        check_near_r(what, M1, M3, n * n, TOL_ID * 10);
        for (k = 0; k < n * n; ++k)
            M2[k] = M1[(k % n) * n + k / n];
        snprintf(what, sizeof what, "%s: M symmetric", name);
        check_near_r(what, M1, M2, n * n, TOL_ID);
    }
}

static void check_golden(const char *name, const poe_model *m, const golden_state *s)
{
    poe_real q[N];
    (void)name;
    golden_to_real(&s->q, q);
    check_status(poe_crba(m, &data, q, M1), POE_OK, "crba");
    check_near("crba vs mass", M1, s->mass.v, m->n * m->n, TOL_GOLDEN);
}

/* M = sum over links of J_v^T m J_v + J_w^T (R Ic R^T) J_w, the Jacobians
 * of each link's centre of mass in the world frame (poe_jacobian). */
static void mass_matrix_by_jacobians(const poe_model *mm, const poe_real *q, double *Mref)
{
    static poe_real J[6 * N];
    const int n = mm->n;
    int i, j, k, a, b;
    for (k = 0; k < n * n; ++k)
        Mref[k] = 0;
    for (k = 0; k < n; ++k) {
        poe_real c[3], Ic[6];
        double Iw[3][3], RI[3][3];
        poe_real(*R)[3];
        if (!(mm->G[k].m > 0))
            continue;
        poe_inertia_com(&mm->G[k], c, Ic);
        check_status(poe_jacobian(mm, &data, q, k, c, POE_FRAME_WORLD, J), POE_OK,
                     "jacobian at a centre of mass");
        R = data.X[k].R;
        for (a = 0; a < 3; ++a) /* Iw = R Ic R^T */
            for (b = 0; b < 3; ++b) {
                static const int S[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
                RI[a][b] = 0;
                for (i = 0; i < 3; ++i)
                    RI[a][b] += (double)R[a][i] * (double)Ic[S[i][b]];
            }
        for (a = 0; a < 3; ++a)
            for (b = 0; b < 3; ++b) {
                Iw[a][b] = 0;
                for (i = 0; i < 3; ++i)
                    Iw[a][b] += RI[a][i] * (double)R[b][i];
            }
        for (i = 0; i < n; ++i)
            for (j = 0; j < n; ++j) {
                double s = 0;
                for (a = 0; a < 3; ++a) {
                    s += (double)mm->G[k].m * (double)J[(3 + a) * n + i] * (double)J[(3 + a) * n + j];
                    for (b = 0; b < 3; ++b)
                        s += (double)J[a * n + i] * Iw[a][b] * (double)J[b * n + j];
                }
                Mref[i * n + j] += s;
            }
    }
}

static void check_jacobians(const char *name, const poe_model *m, rng *r)
{
    static double Mref[N * N];
    poe_real q[N];
    char what[160];
    check_status(poe_model_validate(m), POE_OK, name);
    rng_fill(r, q, m->n, 2);
    check_status(poe_crba(m, &data, q, M1), POE_OK, "crba");
    mass_matrix_by_jacobians(m, q, Mref);
    snprintf(what, sizeof what, "%s: CRBA = sum of J^T G J over links", name);
    check_near(what, M1, Mref, m->n * m->n, TOL_ID * 10);
}

/* With only prismatic joints nothing rotates: M in closed form (models.h,
 * prismatic_closed_form), independent of q. */
static void check_prismatic(rng *r)
{
    static poe_model m;
    static double Mref[N * N];
    const int n = 5;
    poe_real q[5];
    double gref[5];
    prismatic_chain(r, &m);
    rng_fill(r, q, n, 2);
    prismatic_closed_form(&m, &data, q, Mref, gref);
    check_status(poe_crba(&m, &data, q, M1), POE_OK, "crba");
    check_near("prismatic chain: M closed form", M1, Mref, n * n, TOL_ID);
    rng_fill(r, q, n, 2); /* elsewhere, the same M */
    poe_crba(&m, &data, q, M2);
    check_near_r("prismatic chain: M independent of q", M2, M1, n * n, TOL_ID);
}

/* Units change nothing: masses x 2^a and lengths x 2^b scale M by
 * 2^(a + 2b), exactly up to rounding (magnitudes as test_rnea.c's). */
static void check_magnitudes(rng *r)
{
    static poe_model base, scaled;
    poe_real q[6];
    int a, b, i;
    puma_like(&base);
    rng_fill(r, q, 6, 2);
    poe_crba(&base, &data, q, M1);
    for (a = 0; a < 4; ++a)
        for (b = 0; b < 4; ++b) {
            const units u = scale_units(&base, a, b, &scaled);
            double Mref[36];
            check_status(poe_crba(&scaled, &data, q, M2), POE_OK, "crba, scaled");
            for (i = 0; i < 36; ++i)
                Mref[i] = (double)M1[i] * u.sm * u.sl * u.sl;
            check_near("crba in scaled units", M2, Mref, 36, TOL_ID * 10);
        }
}

static void check_bad_inputs(void)
{
    static poe_model m;
    poe_real q[2] = {0, 0}, mm[4];
    m = *two_link();
    check_status(poe_crba(&m, &data, q, NULL), POE_ERR_NULL, "crba NULL M");
    q[0] = (poe_real)NAN;
    check_status(poe_crba(&m, &data, q, mm), POE_ERR_NONFINITE, "crba NaN q");
    q[0] = 0;
    m.parent[1] = 5;
    check_status(poe_crba(&m, &data, q, mm), POE_ERR_PARENT, "crba bad parent");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static test_inputs in;

static poe_status c_crba(void) { return poe_crba(&in.m, &data, in.q, M1); }

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"crba q", in.q, 3, c_crba, 0}, {"crba, model S", in.m.S[1], 6, c_crba, 0},
    };
    test_inputs_init(&in);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), test_inputs_reset, &in, r);
}

int main(int argc, char **argv)
{
    static poe_model m;
    static const poe_real q[N + 1] = {0};
    rng r = {0xdaa66d2c7ddf743fULL};
    for_each_test_model(&r, check_model);
    golden_check_all(argc > 1 ? argv[1] : "data/golden", check_golden);
    spherical_wrist(&m, 0, 0);
    check_jacobians("wrist, zero-length links", &m, &r);
    spherical_wrist(&m, 0, 1);
    check_jacobians("wrist, massless zero-length links", &m, &r);
    massless_chain(&r, &m);
    check_jacobians("massless intermediate links", &m, &r);
    random_tree(&r, N, &m);
    check_jacobians("random tree of POE_MAX_JOINTS", &m, &r);
    m.n = N + 1;
    check_status(poe_crba(&m, &data, q, M1), POE_ERR_SIZE, "crba n = N + 1");
    check_prismatic(&r);
    check_magnitudes(&r);
    check_bad_inputs();
    check_nonfinite_inputs(&r);
    return check_summary("test_crba");
}
