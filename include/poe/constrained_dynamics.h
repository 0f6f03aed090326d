/* poe/constrained_dynamics.h - forward dynamics of a tree closed by loops
 * (poe/loops.h), with Baumgarte stabilization of the closure. */
#ifndef POE_CONSTRAINED_DYNAMICS_H
#define POE_CONSTRAINED_DYNAMICS_H

#include "poe/loops.h"

/* The scratch of poe_constrained_forward_dynamics besides a poe_data, owned
 * by the caller; k the loops' rows. About 2 POE_MAX_LOOP_ROWS
 * POE_MAX_JOINTS reals. */
typedef struct poe_loop_data {
    poe_real J[POE_MAX_LOOP_ROWS * POE_MAX_JOINTS];    /* out: J_c (k x n) */
    poe_real Y[POE_MAX_LOOP_ROWS * POE_MAX_JOINTS];    /* M^-1 J_c^T, by rows (k x n) */
    poe_real A[POE_MAX_LOOP_ROWS * POE_MAX_LOOP_ROWS]; /* J_c M^-1 J_c^T (k x k), then its factor */
    poe_real e[POE_MAX_LOOP_ROWS];                     /* out: the closure error */
    poe_real nu[POE_MAX_LOOP_ROWS];                    /* out: the loops' velocity J_c qd */
    poe_real gamma[POE_MAX_LOOP_ROWS];                 /* the loops' acceleration asked for */
} poe_loop_data;

/* The accelerations qdd and the cut wrenches w (count x 6, (n, f) per loop
 * as in poe/loops.h; the components a loop does not hold are 0) that the
 * torques tau produce at (q, qd) with the loops closed: the solution of
 *     [ M    J_c^T ] [ qdd ]   [ tau - C(q, qd) qd - g(q)                   ]
 *     [ J_c  0     ] [ w   ] = [ -dJ_c/dt qd - 2 alpha nu - beta^2 e        ]
 * (Baumgarte's stabilization with the rates alpha, beta >= 0 [1/s]: a
 * closure error decays as e'' + 2 alpha e' + beta^2 e = 0; alpha = beta = 0
 * keeps the loops' acceleration at zero and lets a drift grow). It is
 * solved by the Schur complement: M = L L^T (poe_crba, poe_cholesky), the
 * unconstrained qdd0 = M^-1 (tau - C qd - g), then
 *     (J_c M^-1 J_c^T) w = J_c qdd0 - gamma,   qdd = qdd0 - M^-1 J_c^T w.
 * Redundant loop rows (J_c of rank below k, e.g. a loop that holds an axis
 * no joint moves along, or a mechanism at a singular configuration) leave
 * w undetermined: POE_ERR_SINGULAR, never a guess; hold fewer axes. So do
 * more rows than joints and a singular M. count 0 is poe_forward_dynamics_crba.
 * Writes d->Mq (M's factor), d->b, ld->J, ld->e, ld->nu. */
poe_status poe_constrained_forward_dynamics(const poe_model *m, poe_data *d, poe_loop_data *ld,
                                            const poe_loop *loops, int count, const poe_real *q,
                                            const poe_real *qd, const poe_real *tau,
                                            poe_real alpha, poe_real beta, poe_real *qdd,
                                            poe_real *w);

#endif
