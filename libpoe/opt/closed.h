/* closed.h - the closed chain's planar kinematics (internal to libpoe_opt:
 * closed.c, closed_arm.c). Forward-mode dual numbers over the nine
 * components of the object's planar state (x, z, theta and their first
 * and second time derivatives), complex numbers z + i x of the x-z plane,
 * planar rigid motions, and the closed-form inverse kinematics of a planar
 * 3R arm (docs/closed_chains.md). */
#ifndef POE_OPT_CLOSED_H
#define POE_OPT_CLOSED_H

#include <math.h>
#include <string.h>
#include "nlp.h"

#define ND 9 /* x, z, theta and their first and second time derivatives */

typedef struct dual {
    double v, d[ND];
} dual;

typedef struct cdual { /* z + i x */
    dual re, im;
} cdual;

static inline dual dconst(double v)
{
    dual a;
    memset(&a, 0, sizeof a);
    a.v = v;
    return a;
}

static inline dual dadd(dual a, dual b)
{
    int k;
    a.v += b.v;
    for (k = 0; k < ND; ++k)
        a.d[k] += b.d[k];
    return a;
}

static inline dual dsub(dual a, dual b)
{
    int k;
    a.v -= b.v;
    for (k = 0; k < ND; ++k)
        a.d[k] -= b.d[k];
    return a;
}

static inline dual dmul(dual a, dual b)
{
    dual r;
    int k;
    r.v = a.v * b.v;
    for (k = 0; k < ND; ++k)
        r.d[k] = a.d[k] * b.v + a.v * b.d[k];
    return r;
}

static inline dual dscale(dual a, double s)
{
    int k;
    a.v *= s;
    for (k = 0; k < ND; ++k)
        a.d[k] *= s;
    return a;
}

static inline dual ddiv(dual a, dual b)
{
    dual r;
    int k;
    r.v = a.v / b.v;
    for (k = 0; k < ND; ++k)
        r.d[k] = (a.d[k] - r.v * b.d[k]) / b.v;
    return r;
}

/* f(a) with f' known */
static inline dual dapply(dual a, double f, double df)
{
    dual r;
    int k;
    r.v = f;
    for (k = 0; k < ND; ++k)
        r.d[k] = df * a.d[k];
    return r;
}

static inline dual dsin(dual a) { return dapply(a, sin(a.v), cos(a.v)); }
static inline dual dcos(dual a) { return dapply(a, cos(a.v), -sin(a.v)); }

static inline dual datan2(dual y, dual x)
{
    const double r2 = x.v * x.v + y.v * y.v;
    dual r;
    int k;
    r.v = atan2(y.v, x.v);
    for (k = 0; k < ND; ++k)
        r.d[k] = (x.v * y.d[k] - y.v * x.d[k]) / r2;
    return r;
}

static inline cdual cmake(dual re, dual im)
{
    cdual c;
    c.re = re;
    c.im = im;
    return c;
}

static inline cdual cconst(double re, double im) { return cmake(dconst(re), dconst(im)); }
static inline cdual cadd(cdual a, cdual b) { return cmake(dadd(a.re, b.re), dadd(a.im, b.im)); }
static inline cdual csub(cdual a, cdual b) { return cmake(dsub(a.re, b.re), dsub(a.im, b.im)); }
static inline cdual cscale(cdual a, dual s) { return cmake(dmul(a.re, s), dmul(a.im, s)); }
static inline cdual ctimes_i(cdual a) { return cmake(dscale(a.im, -1), a.re); }

static inline cdual cmul(cdual a, cdual b)
{
    return cmake(dsub(dmul(a.re, b.re), dmul(a.im, b.im)),
                 dadd(dmul(a.re, b.im), dmul(a.im, b.re)));
}

static inline cdual cexpi(dual phi) { return cmake(dcos(phi), dsin(phi)); }
static inline dual cangle(cdual a) { return datan2(a.im, a.re); }
static inline dual cabs2(cdual a) { return dadd(dmul(a.re, a.re), dmul(a.im, a.im)); }

/* a . b and a x b of complex numbers as 2-vectors (z, x) */
static inline dual cdot(cdual a, cdual b) { return dadd(dmul(a.re, b.re), dmul(a.im, b.im)); }
static inline dual ccross(cdual a, cdual b) { return dsub(dmul(a.re, b.im), dmul(a.im, b.re)); }

/* A planar rigid motion: translation t (complex) and angle. */
typedef struct ptf {
    double tz, tx, phi;
} ptf;

/* One planar 3R arm: the joint frames M_1..3 (planar), the joints' signs
 * (axis +y or -y), the model indices, the elbow branch, and the constant
 * motion from the object's frame to the arm's last frame. */
typedef struct arm {
    ptf M[3];
    double sign[3];
    int joint[3], elbow;
    ptf from_object;
} arm;

/* The arm's joints q, qd, qdd (duals) for its last frame's planar state:
 * position p3, angle F3 and their first and second derivatives. Also the
 * joint positions p1, p2, p3 (for the Jacobian transpose). */
typedef struct arm_state {
    dual q[3], qd[3], qdd[3];
    cdual p[3];
} arm_state;

/* The planar motion of a transform that turns about y and stays in the
 * x-z plane; 0 if it does not. */
int poei_opt_planar(const poe_transform *T, ptf *out);

/* a o b, and a^-1, of constant planar motions */
ptf poei_opt_pcompose(ptf a, ptf b);
ptf poei_opt_pinverse(ptf a);

/* Arm A from the model's joints (shoulder, elbow, wrist) and the elbow
 * branch (+1 or -1); *why says what is wrong. */
poe_status poei_opt_arm_geometry(const poe_model *m, const int *joints, int elbow, arm *A,
                                 const char **why);

/* The cosine of the angle between the arm's two links (1: stretched, -1:
 * folded) when its last frame is at p3. */
dual poei_opt_arm_cosine(const arm *A, cdual p3);

/* The arm's joints q, qd, qdd for its last frame's planar state: position
 * p3, angle F3 and their first (v3, W3) and second (a3, A3) derivatives;
 * also the joint positions. */
poe_status poei_opt_arm_ik(const arm *A, cdual p3, dual F3, cdual v3, dual W3, cdual a3, dual A3,
                           arm_state *s);

/* A frame fixed to the object at k: its position, angle and their
 * derivatives, from the object's pose P, th and derivatives. */
void poei_opt_arm_follow(ptf k, cdual P, dual th, cdual V, dual om, cdual Acc, dual al, cdual *p,
                         dual *F, cdual *v, dual *W, cdual *a, dual *A);

#endif
