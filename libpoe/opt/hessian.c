/* Hessians of the NLP's Lagrangian L = obj_factor f + sum_r lambda_r g_r
 * (poe/opt.h, poe_nlp_hessian_values): the terms' (nlp.h) assembled on the
 * band of the joint B-splines, Gauss-Newton's or Newton's for the effort,
 * safeguarded.
 *
 * Structure. The variables map to control points by selection (repeated
 * ends share a variable), so a term's local matrix H_z over a node's local
 * variables z adds E^T H_z E: its entries are summed into the variable pairs
 * they map to (poei_opt_hessian_scatter). A node touches the p + 1 control
 * points of its span, which gives the band: control points less than
 * degree + 1 apart, and T and the payload mass with everything.
 *
 * Safeguard (second_order 2): far from a minimum the cost's Hessian is
 * indefinite, and Ipopt adds delta I until it is not, which shrinks its
 * steps to gradient steps; so at an iterate where the cost's Hessian so
 * assembled is not positive definite (a dense Cholesky over the variables
 * inside their bounds at the iterate, the reduced Hessian, up to
 * POE_HESSIAN_CHECK_MAX of them) its Gauss-Newton matrix, positive
 * semidefinite, stands in for it: Gauss-Newton far from the solution,
 * Newton near it, where a strict minimum's Hessian is positive definite.
 * And as in the hybrid of Fletcher & Xu (Hybrid methods for nonlinear least
 * squares, IMA J. Numer. Anal. 7, 1987), while the cost falls by a fifth or
 * more from one iterate to the next, Gauss-Newton's matrix is used without
 * computing the curvature at all. The rows' curvature is added after,
 * unchecked. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "dense.h"
#include "nlp.h"

#define POE_HESSIAN_CHECK_MAX 200 /* variables; above, Newton's Hessian unchecked */

struct poe_nlp_hessian {
    poe_nlp *nlp;
    int second_order;          /* 0: Gauss-Newton; 1: Newton; 2: safeguarded Newton */
    int n, p, m, nx, nxt, ixT, ixm, nnz;
    const int *var;            /* the view's: control point (i, j) -> variable, -1: fixed */
    int *start;     /* column c's entries begin at start[c] (nx + 1 values) */
    int *hi;        /* the last trajectory row of column c < nxt */
    double *sv, *tv;           /* the residual curvature's values and the whole Hessian's */
    double *dense;             /* the positive definiteness check (free x free), or NULL */
    double *xl, *xu;           /* second_order: the variables' bounds */
    int *free_index;           /* the check's: a variable's index among those checked, or -1 */
    int nfree, newton, gauss_newton; /* not fixed by their bounds; iterates that got each */
    int have_cost;             /* safeguarded: the cost at the last iterate, */
    double cost;
};

/* Rows of column c that are trajectory variables. */
static int trajectory_rows(const poe_nlp_hessian *h, int c)
{
    return c < h->nxt ? h->hi[c] - c + 1 : 0;
}

static int position(const poe_nlp_hessian *h, int r, int c)
{
    if (r < c) {
        const int t = r;
        r = c;
        c = t;
    }
    if (r < h->nxt)
        return h->start[c] + r - c;
    if (r == h->ixT)
        return h->start[c] + trajectory_rows(h, c);
    return h->start[c] + trajectory_rows(h, c) + (h->ixT >= c);
}

int poei_opt_hessian_position(const opt_hessian *h, int r, int c)
{
    return position(h, r, c);
}

/* The variable of local column a of the span starting at control point
 * first: (r, l) = (a / n, a % n), then T, then the mass. */
static int local_variable(const poe_nlp_hessian *h, int first, int a)
{
    const int np = (h->p + 1) * h->n;
    if (a < np)
        return h->var[(first + a / h->n) * h->n + a % h->n];
    return a == np && h->ixT >= 0 ? h->ixT : h->ixm;
}

void poei_opt_hessian_scatter(const opt_hessian *h, const double *H, int first, double scale,
                              double *values)
{
    const int nc = (h->p + 1) * h->n + (h->ixT >= 0) + (h->ixm >= 0);
    int a, b;
    for (a = 0; a < nc; ++a) {
        const int va = local_variable(h, first, a);
        if (va < 0)
            continue;
        for (b = 0; b < nc; ++b) {
            const int vb = local_variable(h, first, b);
            if (vb >= 0 && vb <= va)
                values[position(h, va, vb)] += scale * H[a * nc + b];
        }
    }
}

int poe_nlp_hessian_complete(const poe_nlp *nlp)
{
    const opt_term *term;
    int t, count;
    if (!nlp || poei_opt_nlp_no_hessian(nlp))
        return 0;
    term = poei_opt_nlp_terms(nlp, &count);
    for (t = 0; t < count; ++t)
        if (term[t].ops->curvature == OPT_CURVATURE_LEFT_OUT)
            return 0;
    return 1;
}

void poe_nlp_hessian_destroy(poe_nlp_hessian *h)
{
    if (!h)
        return;
    free(h->start);
    free(h->hi);
    free(h->sv);
    free(h->tv);
    free(h->dense);
    free(h->free_index);
    free(h->xl);
    free(h->xu);
    free(h);
}

/* The band: column c couples with the rows whose control points are within
 * p of its own (they share a span), then with T and the mass. */
static poe_status band(poe_nlp_hessian *h)
{
    const int rows = h->nxt / h->n; /* rows of x that are control points */
    int *cpmin = malloc(sizeof(int) * (size_t)(rows + 1));
    int *cpmax = malloc(sizeof(int) * (size_t)(rows + 1));
    int i, j, c, s;
    if (!cpmin || !cpmax) {
        free(cpmin);
        free(cpmax);
        return POE_ERR_SIZE;
    }
    /* the control points each row of x stands for: a range, since the
     * variable order follows the control points */
    for (s = 0; s < rows; ++s) {
        cpmin[s] = h->m;
        cpmax[s] = -1;
    }
    for (i = 0; i < h->m; ++i)
        for (j = 0; j < h->n; ++j)
            if ((c = h->var[i * h->n + j]) >= 0) {
                s = c / h->n;
                cpmin[s] = cpmin[s] < i ? cpmin[s] : i;
                cpmax[s] = cpmax[s] > i ? cpmax[s] : i;
            }
    h->nnz = 0;
    for (c = 0; c < h->nx; ++c) {
        if (c < h->nxt) {
            int last = c / h->n;
            while (last + 1 < rows && cpmin[last + 1] <= cpmax[c / h->n] + h->p)
                ++last;
            h->hi[c] = (last + 1) * h->n - 1;
        }
        h->start[c] = h->nnz;
        h->nnz += trajectory_rows(h, c) + (h->ixT >= c) + (h->ixm >= c);
    }
    h->start[h->nx] = h->nnz;
    free(cpmin);
    free(cpmax);
    return POE_OK;
}

/* Newton's scratch: the curvature's values, the bounds, and the dense
 * matrix of the positive definiteness check. */
static poe_status second_order_scratch(poe_nlp_hessian *h)
{
    const int ng = poe_nlp_num_constraints(h->nlp);
    double *gl = malloc(sizeof(double) * (size_t)(ng + 1));
    double *gu = malloc(sizeof(double) * (size_t)(ng + 1));
    poe_status st = POE_ERR_SIZE;
    int c;
    h->xl = malloc(sizeof(double) * (size_t)h->nx);
    h->xu = malloc(sizeof(double) * (size_t)h->nx);
    h->sv = malloc(sizeof(double) * (size_t)(h->nnz + 1));
    h->tv = malloc(sizeof(double) * (size_t)(h->nnz + 1));
    h->free_index = malloc(sizeof(int) * (size_t)h->nx);
    if (gl && gu && h->xl && h->xu && h->sv && h->tv && h->free_index)
        st = poe_nlp_bounds(h->nlp, h->xl, h->xu, gl, gu);
    free(gl);
    free(gu);
    if (st != POE_OK)
        return st;
    for (c = 0; c < h->nx; ++c)
        h->nfree += h->xl[c] < h->xu[c];
    if (h->second_order == 2 && h->nfree <= POE_HESSIAN_CHECK_MAX &&
        !(h->dense = malloc(sizeof(double) * (size_t)(h->nfree * h->nfree + 1))))
        return POE_ERR_SIZE;
    return POE_OK;
}

/* NULL with *status and *why set. */
static poe_nlp_hessian *refused(poe_nlp_hessian *h, poe_status *status, const char **why,
                                poe_status st, const char *reason)
{
    poe_nlp_hessian_destroy(h);
    *status = st;
    *why = reason;
    return NULL;
}

poe_nlp_hessian *poe_nlp_hessian_create(poe_nlp *nlp, int second_order, poe_status *status,
                                        const char **why)
{
    const char *dummy;
    poe_status st;
    opt_view v;
    poe_nlp_hessian *h;
    if (!why)
        why = &dummy;
    if (!status)
        status = &st;
    *why = "";
    if (!nlp)
        return refused(NULL, status, why, POE_ERR_NULL, "no NLP");
    if (poei_opt_nlp_no_hessian(nlp))
        return refused(NULL, status, why, POE_ERR_ARGUMENT, poei_opt_nlp_no_hessian(nlp));
    if (second_order < 0 || second_order > 2)
        return refused(NULL, status, why, POE_ERR_ARGUMENT, "second_order must be 0, 1 or 2");
    if (!(h = calloc(1, sizeof *h)))
        return refused(NULL, status, why, POE_ERR_SIZE, "out of memory");
    poei_opt_nlp_view_of(nlp, &v);
    if (v.wrench)
        return refused(h, status, why, POE_ERR_ARGUMENT,
                       "with loops, Newton's and Gauss-Newton's Hessians are not available (the "
                       "cut wrenches' curvature is not computed): use hessian = \"auto\" or "
                       "\"limited-memory\"");
    h->nlp = nlp;
    h->second_order = second_order;
    h->n = v.tr->n;
    h->p = v.tr->basis.degree;
    h->m = v.tr->basis.m;
    h->nx = v.nx;
    h->nxt = v.nxt;
    h->ixT = v.ixT;
    h->ixm = v.ixm;
    h->var = v.var;
    h->start = malloc(sizeof(int) * (size_t)(h->nx + 1));
    h->hi = malloc(sizeof(int) * (size_t)(h->nxt + 1));
    if (!h->start || !h->hi || band(h) != POE_OK)
        return refused(h, status, why, POE_ERR_SIZE, "out of memory");
    if (h->second_order && (st = second_order_scratch(h)) != POE_OK)
        return refused(h, status, why, st, st == POE_ERR_SIZE ? "out of memory"
                                                              : "the NLP's bounds");
    *status = POE_OK;
    return h;
}

int poe_nlp_hessian_nonzeros(const poe_nlp_hessian *h)
{
    return h ? h->nnz : 0;
}

poe_status poe_nlp_hessian_structure(const poe_nlp_hessian *h, int *row, int *col)
{
    int c, r, z = 0;
    if (!h || !row || !col)
        return POE_ERR_NULL;
    for (c = 0; c < h->nx; ++c) {
        for (r = c; r < c + trajectory_rows(h, c); ++r) {
            row[z] = r;
            col[z++] = c;
        }
        if (h->ixT >= c) {
            row[z] = h->ixT;
            col[z++] = c;
        }
        if (h->ixm >= c) {
            row[z] = h->ixm;
            col[z++] = c;
        }
    }
    return POE_OK;
}

/* The cost terms' Hessians, times scale, into values, and (second not
 * NULL) their residual curvature into second. */
static poe_status cost_part(poe_nlp_hessian *h, const opt_view *v, double scale, double *values,
                            double *second)
{
    const opt_term *term;
    poe_status st;
    int t, count;
    term = poei_opt_nlp_terms(h->nlp, &count);
    for (t = 0; t < count; ++t)
        if (term[t].ops->cost_hessian &&
            (st = term[t].ops->cost_hessian(term[t].self, v, h, scale, values, second)) != POE_OK)
            return st;
    return POE_OK;
}

/* The rows' curvature, times lambda: each row in the NLP's order to its
 * term, then each term once more. */
static poe_status rows_part(poe_nlp_hessian *h, const opt_view *v, const double *lambda,
                            double *values)
{
    const int ng = poe_nlp_num_constraints(h->nlp);
    const opt_term *term;
    poe_status st;
    int r, t, local, count;
    if (!lambda)
        return POE_OK;
    for (r = 0; r < ng; ++r) {
        const opt_term *tm = poei_opt_nlp_row(h->nlp, r, &local);
        if (tm->ops->row_hessian &&
            (st = tm->ops->row_hessian(tm->self, v, h, local, lambda[r], values)) != POE_OK)
            return st;
    }
    term = poei_opt_nlp_terms(h->nlp, &count);
    for (t = 0; t < count; ++t)
        if (term[t].ops->rows_done &&
            (st = term[t].ops->rows_done(term[t].self, v, h, values)) != POE_OK)
            return st;
    return POE_OK;
}

/* Variable c at x is at one of its bounds, to within POE_HESSIAN_AT_BOUND
 * relative: Ipopt's barrier term z / (x - x_bound) then outweighs the cost's
 * curvature in that direction, so the check leaves it out. */
#define POE_HESSIAN_AT_BOUND 1e-6
static int at_bound(const poe_nlp_hessian *h, const double *x, int c)
{
    const double tol = POE_HESSIAN_AT_BOUND * (1 + fabs(x[c]));
    return !(h->xl[c] < h->xu[c]) || x[c] - h->xl[c] <= tol || h->xu[c] - x[c] <= tol;
}

/* 1 when the matrix of values is positive definite on the variables inside
 * their bounds at x, the reduced Hessian of a problem with bounds (a
 * Cholesky factorization; pivots above 1e-12 of the largest diagonal
 * entry). The variables at their bounds are left out: at an optimum with
 * control points at their joint limits the whole matrix may be indefinite
 * where the reduced one is not, and Gauss-Newton's matrix, standing in
 * near the optimum, stalls there. */
static int positive_definite(poe_nlp_hessian *h, const double *x, const double *values)
{
    double *L = h->dense, dmax = 0;
    int nf = 0, z, c, r, i;
    for (c = 0; c < h->nx; ++c)
        h->free_index[c] = at_bound(h, x, c) ? -1 : nf++;
    memset(L, 0, sizeof(double) * (size_t)(nf * nf));
    for (c = 0; c < h->nx; ++c)
        for (z = h->start[c]; z < h->start[c + 1]; ++z) {
            const int k = z - h->start[c];
            if (k < trajectory_rows(h, c))
                r = c + k;
            else
                r = k == trajectory_rows(h, c) && h->ixT >= c ? h->ixT : h->ixm;
            if (h->free_index[r] >= 0 && h->free_index[c] >= 0)
                L[h->free_index[r] * nf + h->free_index[c]] = values[z];
        }
    for (i = 0; i < nf; ++i)
        dmax = fmax(dmax, L[i * nf + i]);
    return poei_opt_cholesky(nf, L, 1e-12 * dmax) == POE_OK;
}

/* Newton's matrix (values + curvature) where it is positive definite, or
 * as asked without the check; else Gauss-Newton's (values). */
static void choose(poe_nlp_hessian *h, const double *x, double obj_factor, double *values)
{
    int z;
    for (z = 0; z < h->nnz; ++z)
        h->tv[z] = values[z] + h->sv[z];
    if (h->second_order == 1 || !h->dense || obj_factor <= 0 || positive_definite(h, x, h->tv)) {
        memcpy(values, h->tv, sizeof(double) * (size_t)h->nnz);
        ++h->newton;
    } else {
        ++h->gauss_newton;
    }
}

poe_status poe_nlp_hessian_values(poe_nlp_hessian *h, const double *x, double obj_factor,
                                  const double *lambda, double *values)
{
    opt_view v;
    poe_status st;
    int z, curvature;
    double f;
    if (!h || !x || !values)
        return POE_ERR_NULL;
    curvature = h->second_order != 0;
    /* Fletcher & Xu's switch: while the cost still falls by a fifth or more
     * per iterate, Gauss-Newton's step is doing well; Newton's is tried (and
     * checked) once it does not */
    if (h->second_order == 2 && poe_nlp_cost(h->nlp, x, &f, NULL) == POE_OK) {
        curvature = !(h->have_cost && h->cost > 0 && f >= 0 && h->cost - f >= 0.2 * h->cost);
        h->cost = f;
        h->have_cost = 1;
    }
    if ((st = poei_opt_nlp_view(h->nlp, x, &v)) != POE_OK)
        return st;
    for (z = 0; z < h->nnz; ++z)
        values[z] = 0;
    if (curvature)
        for (z = 0; z < h->nnz; ++z)
            h->sv[z] = 0;
    if (obj_factor != 0 &&
        (st = cost_part(h, &v, obj_factor, values, curvature ? h->sv : NULL)) != POE_OK)
        return st;
    if (curvature)
        choose(h, x, obj_factor, values);
    else
        ++h->gauss_newton;
    if ((st = rows_part(h, &v, lambda, values)) != POE_OK)
        return st;
    for (z = 0; z < h->nnz; ++z)
        if (!isfinite(values[z]))
            return POE_ERR_NONFINITE;
    return POE_OK;
}

void poe_nlp_hessian_counts(const poe_nlp_hessian *h, int *newton, int *gauss_newton)
{
    *newton = h ? h->newton : 0;
    *gauss_newton = h ? h->gauss_newton : 0;
}
