/* poe/se3.h - the Lie groups SO(3) and SE(3) and their algebras.
 *
 * Conventions (those of the paper and of Lynch & Park, "Modern Robotics"):
 * - A rigid transform T = [R p; 0 1] is a poe_transform; a 3x3 or 6x6
 *   matrix is a row-major array of 9 or 36 poe_real.
 * - A twist V = (w, v) lists the angular part first: w [rad/s], v [m/s].
 *   [V] is the 4x4 matrix [[w] v; 0 0], [w] the skew matrix of w.
 * - A wrench F = (n, f) lists the moment first: n [N m], f [N]; the power
 *   is F.V.
 * - Ad_T V = (R w, p x R w + R v) maps a twist in the frame of T's child to
 *   T's parent; ad_V X = [V, X] is the Lie bracket; the duals are the
 *   transposes: Ad*_T = (Ad_T)^T, ad*_V = (ad_V)^T (paper, Figure 1).
 *
 * Every function returns POE_ERR_NULL for a NULL pointer and
 * POE_ERR_NONFINITE for NaN or Inf in an input or a result (finite inputs
 * near the limits of poe_real can overflow); outputs may alias inputs. */
#ifndef POE_SE3_H
#define POE_SE3_H

#include "poe/config.h"
#include "poe/status.h"

typedef struct poe_transform {
    poe_real R[3][3]; /* rotation */
    poe_real p[3];    /* translation [m] */
} poe_transform;

/* T as a row-major 4x4 homogeneous matrix H, and back (H's bottom row must
 * be 0 0 0 1; R is not re-orthonormalized). */
poe_status poe_transform_to_matrix(const poe_transform *T, poe_real H[16]);
poe_status poe_transform_from_matrix(const poe_real H[16], poe_transform *T);

/* R = exp([w]) (Rodrigues); |w| is the angle [rad]. */
poe_status poe_so3_exp(const poe_real w[3], poe_real R[9]);
/* w = log(R) with |w| in [0, pi]; accurate near 0 and near pi (at pi,
 * where -w is a logarithm too, either may come). R must be a rotation, to
 * the tolerance of poe_model_validate() (else POE_ERR_TRANSFORM). */
poe_status poe_so3_log(const poe_real R[9], poe_real w[3]);
/* Left Jacobian of SO(3): exp([w + dw]) = exp([J_l(w) dw]) exp([w]) + O(dw^2). */
poe_status poe_so3_left_jacobian(const poe_real w[3], poe_real J[9]);
poe_status poe_so3_left_jacobian_inv(const poe_real w[3], poe_real Jinv[9]);

/* T = exp([S] theta): the screw motion of S (any twist, unit or not) for
 * the amount theta. */
poe_status poe_se3_exp(const poe_real S[6], poe_real theta, poe_transform *T);
/* xi = log(T), the twist with exp([xi]) = T and |xi_w| in [0, pi]; T's
 * rotation as for poe_so3_log. */
poe_status poe_se3_log(const poe_transform *T, poe_real xi[6]);
poe_status poe_se3_mul(const poe_transform *A, const poe_transform *B, poe_transform *AB);
poe_status poe_se3_inv(const poe_transform *T, poe_transform *Tinv);

poe_status poe_se3_Ad(const poe_transform *T, const poe_real V[6], poe_real out[6]);
/* Ad_{T^-1} V, without forming T^-1. */
poe_status poe_se3_Ad_inv(const poe_transform *T, const poe_real V[6], poe_real out[6]);
poe_status poe_se3_ad(const poe_real V[6], const poe_real X[6], poe_real out[6]);
/* (Ad_T)^T F: a wrench in T's parent frame expressed in its child frame. */
poe_status poe_se3_Ad_dual(const poe_transform *T, const poe_real F[6], poe_real out[6]);
/* (ad_V)^T F. */
poe_status poe_se3_ad_dual(const poe_real V[6], const poe_real F[6], poe_real out[6]);
poe_status poe_se3_Ad_matrix(const poe_transform *T, poe_real A[36]);
poe_status poe_se3_ad_matrix(const poe_real V[6], poe_real A[36]);

/* Left Jacobian of SE(3) (Barfoot, "State Estimation for Robotics", eq.
 * 7.86, reordered to (w, v)): exp([xi + d]) = exp([J_l(xi) d]) exp([xi]) +
 * O(d^2). It is also dexp: d/dt exp([xi]) exp(-[xi]) = [J_l(xi) dxi/dt]. */
poe_status poe_se3_left_jacobian(const poe_real xi[6], poe_real J[36]);
poe_status poe_se3_left_jacobian_inv(const poe_real xi[6], poe_real Jinv[36]);

#endif
