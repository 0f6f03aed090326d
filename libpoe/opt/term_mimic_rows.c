/* Mimic joints' control points (poe_opt_mimic): for each free control
 * point i of a mimic j that follows master k with multiplier a and offset
 * b, the linear row P_ij - a P_ik = b. Since the basis is a partition of
 * unity, q_j(t) = sum_i B_i(s) P_ij = a q_k(t) + b then holds at every
 * instant (and qd_j = a qd_k, qdd_j = a qdd_k), so the tree's motion obeys
 * the relation wherever the rows hold. The fixed ends follow the masters'
 * already (the caller's q_start, q_end), so only free points have rows;
 * the repeated ends share one variable, hence one row. */
#include <stdlib.h>
#include "nlp.h"

typedef struct mimic_row {
    int      point, joint, master; /* control point i, mimic j, master k */
    poe_real multiplier, offset;
} mimic_row;

typedef struct mimic_rows {
    int        count;
    mimic_row *row;
} mimic_rows;

static int applies(const poe_opt_problem *pb)
{
    return pb->mimic.count > 0;
}

static void destroy(void *self)
{
    mimic_rows *t = self;
    if (!t)
        return;
    free(t->row);
    free(t);
}

/* The rows of mimic k of the problem: one per variable of its curve. */
static void add_mimic(mimic_rows *t, const opt_view *v, const poe_opt_mimic *mc, int k)
{
    const int n = v->tr->n, j = mc->joint[k];
    int i, last = -1;
    if (mc->master[k] < 0 || v->pb->trajectory.locked[j])
        return; /* held at its start by its bounds */
    for (i = 0; i < v->tr->basis.m; ++i) {
        const int c = v->var[i * n + j];
        mimic_row *r = &t->row[t->count];
        if (c < 0 || c == last)
            continue;
        last = c;
        r->point = i;
        r->joint = j;
        r->master = mc->master[k];
        r->multiplier = mc->multiplier[k];
        r->offset = mc->offset[k];
        t->count++;
    }
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    const poe_opt_mimic *mc = &b->pb->mimic;
    mimic_rows *t = calloc(1, sizeof *t);
    int k;
    *self = t;
    if (!t || !(t->row = malloc(sizeof(mimic_row) * (size_t)(mc->count * b->v->tr->basis.m))))
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (k = 0; k < mc->count; ++k)
        add_mimic(t, b->v, mc, k);
    return POE_OK;
}

static int rows(const void *self)
{
    return ((const mimic_rows *)self)->count;
}

static void row_entry(const void *self, int r, int *joint, int *entry)
{
    *joint = ((const mimic_rows *)self)->row[r].joint;
    (void)entry;
}

static void row_bounds(const void *self, double *gl, double *gu)
{
    const mimic_rows *t = self;
    int r;
    for (r = 0; r < t->count; ++r)
        gl[r] = gu[r] = (double)t->row[r].offset;
}

/* The mimic's variable, then the master's (-1, left out, if it is fixed). */
static void row_columns(const void *self, const opt_view *v, int r, opt_columns *c)
{
    const mimic_row *m = &((const mimic_rows *)self)->row[r];
    const int n = v->tr->n;
    poei_opt_column(c, v->var[m->point * n + m->joint]);
    poei_opt_column(c, v->var[m->point * n + m->master]);
}

static poe_status constraints(void *self, const opt_view *v, double *g)
{
    const mimic_rows *t = self;
    const int n = v->tr->n;
    int r;
    for (r = 0; r < t->count; ++r) {
        const mimic_row *m = &t->row[r];
        g[r] = (double)(v->P[m->point * n + m->joint] -
                        m->multiplier * v->P[m->point * n + m->master]);
    }
    return POE_OK;
}

static poe_status jacobian(void *self, const opt_view *v, const opt_structure *s, double *values)
{
    const mimic_rows *t = self;
    const int n = v->tr->n;
    int r;
    for (r = 0; r < t->count; ++r) {
        const mimic_row *m = &t->row[r];
        const int cm = v->var[m->point * n + m->master];
        v->dense[v->var[m->point * n + m->joint]] += 1;
        if (cm >= 0)
            v->dense[cm] -= (double)m->multiplier;
        poei_opt_gather(v, s, r, values);
    }
    return POE_OK;
}

const opt_term_ops poei_opt_mimic_rows = {
    .name = "mimic rows",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    .rows = rows,
    .row_bounds = row_bounds,
    .row_entry = row_entry,
    .row_columns = row_columns,
    .constraints = constraints,
    .jacobian = jacobian,
    .curvature = OPT_CURVATURE_NONE,
};
