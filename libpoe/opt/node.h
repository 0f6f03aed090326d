/* node.h - the state of a joint B-spline path at one node (internal to
 * libpoe_opt). */
#ifndef POE_OPT_NODE_H
#define POE_OPT_NODE_H

#include "poe/config.h"

/* q, qd, qdd (n values each) at a node of the curves with control points P
 * (rows of n): q = sum_r B_r P_(first + r), qd = sum_r B'_r P_(first + r) / T,
 * qdd = sum_r B''_r P_(first + r) / T^2, for the basis B = (B, B', B'')
 * (3 x (p + 1) values) of the p + 1 control points first .. first + p. With
 * B' and B'' derivatives in s = t / T, T is the duration; with derivatives
 * already in t, T = 1. */
void poei_opt_node_state(const poe_real *P, int n, int p, int first, const poe_real *B,
                         poe_real T, poe_real *q, poe_real *qd, poe_real *qdd);

#endif
