/* models.h - models for the property tests, built with the builder API,
 * and the helpers that several test files share to build or change them. */
#ifndef POE_TESTS_MODELS_H
#define POE_TESTS_MODELS_H

#include <string.h>
#include "check.h"

static inline void tf_from_axis_angle(rng *r, double angle, const double p[3], poe_transform *T)
{
    poe_real w[3], R[9];
    int k;
    rng_fill(r, w, 3, angle);
    poe_so3_exp(w, R);
    for (k = 0; k < 9; ++k)
        T->R[k / 3][k % 3] = R[k];
    for (k = 0; k < 3; ++k)
        T->p[k] = (poe_real)p[k];
}

/* A physical random inertia: a solid ellipsoid in rotated axes, offset. */
static inline void random_inertia(rng *r, poe_inertia *G)
{
    const double m = 0.5 + 2.0 * (rng_uniform(r) + 1);
    const double a = 0.05 + 0.1 * (rng_uniform(r) + 1), b = 0.05 + 0.1 * (rng_uniform(r) + 1),
                 c = 0.05 + 0.1 * (rng_uniform(r) + 1);
    const poe_real Ic[6] = {(poe_real)(m / 5 * (b * b + c * c)), 0, 0,
                            (poe_real)(m / 5 * (a * a + c * c)), 0,
                            (poe_real)(m / 5 * (a * a + b * b))};
    double com[3];
    poe_transform F;
    int k;
    for (k = 0; k < 3; ++k)
        com[k] = 0.1 * rng_uniform(r);
    tf_from_axis_angle(r, 2.0, com, &F);
    poe_inertia_from_com((poe_real)m, &F, Ic, G);
}

static inline void unit3(rng *r, poe_real a[3])
{
    double n;
    rng_fill(r, a, 3, 1.0);
    n = sqrt((double)(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
    a[0] = (poe_real)(a[0] / n);
    a[1] = (poe_real)(a[1] / n);
    a[2] = (poe_real)(a[2] / n);
}

/* A random tree of n joints: parent[i] drawn among all earlier links (not
 * depth-first), every fourth joint prismatic, general axes and frames; and
 * every third revolute screw moved off the frame origin (v = -w x r). */
static inline void random_tree(rng *r, int n, poe_model *m)
{
    poe_builder b;
    int i;
    poe_builder_init(&b, m, NULL);
    for (i = 0; i < n; ++i) {
        const int parent = i == 0 ? 0 : (int)((rng_uniform(r) + 1) / 2 * (i + 1)) % (i + 1);
        const double p[3] = {0.3 * rng_uniform(r), 0.3 * rng_uniform(r), 0.3 * rng_uniform(r)};
        poe_transform M;
        poe_inertia G;
        poe_real axis[3];
        tf_from_axis_angle(r, 1.5, p, &M);
        unit3(r, axis);
        random_inertia(r, &G);
        check_status(poe_builder_add(&b, parent, i % 4 == 2 ? POE_JOINT_PRISMATIC
                                                             : POE_JOINT_REVOLUTE,
                                     &M, axis, &G, NULL),
                     POE_OK, "random tree joint");
    }
    for (i = 0; i < n; i += 3)
        if (poe_joint_is_revolute(m, i)) {
            const poe_real off[3] = {(poe_real)0.05, (poe_real)-0.1, (poe_real)0.02};
            poe_real v[3];
            v[0] = -(m->S[i][1] * off[2] - m->S[i][2] * off[1]);
            v[1] = -(m->S[i][2] * off[0] - m->S[i][0] * off[2]);
            v[2] = -(m->S[i][0] * off[1] - m->S[i][1] * off[0]);
            m->S[i][3] = v[0];
            m->S[i][4] = v[1];
            m->S[i][5] = v[2];
        }
}

/* A planar chain of n revolute joints about y, links of 0.4 m along x. */
static inline void planar_chain(int n, poe_model *m)
{
    const poe_real y[3] = {0, 1, 0};
    const poe_real Ic[6] = {(poe_real)0.01, 0, 0, (poe_real)0.05, 0, (poe_real)0.05};
    poe_builder b;
    int i;
    poe_builder_init(&b, m, NULL);
    for (i = 0; i < n; ++i) {
        poe_transform M = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {i ? (poe_real)0.4 : 0, 0, 0}};
        poe_transform C = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {(poe_real)0.2, 0, 0}};
        poe_inertia G;
        check_status(poe_inertia_from_com((poe_real)(2.0 + 0.5 * i), &C, Ic, &G), POE_OK,
                     "planar chain inertia");
        check_status(poe_builder_add(&b, i, POE_JOINT_REVOLUTE, &M, y, &G, NULL), POE_OK,
                     "planar chain joint");
    }
}

/* A 6R arm of Puma 560 geometry and mass (Corke & Armstrong-Helouvry 1994),
 * joint frames placed by the modified DH parameters of docs/model_data.md.
 * Corke's link-3 moments (0.066, 0.086, 0.0125) violate the triangle
 * inequality (0.066 + 0.0125 < 0.086), so poe refuses them: the smallest is
 * raised to 0.020 here (and the axes are ordered x, z, y). */
static inline void puma_like(poe_model *m)
{
    const double alpha[6] = {0, -1.5707963267948966, 0, -1.5707963267948966, 1.5707963267948966,
                             -1.5707963267948966};
    const double a[6] = {0, 0, 0.4318, 0.0203, 0, 0}, dd[6] = {0, 0.2435, -0.0934, 0.4331, 0, 0};
    const double mass[6] = {1e-3, 17.4, 4.8, 0.82, 0.34, 0.09};
    const double com[6][3] = {{0, 0, 0}, {0.068, 0.006, -0.016}, {0, -0.070, 0.014},
                              {0, 0, -0.019}, {0, 0, 0}, {0, 0, 0.032}};
    const double I[6][3] = {{0.35, 0.35, 0.35}, {0.13, 0.524, 0.539}, {0.066, 0.020, 0.086},
                            {1.8e-3, 1.8e-3, 1.3e-3}, {0.3e-3, 0.3e-3, 0.4e-3},
                            {0.15e-3, 0.15e-3, 0.04e-3}};
    const poe_real z[3] = {0, 0, 1};
    poe_builder b;
    int i;
    poe_builder_init(&b, m, NULL);
    for (i = 0; i < 6; ++i) {
        const double ca = cos(alpha[i]), sa = sin(alpha[i]);
        /* modified DH: Rot_x(alpha) Trans_x(a) Trans_z(d) */
        poe_transform M = {{{1, 0, 0}, {0, (poe_real)ca, (poe_real)-sa}, {0, (poe_real)sa, (poe_real)ca}},
                           {(poe_real)a[i], (poe_real)(-sa * dd[i]), (poe_real)(ca * dd[i])}};
        poe_transform C = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                           {(poe_real)com[i][0], (poe_real)com[i][1], (poe_real)com[i][2]}};
        const poe_real Ic[6] = {(poe_real)I[i][0], 0, 0, (poe_real)I[i][1], 0, (poe_real)I[i][2]};
        poe_inertia G;
        check_status(poe_inertia_from_com((poe_real)mass[i], &C, Ic, &G), POE_OK,
                     "Puma-like inertia");
        check_status(poe_builder_add(&b, i, POE_JOINT_REVOLUTE, &M, z, &G, NULL), POE_OK,
                     "Puma-like joint");
    }
    check_true(m->n == 6, "Puma-like arm has %d joints", m->n);
}

/* T = (R, p); R NULL: the identity. */
static inline void tf_set(const poe_real R[9], double x, double y, double z, poe_transform *T)
{
    int k;
    for (k = 0; k < 9; ++k)
        T->R[k / 3][k % 3] = R ? R[k] : (poe_real)(k % 4 == 0);
    T->p[0] = (poe_real)x;
    T->p[1] = (poe_real)y;
    T->p[2] = (poe_real)z;
}

/* A body of the given mass with its centre at c and principal moments
 * a, b, c about it along the frame's axes. */
static inline void inertia_at(double mass, double cx, double cy, double cz, double a, double b,
                              double c, poe_inertia *G)
{
    poe_transform C;
    const poe_real Ic[6] = {(poe_real)a, 0, 0, (poe_real)b, 0, (poe_real)c};
    tf_set(NULL, cx, cy, cz, &C);
    check_status(poe_inertia_from_com((poe_real)mass, &C, Ic, G), POE_OK, "test inertia");
}

/* A two-link arm as firmware declares it (the form `poe export-c` emits). */
static inline const poe_model *two_link(void)
{
    static const poe_model arm = {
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
    return &arm;
}

/* A spherical wrist: three revolute joints about z, y, x (or z, y, z) at
 * one point (M = 1: links of length 0), the inner links massless or not,
 * the outer one carrying a body off the centre. */
static inline void spherical_wrist(poe_model *m, int zyz, int massless_inner)
{
    const poe_real z[3] = {0, 0, 1}, y[3] = {0, 1, 0}, x[3] = {1, 0, 0};
    poe_builder b;
    poe_transform I, base;
    poe_inertia Gin, Gout;
    int body = 0;
    tf_set(NULL, 0, 0, 0, &I);
    tf_set(NULL, 0.1, -0.2, 0.4, &base);
    inertia_at(0.3, 0, 0, 0, 1e-3, 2e-3, 2.5e-3, &Gin);
    inertia_at(2.0, 0.1, 0.05, 0.3, 0.01, 0.02, 0.025, &Gout);
    poe_builder_init(&b, m, NULL);
    poe_builder_add(&b, 0, POE_JOINT_REVOLUTE, &base, z, massless_inner ? NULL : &Gin, &body);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &I, y, massless_inner ? NULL : &Gin, &body);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &I, zyz ? z : x, &Gout, &body);
    check_status(poe_builder_finish(&b), POE_OK, "spherical wrist");
}

/* Five revolute joints: massive, massless (0.3 m long), massive, massless
 * (zero length), massive. */
static inline void massless_chain(rng *r, poe_model *m)
{
    const poe_real z[3] = {0, 0, 1}, y[3] = {0, 1, 0};
    poe_real ax[3];
    poe_builder b;
    poe_transform M;
    poe_inertia G;
    int body = 0, i;
    poe_builder_init(&b, m, NULL);
    for (i = 0; i < 5; ++i) {
        double p[3] = {0.2, 0.1 * (i % 2), 0.3};
        if (i == 3)
            p[0] = p[1] = p[2] = 0;
        tf_from_axis_angle(r, 1.0, p, &M);
        random_inertia(r, &G);
        unit3(r, ax);
        poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &M, i == 0 ? z : (i == 2 ? y : ax),
                        i % 2 ? NULL : &G, &body);
    }
    check_status(poe_builder_finish(&b), POE_OK, "massless intermediate links");
}

/* Five prismatic joints with general axes in rotated frames, the third
 * parallel to the second. */
static inline void prismatic_chain(rng *r, poe_model *m)
{
    poe_builder b;
    int i, body = 0;
    poe_builder_init(&b, m, NULL);
    for (i = 0; i < 5; ++i) {
        const double p[3] = {0.3 * rng_uniform(r), 0.2, 0.4 * rng_uniform(r)};
        poe_transform M;
        poe_inertia G;
        poe_real ax[3];
        tf_from_axis_angle(r, 1.5, p, &M);
        random_inertia(r, &G);
        unit3(r, ax);
        if (i == 2) { /* one parallel to the joint before */
            ax[0] = 0;
            ax[1] = 0;
            ax[2] = 1;
        }
        check_status(poe_builder_add(&b, body, POE_JOINT_PRISMATIC, &M, ax, &G, &body), POE_OK,
                     "prismatic joint");
    }
    check_status(poe_builder_finish(&b), POE_OK, "prismatic chain");
}

/* The closed form of a prismatic chain's dynamics, where nothing rotates:
 * M_ij = (a_i . a_j) times the mass beyond both joints, g_i = -a_i . g
 * times the mass beyond i (a_i the unit axes in the base frame, from
 * forward kinematics at q into d), no velocity terms, no dependence on q. */
static inline void prismatic_closed_form(const poe_model *m, poe_data *d, const poe_real *q,
                                         double *Mref, double *gref)
{
    double a[POE_MAX_JOINTS][3], beyond[POE_MAX_JOINTS];
    const int n = m->n;
    int i, j, k;
    poe_forward_kinematics(m, d, q);
    for (i = 0; i < n; ++i)
        for (k = 0; k < 3; ++k)
            a[i][k] = (double)d->s[i][3 + k];
    for (i = n - 1; i >= 0; --i)
        beyond[i] = (double)m->G[i].m + (i + 1 < n ? beyond[i + 1] : 0);
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j)
            Mref[i * n + j] = beyond[i > j ? i : j] *
                              (a[i][0] * a[j][0] + a[i][1] * a[j][1] + a[i][2] * a[j][2]);
        gref[i] = -beyond[i] * (a[i][0] * m->gravity[0] + a[i][1] * m->gravity[1] +
                                a[i][2] * m->gravity[2]);
    }
}

/* Two revolute joints on one axis with a massless link between them: a
 * singular mass matrix. */
static inline void coincident_axes(rng *r, poe_model *m)
{
    poe_real a[3], w[3], R[9], a2[3];
    poe_transform F, base;
    poe_inertia G;
    poe_builder b;
    const double t = 0.3 + 0.4 * (rng_uniform(r) + 1) / 2;
    int body = 0, k;
    unit3(r, a);
    rng_fill(r, w, 3, 2);
    poe_so3_exp(w, R);
    /* frame 2 on axis 1, rotated; axis 2 = axis 1 seen from frame 2 */
    tf_set(R, t * a[0], t * a[1], t * a[2], &F);
    for (k = 0; k < 3; ++k)
        a2[k] = R[k] * a[0] + R[3 + k] * a[1] + R[6 + k] * a[2];
    tf_set(NULL, 0.1, 0.2, 0.3, &base);
    random_inertia(r, &G);
    poe_builder_init(&b, m, NULL);
    poe_builder_add(&b, 0, POE_JOINT_REVOLUTE, &base, a, NULL, &body);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &F, a2, &G, &body);
    check_status(poe_builder_finish(&b), POE_OK, "two joints on one axis");
}

/* The model in other units: masses times `mass`, lengths times `length`. */
static inline void scale_model(poe_model *m, double mass, double length)
{
    int i, k;
    for (i = 0; i < m->n; ++i) {
        for (k = 0; k < 3; ++k) {
            m->M[i].p[k] = (poe_real)(m->M[i].p[k] * length);
            m->G[i].h[k] = (poe_real)(m->G[i].h[k] * mass * length);
            m->S[i][3 + k] = (poe_real)(m->S[i][3 + k] * length); /* v = -w x r */
        }
        m->G[i].m = (poe_real)(m->G[i].m * mass);
        for (k = 0; k < 6; ++k)
            m->G[i].I[k] = (poe_real)(m->G[i].I[k] * mass * length * length);
    }
}

/* The residual |RNEA(qdd) - tau| relative to |tau|: small unless the
 * accelerations qdd a solver gave for tau are garbage. */
static inline double rnea_residual(const poe_model *m, poe_data *d, const poe_real *q,
                                   const poe_real *qd, const poe_real *tau, const poe_real *qdd)
{
    poe_real t2[POE_MAX_JOINTS];
    double e = 0, s = 0;
    int i;
    poe_rnea(m, d, q, qd, qdd, t2);
    for (i = 0; i < m->n; ++i) {
        e = fmax(e, fabs((double)t2[i] - (double)tau[i]));
        s = fmax(s, fabs((double)tau[i]));
    }
    return e / s;
}

/* The models of the dynamics tests: a planar 5R chain, the Puma-like arm
 * and random trees of 20 and 40 joints, through check in turn (with_fext:
 * whether to add external wrenches, 0 for the largest tree). */
static inline void for_each_test_model(rng *r, void (*check)(const char *name, const poe_model *m,
                                                               rng *r, int with_fext))
{
    static poe_model m;
    planar_chain(5, &m);
    check("planar 5R", &m, r, 1);
    puma_like(&m);
    check("Puma-like 6R", &m, r, 1);
    random_tree(r, 20, &m);
    check("random tree 20", &m, r, 1);
    random_tree(r, 40, &m);
    check("random tree 40", &m, r, 0);
}

/* A random motion of the n joints of a test model: q up to 2 rad, qd and
 * qdd up to 1.5, and, if fext is not NULL, external wrenches up to 2 (0
 * without with_fext). */
static inline void random_motion(rng *r, int n, poe_real *q, poe_real *qd, poe_real *qdd,
                                 poe_real *fext, int with_fext)
{
    rng_fill(r, q, n, 2.0);
    rng_fill(r, qd, n, 1.5);
    rng_fill(r, qdd, n, 1.5);
    if (fext)
        rng_fill(r, fext, 6 * n, with_fext ? 2.0 : 0.0);
}

/* The inputs of the NaN/Inf cases of the dynamics: a 3-joint chain m and
 * its state q, qd, x (qdd or tau), external wrenches and a weight g. */
typedef struct test_inputs {
    poe_model m, chain;
    poe_real q[3], qd[3], x[3], fext[18], g[3];
} test_inputs;

static inline void test_inputs_init(test_inputs *in)
{
    planar_chain(3, &in->chain);
}

/* check_nonfinite's reset for a test_inputs: the chain and a new state. */
static inline void test_inputs_reset(rng *r, void *inputs)
{
    test_inputs *in = (test_inputs *)inputs;
    in->m = in->chain;
    rng_fill(r, in->q, 3, 1);
    rng_fill(r, in->qd, 3, 1);
    rng_fill(r, in->x, 3, 1);
    rng_fill(r, in->fext, 18, 1);
    rng_fill(r, in->g, 3, 1);
}

/* The same model without any mass: nothing resists a motion. */
static inline void remove_masses(poe_model *m)
{
    int i;
    for (i = 0; i < m->n; ++i)
        memset(&m->G[i], 0, sizeof m->G[i]);
}

/* The unit changes of the magnitude tests, a and b in 0..3: masses times
 * sm = 2^e_a, lengths times sl = 2^(e_b / 2) and time times 1 / st,
 * st = 2^(e_b / 4), with e = -100, -30, 30, 100 (float: -20, -7, 7, 20).
 * scaled receives base in those units, its gravity (m / s^2) times
 * sl st^2. Far beyond the range of poe_real, HUGE_REAL. */
#ifdef POE_FLOAT
#define HUGE_REAL 1e25
#else
#define HUGE_REAL 1e200
#endif
typedef struct units {
    double sm, sl, st;
} units;

static inline units scale_units(const poe_model *base, int a, int b, poe_model *scaled)
{
#ifdef POE_FLOAT
    static const int ex[] = {-20, -7, 7, 20};
#else
    static const int ex[] = {-100, -30, 30, 100};
#endif
    units u;
    int i;
    u.sm = ldexp(1, ex[a]);
    u.sl = ldexp(1, ex[b] / 2);
    u.st = ldexp(1, ex[b] / 4);
    *scaled = *base;
    scale_model(scaled, u.sm, u.sl);
    for (i = 0; i < 3; ++i)
        scaled->gravity[i] = (poe_real)(base->gravity[i] * u.sl * u.st * u.st);
    return u;
}

/* An inverse or forward dynamics call with external wrenches: poe_rnea_fext
 * (x: qdd, out: tau) or poe_aba_fext (x: tau, out: qdd). */
typedef poe_status (*dynamics_fext)(const poe_model *m, poe_data *d, const poe_real *q,
                                    const poe_real *qd, const poe_real *x, const poe_real *fext,
                                    poe_real *out);

/* d out / d (q, qd or x: which = 0, 1, 2) of f by central differences with
 * the step FD_STEP, n x n row-major; the error is O(h^2). */
static inline void central_differences(dynamics_fext f, const poe_model *m, poe_data *d,
                                       const poe_real *q, const poe_real *qd, const poe_real *x,
                                       const poe_real *fext, int which, poe_real *out)
{
    const int n = m->n;
    poe_real in[3][POE_MAX_JOINTS], yp[POE_MAX_JOINTS], ym[POE_MAX_JOINTS];
    int i, j;
    for (j = 0; j < n; ++j) {
        const double h = FD_STEP;
        memcpy(in[0], q, sizeof(poe_real) * n);
        memcpy(in[1], qd, sizeof(poe_real) * n);
        memcpy(in[2], x, sizeof(poe_real) * n);
        in[which][j] = (poe_real)(in[which][j] + h);
        f(m, d, in[0], in[1], in[2], fext, yp);
        in[which][j] = (poe_real)(in[which][j] - 2 * h);
        f(m, d, in[0], in[1], in[2], fext, ym);
        for (i = 0; i < n; ++i)
            out[i * n + j] = (poe_real)((yp[i] - ym[i]) / (2 * h));
    }
}

/* A forward dynamics solver under test: qdd for tau (poe_aba, or CRBA and
 * Cholesky). */
typedef poe_status (*fd_solver)(const poe_model *m, poe_data *d, const poe_real *q,
                                const poe_real *qd, const poe_real *tau, poe_real *qdd);

/* Singular and near-singular mass matrices through solve: refused, or
 * answered with a small residual |RNEA(qdd) - tau|, never garbage. Two
 * joints on one axis with a massless link between them (50 random poses)
 * make M singular; in rounding its last pivot is noise, which must not pass
 * for a pivot. A ZYZ wrist with massless inner links towards gimbal lock
 * (q2 -> 0) makes M as singular as q2^2. A model without mass leaves the
 * accelerations undetermined. */
static inline void check_singular_solver(const char *name, fd_solver solve, poe_data *d, rng *r)
{
#ifdef POE_FLOAT
    const double near = 0.2, refused = 1e-3, garbage = 0.1;
#else
    const double near = 1e-4, refused = 1e-8, garbage = 1e-3;
#endif
    static poe_model m;
    poe_real q[5], qd[5] = {(poe_real)0.1, (poe_real)0.2, (poe_real)0.3, 0, 0},
                   tau[5] = {1, (poe_real)0.5, (poe_real)0.2, 0, 0}, qdd[5], t2[5];
    int trial, k, singular = 0, ok_garbage = 0;
    for (trial = 0; trial < 50; ++trial) {
        coincident_axes(r, &m);
        rng_fill(r, q, 2, 3);
        singular += solve(&m, d, q, qd, tau, qdd) == POE_ERR_SINGULAR;
        check_status(poe_rnea(&m, d, q, qd, tau, t2), POE_OK, "rnea on one axis");
    }
    check_true(singular == 50, "%s, two joints on one axis: %d of 50 solves say singular", name,
               singular);
    spherical_wrist(&m, 1, 1);
    for (k = 0; k <= 12; ++k) {
        const double q2 = k == 12 ? 0 : pow(10, -k);
        poe_status st;
        q[0] = (poe_real)0.3;
        q[1] = (poe_real)q2;
        q[2] = (poe_real)-0.2;
        st = solve(&m, d, q, qd, tau, qdd);
        if (st == POE_OK && rnea_residual(&m, d, q, qd, tau, qdd) > garbage) {
            ++ok_garbage;
            printf("FAIL: %s, gimbal lock q2 = %g: accelerations with residual %g\n", name, q2,
                   rnea_residual(&m, d, q, qd, tau, qdd));
        }
        check_true(st == POE_OK || st == POE_ERR_SINGULAR, "%s, gimbal q2 = %g: status %s", name,
                   q2, poe_status_string(st));
        if (q2 >= near)
            check_status(st, POE_OK, "away from gimbal lock");
        if (q2 <= refused)
            check_status(st, POE_ERR_SINGULAR, "at gimbal lock");
    }
    check_true(ok_garbage == 0, "%s, near gimbal lock: %d garbage answers", name, ok_garbage);
    massless_chain(r, &m);
    remove_masses(&m);
    rng_fill(r, q, 5, 1);
    rng_fill(r, qd, 5, 1);
    for (k = 0; k < 5; ++k)
        tau[k] = 0;
    check_status(solve(&m, d, q, qd, tau, qdd), POE_ERR_SINGULAR, "massless model");
}

#endif
