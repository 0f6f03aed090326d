/* poe/config.h - compile-time configuration: scalar type and size limits.
 *
 * poe_real is double by default; build with -DPOE_FLOAT (make FLOAT=1) for
 * float. POE_MAX_JOINTS sizes every fixed array in poe_model and poe_data;
 * override it with -DPOE_MAX_JOINTS=N (the caller's storage grows linearly,
 * the mass-matrix outputs quadratically, with N). */
#ifndef POE_CONFIG_H
#define POE_CONFIG_H

#ifndef POE_MAX_JOINTS
#define POE_MAX_JOINTS 64
#endif

/* Control points of one B-spline curve (poe/bspline.h): 256 holds the five
 * levels of a refinement by knot insertion from 18 (18, 33, 63, 123, 243). */
#ifndef POE_MAX_CONTROL_POINTS
#define POE_MAX_CONTROL_POINTS 256
#endif

/* Bodies of a model under construction: links plus frames attached by fixed
 * joints (see poe/builder.h). */
#ifndef POE_MAX_BODIES
#define POE_MAX_BODIES (2 * POE_MAX_JOINTS)
#endif

#ifdef POE_FLOAT
typedef float poe_real;
#else
typedef double poe_real;
#endif

#endif
