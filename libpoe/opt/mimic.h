/* mimic.h - the torques of the independent joints of a tree with mimic
 * joints (poe_opt_mimic; internal to libpoe_opt). With C = dq_tree/dq the
 * coupling (column k of an independent joint: 1 at k, the multiplier a at
 * each mimic of k), the virtual work tau' . qd = tau . C qd gives the
 * independent joints' torques tau' = C^T tau: tau'_k = tau_k + sum a
 * tau_mimic, and 0 on a mimic, in the tree's numbering. node.c applies it
 * to every torque and derivative (dtau'/dy = C^T dtau/dy) and, for the
 * curvature of phi = g . tau' = (C g) . tau, weights the tree by C g. */
#ifndef POE_OPT_MIMIC_H
#define POE_OPT_MIMIC_H

#include "poe/opt.h"

/* tau <- C^T tau (n values). */
void poei_opt_mimic_torque(const poe_opt_mimic *mc, poe_real *tau);

/* D <- C^T D for D of n rows of `columns` values (row-major). */
void poei_opt_mimic_rows_of(const poe_opt_mimic *mc, int columns, poe_real *D);

/* gt = C g (n values each): g, with a mimic's entry its master's times the
 * multiplier (0 for a mimic of a fixed joint). */
void poei_opt_mimic_weights(const poe_opt_mimic *mc, int n, const poe_real *g, poe_real *gt);

/* What poe_opt_check refuses of pb's mimic joints. */
poe_status poei_opt_mimic_check(const poe_opt_problem *pb, const char **why);

#endif
