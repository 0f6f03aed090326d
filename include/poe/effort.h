/* poe/effort.h - the minimum-effort objective and its exact gradient.
 *
 *   J(P, T) = integral over [0, T] of 1/2 sum_j (w_j tau_j(t))^2 dt
 *
 * over the actuated joints, for joint paths q(t) = sum_i B_i(s) p_i on a
 * B-spline basis with domain [u0, u1] played over [0, T] (s runs over the
 * domain as t runs over [0, T]). tau is the RNEA torque along the path, so
 * J is an explicit function of the control points P; its gradient (paper,
 * eq. 8) comes from the derivatives of RNEA, contracted with w^2 tau
 * (poe_rnea_linearization_vjp), and the chain rule through the basis:
 *   dJ/dp_ij = integral w_j^2 tau . (dtau/dq_j B_i + dtau/dqd_j B_i' / T
 *                                    + dtau/dqdd_j B_i'' / T^2) dt
 * (B' the derivative in s, with the domain scaled to [0, 1]). The integral
 * is a Gauss-Legendre sum over each nonempty knot span. The passive joints
 * give a second integral Jp = integral 1/2 sum_passive tau_j^2 dt, which
 * their zero-torque condition needs. Since RNEA is linear in the inertias,
 * dtau/dparam is the RNEA torque of cfg->dmodel, and
 * dJ/dparam = integral w^2 tau . dtau/dparam dt. */
#ifndef POE_EFFORT_H
#define POE_EFFORT_H

#include "poe/actuator.h"
#include "poe/bspline.h"
#include "poe/data.h"
#include "poe/gauss.h"

typedef struct poe_effort_config {
    int                  points;    /* Gauss-Legendre points per knot span, 1..POE_MAX_GAUSS_POINTS */
    const poe_real      *weight;    /* w (n values); NULL: all 1 */
    const poe_real      *fext;      /* n x 6 constant external wrenches in link frames, as
                                       poe_rnea_fext; NULL: none */
    const poe_actuators *actuators; /* drive terms added to tau (poe/actuator.h); NULL: none */
    const poe_model     *dmodel;    /* NULL, or the derivative of the model with respect to a
                                       parameter its inertias are linear in (the payload
                                       mass: the payload's inertia per kg on its link, all
                                       else massless; same joints and gravity) */
} poe_effort_config;

typedef struct poe_effort_value {
    poe_real J;          /* actuated effort [N^2 m^2 s] */
    poe_real dJ_dT;      /* its derivative with respect to the duration T */
    poe_real dJ_dparam;  /* and with respect to the parameter of cfg->dmodel */
    poe_real Jp;         /* passive-joint effort */
    poe_real dJp_dT;
    poe_real dJp_dparam;
} poe_effort_value;

/* J and Jp for the n-joint paths with control points P (m x n, the basis's
 * m) played over T > 0 seconds. When dJ_dP (m x n) is not NULL it receives
 * the gradient of J and out->dJ_dT and out->dJ_dparam are set (else 0);
 * likewise dJp_dP. With both NULL only the values are computed (RNEA
 * alone). */
poe_status poe_effort(const poe_model *m, poe_data *d, const poe_bspline *b, const poe_real *P,
                      poe_real T, const poe_effort_config *cfg, poe_effort_value *out,
                      poe_real *dJ_dP, poe_real *dJp_dP);

#endif
