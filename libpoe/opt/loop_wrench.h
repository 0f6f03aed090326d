/* loop_wrench.h - the cut wrenches of a problem's loops at one node of the
 * path, and the torque model they make (internal to libpoe_opt).
 *
 * With loops, the joint torques at a state are the tree's plus the cut
 * wrenches' through the loops' Jacobian (poe/loops.h),
 *     tau = tau0 + A lambda,   tau0 = RNEA(q, qd, qdd) + drives,  A = J_c(q)^T,
 * with the wrenches lambda (k held components) that the loops leave free
 * chosen at each instant: the least weighted effort 1/2 tau^T W tau (W the
 * effort weights w_j^2 on the actuated joints, 0 on the passive ones) with
 * the passive joints' torques zero, S tau = 0 (S selects them):
 *     [ A^T W A   A^T S^T ] [ lambda ]   [ -A^T W tau0 ]
 *     [ S A       0       ] [ mu     ] = [ -S tau0     ].
 * The KKT matrix K is factored (LU with partial pivoting) at each node; the
 * passive rows are scaled by sigma (and mu by 1 / sigma) to balance it. It
 * is singular when the loops' rows are redundant (a wrench direction that
 * moves no joint) or cannot hold the passive torques at zero (fewer loop
 * rows than passive joints, or a passive joint outside every loop).
 *
 * The derivatives of tau(y) = tau0(y) + A(q) lambda(y) for a component y
 * of (q, qd, qdd), from differentiating the KKT conditions A^T g = 0 and
 * S tau = 0 with g = W tau + S^T mu:
 *     dtau/dy = P (dtau0/dy + [y = q_l] U_l) - [y = q_l] A Kll dJg_l,
 *     P = 1 - A Z,   Z = (K^-1 [A^T W; S])_lambda rows,
 * with U = d(A lambda)/dq at fixed lambda (poe_loop_wrench_torque), dJg =
 * d(J_c g)/dq at fixed g (poe_loop_velocity_derivative) and Kll the lambda
 * block of K^-1. The payload's dtau/dm = P tau_unit. */
#ifndef POE_OPT_LOOP_WRENCH_H
#define POE_OPT_LOOP_WRENCH_H

#include "nlp.h"

struct opt_loop_wrench {
    const poe_loop *loops;
    int       count, n, k, p;             /* loops, joints, loop rows, passive joints */
    int       passive[POE_MAX_JOINTS];    /* the passive joints */
    double    W[POE_MAX_JOINTS];          /* the weights of the inner least squares */
    double    sigma;                      /* the passive rows' scale */
    double   *A, *K, *Z, *P, *T;          /* J_c^T (n x k); K ((k + p)^2, factored); Z
                                             ((k + p) x (n + k)): K^-1 [A^T W, 1; sigma S, 0];
                                             P (n x n); T (n x n): a product */
    poe_real *J, *U, *D;                  /* J_c (k x n); d(A lambda)/dq (n x n); dJg (k x n) */
    int      *piv;
    poe_real  lambda[POE_MAX_LOOP_ROWS];  /* at the last solve */
    poe_real  w[6 * POE_MAX_LOOPS];       /* the same as the loops' wrenches */
    poe_real  g[POE_MAX_JOINTS];          /* W tau + S^T mu */
};

/* The loop wrenches of problem pb; POE_ERR_SIZE without memory. */
poe_status poei_opt_loop_wrench_init(opt_loop_wrench *L, const poe_opt_problem *pb);
void poei_opt_loop_wrench_free(opt_loop_wrench *L);

/* tau (n): tau0 in, tau out, at q; w (count x 6, (n, f) per loop) the cut
 * wrenches, or NULL. POE_ERR_SINGULAR for a singular KKT matrix. */
poe_status poei_opt_loop_wrench_solve(opt_loop_wrench *L, const poe_model *m, poe_data *d,
                                      const poe_real *q, poe_real *tau, poe_real *w);

/* After poei_opt_loop_wrench_solve at q: the tree's dtau0/dq, dtau0/dqd,
 * dtau0/dqdd (n x n each, in place) become tau's, and P is set for
 * poei_opt_loop_wrench_project. */
poe_status poei_opt_loop_wrench_linearize(opt_loop_wrench *L, const poe_model *m, poe_data *d,
                                          const poe_real *q, poe_real *dq, poe_real *dqd,
                                          poe_real *dqdd);

/* x (n values) = P x: a derivative of tau0 made tau's at fixed q (the
 * payload's dtau/dm), after poei_opt_loop_wrench_linearize. */
void poei_opt_loop_wrench_project(const opt_loop_wrench *L, poe_real *x);

#endif
