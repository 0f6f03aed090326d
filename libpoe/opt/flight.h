/* flight.h - passive joints integrated instead of constrained (internal to
 * libpoe_opt; see flight.c). */
#ifndef POE_OPT_FLIGHT_H
#define POE_OPT_FLIGHT_H

#include "poe/opt.h"

/* What one integration needs; the arrays are the caller's (nlp.c). */
typedef struct poe_flight {
    const poe_model      *m;      /* passive flags: m->passive */
    const poe_trajectory *tr;     /* the B-spline paths (used for the actuated joints) */
    poe_data             *d;
    const poe_real       *weight; /* w_j of J over the actuated joints */
    const poe_real       *q0, *qd0; /* initial state (the passive entries are used) */
    int                   steps;  /* RK4 steps over [0, T] */
    int                   nx;     /* variables (the trajectory's; a P entry maps to
                                     poe_trajectory_variable_index) */
    double               *work;   /* poe_flight_work_size(n, nx) doubles */
} poe_flight;

/* Doubles of scratch poe_flight_run needs. */
size_t poe_flight_work_size(int n, int nx);

/* Integrates over [0, T] with control points P: J (the effort of the
 * actuated joints, integrated with the passive state), qT (n values: the
 * configuration at T). With dJ_dx (nx) and dqT_dx (n x nx, row-major) not
 * NULL, also their exact derivatives with respect to the variables (those
 * of the discrete RK4 recursion). With samples not NULL (steps + 1 rows of
 * n each in q, qd, qdd, tau), the state at every grid time k T / steps. */
typedef struct poe_flight_samples {
    poe_real *q, *qd, *qdd, *tau;
} poe_flight_samples;

poe_status poe_flight_run(const poe_flight *f, const poe_real *P, poe_real T, poe_real *J,
                          poe_real *qT, double *dJ_dx, double *dqT_dx,
                          const poe_flight_samples *samples);

#endif
