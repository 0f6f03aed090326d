/* models.h - models for the property tests, built with the builder API. */
#ifndef POE_TESTS_MODELS_H
#define POE_TESTS_MODELS_H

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
    a[0] = (poe_real)(a[0] / n), a[1] = (poe_real)(a[1] / n), a[2] = (poe_real)(a[2] / n);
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
            m->S[i][3] = v[0], m->S[i][4] = v[1], m->S[i][5] = v[2];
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

#endif
