/* The trajectory optimization problem as a nonlinear program (poe/opt.h,
 * poe_nlp_*): a path and a table of terms (nlp.h), walked. The path maps x
 * to the motion; the cost is the sum of the terms' costs, the rows are the
 * terms' rows (path rows by time, then point rows), and the Jacobian is
 * the terms' blocks. Every derivative is exact; finite differences of these
 * same functions are the comparison option (solve.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "loop_wrench.h"
#include "nlp.h"

struct poe_nlp {
    poe_opt_problem     pb;
    poe_model           model; /* with the payload at the iterate's mass */
    poe_actuators       act;
    poe_effort_config   cfg;
    poe_data            d;
    opt_loop_wrench     wrench; /* with loops */
    opt_view            v;
    const opt_path_ops *path;
    void               *path_self;
    opt_term           *term;
    int                 nterms, ng, nnz;
    int                *row_term, *row_local; /* row r: its term and the term's row */
    int                *row_of, *nz_of;       /* internal row / nonzero -> the NLP's */
    int                *jstart, *jcol;        /* the terms' structures, internal order */
    int                *jrow_out, *jcol_out;  /* the NLP's structure */
    double             *gi, *ji;              /* row and Jacobian values, internal order */
    poe_real           *gP;                   /* the cost's gradient by control point */
};

int poei_opt_add_variable(opt_build *b)
{
    return b->v->nx++;
}

void poei_opt_column(opt_columns *c, int col)
{
    if (col < 0 || c->mark[col] == c->stamp)
        return;
    c->mark[col] = c->stamp;
    if (c->col)
        c->col[c->count] = col;
    ++c->count;
}

void poei_opt_gather(const opt_view *v, const opt_structure *s, int r, double *values)
{
    int z;
    for (z = s->start[r]; z < s->start[r + 1]; ++z) {
        values[z] = v->dense[s->col[z]];
        v->dense[s->col[z]] = 0;
    }
}

/* ---- set-up ---------------------------------------------------------- */

/* The row and Jacobian layout (layout_rows, layout_jacobian). */
static void free_layout(poe_nlp *nlp)
{
    free(nlp->row_term);
    free(nlp->row_local);
    free(nlp->row_of);
    free(nlp->nz_of);
    free(nlp->jstart);
    free(nlp->jcol);
    free(nlp->jrow_out);
    free(nlp->jcol_out);
    free(nlp->gi);
    free(nlp->ji);
    nlp->row_term = nlp->row_local = nlp->row_of = nlp->nz_of = NULL;
    nlp->jstart = nlp->jcol = nlp->jrow_out = nlp->jcol_out = NULL;
    nlp->gi = nlp->ji = NULL;
    nlp->ng = nlp->nnz = 0;
}

void poe_nlp_destroy(poe_nlp *nlp)
{
    int t;
    if (!nlp)
        return;
    for (t = 0; t < nlp->nterms; ++t)
        if (nlp->term[t].ops->destroy)
            nlp->term[t].ops->destroy(nlp->term[t].self);
    if (nlp->path)
        nlp->path->destroy(nlp->path_self);
    free(nlp->term);
    free_layout(nlp);
    free(nlp->gP);
    free(nlp->v.dense);
    poei_opt_loop_wrench_free(&nlp->wrench);
    free(nlp);
}

/* The torque model and the view before the path and the terms. */
static void init_view(poe_nlp *nlp, const poe_opt_problem *pb)
{
    nlp->pb = *pb;
    nlp->model = *pb->model;
    nlp->act.armature = nlp->pb.drives.armature;
    nlp->act.viscous = nlp->pb.drives.viscous;
    nlp->act.coulomb = nlp->pb.drives.coulomb;
    nlp->act.eps = pb->drives.coulomb_speed;
    nlp->cfg.points = pb->cost.quadrature_points;
    nlp->cfg.weight = nlp->pb.cost.weights;
    nlp->cfg.actuators = pb->drives.enabled ? &nlp->act : NULL;
    nlp->v.pb = &nlp->pb;
    nlp->v.model = &nlp->model;
    nlp->v.cfg = &nlp->cfg;
    nlp->v.d = &nlp->d;
    nlp->v.T = pb->trajectory.duration;
    nlp->v.ixT = nlp->v.ixm = -1;
}

/* The path, then the terms of its table that apply. */
static poe_status create_parts(poe_nlp *nlp, const char **why)
{
    opt_build b;
    const opt_term_ops *const *ops;
    poe_status st;
    int count = 0;
    b.pb = &nlp->pb;
    b.v = &nlp->v;
    b.model = &nlp->model;
    b.cfg = &nlp->cfg;
    nlp->path = poei_opt_path_of(&nlp->pb);
    b.path = NULL;
    if ((st = nlp->path->create(&b, &nlp->path_self, why)) != POE_OK)
        return st;
    b.path = nlp->path_self;
    for (ops = nlp->path->terms; *ops; ++ops)
        ++count;
    if (!(nlp->term = calloc((size_t)count, sizeof *nlp->term)))
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (ops = nlp->path->terms; *ops; ++ops) {
        opt_term *t = &nlp->term[nlp->nterms];
        if (!(*ops)->applies(&nlp->pb))
            continue;
        t->ops = *ops;
        ++nlp->nterms;
        if ((*ops)->create && (st = (*ops)->create(&b, &t->self, why)) != POE_OK)
            return st;
    }
    return POE_OK;
}

/* A row's place in the NLP's order: path rows by time, then point rows. */
typedef struct row_key {
    int      point; /* 1: a point row */
    poe_real s;     /* a path row's time */
    int      term, local;
} row_key;

static int compare_rows(const void *a, const void *b)
{
    const row_key *x = a, *y = b;
    if (x->point != y->point)
        return x->point - y->point;
    if (!x->point && x->s != y->s)
        return x->s < y->s ? -1 : 1;
    if (x->term != y->term)
        return x->term - y->term;
    return x->local - y->local;
}

/* The rows: each term's count and offset, and the NLP's order. */
static poe_status layout_rows(poe_nlp *nlp)
{
    row_key *key;
    int t, r, i;
    for (t = 0; t < nlp->nterms; ++t) {
        opt_term *tm = &nlp->term[t];
        tm->rows = tm->ops->rows ? tm->ops->rows(tm->self) : 0;
        tm->row_offset = nlp->ng;
        nlp->ng += tm->rows;
    }
    key = malloc(sizeof *key * (size_t)(nlp->ng + 1));
    nlp->row_term = malloc(sizeof(int) * (size_t)(nlp->ng + 1));
    nlp->row_local = malloc(sizeof(int) * (size_t)(nlp->ng + 1));
    nlp->row_of = malloc(sizeof(int) * (size_t)(nlp->ng + 1));
    nlp->gi = malloc(sizeof(double) * (size_t)(nlp->ng + 1));
    nlp->jstart = malloc(sizeof(int) * (size_t)(nlp->ng + 1));
    if (!key || !nlp->row_term || !nlp->row_local || !nlp->row_of || !nlp->gi || !nlp->jstart) {
        free(key);
        return POE_ERR_SIZE;
    }
    for (t = 0; t < nlp->nterms; ++t)
        for (r = 0; r < nlp->term[t].rows; ++r) {
            const opt_term_ops *ops = nlp->term[t].ops;
            i = nlp->term[t].row_offset + r;
            key[i].point = ops->row_time == NULL;
            key[i].s = ops->row_time ? ops->row_time(nlp->term[t].self, r) : 0;
            key[i].term = t;
            key[i].local = r;
        }
    qsort(key, (size_t)nlp->ng, sizeof *key, compare_rows);
    for (i = 0; i < nlp->ng; ++i) {
        const opt_term *tm = &nlp->term[key[i].term];
        nlp->row_term[i] = key[i].term;
        nlp->row_local[i] = key[i].local;
        nlp->row_of[tm->row_offset + key[i].local] = i;
    }
    free(key);
    return POE_OK;
}

/* Every term's row columns, by its rows (col NULL: count only). */
static void list_columns(poe_nlp *nlp, int *mark)
{
    opt_columns c;
    int t, r, i;
    c.col = nlp->jcol;
    c.count = 0;
    c.mark = mark;
    for (t = 0; t < nlp->nterms; ++t) {
        opt_term *tm = &nlp->term[t];
        tm->nz_offset = c.count;
        for (r = 0; r < tm->rows; ++r) {
            i = tm->row_offset + r;
            nlp->jstart[i] = c.count;
            c.stamp = i + 1;
            tm->ops->row_columns(tm->self, &nlp->v, r, &c);
        }
        tm->jac.start = nlp->jstart + tm->row_offset;
        tm->jac.col = nlp->jcol;
    }
    nlp->jstart[nlp->ng] = c.count;
    nlp->nnz = c.count;
}

/* The Jacobian's structure: the terms' (internal order), then the NLP's,
 * row by row in its order. */
static poe_status layout_jacobian(poe_nlp *nlp)
{
    int *mark = calloc((size_t)nlp->v.nx + 1, sizeof(int));
    int r, z, k = 0;
    if (!mark)
        return POE_ERR_SIZE;
    list_columns(nlp, mark);
    nlp->jcol = malloc(sizeof(int) * (size_t)(nlp->nnz + 1));
    nlp->nz_of = malloc(sizeof(int) * (size_t)(nlp->nnz + 1));
    nlp->jrow_out = malloc(sizeof(int) * (size_t)(nlp->nnz + 1));
    nlp->jcol_out = malloc(sizeof(int) * (size_t)(nlp->nnz + 1));
    nlp->ji = malloc(sizeof(double) * (size_t)(nlp->nnz + 1));
    if (!nlp->jcol || !nlp->nz_of || !nlp->jrow_out || !nlp->jcol_out || !nlp->ji) {
        free(mark);
        return POE_ERR_SIZE;
    }
    memset(mark, 0, sizeof(int) * (size_t)nlp->v.nx);
    list_columns(nlp, mark);
    free(mark);
    for (r = 0; r < nlp->ng; ++r) {
        const opt_term *tm = &nlp->term[nlp->row_term[r]];
        const int i = tm->row_offset + nlp->row_local[r];
        for (z = nlp->jstart[i]; z < nlp->jstart[i + 1]; ++z) {
            nlp->nz_of[z] = k;
            nlp->jrow_out[k] = r;
            nlp->jcol_out[k++] = nlp->jcol[z];
        }
    }
    return POE_OK;
}

poe_nlp *poe_nlp_create(const poe_opt_problem *pb, poe_status *status, const char **why)
{
    const char *dummy;
    poe_status st;
    poe_nlp *nlp;
    if (!why)
        why = &dummy;
    if (!status)
        status = &st;
    if ((*status = poe_opt_check(pb, why)) != POE_OK)
        return NULL;
    if (!(nlp = calloc(1, sizeof *nlp))) {
        *why = "out of memory";
        *status = POE_ERR_SIZE;
        return NULL;
    }
    init_view(nlp, pb);
    if (pb->loops.count > 0) {
        nlp->v.wrench = &nlp->wrench;
        if ((*status = poei_opt_loop_wrench_init(&nlp->wrench, &nlp->pb)) != POE_OK)
            *why = "out of memory";
    }
    if (*status == POE_OK && (*status = create_parts(nlp, why)) == POE_OK) {
        const size_t m = (size_t)(nlp->v.tr->basis.m * nlp->v.tr->n);
        nlp->v.dense = calloc((size_t)nlp->v.nx + 1, sizeof(double));
        nlp->gP = malloc(sizeof(poe_real) * m);
        *status = nlp->v.dense && nlp->gP ? layout_rows(nlp) : POE_ERR_SIZE;
        if (*status == POE_OK)
            *status = layout_jacobian(nlp);
        if (*status != POE_OK)
            *why = "out of memory";
    }
    if (*status != POE_OK) {
        poe_nlp_destroy(nlp);
        return NULL;
    }
    return nlp;
}

poe_status poei_opt_nlp_relayout(poe_nlp *nlp)
{
    poe_status st;
    free_layout(nlp);
    if ((st = layout_rows(nlp)) != POE_OK)
        return st;
    return layout_jacobian(nlp);
}

int poei_opt_nlp_row_number(const poe_nlp *nlp, int t, int local)
{
    return nlp->row_of[nlp->term[t].row_offset + local];
}

int poe_nlp_num_variables(const poe_nlp *nlp) { return nlp ? nlp->v.nx : 0; }
int poe_nlp_num_constraints(const poe_nlp *nlp) { return nlp ? nlp->ng : 0; }
int poe_nlp_jacobian_nonzeros(const poe_nlp *nlp) { return nlp ? nlp->nnz : 0; }

poe_status poe_nlp_row_info(const poe_nlp *nlp, int r, const char **term, int *joint,
                            int *entry, poe_real *s)
{
    const opt_term *t;
    int local;
    if (!nlp || !term || !joint || !entry || !s)
        return POE_ERR_NULL;
    if (!(t = poei_opt_nlp_row(nlp, r, &local)))
        return POE_ERR_SIZE;
    *term = t->ops->name;
    *joint = *entry = -1;
    if (t->ops->row_entry)
        t->ops->row_entry(t->self, local, joint, entry);
    *s = t->ops->row_time ? t->ops->row_time(t->self, local) : -1;
    return POE_OK;
}

poe_status poe_nlp_bounds(const poe_nlp *nlp, double *xl, double *xu, double *gl, double *gu)
{
    double *lo, *hi;
    int t, i;
    if (!nlp || !xl || !xu || (nlp->ng && (!gl || !gu)))
        return POE_ERR_NULL;
    lo = malloc(sizeof(double) * (size_t)(nlp->ng + 1));
    hi = malloc(sizeof(double) * (size_t)(nlp->ng + 1));
    if (!lo || !hi) {
        free(lo);
        free(hi);
        return POE_ERR_SIZE;
    }
    nlp->path->bounds(nlp->path_self, xl, xu);
    for (t = 0; t < nlp->nterms; ++t) {
        const opt_term *tm = &nlp->term[t];
        if (tm->ops->bounds)
            tm->ops->bounds(tm->self, &nlp->v, xl, xu);
        if (tm->rows)
            tm->ops->row_bounds(tm->self, lo + tm->row_offset, hi + tm->row_offset);
    }
    for (i = 0; i < nlp->ng; ++i) {
        gl[nlp->row_of[i]] = lo[i];
        gu[nlp->row_of[i]] = hi[i];
    }
    free(lo);
    free(hi);
    return POE_OK;
}

poe_status poe_nlp_initial(const poe_nlp *nlp, double *x)
{
    int t;
    if (!nlp || !x)
        return POE_ERR_NULL;
    nlp->path->initial(nlp->path_self, x);
    for (t = 0; t < nlp->nterms; ++t)
        if (nlp->term[t].ops->initial)
            nlp->term[t].ops->initial(nlp->term[t].self, &nlp->v, x);
    return POE_OK;
}

/* ---- evaluation ------------------------------------------------------- */

/* The motion at x into the view: the path's, then the terms' variables. */
static poe_status unpack(poe_nlp *nlp, const double *x)
{
    poe_status st;
    int j, t;
    for (j = 0; j < nlp->v.nx; ++j)
        if (!isfinite(x[j]))
            return POE_ERR_NONFINITE;
    nlp->v.x = x;
    if ((st = nlp->path->unpack(nlp->path_self, x, &nlp->v)) != POE_OK)
        return st;
    for (t = 0; t < nlp->nterms; ++t)
        if (nlp->term[t].ops->unpack &&
            (st = nlp->term[t].ops->unpack(nlp->term[t].self, x, &nlp->v)) != POE_OK)
            return st;
    return POE_OK;
}

/* The cost of terms t0 .. t1 - 1 and (grad not NULL) its gradient. */
static poe_status cost_of(poe_nlp *nlp, int t0, int t1, const double *x, double *f,
                          double *grad)
{
    poe_status st;
    int t, j;
    if ((st = unpack(nlp, x)) != POE_OK)
        return st;
    *f = 0;
    if (grad) {
        memset(grad, 0, sizeof(double) * (size_t)nlp->v.nx);
        for (j = 0; j < nlp->v.tr->basis.m * nlp->v.tr->n; ++j)
            nlp->gP[j] = 0;
    }
    for (t = t0; t < t1; ++t) {
        const opt_term *tm = &nlp->term[t];
        if (tm->ops->cost &&
            (st = tm->ops->cost(tm->self, &nlp->v, f, grad ? nlp->gP : NULL, grad)) != POE_OK)
            return st;
    }
    if (grad && nlp->path->pullback)
        nlp->path->pullback(nlp->path_self, nlp->gP, grad);
    return isfinite(*f) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_nlp_cost(poe_nlp *nlp, const double *x, double *f, double *grad)
{
    if (!nlp || !x || !f)
        return POE_ERR_NULL;
    return cost_of(nlp, 0, nlp->nterms, x, f, grad);
}

poe_status poei_opt_nlp_term_cost(poe_nlp *nlp, int t, const double *x, double *f, double *grad)
{
    return cost_of(nlp, t, t + 1, x, f, grad);
}

poe_status poe_nlp_effort(poe_nlp *nlp, const double *x, double *J)
{
    poe_status st;
    int t;
    if (!nlp || !x || !J)
        return POE_ERR_NULL;
    if ((st = unpack(nlp, x)) != POE_OK)
        return st;
    *J = 0;
    for (t = 0; t < nlp->nterms; ++t)
        if (nlp->term[t].ops->effort &&
            (st = nlp->term[t].ops->effort(nlp->term[t].self, &nlp->v, J)) != POE_OK)
            return st;
    return POE_OK;
}

poe_status poe_nlp_constraints(poe_nlp *nlp, const double *x, double *g)
{
    poe_status st;
    int t, i;
    if (!nlp || !x || (nlp->ng && !g))
        return POE_ERR_NULL;
    if (nlp->ng == 0)
        return POE_OK;
    if ((st = unpack(nlp, x)) != POE_OK)
        return st;
    for (t = 0; t < nlp->nterms; ++t) {
        const opt_term *tm = &nlp->term[t];
        if (tm->rows &&
            (st = tm->ops->constraints(tm->self, &nlp->v, nlp->gi + tm->row_offset)) != POE_OK)
            return st;
    }
    for (i = 0; i < nlp->ng; ++i)
        g[nlp->row_of[i]] = nlp->gi[i];
    return POE_OK;
}

poe_status poe_nlp_jacobian_structure(const poe_nlp *nlp, int *row, int *col)
{
    if (!nlp || (nlp->nnz && (!row || !col)))
        return POE_ERR_NULL;
    memcpy(row, nlp->jrow_out, sizeof(int) * (size_t)nlp->nnz);
    memcpy(col, nlp->jcol_out, sizeof(int) * (size_t)nlp->nnz);
    return POE_OK;
}

poe_status poe_nlp_jacobian(poe_nlp *nlp, const double *x, double *values)
{
    poe_status st;
    int t, z;
    if (!nlp || !x || (nlp->nnz && !values))
        return POE_ERR_NULL;
    if (nlp->ng == 0)
        return POE_OK;
    if ((st = unpack(nlp, x)) != POE_OK)
        return st;
    for (t = 0; t < nlp->nterms; ++t) {
        const opt_term *tm = &nlp->term[t];
        if (tm->rows && (st = tm->ops->jacobian(tm->self, &nlp->v, &tm->jac, nlp->ji)) != POE_OK)
            return st;
    }
    for (z = 0; z < nlp->nnz; ++z) {
        values[nlp->nz_of[z]] = nlp->ji[z];
        if (!isfinite(nlp->ji[z]))
            return POE_ERR_NONFINITE;
    }
    return POE_OK;
}

/* ---- the parts, for hessian.c, the paths and the tests ---------------- */

void poei_opt_nlp_view_of(poe_nlp *nlp, opt_view *v)
{
    *v = nlp->v;
}

poe_status poei_opt_nlp_view(poe_nlp *nlp, const double *x, opt_view *v)
{
    const poe_status st = unpack(nlp, x);
    *v = nlp->v;
    return st;
}

poe_status poei_opt_nlp_solution(const poe_opt_problem *pb, const poe_real *x, poe_nlp **nlp,
                                 double **xd, opt_view *v)
{
    poe_status st;
    int k;
    *xd = NULL;
    if (!(*nlp = poe_nlp_create(pb, &st, NULL)))
        return st;
    if (!(*xd = malloc(sizeof(double) * (size_t)((*nlp)->v.nx + 1))))
        return POE_ERR_SIZE;
    for (k = 0; k < (*nlp)->v.nx; ++k)
        (*xd)[k] = (double)x[k];
    return poei_opt_nlp_view(*nlp, *xd, v);
}

const opt_term *poei_opt_nlp_terms(const poe_nlp *nlp, int *count)
{
    *count = nlp->nterms;
    return nlp->term;
}

const opt_term *poei_opt_nlp_row(const poe_nlp *nlp, int r, int *local)
{
    if (r < 0 || r >= nlp->ng)
        return NULL;
    *local = nlp->row_local[r];
    return &nlp->term[nlp->row_term[r]];
}

void *poei_opt_nlp_path(const poe_nlp *nlp, const opt_path_ops *ops)
{
    return nlp->path == ops ? nlp->path_self : NULL;
}

const char *poei_opt_nlp_initial_hint(const poe_nlp *nlp)
{
    return nlp->path->initial_hint;
}

const char *poei_opt_nlp_no_hessian(const poe_nlp *nlp)
{
    return nlp->path->no_hessian;
}
