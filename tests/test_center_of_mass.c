/* The centre of mass and its Jacobian (center_of_mass.c): c against the
 * mass-weighted sum of the links' centres placed by forward kinematics,
 * Jc against central differences of c and against the mass-weighted sum
 * of the point Jacobians of the links' centres (poe_jacobian), the total
 * mass, a model without mass, bad arguments, and NaN and Inf in q (the
 * values against Pinocchio are in tests/python/test_model_api.py). */
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;
static poe_real Jc[3 * N], Jp[6 * N];

/* sum_k m_k c_k / sum_k m_k, the centres placed by poe_forward_kinematics,
 * and sum_k m_k J_v(c_k) / sum_k m_k (3 x n). */
static double reference(const poe_model *m, const poe_real *q, double c[3], double *J)
{
    const int n = m->n;
    double mass = 0;
    int i, j, k;
    c[0] = c[1] = c[2] = 0;
    for (k = 0; k < 3 * n; ++k)
        J[k] = 0;
    for (i = 0; i < n; ++i) {
        poe_real ci[3], Ic[6];
        const double mi = (double)m->G[i].m;
        if (!(mi > 0))
            continue;
        poe_inertia_com(&m->G[i], ci, Ic);
        check_status(poe_jacobian(m, &data, q, i, ci, POE_FRAME_WORLD, Jp), POE_OK, "jacobian");
        for (k = 0; k < 3; ++k) {
            double x = (double)data.X[i].p[k];
            for (j = 0; j < 3; ++j)
                x += (double)data.X[i].R[k][j] * (double)ci[j];
            c[k] += mi * x;
            for (j = 0; j < n; ++j)
                J[k * n + j] += mi * (double)Jp[(3 + k) * n + j];
        }
        mass += mi;
    }
    for (k = 0; k < 3; ++k)
        c[k] /= mass;
    for (k = 0; k < 3 * n; ++k)
        J[k] /= mass;
    return mass;
}

static void check_model(const char *name, const poe_model *m, rng *r, int with_fext)
{
    static double Jref[3 * N], Jfd[3 * N];
    const int n = m->n;
    poe_real q[N], qd[N], qdd[N], c[3], cp[3], cm[3], mass;
    double cref[3], mref;
    char what[160];
    int s, j, k;
    (void)with_fext;
    for (s = 0; s < 3; ++s) {
        random_motion(r, n, q, qd, qdd, NULL, 0);
        mref = reference(m, q, cref, Jref);
        check_status(poe_center_of_mass(m, &data, q, c, Jc, &mass), POE_OK, "center_of_mass");
        snprintf(what, sizeof what, "%s: c = sum m_k c_k / sum m_k", name);
        check_near(what, c, cref, 3, TOL_ID * 10);
        snprintf(what, sizeof what, "%s: mass", name);
        check_near(what, &mass, &mref, 1, TOL_ID);
        snprintf(what, sizeof what, "%s: Jc = sum m_k J_v(c_k) / sum m_k", name);
        check_near(what, Jc, Jref, 3 * n, TOL_ID * 10);
        for (j = 0; j < n; ++j) { /* dc/dq_j by central differences, O(h^2) */
            const poe_real keep = q[j];
            q[j] = keep + (poe_real)FD_STEP;
            poe_center_of_mass(m, &data, q, cp, NULL, NULL);
            q[j] = keep - (poe_real)FD_STEP;
            poe_center_of_mass(m, &data, q, cm, NULL, NULL);
            q[j] = keep;
            for (k = 0; k < 3; ++k)
                Jfd[k * n + j] = ((double)cp[k] - (double)cm[k]) / (2 * FD_STEP);
        }
        snprintf(what, sizeof what, "%s: Jc vs central differences", name);
        check_near(what, Jc, Jfd, 3 * n, TOL_FD);
    }
}

static void check_bad_inputs(rng *r)
{
    static poe_model m;
    poe_real q[5] = {0, 0, 0, 0, 0}, c[3], mass = -1;
    m = *two_link();
    check_status(poe_center_of_mass(&m, &data, q, NULL, NULL, NULL), POE_ERR_NULL,
                 "center_of_mass NULL c");
    check_status(poe_center_of_mass(&m, NULL, q, c, NULL, NULL), POE_ERR_NULL,
                 "center_of_mass NULL data");
    q[1] = (poe_real)NAN;
    check_status(poe_center_of_mass(&m, &data, q, c, Jc, NULL), POE_ERR_NONFINITE,
                 "center_of_mass NaN q");
    q[1] = (poe_real)INFINITY;
    check_status(poe_center_of_mass(&m, &data, q, c, Jc, NULL), POE_ERR_NONFINITE,
                 "center_of_mass Inf q");
    q[1] = 0;
    m.parent[1] = 5;
    check_status(poe_center_of_mass(&m, &data, q, c, Jc, NULL), POE_ERR_PARENT,
                 "center_of_mass bad parent");
    random_tree(r, 5, &m);
    remove_masses(&m);
    check_status(poe_center_of_mass(&m, &data, q, c, Jc, &mass), POE_ERR_SINGULAR,
                 "center_of_mass of a massless model");
    check_true(mass == 0, "center_of_mass of a massless model: mass %g, want 0", (double)mass);
}

int main(void)
{
    rng r = {0x5eed0c0a11ce5ULL};
    for_each_test_model(&r, check_model);
    check_bad_inputs(&r);
    return check_summary("test_center_of_mass");
}
