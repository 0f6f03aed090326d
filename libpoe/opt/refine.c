/* Dense-grid checks and refinement (nlp.h, opt_dense): the terms that bound
 * a function of the motion only at their evaluation times check it on a
 * grid; the solve (solve.c) adds rows where it is violated and solves
 * again, and the result's dense_violation is the same check on a 2 kHz
 * grid (poe_opt_dense_violation). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "nlp.h"

/* Records a maximum at time s of (interpolated) value e. */
static void record(opt_dense *out, poe_real s, double e, int index)
{
    if (!(e > out->tolerance))
        return;
    if (out->count < out->max) {
        out->s[out->count] = s;
        out->index[out->count] = index;
    }
    ++out->count;
}

/* The peak of the parabola through p's three values, e[1] the largest:
 * with d = s - s[1], e = e[1] + b d + a d^2 through the neighbours. */
static void interpolated_peak(const opt_peaks *p, poe_real *s, double *e)
{
    const double d0 = (double)(p->s[0] - p->s[1]), d2 = (double)(p->s[2] - p->s[1]);
    const double r0 = (p->e[0] - p->e[1]) / d0, r2 = (p->e[2] - p->e[1]) / d2;
    const double a = (r0 - r2) / (d0 - d2), b = r0 - a * d0;
    double d;
    *s = p->s[1];
    *e = p->e[1];
    if (!(a < 0) || p->kink[1])
        return;
    d = fmin(fmax(-b / (2 * a), d0), d2);
    *s = p->s[1] + (poe_real)d;
    *e = fmax(p->e[1], p->e[1] + b * d + a * d * d);
}

int poei_opt_kink(const poe_bspline *b, int first, poe_real s, int order)
{
    const int p = b->degree;
    return p - order <= 1 && s > b->knots[p] && s == b->knots[first + p];
}

void poei_opt_peaks_feed(opt_peaks *p, poe_real s, double e, int kink, int index,
                         opt_dense *out)
{
    if (e > out->violation)
        out->violation = e;
    p->s[2] = s;
    p->e[2] = e;
    p->kink[2] = kink;
    if (p->seen > 0 && p->e[1] > e && (p->seen == 1 || p->e[1] >= p->e[0])) {
        poe_real sp = p->s[1];
        double ep = p->e[1];
        if (p->seen > 1)
            interpolated_peak(p, &sp, &ep);
        record(out, sp, ep, index);
    }
    p->s[0] = p->s[1];
    p->e[0] = p->e[1];
    p->kink[0] = p->kink[1];
    p->s[1] = s;
    p->e[1] = e;
    p->kink[1] = kink;
    ++p->seen;
}

void poei_opt_peaks_end(opt_peaks *p, int index, opt_dense *out)
{
    if (p->seen == 1 || (p->seen > 1 && p->e[1] >= p->e[0]))
        record(out, p->s[1], p->e[1], index);
    p->seen = 0;
}

poe_status poei_opt_refine_grid(const poe_nlp *nlp, poe_real **s, int *count)
{
    opt_view v;
    const poe_bspline *b;
    int k, i, spans = 0, per;
    poei_opt_nlp_view_of((poe_nlp *)nlp, &v);
    b = &v.tr->basis;
    for (k = 0; k + 1 < b->m + b->degree + 1; ++k)
        spans += b->knots[k + 1] > b->knots[k];
    per = (int)fmax(OPT_REFINE_POINTS, ceil((double)v.T * OPT_REFINE_RATE / spans));
    *count = 0;
    if (!(*s = malloc(sizeof(poe_real) * (size_t)(spans * per + 1))))
        return POE_ERR_SIZE;
    for (k = 0; k + 1 < b->m + b->degree + 1; ++k) {
        const poe_real u0 = b->knots[k], u1 = b->knots[k + 1];
        if (!(u1 > u0))
            continue;
        for (i = 0; i < per; ++i)
            (*s)[(*count)++] = u0 + (u1 - u0) * (poe_real)i / (poe_real)per;
    }
    (*s)[(*count)++] = b->knots[b->m + b->degree];
    return POE_OK;
}

poe_status poei_opt_derivative_dense(const opt_view *v, int order, const poe_real *s, int count,
                                     opt_dense *out)
{
    static const char *const label[] = {"velocity", "acceleration", "jerk"};
    const poe_real *L = poei_opt_derivative_limits(v->pb, order);
    const int n = v->tr->n, p = v->tr->basis.degree;
    const double Tr = pow((double)v->T, order);
    poe_real B[4 * (POE_MAX_DEGREE + 1)];
    opt_peaks peak[POE_MAX_JOINTS];
    poe_status st;
    int i, j, r, first;
    out->label = label[order - 1];
    out->item = -1;
    out->tolerance = 0;
    memset(peak, 0, sizeof peak);
    for (i = 0; i < count; ++i) {
        if ((st = poe_bspline_basis(&v->tr->basis, s[i], order, &first, B)) != POE_OK)
            return st;
        for (j = 0; j < n; ++j) {
            double d = 0;
            if (!v->spline[j] || !poei_opt_limited(L[j]))
                continue;
            for (r = 0; r <= p; ++r)
                d += (double)(B[order * (p + 1) + r] * v->P[(first + r) * n + j]);
            poei_opt_peaks_feed(&peak[j], s[i], fabs(d / Tr) / (double)L[j] - 1,
                                poei_opt_kink(&v->tr->basis, first, s[i], order), j, out);
        }
    }
    for (j = 0; j < n; ++j)
        if (v->spline[j] && poei_opt_limited(L[j]))
            poei_opt_peaks_end(&peak[j], j, out);
    return POE_OK;
}

void poei_opt_checks_free(opt_checks *c)
{
    free(c->entry);
    free(c->term);
    free(c->s);
    free(c->index);
    memset(c, 0, sizeof *c);
}

/* The entries of every term, and room for their maxima. */
static poe_status checks_alloc(const opt_term *term, int nterms, int max, opt_checks *c)
{
    int t, e, k = 0;
    memset(c, 0, sizeof *c);
    for (t = 0; t < nterms; ++t)
        if (term[t].ops->dense_entries)
            c->count += term[t].ops->dense_entries(term[t].self);
    c->entry = calloc((size_t)c->count + 1, sizeof *c->entry);
    c->term = malloc(sizeof(int) * (size_t)(c->count + 1));
    c->s = malloc(sizeof(poe_real) * (size_t)(c->count * max + 1));
    c->index = malloc(sizeof(int) * (size_t)(c->count * max + 1));
    if (!c->entry || !c->term || !c->s || !c->index)
        return POE_ERR_SIZE;
    for (t = 0; t < nterms; ++t) {
        const int entries = term[t].ops->dense_entries ? term[t].ops->dense_entries(term[t].self)
                                                       : 0;
        for (e = 0; e < entries; ++e, ++k) {
            c->term[k] = t;
            c->entry[k].max = max;
            c->entry[k].s = c->s + (size_t)k * (size_t)max;
            c->entry[k].index = c->index + (size_t)k * (size_t)max;
        }
    }
    return POE_OK;
}

poe_status poei_opt_checks_run(poe_nlp *nlp, const double *x, const poe_real *s, int count,
                               int max, opt_checks *c)
{
    int nterms, k;
    const opt_term *term = poei_opt_nlp_terms(nlp, &nterms);
    opt_view v;
    poe_status st;
    if ((st = checks_alloc(term, nterms, max, c)) != POE_OK ||
        (st = poei_opt_nlp_view(nlp, x, &v)) != POE_OK)
        return st;
    for (k = 0; k < c->count; k += term[c->term[k]].ops->dense_entries(term[c->term[k]].self))
        if ((st = term[c->term[k]].ops->dense(term[c->term[k]].self, &v, s, count,
                                              c->entry + k)) != POE_OK)
            return st;
    return POE_OK;
}

int poei_opt_checks_hold(const poe_nlp *nlp, const opt_checks *c)
{
    int nterms, k;
    const opt_term *term = poei_opt_nlp_terms(nlp, &nterms);
    for (k = 0; k < c->count; ++k)
        if (term[c->term[k]].ops->refine &&
            (c->entry[k].count > 0 || c->entry[k].violation > c->entry[k].tolerance))
            return 0;
    return 1;
}

poe_status poei_opt_refine(poe_nlp *nlp, const opt_checks *c, int *added)
{
    int nterms, k, before = poe_nlp_num_constraints(nlp);
    const opt_term *term = poei_opt_nlp_terms(nlp, &nterms);
    opt_view v;
    poe_status st;
    *added = 0;
    poei_opt_nlp_view_of(nlp, &v);
    for (k = 0; k < c->count; k += term[c->term[k]].ops->dense_entries(term[c->term[k]].self))
        if (term[c->term[k]].ops->refine &&
            (st = term[c->term[k]].ops->refine(term[c->term[k]].self, &v, c->entry + k)) !=
                POE_OK)
            return st;
    if ((st = poei_opt_nlp_relayout(nlp)) != POE_OK)
        return st;
    *added = poe_nlp_num_constraints(nlp) - before;
    return POE_OK;
}

int poe_opt_dense_violation(const poe_opt_problem *pb, const poe_real *x, double rate,
                            poe_opt_dense *out, int max, poe_status *status)
{
    poe_nlp *nlp = NULL;
    double *xd = NULL;
    poe_real *s = NULL;
    opt_checks c;
    opt_view v;
    poe_status st;
    int k, count = 0;
    memset(&c, 0, sizeof c);
    if (!status)
        status = &st;
    if (!pb || !x || (max > 0 && !out) || !(rate > 0)) {
        *status = POE_ERR_ARGUMENT;
        return 0;
    }
    *status = poei_opt_nlp_solution(pb, x, &nlp, &xd, &v);
    if (*status == POE_OK) {
        const int N = (int)fmax(2, ceil((double)v.T * rate - 1e-9) + 1);
        if (!(s = malloc(sizeof(poe_real) * (size_t)N)))
            *status = POE_ERR_SIZE;
        for (k = 0; *status == POE_OK && k < N; ++k)
            s[k] = (poe_real)k / (poe_real)(N - 1);
        if (*status == POE_OK)
            *status = poei_opt_checks_run(nlp, xd, s, N, 0, &c);
    }
    for (k = 0; *status == POE_OK && k < c.count; ++k)
        if (k < max) {
            out[k].label = c.entry[k].label;
            out[k].violation = c.entry[k].violation;
            out[k].tolerance = c.entry[k].tolerance;
            out[k].item = c.entry[k].item;
        }
    count = *status == POE_OK ? c.count : 0;
    poei_opt_checks_free(&c);
    free(s);
    free(xd);
    poe_nlp_destroy(nlp);
    return count;
}
