/* Models (model.c, builder.c, inertia.c): the static initializer and the
 * builder through one validation, fixed-joint folding, the size limits,
 * every validation error, the inertia helpers, and NaN and Inf in every
 * input of their functions. */
#include <string.h>
#include "models.h"

#define N POE_MAX_JOINTS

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
    check_status(poe_model_validate(two_link()), POE_OK, "static const model");
    check_status(poe_rnea(two_link(), &data, q, zero, zero, tau), POE_OK, "rnea, static model");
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
    for (k = 0; k < 2; ++k) { /* the folded joints are joints 0 and 2 of the locked model */
        ql[2 * k] = q[k];
        qdl[2 * k] = qd[k];
        qddl[2 * k] = qdd[k];
    }
    poe_rnea(&folded, &data, q, qd, qdd, tau_f);
    poe_rnea(&locked, &data, ql, qdl, qddl, tau_l);
    pick[0] = tau_l[0];
    pick[1] = tau_l[2];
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
        for (k = 0; k < 3; ++k) {
            a[9 + k] = Xf.p[k];
            b[9 + k] = data.X[3].p[k];
        }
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

/* Bodies: N links and N fixed frames fill POE_MAX_BODIES - 1 after the
 * base; one more is refused. */
static void check_body_limit(void)
{
    static poe_model big;
    poe_builder b;
    poe_transform M;
    int i, body = 0;
    poe_status s = POE_OK;
    tf_set(NULL, 0, 0, 0.1, &M);
    poe_builder_init(&b, &big, NULL);
    for (i = 0; i < POE_MAX_BODIES - 1 && s == POE_OK; ++i) {
        const poe_real x[3] = {1, 0, 0};
        s = poe_builder_add(&b, body, i < N ? POE_JOINT_REVOLUTE : POE_JOINT_FIXED, &M, x, NULL,
                            &body);
    }
    check_status(s, POE_OK, "POE_MAX_BODIES bodies");
    check_status(poe_builder_add(&b, body, POE_JOINT_FIXED, &M, NULL, NULL, &body), POE_ERR_SIZE,
                 "one body over POE_MAX_BODIES");
    check_true(big.n == N, "the full builder has %d joints", big.n);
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
    x->G[1].I[0] = 1;
    x->G[1].I[3] = (poe_real)0.1;
    x->G[1].I[5] = (poe_real)0.1;
}
static void c_massless_spin(poe_model *x)
{
    x->G[1].m = 0;
    x->G[1].h[0] = 0;
}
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
        m = *two_link();
        cases[k].f(&m);
        check_status(poe_model_validate(&m), cases[k].want, cases[k].what);
        check_true(poe_model_first_invalid_joint(&m) == cases[k].joint,
                   "%s: reported at joint %d, want %d", cases[k].what,
                   poe_model_first_invalid_joint(&m), cases[k].joint);
    }
    check_status(poe_model_validate(NULL), POE_ERR_NULL, "NULL model");
    check_true(poe_model_first_invalid_joint(two_link()) == -1, "valid model: no joint reported");
    m = *two_link();
    memset(&m.G[1], 0, sizeof m.G[1]);
    check_status(poe_model_validate(&m), POE_OK, "massless end link is a valid model");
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

/* Inputs of the calls below, valid until a case poisons one entry. */
static poe_real nIc[6], ngrav[3], naxis[3], nlim[4], nmass, nw[3], nA[36];
static poe_transform nTf, nTf2;
static poe_inertia nG, nG2;
static poe_model nm, chain;

static poe_status c_validate(void) { return poe_model_validate(&nm); }
static poe_status c_from_com(void) { return poe_inertia_from_com(nmass, &nTf, nIc, &nG2); }
static poe_status c_in_transform(void) { return poe_inertia_transform(&nTf, &nG, &nG2); }
static poe_status c_in_add(void) { return poe_inertia_add(&nG, &nG, &nG2); }
static poe_status c_in_com(void) { return poe_inertia_com(&nG, nw, nIc); }
static poe_status c_in_check(void) { return poe_inertia_check(&nG); }
static poe_status c_in_matrix(void) { return poe_inertia_matrix(&nG, nA); }
static poe_status c_builder_init(void)
{
    static poe_builder b;
    static poe_model tmp;
    return poe_builder_init(&b, &tmp, ngrav);
}
static poe_status c_builder_add(void)
{
    static poe_builder b;
    static poe_model tmp;
    poe_builder_init(&b, &tmp, NULL);
    return poe_builder_add(&b, 0, POE_JOINT_REVOLUTE, &nTf, naxis, &nG, NULL);
}
static poe_status c_builder_limits(void)
{
    static poe_builder b;
    static poe_model tmp;
    const poe_real z[3] = {0, 0, 1};
    int body;
    poe_builder_init(&b, &tmp, NULL);
    poe_builder_add(&b, 0, POE_JOINT_REVOLUTE, &nTf2, z, NULL, &body);
    return poe_builder_set_limits(&b, body, nlim[0], nlim[1], nlim[2], nlim[3]);
}

static void reset_inputs(rng *r, void *unused)
{
    static const double offset[3] = {0.1, 0.2, 0.3};
    int i;
    (void)unused;
    nm = chain;
    nmass = 2;
    nlim[0] = -1;
    nlim[1] = 1;
    nlim[2] = 2;
    nlim[3] = 3;
    ngrav[0] = 0;
    ngrav[1] = 0;
    ngrav[2] = (poe_real)-9.81;
    naxis[0] = 0;
    naxis[1] = (poe_real)0.6;
    naxis[2] = (poe_real)0.8;
    tf_from_axis_angle(r, 2.0, offset, &nTf);
    nTf2 = nTf;
    random_inertia(r, &nG);
    for (i = 0; i < 6; ++i)
        nIc[i] = (poe_real)(i == 0 || i == 3 || i == 5 ? 0.02 : 0);
}

/* NaN and Inf in every input of model validation, the builder and the
 * inertia functions. */
static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"model M R", nm.M[1].R[1], 3, c_validate, 0}, {"model M p", nm.M[2].p, 3, c_validate, 0},
        {"model S", nm.S[0], 6, c_validate, 0}, {"model G m", &nm.G[1].m, 1, c_validate, 0},
        {"model G h", nm.G[2].h, 3, c_validate, 0}, {"model G I", nm.G[0].I, 6, c_validate, 0},
        {"model gravity", nm.gravity, 3, c_validate, 0},
        {"model lower", nm.lower, 3, c_validate, NONFINITE_INF_OK},
        {"model upper", nm.upper, 3, c_validate, NONFINITE_INF_OK},
        {"model velocity", nm.velocity, 3, c_validate, NONFINITE_INF_OK},
        {"model effort", nm.effort, 3, c_validate, NONFINITE_INF_OK},
        {"inertia from com m", &nmass, 1, c_from_com, 0},
        {"inertia from com Ic", nIc, 6, c_from_com, 0},
        {"inertia from com frame", nTf.p, 3, c_from_com, 0},
        {"inertia transform T", nTf.R[2], 3, c_in_transform, 0},
        {"inertia transform G", nG.I, 6, c_in_transform, 0},
        {"inertia add", nG.h, 3, c_in_add, 0}, {"inertia com m", &nG.m, 1, c_in_com, 0},
        {"inertia com h", nG.h, 3, c_in_com, 0}, {"inertia check", nG.I, 6, c_in_check, 0},
        {"inertia matrix", nG.h, 3, c_in_matrix, 0},
        {"builder gravity", ngrav, 3, c_builder_init, 0},
        {"builder M", nTf.R[1], 3, c_builder_add, 0}, {"builder axis", naxis, 3, c_builder_add, 0},
        {"builder G", nG.I, 6, c_builder_add, 0},
        {"builder limits", nlim, 4, c_builder_limits, NONFINITE_INF_OK},
    };
    planar_chain(3, &chain);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), reset_inputs, NULL, r);
}

int main(void)
{
    rng r = {0xfeedfacecafebeefULL};
    check_static_model();
    check_fixed_folding(&r);
    check_joint_limit();
    check_body_limit();
    check_validation();
    check_inertia_helpers();
    check_nonfinite_inputs(&r);
    return check_summary("test_model");
}
