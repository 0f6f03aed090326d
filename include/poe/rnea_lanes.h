/* poe/rnea_lanes.h - inverse dynamics of POE_LANES states at once: the
 * recursive Newton-Euler algorithm of poe/rnea.h, data-parallel, for
 * batches of states (trajectories, sampling, the Python batch form).
 *
 * The recursions are poe_rnea's, step for step; every quantity is stored for
 * POE_LANES states side by side (a struct of arrays, [joint][component][lane])
 * and every step is a loop over the lanes, which the compiler turns into SIMD
 * instructions where the target has them (at -O3, or -O2 -ftree-vectorize).
 * The model's branches (joint kinds, the tree) are the same for all lanes.
 * The results equal poe_rnea's to rounding. On a target without SIMD it is
 * as fast as poe_rnea, not faster: use poe_rnea there. */
#ifndef POE_RNEA_LANES_H
#define POE_RNEA_LANES_H

#include "poe/model.h"

/* States per pass: 4 fills a 256-bit vector of doubles (AVX2), two of SSE2.
 * Override with -DPOE_LANES=N (1..64) when building the library and its
 * callers alike (poe_config_check does not see it). */
#ifndef POE_LANES
#define POE_LANES 4
#endif

/* The scratch of poe_rnea_lanes, owned by the caller (one per thread), like
 * poe_data: (35 POE_MAX_JOINTS + 12) POE_LANES poe_reals, about 70 KB in
 * double with the defaults. Every field is scratch. */
typedef struct poe_lanes_data {
    poe_real R[POE_MAX_JOINTS][9][POE_LANES];  /* T_{parent,i}(q): rotation, row-major */
    poe_real p[POE_MAX_JOINTS][3][POE_LANES];  /* and translation */
    poe_real V[POE_MAX_JOINTS][6][POE_LANES];  /* link twist, frame i */
    poe_real Vd[POE_MAX_JOINTS][6][POE_LANES]; /* its time derivative, gravity included */
    poe_real W[POE_MAX_JOINTS][6][POE_LANES];  /* wrench joint i transmits to link i */
    poe_real q[POE_MAX_JOINTS][POE_LANES];     /* the inputs, transposed */
    poe_real qd[POE_MAX_JOINTS][POE_LANES];
    poe_real qdd[POE_MAX_JOINTS][POE_LANES];
    poe_real tau[POE_MAX_JOINTS][POE_LANES];   /* the result, transposed */
    poe_real V0[6][POE_LANES], Vd0[6][POE_LANES]; /* the base: 0 and (0, -g) */
} poe_lanes_data;

/* tau = M(q) qdd + C(q, qd) qd + g(q) for `count` states (1..POE_LANES):
 * q, qd, qdd and tau are count x n, row-major (state r at r * n), as
 * poe_rnea's arguments one after the other. Unused lanes compute copies of
 * the last state. POE_ERR_SIZE if count is outside 1..POE_LANES;
 * POE_ERR_NONFINITE if any input or result of any state is not finite (tau
 * is written all the same). */
poe_status poe_rnea_lanes(const poe_model *m, poe_lanes_data *d, int count, const poe_real *q,
                          const poe_real *qd, const poe_real *qdd, poe_real *tau);

#endif
