/* closed.h - a closed chain of two planar 3R arms holding one object
 * (internal to libpoe_opt; see closed.c and poe_closed_chain in poe/opt.h). */
#ifndef POE_OPT_CLOSED_H
#define POE_OPT_CLOSED_H

#include "poe/opt.h"

typedef struct poe_closed poe_closed;

poe_closed *poe_closed_create(const poe_opt_problem *pb, poe_status *st, const char **why);
void poe_closed_destroy(poe_closed *c);
int poe_closed_num_variables(const poe_closed *c);
/* The variables: the object path's free control points (the internal
 * wrench is solved for, not a variable). The initial guess: a straight line. */
void poe_closed_initial(const poe_closed *c, double *x);
/* The effort J and (grad not NULL) its gradient. */
poe_status poe_closed_effort(poe_closed *c, const double *x, double *J, double *grad);
/* The reach rows (poe_closed_num_constraints of them), their bounds, their
 * values g and their Jacobian J, dense and row-major. g is scratch for
 * poe_closed_jacobian. */
int poe_closed_num_constraints(const poe_closed *c);
void poe_closed_bounds(const poe_closed *c, double *gl, double *gu);
poe_status poe_closed_constraints(poe_closed *c, const double *x, double *g);
poe_status poe_closed_jacobian(poe_closed *c, const double *x, double *g, double *J);
/* The motion at N times (see poe_opt_closed_samples). */
poe_status poe_closed_samples(poe_closed *c, const double *x, int N, const poe_real *t,
                              poe_real *q, poe_real *qd, poe_real *qdd, poe_real *tau,
                              poe_real *wrench);

#endif
