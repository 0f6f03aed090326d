/* poe/crba.h - the joint-space mass matrix by the composite rigid body
 * algorithm. */
#ifndef POE_CRBA_H
#define POE_CRBA_H

#include "poe/data.h"

/* M(q) (n x n, row-major, symmetric, every entry written) [kg m^2, kg m or
 * kg]. Writes d->T, d->X, d->s, d->Ic. */
poe_status poe_crba(const poe_model *m, poe_data *d, const poe_real *q, poe_real *M);

#endif
