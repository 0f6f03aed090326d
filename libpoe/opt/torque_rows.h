/* torque_rows.h - rows on the joint torques tau_j(t_k) at the check times
 * (internal to libpoe_opt): the machinery that the torque limits
 * (term_torque_rows.c) and the passive joints' zero torque
 * (term_passive_rows.c) share; each of those picks its joints and bounds. */
#ifndef POE_OPT_TORQUE_ROWS_H
#define POE_OPT_TORQUE_ROWS_H

#include "nlp.h"

/* 1 when joint j of pb has a row, with its bounds. */
typedef int (*opt_torque_row_rule)(const poe_opt_problem *pb, int j, double *lo, double *hi);

/* label: the dense check's entry (opt_dense), or NULL for none. */
poe_status poei_opt_torque_rows_create(opt_build *b, opt_torque_row_rule rule,
                                       const char *label, void **self, const char **why);
void poei_opt_torque_rows_destroy(void *self);
int poei_opt_torque_rows_count(const void *self);
poe_real poei_opt_torque_rows_time(const void *self, int r);
void poei_opt_torque_rows_bounds(const void *self, double *gl, double *gu);
void poei_opt_torque_rows_entry(const void *self, int r, int *joint, int *entry);
void poei_opt_torque_rows_columns(const void *self, const opt_view *v, int r, opt_columns *c);
poe_status poei_opt_torque_rows_values(void *self, const opt_view *v, double *g);
poe_status poei_opt_torque_rows_jacobian(void *self, const opt_view *v, const opt_structure *s,
                                         double *values);
poe_status poei_opt_torque_rows_hessian(void *self, const opt_view *v, const opt_hessian *h,
                                        int r, double lambda, double *values);
poe_status poei_opt_torque_rows_done(void *self, const opt_view *v, const opt_hessian *h,
                                     double *values);
int poei_opt_torque_rows_entries(const void *self);
poe_status poei_opt_torque_rows_dense(void *self, const opt_view *v, const poe_real *s,
                                      int count, opt_dense *out);
poe_status poei_opt_torque_rows_refine(void *self, const opt_view *v, const opt_dense *found);

/* The torques hold on the dense grid to this, relative to their limits. */
#define OPT_TORQUE_TOLERANCE 1e-4

/* The table of operations of a torque-row term named label, with its own
 * applies and create (which calls poei_opt_torque_rows_create). */
#define POEI_OPT_TORQUE_ROWS(label, applies_fn, create_fn)                                        \
    {                                                                                            \
        .name = label, .applies = applies_fn, .create = create_fn,                               \
        .destroy = poei_opt_torque_rows_destroy, .rows = poei_opt_torque_rows_count,             \
        .row_time = poei_opt_torque_rows_time, .row_bounds = poei_opt_torque_rows_bounds,        \
        .row_entry = poei_opt_torque_rows_entry,                                                 \
        .row_columns = poei_opt_torque_rows_columns, .constraints = poei_opt_torque_rows_values, \
        .jacobian = poei_opt_torque_rows_jacobian, .curvature = OPT_CURVATURE_EXACT,             \
        .row_hessian = poei_opt_torque_rows_hessian, .rows_done = poei_opt_torque_rows_done,     \
        .dense_entries = poei_opt_torque_rows_entries, .dense = poei_opt_torque_rows_dense,      \
        .refine = poei_opt_torque_rows_refine                                                    \
    }

#endif
