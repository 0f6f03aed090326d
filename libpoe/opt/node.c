/* The state of a B-spline path at a node (node.h). */
#include "node.h"

void poei_opt_node_state(const poe_real *P, int n, int p, int first, const poe_real *B,
                         poe_real T, poe_real *q, poe_real *qd, poe_real *qdd)
{
    int j, r;
    for (j = 0; j < n; ++j) {
        poe_real s0 = 0, s1 = 0, s2 = 0;
        for (r = 0; r <= p; ++r) {
            const poe_real x = P[(first + r) * n + j];
            s0 += B[r] * x;
            s1 += B[p + 1 + r] * x;
            s2 += B[2 * (p + 1) + r] * x;
        }
        q[j] = s0;
        qd[j] = s1 / T;
        qdd[j] = s2 / (T * T);
    }
}
