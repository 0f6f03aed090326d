/* Names of the poe_status codes. */
#include "poe/status.h"

const char *poe_status_string(poe_status s)
{
    switch (s) {
    case POE_OK:            return "ok";
    case POE_ERR_NULL:      return "null argument";
    case POE_ERR_SIZE:      return "size or index out of range";
    case POE_ERR_PARENT:    return "bad parent index (parent[i] must be in -1..i-1)";
    case POE_ERR_AXIS:      return "joint screw is not a unit rotation or unit translation";
    case POE_ERR_TRANSFORM: return "transform is not a rigid motion";
    case POE_ERR_INERTIA:   return "inertia not positive semidefinite (or negative mass)";
    case POE_ERR_TRIANGLE:  return "principal moments of inertia violate the triangle inequality";
    case POE_ERR_LIMITS:    return "inconsistent joint limits";
    case POE_ERR_NONFINITE: return "non-finite value (NaN or Inf)";
    case POE_ERR_SINGULAR:  return "singular mass matrix";
    case POE_ERR_ARGUMENT:  return "argument out of its domain";
    case POE_ERR_KNOTS:     return "bad B-spline knot vector";
    case POE_STATUS_COUNT:  break;
    }
    return "unknown status";
}
