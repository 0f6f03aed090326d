/* poe/loops.h - closed kinematic loops on a tree: two frames that coincide.
 *
 * A closed chain (two arms holding one object, a four-bar, a five-bar) is a
 * tree plus loop closures: each loop is cut somewhere, and the two frames
 * of the cut, A = frame[0] and B = frame[1], each a placement on a link of
 * the tree (or on the base), must coincide. A loop holds some of the six
 * components of their relative pose: the translations `axes` and the
 * rotations `rotation_axes`, each a set of base-frame axes (POE_LOOP_X |
 * POE_LOOP_Y | POE_LOOP_Z): 7 and 7 weld the frames, 7 and 0 make a
 * spherical joint of the cut, X|Z and Y a planar weld in the x-z plane.
 *
 * Per loop, in the order (rotation x, y, z; translation x, y, z), the held
 * components of (base frame, p the frames' origins, R their rotations)
 *   the closure error     e  = (log(R_B R_A^T), p_B - p_A),
 *   the loop's velocity   nu = (w_B - w_A, pd_B - pd_A) = J_c(q) qd,
 * where J_c = J_B - J_A, each J the "world" Jacobian (poe/kinematics.h) of
 * its frame's origin. The rows of all loops follow each other in order.
 * nu is the derivative of e where e = 0 (a closed loop); elsewhere
 * e's rotation has the derivative J_l^-1(e_r) (w_B - R_B R_A^T w_A).
 *
 * The cut transmits a wrench w = (n, f): the moment [N m] about the cut
 * point and the force [N], in base axes, that B's side applies to A's body
 * (and -w to B's body), with its held components only (the others 0). The
 * tree's torques are then (Jacobian transpose)
 *   tau = M(q) qdd + C(q, qd) qd + g(q) + J_c^T w.                        */
#ifndef POE_LOOPS_H
#define POE_LOOPS_H

#include "poe/data.h"

/* Loops in one computation, and the rows of their held components. */
#ifndef POE_MAX_LOOPS
#define POE_MAX_LOOPS 8
#endif
#define POE_MAX_LOOP_ROWS (6 * POE_MAX_LOOPS)

/* The axes of a loop's masks. */
#define POE_LOOP_X 1
#define POE_LOOP_Y 2
#define POE_LOOP_Z 4

typedef struct poe_loop_frame {
    int           link;      /* the link carrying the frame, 0..n-1; -1 = the base */
    poe_transform placement; /* the frame in the link's frame */
} poe_loop_frame;

typedef struct poe_loop {
    poe_loop_frame frame[2]; /* A, B */
    int axes;                /* held translations, base axes (POE_LOOP_X | ...) */
    int rotation_axes;       /* held rotations, base axes */
} poe_loop;

/* Checks count loops for the model m: count in 0..POE_MAX_LOOPS, links in
 * -1..n-1 (POE_ERR_SIZE), placements finite (POE_ERR_NONFINITE) and rigid
 * (POE_ERR_TRANSFORM), masks in 0..7 and not both 0 (POE_ERR_ARGUMENT).
 * rows (NULL: not wanted) receives the number of held components. loops
 * may be NULL when count is 0. */
poe_status poe_loops_check(const poe_model *m, const poe_loop *loops, int count, int *rows);

/* The closure error e (rows values) at q and, when dedq is not NULL, its
 * exact derivative de/dq (rows x n, row-major). */
poe_status poe_loop_error(const poe_model *m, poe_data *d, const poe_loop *loops, int count,
                          const poe_real *q, poe_real *e, poe_real *dedq);

/* The loops' Jacobian J_c (rows x n, row-major) at q: nu = J_c qd. */
poe_status poe_loop_jacobian(const poe_model *m, poe_data *d, const poe_loop *loops, int count,
                             const poe_real *q, poe_real *J);

/* At (q, qd): the closure error e, the velocity nu = J_c qd and the bias
 * acceleration dJ_c/dt qd (the loops' acceleration at qdd = 0, gravity
 * aside), rows values each; any output may be NULL. */
poe_status poe_loop_motion(const poe_model *m, poe_data *d, const poe_loop *loops, int count,
                           const poe_real *q, const poe_real *qd, poe_real *e, poe_real *nu,
                           poe_real *bias);

/* The derivative of the loops' velocity nu = J_c(q) qd with respect to q
 * at fixed qd (rows x n, row-major). */
poe_status poe_loop_velocity_derivative(const poe_model *m, poe_data *d, const poe_loop *loops,
                                        int count, const poe_real *q, const poe_real *qd,
                                        poe_real *dnu_dq);

/* The loops' generalized force tau = J_c(q)^T w for the cut wrenches w
 * (count x 6, (n, f) per loop; the components a loop does not hold must be
 * 0, else POE_ERR_ARGUMENT) and, when dtau_dq is not NULL, its derivative
 * with respect to q at fixed w (n x n, row-major). */
poe_status poe_loop_wrench_torque(const poe_model *m, poe_data *d, const poe_loop *loops,
                                  int count, const poe_real *q, const poe_real *w,
                                  poe_real *tau, poe_real *dtau_dq);

#endif
