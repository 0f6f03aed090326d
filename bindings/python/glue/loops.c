/* The loops over N states of poepy.h for closed chains (poe/loops.h), one
 * core call per state, under the Model's lock. */
#include <stdlib.h>
#include "poepy_internal.h"

typedef enum { CONSTRAINED_FD, LOOP_ERROR, LOOP_JACOBIAN } loop_algorithm;

typedef struct loop_io {
    const poe_loop *loops;
    int count, rows; /* loops, and their held rows */
    const double *q, *qd, *tau;
    double alpha, beta;
    double *out[2];
} loop_io;

/* Row r of algorithm a; ld is the scratch of the constrained dynamics. */
static poe_status loop_row(loop_algorithm a, const poe_model *m, poe_data *d,
                           poe_loop_data *ld, const loop_io *x, int r)
{
    const size_t n = (size_t)m->n, o = (size_t)r * n, k = (size_t)x->rows;
    switch (a) {
    case CONSTRAINED_FD:
        return poe_constrained_forward_dynamics(m, d, ld, x->loops, x->count, x->q + o, x->qd + o,
                                                x->tau + o, x->alpha, x->beta, x->out[0] + o,
                                                x->out[1] + (size_t)r * 6 * (size_t)x->count);
    case LOOP_ERROR:
        return poe_loop_error(m, d, x->loops, x->count, x->q + o, x->out[0] + (size_t)r * k,
                              x->out[1] ? x->out[1] + (size_t)r * k * n : NULL);
    case LOOP_JACOBIAN:
        return poe_loop_jacobian(m, d, x->loops, x->count, x->q + o, x->out[0] + (size_t)r * k * n);
    }
    return POE_ERR_ARGUMENT;
}

/* Rows 0..N-1 of algorithm a under the lock, each checked, then one core call. */
static long long loop_rows(poepy_lock *l, loop_algorithm a, const poe_model *m, poe_data *d,
                           loop_io *x, int N)
{
    poe_loop_data *ld = NULL;
    long long code = 0;
    poe_status st = poe_loops_check(m, x->loops, x->count, &x->rows);
    int r;
    if (st != POE_OK)
        return glue_code(st, -1, -1, -1);
    if (a == CONSTRAINED_FD && !(ld = malloc(sizeof *ld)))
        return glue_code(POE_ERR_NULL, -1, -1, -1);
    pthread_mutex_lock(&l->mutex);
    for (r = 0; r < N && !code; ++r) {
        if ((code = glue_check_row(x->q, x->qd, x->tau, m->n, r)) == 0 &&
            (st = loop_row(a, m, d, ld, x, r)) != POE_OK)
            code = glue_code(st, -1, r, -1);
    }
    pthread_mutex_unlock(&l->mutex);
    free(ld);
    return code;
}

long long poepy_constrained_fd(poepy_lock *l, const poe_model *m, poe_data *d,
                               const poe_loop *loops, int count, int N, const double *q,
                               const double *qd, const double *tau, double alpha, double beta,
                               double *qdd, double *w)
{
    loop_io x = {loops, count, 0, q, qd, tau, alpha, beta, {qdd, w}};
    return loop_rows(l, CONSTRAINED_FD, m, d, &x, N);
}

long long poepy_loop_error(poepy_lock *l, const poe_model *m, poe_data *d, const poe_loop *loops,
                           int count, int N, const double *q, double *e, double *dedq)
{
    loop_io x = {loops, count, 0, q, NULL, NULL, 0, 0, {e, dedq}};
    return loop_rows(l, LOOP_ERROR, m, d, &x, N);
}

long long poepy_loop_jacobian(poepy_lock *l, const poe_model *m, poe_data *d,
                              const poe_loop *loops, int count, int N, const double *q,
                              double *J)
{
    loop_io x = {loops, count, 0, q, NULL, NULL, 0, 0, {J, NULL}};
    return loop_rows(l, LOOP_JACOBIAN, m, d, &x, N);
}
