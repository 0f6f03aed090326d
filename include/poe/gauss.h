/* poe/gauss.h - Gauss-Legendre quadrature rules. */
#ifndef POE_GAUSS_H
#define POE_GAUSS_H

#include "poe/config.h"
#include "poe/status.h"

#define POE_MAX_GAUSS_POINTS 10

/* The points-point rule on [-1, 1]: *x and *w point to `points` nodes and
 * weights in static read-only storage. */
poe_status poe_gauss_legendre(int points, const poe_real **x, const poe_real **w);

#endif
