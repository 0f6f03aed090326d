/* node.h - the joint torques at one node of a B-spline path and their
 * derivatives (internal to libpoe_opt): the one torque model that the
 * effort (term_effort.c) and the torque rows (term_torque_rows.c) share,
 * tau = RNEA(q, qd, qdd) plus the drive terms of v->cfg, with the payload
 * mass's dtau/dm = RNEA of v->cfg->dmodel; with loops, plus the cut
 * wrenches of least effort through the loops' Jacobian (loop_wrench.h),
 * and every derivative the total one. */
#ifndef POE_OPT_NODE_H
#define POE_OPT_NODE_H

#include "nlp.h"

/* q, qd, qdd (n values each) at a node of the curves with control points P
 * (rows of n): q = sum_r B_r P_(first + r), qd = sum_r B'_r P_(first + r) / T,
 * qdd = sum_r B''_r P_(first + r) / T^2, for the basis B = (B, B', B'')
 * (3 x (p + 1) values) of the p + 1 control points first .. first + p. With
 * B' and B'' derivatives in s = t / T, T is the duration; with derivatives
 * already in t, T = 1. */
void poei_opt_node_state(const poe_real *P, int n, int p, int first, const poe_real *B,
                         poe_real T, poe_real *q, poe_real *qd, poe_real *qdd);

/* The torques tau (n) at (q, qd, qdd) and, with loops and w not NULL, the
 * cut wrenches w (nloops x 6, (n, f) per loop; poe/loops.h). */
poe_status poei_opt_node_torque(const opt_view *v, const poe_real *q, const poe_real *qd,
                                const poe_real *qdd, poe_real *tau, poe_real *w);

/* Scratch for the derivatives at one node. The local variables z of a node
 * are the control points of its span by joint, then T and the mass where
 * they are variables: nc = poei_opt_local_columns(v) of them. */
typedef struct opt_node {
    int       n, p;
    poe_real *dq, *dqd, *dqdd; /* dtau/dq, dtau/dqd, dtau/dqdd (n x n, row-major) */
    double   *K, *KY, *Y;      /* d2phi/dy2 (3n x 3n), K y_z (3n x nc), d2phi/dz2 (nc x nc) */
} opt_node;

poe_status poei_opt_node_init(opt_node *nd, const opt_view *v);
void poei_opt_node_free(opt_node *nd);

/* dtau/dq, dtau/dqd, dtau/dqdd at (q, qd, qdd) into nd, the drive terms
 * included; with tau not NULL, the torques too. */
poe_status poei_opt_node_linearize(opt_node *nd, const opt_view *v, const poe_real *q,
                                   const poe_real *qd, const poe_real *qdd, poe_real *tau);

/* dtau/dm (n) at the state of the last poei_opt_node_linearize. */
poe_status poei_opt_node_mass_torque(const opt_view *v, const poe_real *q, const poe_real *qd,
                                     const poe_real *qdd, poe_real *tau_m);

/* nd->Y = d2phi/dz2 for phi = g . tau(y(z), m) with g fixed, at the node of
 * basis B (derivatives in t) and state y = (q, qd, qdd); nd holds the
 * node's linearization (poei_opt_node_linearize). K = d2phi/dy2 by forward
 * differences of the exact vector-Jacobian product g^T dtau/dy along q and
 * qd (tau is linear in qdd), then
 *   d2phi/dz2 = y_z^T K y_z + sum_i dphi/dy_i d2y_i/dz2 + (the mass row),
 * with the time scaling's curvature d2qd/dp dT = -B'/T, d2qd/dT2 = 2 qd/T^2,
 * d2qdd/dp dT = -2 B''/T, d2qdd/dT2 = 6 qdd/T^2 and d2phi/dm dz =
 * (g^T dtau_unit/dy) y_z exactly (RNEA is linear in the inertia). Not
 * with loops (POE_ERR_ARGUMENT). */
poe_status poei_opt_node_curvature(opt_node *nd, const opt_view *v, const poe_real *B,
                                   const poe_real *q, const poe_real *qd, const poe_real *qdd,
                                   const poe_real *g);

#endif
