/* poe/model.h - a tree of rigid links joined by revolute or prismatic joints.
 *
 * Link i (0 <= i < n) hangs from link parent[i] < i (-1 is the fixed base) by
 * joint i. In the product-of-exponentials form (paper, section 2.1),
 *     T_{parent,i}(q_i) = M_i exp([S_i] q_i),
 * M_i the pose of frame i in its parent's frame at q = 0 and S_i the unit
 * joint screw in frame i: (w, -w x r) for a revolute joint about the unit
 * axis w through the point r, (0, v) for a prismatic joint along the unit
 * direction v. Both kinds of joint use this one formula.
 *
 * The model is read-only while a computation runs, so it can be a static
 * const initializer (see `poe export-c`) or be built at run time with
 * poe/builder.h. Either way, check it once with poe_model_validate(); the
 * algorithms assume a valid model and check only its topology and sizes. */
#ifndef POE_MODEL_H
#define POE_MODEL_H

#include "poe/config.h"
#include "poe/status.h"
#include "poe/se3.h"

/* The spatial inertia of a link in its own frame, as the ten inertial
 * parameters that dynamics is linear in: mass m [kg], first moment h = m c
 * [kg m] (c the centre of mass), rotational inertia I [kg m^2] about the
 * frame origin, stored as its six distinct entries in URDF's order
 * (Ixx, Ixy, Ixz, Iyy, Iyz, Izz). As a 6x6 matrix on (w, v) twists:
 *     G = [ I     [h] ]
 *         [ [h]^T  m 1 ]                                                   */
typedef struct poe_inertia {
    poe_real m;
    poe_real h[3];
    poe_real I[6];
} poe_inertia;

typedef struct poe_model {
    int         n;                          /* joints = links, 1..POE_MAX_JOINTS */
    int         parent[POE_MAX_JOINTS];     /* parent[i] < i; -1 = base */
    poe_transform M[POE_MAX_JOINTS];        /* T_{parent,i} at q = 0 */
    poe_real    S[POE_MAX_JOINTS][6];       /* unit joint screw (w, v) in frame i */
    poe_inertia G[POE_MAX_JOINTS];          /* link spatial inertia in frame i */
    poe_real    lower[POE_MAX_JOINTS];      /* position limits [rad or m]; +-INFINITY if none */
    poe_real    upper[POE_MAX_JOINTS];
    poe_real    velocity[POE_MAX_JOINTS];   /* speed limit [rad/s or m/s], > 0; INFINITY if none */
    poe_real    effort[POE_MAX_JOINTS];     /* torque/force limit [N m or N], > 0; INFINITY if none */
    int         passive[POE_MAX_JOINTS];    /* 1: unactuated joint (its torque must be 0) */
    poe_real    gravity[3];                 /* gravity acceleration in the base frame [m/s^2] */
} poe_model;

/* Checks everything the algorithms rely on: 1 <= n <= POE_MAX_JOINTS,
 * parent[i] in -1..i-1, every M_i rigid, every S_i a unit rotation or unit
 * translation, every inertia physical (mass >= 0, rotational inertia about
 * the centre of mass positive semidefinite, principal moments obeying the
 * triangle inequality; a massless link has h = 0 and I = 0), limits
 * consistent (not NaN, lower <= upper, velocity and effort > 0), gravity and
 * all other values finite. Returns the first problem found. */
poe_status poe_model_validate(const poe_model *m);

/* Index of the first joint the problem of poe_model_validate() was found in,
 * -1 if the model is valid or the problem is not a joint's. */
int poe_model_first_invalid_joint(const poe_model *m);

/* 1 if joint i is revolute (S_i has a rotation part), 0 if prismatic. */
int poe_joint_is_revolute(const poe_model *m, int i);

#endif
