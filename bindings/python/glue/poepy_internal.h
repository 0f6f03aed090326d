/* poepy_internal.h - what the glue's files share (not read by cffi). */
#ifndef POEPY_INTERNAL_H
#define POEPY_INTERNAL_H

#include <pthread.h>
#include "poepy.h"

#ifdef POE_FLOAT
#error "the Python package works in double: build it without POE_FLOAT"
#endif

/* cffi releases the GIL during every call, so threads sharing one Model
 * would share its poe_data: each call holds the Model's mutex. The mutex
 * also guards the Model's scratch for the batch form of inverse dynamics,
 * allocated at its first use (batch.c). */
struct poepy_lock {
    pthread_mutex_t mutex;
    poe_lanes_data *lanes;
};

/* The failure code of poepy.h: status, argument, row and column (-1: none). */
long long glue_code(poe_status st, int arg, int row, int col);

/* The first non-finite value among the inputs a, b, c (b, c may be NULL)
 * of row r, n values each, as a failure code; 0 if all are finite (rows.c). */
long long glue_check_row(const double *a, const double *b, const double *c, int n, int r);

/* Rows r0..N-1 of inverse dynamics, one poe_rnea each (rows.c). */
long long glue_rnea_rows(const poe_model *m, poe_data *d, int r0, int N, const double *q,
                         const double *qd, const double *qdd, double *tau);

/* Rows 0..N-1 of inverse dynamics, POE_LANES at a time (batch.c). */
long long glue_rnea_batch(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                          const double *q, const double *qd, const double *qdd, double *tau);

#endif
