/* Models: the static initializer and the builder through one validation,
 * fixed-joint folding, every validation error, and bad inputs to every
 * algorithm (a status, never a crash). */
#include <string.h>
#include "models.h"

#define N POE_MAX_JOINTS

/* A two-link arm as firmware declares it (the form `poe export-c` emits). */
static const poe_model two_link = {
    2,
    {-1, 0},
    {{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, (poe_real)0.5}},
     {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {(poe_real)0.4, 0, 0}}},
    {{0, 1, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0}},
    {{2, {(poe_real)0.4, 0, 0}, {(poe_real)0.01, 0, 0, (poe_real)0.1, 0, (poe_real)0.1}},
     {1, {(poe_real)0.2, 0, 0}, {(poe_real)0.005, 0, 0, (poe_real)0.05, 0, (poe_real)0.05}}},
    {-3, -3},
    {3, 3},
    {2, 2},
    {50, 30},
    {0, 0},
    {0, 0, (poe_real)-9.81},
};

static poe_data data;
static poe_model m;

static void check_static_model(void)
{
    /* Closed form for the planar 2R arm about y at q = 0, at rest: a weight
     * (0, 0, -m g) at x > 0 has the moment x m g about +y, and the joint
     * holds it with the opposite torque. */
    const poe_real q[2] = {0, 0}, zero[2] = {0, 0};
    poe_real tau[2];
    const double g = 9.81, want[2] = {-g * (2 * 0.2 + 1 * (0.4 + 0.2)), -g * 1 * 0.2};
    check_status(poe_model_validate(&two_link), POE_OK, "static const model");
    check_status(poe_rnea(&two_link, &data, q, zero, zero, tau), POE_OK, "rnea, static model");
    check_near("2R gravity torque, closed form", tau, want, 2, TOL_ID);
}

/* The body hung by a fixed joint moves like one hung by a revolute joint
 * that stays at q = 0: folding must not change the other joints' torques. */
static void check_fixed_folding(rng *r)
{
    static poe_model folded, locked;
    poe_builder bf, bl;
    const poe_real z[3] = {0, 0, 1}, y[3] = {0, 1, 0};
    poe_transform M[5], frame;
    poe_inertia G[5];
    poe_real q[6], qd[6], qdd[6], tau_f[6], tau_l[6], ql[6], qdl[6], qddl[6], pick[6];
    int i, body_f = 0, body_l = 0, link, k;
    for (i = 0; i < 5; ++i) {
        const double p[3] = {0.2 * rng_uniform(r), 0.3, 0.1 * rng_uniform(r)};
        tf_from_axis_angle(r, 1.0, p, &M[i]);
        random_inertia(r, &G[i]);
    }
    poe_builder_init(&bf, &folded, NULL);
    poe_builder_init(&bl, &locked, NULL);
    /* base -rev- A -fixed- B -rev- C -fixed- D(leaf) ; and a fixed body on the base */
    check_status(poe_builder_add(&bf, 0, POE_JOINT_FIXED, &M[4], NULL, &G[4], NULL), POE_OK,
                 "fixed body on the base");
    poe_builder_add(&bf, 0, POE_JOINT_REVOLUTE, &M[0], z, &G[0], &body_f);
    poe_builder_add(&bf, body_f, POE_JOINT_FIXED, &M[1], NULL, &G[1], &body_f);
    poe_builder_add(&bf, body_f, POE_JOINT_REVOLUTE, &M[2], y, &G[2], &body_f);
    check_status(poe_builder_add(&bf, body_f, POE_JOINT_FIXED, &M[3], NULL, &G[3], &body_f),
                 POE_OK, "fixed leaf");
    check_status(poe_builder_finish(&bf), POE_OK, "folded model");
    check_true(folded.n == 2, "folded model has 2 joints, has %d", folded.n);

    poe_builder_add(&bl, 0, POE_JOINT_REVOLUTE, &M[0], z, &G[0], &body_l);
    poe_builder_add(&bl, body_l, POE_JOINT_REVOLUTE, &M[1], y, &G[1], &body_l);
    poe_builder_add(&bl, body_l, POE_JOINT_REVOLUTE, &M[2], y, &G[2], &body_l);
    poe_builder_add(&bl, body_l, POE_JOINT_REVOLUTE, &M[3], z, &G[3], &body_l);
    check_status(poe_builder_finish(&bl), POE_OK, "locked model");
    rng_fill(r, q, 2, 1.5);
    rng_fill(r, qd, 2, 1.5);
    rng_fill(r, qdd, 2, 1.5);
    memset(ql, 0, sizeof ql);
    memset(qdl, 0, sizeof qdl);
    memset(qddl, 0, sizeof qddl);
    ql[0] = q[0], ql[2] = q[1], qdl[0] = qd[0], qdl[2] = qd[1], qddl[0] = qdd[0], qddl[2] = qdd[1];
    poe_rnea(&folded, &data, q, qd, qdd, tau_f);
    poe_rnea(&locked, &data, ql, qdl, qddl, tau_l);
    pick[0] = tau_l[0], pick[1] = tau_l[2];
    check_near_r("fixed joint folded = revolute joint held at 0", tau_f, pick, 2, TOL_ID * 100);
    /* the leaf's frame, through the builder, is where the locked model puts it */
    check_status(poe_builder_frame(&bf, body_f, &link, &frame), POE_OK, "builder frame");
    poe_forward_kinematics(&folded, &data, q);
    {
        poe_transform Xf;
        poe_real a[12], b[12];
        poe_se3_mul(&data.X[link], &frame, &Xf);
        poe_forward_kinematics(&locked, &data, ql);
        for (k = 0; k < 9; ++k) {
            a[k] = Xf.R[k / 3][k % 3];
            b[k] = data.X[3].R[k / 3][k % 3];
        }
        for (k = 0; k < 3; ++k)
            a[9 + k] = Xf.p[k], b[9 + k] = data.X[3].p[k];
        check_near_r("frame of a folded body", a, b, 12, TOL_ID);
    }
    check_status(poe_builder_set_limits(&bf, body_f, -1, 1, 1, 1), POE_ERR_ARGUMENT,
                 "limits on a fixed body");
    check_status(poe_builder_set_limits(&bf, 2, -1, 1, 1, 1), POE_OK, "limits on a joint");
    check_status(poe_builder_set_limits(&bf, 2, 1, -1, 1, 1), POE_ERR_LIMITS, "lower > upper");
    check_status(poe_builder_set_passive(&bf, 2, 1), POE_OK, "passive flag");
    check_true(folded.passive[0] == 1, "passive flag lands on joint 0");
    check_status(poe_builder_add(&bf, 99, POE_JOINT_REVOLUTE, &M[0], z, &G[0], NULL),
                 POE_ERR_SIZE, "unknown parent body");
    check_status(poe_builder_add(&bf, 0, (poe_joint_type)7, &M[0], z, &G[0], NULL),
                 POE_ERR_ARGUMENT, "unknown joint type");
    {
        const poe_real bad_axis[3] = {0, 0, 2};
        check_status(poe_builder_add(&bf, 0, POE_JOINT_REVOLUTE, &M[0], bad_axis, &G[0], NULL),
                     POE_ERR_AXIS, "non-unit axis");
    }
}

/* POE_MAX_JOINTS joints fit; one more is refused. */
static void check_joint_limit(void)
{
    static poe_model big;
    poe_builder b;
    const poe_real x[3] = {1, 0, 0};
    const poe_transform M = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, (poe_real)0.1}};
    const poe_inertia G = {1, {0, 0, (poe_real)0.05}, {(poe_real)0.01, 0, 0, (poe_real)0.01, 0, (poe_real)0.001}};
    static poe_real q[N + 1], tau[N + 1];
    int i, body = 0;
    poe_status s = POE_OK;
    poe_builder_init(&b, &big, NULL);
    for (i = 0; i < N && s == POE_OK; ++i)
        s = poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &M, x, &G, &body);
    check_status(s, POE_OK, "POE_MAX_JOINTS joints");
    check_status(poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &M, x, &G, &body), POE_ERR_SIZE,
                 "one joint over POE_MAX_JOINTS");
    check_status(poe_builder_finish(&b), POE_OK, "the full model");
    check_status(poe_rnea(&big, &data, q, q, q, tau), POE_OK, "rnea at POE_MAX_JOINTS");
    big.n = N + 1;
    check_status(poe_model_validate(&big), POE_ERR_SIZE, "n = POE_MAX_JOINTS + 1");
    check_status(poe_rnea(&big, &data, q, q, q, tau), POE_ERR_SIZE, "rnea, n too big");
    big.n = 0;
    check_status(poe_model_validate(&big), POE_ERR_SIZE, "n = 0");
}

typedef void (*corrupt_fn)(poe_model *);
static void c_parent_self(poe_model *x) { x->parent[1] = 1; }
static void c_parent_low(poe_model *x) { x->parent[0] = -2; }
static void c_axis_long(poe_model *x) { x->S[1][1] = (poe_real)1.1; }
static void c_axis_pitch(poe_model *x) { x->S[1][4] = (poe_real)0.3; }
static void c_axis_zero(poe_model *x) { x->S[1][1] = 0; }
static void c_rot_scaled(poe_model *x) { x->M[0].R[0][0] = (poe_real)1.2; }
static void c_rot_mirror(poe_model *x) { x->M[0].R[2][2] = -1; }
static void c_nan_M(poe_model *x) { x->M[1].p[0] = (poe_real)NAN; }
static void c_mass_neg(poe_model *x) { x->G[0].m = -1; }
static void c_inertia_neg(poe_model *x) { x->G[0].I[3] = (poe_real)-0.1; }
static void c_triangle(poe_model *x)
{ /* Ixx > Iyy + Izz about the centre of mass (at the origin here) */
    x->G[1].h[0] = 0;
    x->G[1].I[0] = 1, x->G[1].I[3] = (poe_real)0.1, x->G[1].I[5] = (poe_real)0.1;
}
static void c_massless_spin(poe_model *x) { x->G[1].m = 0, x->G[1].h[0] = 0; }
static void c_inertia_inf(poe_model *x) { x->G[1].I[1] = (poe_real)INFINITY; }
static void c_limits(poe_model *x) { x->lower[0] = 4; }
static void c_velocity(poe_model *x) { x->velocity[1] = 0; }
static void c_effort_nan(poe_model *x) { x->effort[1] = (poe_real)NAN; }
static void c_gravity(poe_model *x) { x->gravity[2] = (poe_real)NAN; }
static void c_passive(poe_model *x) { x->passive[0] = 2; }

static void check_validation(void)
{
    static const struct {
        corrupt_fn f;
        poe_status want;
        int joint;
        const char *what;
    } cases[] = {
        {c_parent_self, POE_ERR_PARENT, 1, "parent[i] = i"},
        {c_parent_low, POE_ERR_PARENT, 0, "parent < -1"},
        {c_axis_long, POE_ERR_AXIS, 1, "axis of length 1.1"},
        {c_axis_pitch, POE_ERR_AXIS, 1, "screw with pitch"},
        {c_axis_zero, POE_ERR_AXIS, 1, "zero screw"},
        {c_rot_scaled, POE_ERR_TRANSFORM, 0, "scaled rotation"},
        {c_rot_mirror, POE_ERR_TRANSFORM, 0, "reflection"},
        {c_nan_M, POE_ERR_NONFINITE, 1, "NaN in M"},
        {c_mass_neg, POE_ERR_INERTIA, 0, "negative mass"},
        {c_inertia_neg, POE_ERR_INERTIA, 0, "indefinite inertia"},
        {c_triangle, POE_ERR_TRIANGLE, 1, "triangle inequality"},
        {c_massless_spin, POE_ERR_INERTIA, 1, "massless link with rotational inertia"},
        {c_inertia_inf, POE_ERR_NONFINITE, 1, "Inf in inertia"},
        {c_limits, POE_ERR_LIMITS, 0, "lower > upper"},
        {c_velocity, POE_ERR_LIMITS, 1, "zero velocity limit"},
        {c_effort_nan, POE_ERR_NONFINITE, 1, "NaN effort limit"},
        {c_gravity, POE_ERR_NONFINITE, -1, "NaN gravity"},
        {c_passive, POE_ERR_ARGUMENT, 0, "passive flag 2"},
    };
    int k;
    for (k = 0; k < (int)(sizeof cases / sizeof cases[0]); ++k) {
        m = two_link;
        cases[k].f(&m);
        check_status(poe_model_validate(&m), cases[k].want, cases[k].what);
        check_true(poe_model_first_invalid_joint(&m) == cases[k].joint,
                   "%s: reported at joint %d, want %d", cases[k].what,
                   poe_model_first_invalid_joint(&m), cases[k].joint);
    }
    check_status(poe_model_validate(NULL), POE_ERR_NULL, "NULL model");
    check_true(poe_model_first_invalid_joint(&two_link) == -1, "valid model: no joint reported");
}

/* Every algorithm: NULLs, a broken tree, NaN/Inf in each input. */
static void check_bad_inputs(void)
{
    poe_real q[2] = {0, 0}, qd[2] = {0, 0}, qdd[2] = {0, 0}, out[2], J[12], mm[4], d1[4], d2[4];
    poe_real fext[12] = {0};
    const poe_real *inputs[3] = {q, qd, qdd};
    int k;
    m = two_link;
    check_status(poe_rnea(NULL, &data, q, qd, qdd, out), POE_ERR_NULL, "rnea NULL model");
    check_status(poe_rnea(&m, NULL, q, qd, qdd, out), POE_ERR_NULL, "rnea NULL data");
    check_status(poe_rnea(&m, &data, q, qd, qdd, NULL), POE_ERR_NULL, "rnea NULL tau");
    check_status(poe_aba(&m, &data, NULL, qd, qdd, out), POE_ERR_NULL, "aba NULL q");
    check_status(poe_crba(&m, &data, q, NULL), POE_ERR_NULL, "crba NULL M");
    check_status(poe_jacobian(&m, &data, q, 0, NULL, POE_FRAME_WORLD, NULL), POE_ERR_NULL,
                 "jacobian NULL J");
    check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, d1, NULL, mm), POE_ERR_NULL,
                 "derivatives NULL output");
    check_status(poe_jacobian(&m, &data, q, 2, NULL, POE_FRAME_WORLD, J), POE_ERR_SIZE,
                 "jacobian of link n");
    check_status(poe_jacobian(&m, &data, q, 0, NULL, (poe_frame)9, J), POE_ERR_ARGUMENT,
                 "jacobian unknown frame");
    for (k = 0; k < 3; ++k) {
        poe_real *x = (poe_real *)inputs[k];
        x[1] = (poe_real)NAN;
        check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_ERR_NONFINITE, "rnea NaN input");
        check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, d1, d2, mm), POE_ERR_NONFINITE,
                     "derivatives NaN input");
        check_status(poe_aba(&m, &data, q, qd, qdd, out), POE_ERR_NONFINITE, "aba NaN input");
        check_status(poe_forward_dynamics_crba(&m, &data, q, qd, qdd, NULL, out),
                     POE_ERR_NONFINITE, "fd_crba NaN input");
        x[1] = (poe_real)INFINITY;
        check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_ERR_NONFINITE, "rnea Inf input");
        x[1] = 0;
    }
    fext[4] = (poe_real)NAN;
    check_status(poe_rnea_fext(&m, &data, q, qd, qdd, fext, out), POE_ERR_NONFINITE,
                 "rnea NaN fext");
    check_status(poe_aba_fext(&m, &data, q, qd, qdd, fext, out), POE_ERR_NONFINITE,
                 "aba NaN fext");
    q[0] = (poe_real)NAN;
    check_status(poe_crba(&m, &data, q, mm), POE_ERR_NONFINITE, "crba NaN q");
    check_status(poe_forward_kinematics(&m, &data, q), POE_ERR_NONFINITE, "fk NaN q");
    q[0] = 0;
    /* an unvalidated model with NaN inertia: the result is flagged, not returned */
    m.G[1].m = (poe_real)NAN;
    check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_ERR_NONFINITE, "rnea NaN model");
    m = two_link;
    m.parent[1] = 5;
    check_status(poe_rnea(&m, &data, q, qd, qdd, out), POE_ERR_PARENT, "rnea bad parent");
    check_status(poe_aba(&m, &data, q, qd, qdd, out), POE_ERR_PARENT, "aba bad parent");
    check_status(poe_crba(&m, &data, q, mm), POE_ERR_PARENT, "crba bad parent");
    check_status(poe_rnea_derivatives(&m, &data, q, qd, qdd, d1, d2, mm), POE_ERR_PARENT,
                 "derivatives bad parent");
    m = two_link;
    m.n = -3;
    check_status(poe_aba(&m, &data, q, qd, qdd, out), POE_ERR_SIZE, "aba n < 0");
    /* a massless end link: its articulated inertia about the axis is zero */
    m = two_link;
    memset(&m.G[1], 0, sizeof m.G[1]);
    check_status(poe_model_validate(&m), POE_OK, "massless end link is a valid model");
    check_status(poe_aba(&m, &data, q, qd, qdd, out), POE_ERR_SINGULAR, "aba massless end");
    check_status(poe_forward_dynamics_crba(&m, &data, q, qd, qdd, NULL, out), POE_ERR_SINGULAR,
                 "fd_crba massless end");
}

static void check_inertia_helpers(void)
{
    /* a rod of 2 kg, 1 m along its own x axis, turned 90 degrees about z
     * (so along y) and centred at (0, 0.5, 0): about the link origin
     * Ixx = m L^2 / 3, Iyy ~ 0 (the rod's own small radius), Izz = m L^2 / 3 */
    const poe_real Ic[6] = {(poe_real)1e-4, 0, 0, (poe_real)(2.0 / 12), 0, (poe_real)(2.0 / 12)};
    const poe_transform F = {{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}, {0, (poe_real)0.5, 0}};
    poe_inertia G;
    poe_real c[3], back[6];
    const double want[6] = {2.0 / 3, 0, 0, 1e-4, 0, 2.0 / 3};
    check_status(poe_inertia_from_com(2, &F, Ic, &G), POE_OK, "rod inertia");
    check_near("rod about the link origin", G.I, want, 6, TOL_ID);
    poe_inertia_com(&G, c, back);
    check_near_r("centre of mass back", c, F.p, 3, TOL_ID);
    {
        const poe_real bad[6] = {1, 0, 0, (poe_real)0.1, 0, (poe_real)0.1};
        check_status(poe_inertia_from_com(1, NULL, bad, &G), POE_ERR_TRIANGLE,
                     "from_com triangle inequality");
    }
}

int main(void)
{
    rng r = {0xfeedfacecafebeefULL};
    check_static_model();
    check_fixed_folding(&r);
    check_joint_limit();
    check_validation();
    check_bad_inputs();
    check_inertia_helpers();
    return check_summary("test_model");
}
