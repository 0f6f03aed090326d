/* poe/poe.h - the whole public API of the poe core library.
 *
 * poe computes robot kinematics and dynamics in the product-of-exponentials
 * form of Bobrow, Martin, Sohl, Wang, Park & Kim, "Optimal Robot Motions for
 * Physical Criteria" (J. Robotic Systems, 2001): C99, libm only, no heap, no
 * global state; every function returns a poe_status. */
#ifndef POE_POE_H
#define POE_POE_H

#include "poe/config.h"
#include "poe/status.h"
#include "poe/se3.h"
#include "poe/model.h"
#include "poe/inertia.h"
#include "poe/builder.h"
#include "poe/data.h"
#include "poe/kinematics.h"
#include "poe/rnea.h"
#include "poe/rnea_lanes.h"
#include "poe/rnea_derivatives.h"
#include "poe/crba.h"
#include "poe/center_of_mass.h"
#include "poe/aba.h"
#include "poe/aba_derivatives.h"
#include "poe/cholesky.h"
#include "poe/forward_dynamics.h"
#include "poe/loops.h"
#include "poe/constrained_dynamics.h"
#include "poe/gauss.h"
#include "poe/bspline.h"
#include "poe/trajectory.h"
#include "poe/effort.h"

#endif
