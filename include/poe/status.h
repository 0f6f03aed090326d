/* poe/status.h - error codes returned by every public function. */
#ifndef POE_STATUS_H
#define POE_STATUS_H

#include "poe/config.h"

typedef enum poe_status {
    POE_OK = 0,
    POE_ERR_NULL,         /* a required pointer is NULL */
    POE_ERR_SIZE,         /* a count or index outside its range (n outside 1..POE_MAX_JOINTS) */
    POE_ERR_PARENT,       /* parent[i] is not in -1..i-1 */
    POE_ERR_AXIS,         /* joint screw is not a unit rotation (|w| = 1, w.v = 0) or unit translation (w = 0, |v| = 1) */
    POE_ERR_TRANSFORM,    /* a homogeneous transform is not rigid (R not orthonormal with det +1, or bottom row not 0 0 0 1) */
    POE_ERR_INERTIA,      /* mass negative, or rotational inertia not symmetric positive semidefinite */
    POE_ERR_TRIANGLE,     /* principal moments of inertia violate the triangle inequality */
    POE_ERR_LIMITS,       /* joint limits inconsistent (lower > upper, negative velocity or effort limit) */
    POE_ERR_NONFINITE,    /* NaN or Inf in an input or a result */
    POE_ERR_SINGULAR,     /* mass matrix (or articulated inertia) not positive definite */
    POE_ERR_ARGUMENT,     /* an argument outside its domain (unknown enum value, bad option) */
    POE_ERR_KNOTS,        /* B-spline knot vector not clamped, not non-decreasing or of the wrong length */
    POE_STATUS_COUNT
} poe_status;

/* POE_OK if the caller was compiled with the POE_MAX_JOINTS and poe_real
 * the library was built with (their struct layouts must agree); call it as
 * POE_CONFIG_CHECK() once at start-up. */
poe_status poe_config_check(int max_joints, int real_size);
#define POE_CONFIG_CHECK() poe_config_check(POE_MAX_JOINTS, (int)sizeof(poe_real))

/* A static, human-readable name of s ("ok", "null argument", ...); never NULL. */
const char *poe_status_string(poe_status s);

#endif
