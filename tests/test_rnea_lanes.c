/* test_rnea_lanes - poe_rnea_lanes against poe_rnea, state by state, on
 * every kind of joint (revolute about +-x, +-y, +-z, about a general axis,
 * off the origin, prismatic), on chains and random trees, for every count
 * 1..POE_LANES, with angles small, large and beyond the range of the
 * vectorized sine (2^20 rad); and its argument checks. */
#include "check.h"
#include "models.h"

#define N 40
#define LMAX (POE_LANES * N)

static poe_data data;
static poe_lanes_data lanes;

/* 2 L joints: revolute about +x, -x, +y, -y, +z, -z in turn, then
 * prismatic along the same, in random frames, each hanging from a random
 * earlier link. */
static void axes_tree(rng *r, int L, poe_model *m)
{
    poe_builder b;
    int i;
    poe_builder_init(&b, m, NULL);
    for (i = 0; i < 2 * L; ++i) {
        const int parent = i == 0 ? 0 : (int)((rng_uniform(r) + 1) / 2 * (i + 1)) % (i + 1);
        const double p[3] = {0.3 * rng_uniform(r), 0.3 * rng_uniform(r), 0.3 * rng_uniform(r)};
        poe_real axis[3] = {0, 0, 0};
        poe_transform M;
        poe_inertia G;
        axis[(i / 2) % 3] = i % 2 ? -1 : 1;
        tf_from_axis_angle(r, 1.5, p, &M);
        random_inertia(r, &G);
        check_status(poe_builder_add(&b, parent, i < L ? POE_JOINT_REVOLUTE : POE_JOINT_PRISMATIC,
                                     &M, axis, &G, NULL),
                     POE_OK, "axes tree joint");
    }
}

/* count states (angles up to qscale, one lane's first angle `far` if not 0)
 * through poe_rnea_lanes and one by one through poe_rnea. */
static void check_count(const char *name, const poe_model *m, rng *r, int count, double qscale,
                        double far)
{
    static poe_real q[LMAX], qd[LMAX], qdd[LMAX], tau[LMAX + 1], want[LMAX];
    const int n = m->n;
    char what[160];
    int s;
    rng_fill(r, q, count * n, qscale);
    rng_fill(r, qd, count * n, 2.0);
    rng_fill(r, qdd, count * n, 2.0);
    if (far != 0)
        q[(count - 1) * n] = (poe_real)far;
    tau[count * n] = 12345; /* the first value after the result */
    check_status(poe_rnea_lanes(m, &lanes, count, q, qd, qdd, tau), POE_OK, "poe_rnea_lanes");
    for (s = 0; s < count; ++s)
        check_status(poe_rnea(m, &data, q + s * n, qd + s * n, qdd + s * n, want + s * n), POE_OK,
                     "poe_rnea");
    snprintf(what, sizeof what, "%s: lanes = rnea, %d of %d states, |q| <= %g%s", name, count,
             POE_LANES, qscale, far != 0 ? ", one lane far" : "");
    check_near_r(what, tau, want, count * n, TOL_ID);
    check_true(tau[count * n] == 12345, "%s: poe_rnea_lanes wrote past its %d states", name,
               count);
}

static void check_model(const char *name, const poe_model *m, rng *r)
{
    int count;
    for (count = 1; count <= POE_LANES; ++count) {
        check_count(name, m, r, count, 3.5, 0);
        check_count(name, m, r, count, 1e3, 0);
    }
#ifndef POE_FLOAT /* float's single precision has no angle to spare there */
    check_count(name, m, r, POE_LANES, 5e5, 0);
    check_count(name, m, r, POE_LANES, 3.5, 3e6);
    check_count(name, m, r, POE_LANES, 3.5, -1e300);
#endif
}

static void check_arguments(const poe_model *m)
{
    static poe_real q[LMAX], qd[LMAX], qdd[LMAX], tau[LMAX];
    static poe_model bad;
    const int n = m->n;
    check_status(poe_rnea_lanes(NULL, &lanes, 1, q, qd, qdd, tau), POE_ERR_NULL, "NULL model");
    check_status(poe_rnea_lanes(m, NULL, 1, q, qd, qdd, tau), POE_ERR_NULL, "NULL data");
    check_status(poe_rnea_lanes(m, &lanes, 1, q, NULL, qdd, tau), POE_ERR_NULL, "NULL qd");
    check_status(poe_rnea_lanes(m, &lanes, 1, q, qd, qdd, NULL), POE_ERR_NULL, "NULL tau");
    check_status(poe_rnea_lanes(m, &lanes, 0, q, qd, qdd, tau), POE_ERR_SIZE, "count 0");
    check_status(poe_rnea_lanes(m, &lanes, POE_LANES + 1, q, qd, qdd, tau), POE_ERR_SIZE,
                 "count POE_LANES + 1");
    bad = *m;
    bad.parent[1] = 1;
    check_status(poe_rnea_lanes(&bad, &lanes, 1, q, qd, qdd, tau), POE_ERR_PARENT, "bad parent");
    bad = *m;
    bad.n = 0;
    check_status(poe_rnea_lanes(&bad, &lanes, 1, q, qd, qdd, tau), POE_ERR_SIZE, "n = 0");
    /* a NaN or Inf in any input of any state, or a result that overflows */
    q[(POE_LANES - 1) * n + 1] = NAN;
    check_status(poe_rnea_lanes(m, &lanes, POE_LANES, q, qd, qdd, tau), POE_ERR_NONFINITE,
                 "NaN in q of the last state");
    check_status(poe_rnea_lanes(m, &lanes, POE_LANES > 1 ? POE_LANES - 1 : 1, q, qd, qdd, tau),
                 POE_LANES > 1 ? POE_OK : POE_ERR_NONFINITE, "NaN past count not read");
    q[(POE_LANES - 1) * n + 1] = 0;
    qdd[n - 1] = -INFINITY;
    check_status(poe_rnea_lanes(m, &lanes, 1, q, qd, qdd, tau), POE_ERR_NONFINITE, "-Inf in qdd");
    qdd[n - 1] = 0;
    qd[0] = (poe_real)1e30;
#ifndef POE_FLOAT
    qd[0] = 1e200;
#endif
    check_status(poe_rnea_lanes(m, &lanes, 1, q, qd, qdd, tau), POE_ERR_NONFINITE,
                 "overflowing result");
    qd[0] = 0;
    check_status(poe_rnea_lanes(m, &lanes, 1, q, qd, qdd, tau), POE_OK, "all zero");
}

int main(void)
{
    static poe_model m;
    rng r = {0x5eed1234abcd9876ULL};
    planar_chain(5, &m);
    check_model("planar 5R (y axes)", &m, &r);
    check_arguments(&m);
    puma_like(&m);
    check_model("Puma-like 6R (z axes)", &m, &r);
    axes_tree(&r, 6, &m);
    check_model("axes tree 12 (+-x, +-y, +-z; revolute, prismatic)", &m, &r);
    random_tree(&r, 20, &m);
    check_model("random tree 20 (general screws)", &m, &r);
    random_tree(&r, N, &m);
    check_model("random tree 40", &m, &r);
    return check_summary("test_rnea_lanes");
}
