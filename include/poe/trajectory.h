/* poe/trajectory.h - joint trajectories as B-splines on [0, 1] played over
 * a duration T, with rest at both ends and joint limits on control points.
 *
 * q(t) = sum_i B_i(t / T) p_i with a clamped uniform basis of degree 3 or 5
 * on [0, 1] (paper, section 2.3). The first r = (degree + 1) / 2 control
 * points all equal the start configuration and the last r the end one, so
 * that qd = 0 (cubic) or qd = qdd = 0 (quintic) at both ends by
 * construction; an end that is not at rest (poe_trajectory_set_rest) ties
 * only its first (last) control point to its configuration, and the next
 * r - 1 are free like the interior ones. The optimization variables x are
 * then, in this order: the start configuration (n values, if free), the
 * interior control points (row-major), the end configuration (n, if free).
 * Since the basis is a partition of unity with nonnegative functions, a
 * curve stays in the box of its control points: position limits on q become
 * bounds on x (the convex hull property). */
#ifndef POE_TRAJECTORY_H
#define POE_TRAJECTORY_H

#include "poe/bspline.h"

typedef struct poe_trajectory {
    poe_bspline basis;   /* clamped uniform, on [0, 1] */
    int         n;       /* joints */
    int         rest;    /* r: repeated control points at an end at rest */
    int         free_start, free_end; /* 1: that end configuration is a variable */
    int         rest_start, rest_end; /* 1 (the default): that end is at rest */
} poe_trajectory;

/* A trajectory of n joints with m control points per joint (m >= 2r, and
 * m >= degree + 1), degree 3 or 5, at rest at both ends. */
poe_status poe_trajectory_init(poe_trajectory *tr, int degree, int m, int n, int free_start,
                               int free_end);

/* Whether each end is at rest (1) or moves (0: its velocity, and for a
 * quintic its acceleration, come from free control points). */
poe_status poe_trajectory_set_rest(poe_trajectory *tr, int rest_start, int rest_end);

/* The number of variables. */
int poe_trajectory_num_variables(const poe_trajectory *tr);

/* The control points P (m x n) from the variables x and the end
 * configurations q0, q1 (n values each; each may be NULL when its end is
 * free, and is ignored then). */
poe_status poe_trajectory_control_points(const poe_trajectory *tr, const poe_real *x,
                                         const poe_real *q0, const poe_real *q1, poe_real *P);

/* The variables x of control points P (the inverse of the above for P that
 * satisfies the rest conditions). */
poe_status poe_trajectory_variables(const poe_trajectory *tr, const poe_real *P, poe_real *x);

/* The index in x of control point i of joint j, -1 if it is a fixed end. */
int poe_trajectory_variable_index(const poe_trajectory *tr, int i, int j);

/* The straight line in joint space from q0 to q1: control points evenly
 * spaced between them (r at each end), as variables x. */
poe_status poe_trajectory_straight_line(const poe_trajectory *tr, const poe_real *q0,
                                        const poe_real *q1, poe_real *x);

/* The gradient with respect to x of a function of P, from its gradient
 * with respect to P (m x n): the chain rule through the repeated ends. */
poe_status poe_trajectory_gradient(const poe_trajectory *tr, const poe_real *dP, poe_real *dx);

/* Bounds xl <= x <= xu from joint position limits lower, upper (n each,
 * +-INFINITY allowed). */
poe_status poe_trajectory_bounds(const poe_trajectory *tr, const poe_real *lower,
                                 const poe_real *upper, poe_real *xl, poe_real *xu);

/* q, qd, qdd, qddd (n each, any NULL) at time t in [0, T] of the trajectory
 * with control points P played over the duration T [s]. */
poe_status poe_trajectory_eval(const poe_trajectory *tr, const poe_real *P, poe_real T,
                               poe_real t, poe_real *q, poe_real *qd, poe_real *qdd,
                               poe_real *qddd);

/* The derivatives of q, qd and qdd with respect to the duration T at a
 * fixed fraction s = t / T of it (the time of a check point or quadrature
 * node): dq/dT = 0, dqd/dT = -qd / T, dqdd/dT = -2 qdd / T, since
 * q(t) = Q(s), qd = Q'(s) / T, qdd = Q''(s) / T^2. */
poe_status poe_trajectory_eval_dT(const poe_trajectory *tr, const poe_real *P, poe_real T,
                                  poe_real t, poe_real *dq_dT, poe_real *dqd_dT,
                                  poe_real *dqdd_dT);

#endif
