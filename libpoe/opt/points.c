/* The evaluation times of rows along a B-spline path (nlp.h, opt_points):
 * fractions s of the duration with the basis there, computed once, so that
 * a row at a fixed s stays there when the duration is free. */
#include <stdlib.h>
#include "nlp.h"

#define DERIVATIVES 4 /* B, B', B'', B''' */

poe_status poei_opt_points_add(opt_points *pt, const poe_bspline *b, const poe_real *s,
                               int count)
{
    const size_t p1 = (size_t)b->degree + 1, total = (size_t)(pt->count + count);
    poe_real *ps = realloc(pt->s, sizeof(poe_real) * total);
    int *first = ps ? realloc(pt->first, sizeof(int) * total) : NULL;
    poe_real *B = first ? realloc(pt->B, sizeof(poe_real) * total * DERIVATIVES * p1) : NULL;
    int k;
    if (ps)
        pt->s = ps;
    if (first)
        pt->first = first;
    if (!B)
        return POE_ERR_SIZE;
    pt->B = B;
    for (k = 0; k < count; ++k) {
        const int i = pt->count + k;
        poe_status st;
        pt->s[i] = s[k];
        if ((st = poe_bspline_basis(b, s[k], DERIVATIVES - 1, &pt->first[i],
                                    pt->B + (size_t)i * DERIVATIVES * p1)) != POE_OK)
            return st;
    }
    pt->count += count;
    return POE_OK;
}

poe_status poei_opt_check_times(opt_points *pt, const poe_bspline *b, int K)
{
    poe_real *s = malloc(sizeof(poe_real) * (size_t)K);
    poe_status st;
    int k;
    pt->count = 0;
    pt->s = NULL;
    pt->first = NULL;
    pt->B = NULL;
    if (!s)
        return POE_ERR_SIZE;
    for (k = 0; k < K; ++k)
        s[k] = (poe_real)k / (poe_real)(K - 1);
    st = poei_opt_points_add(pt, b, s, K);
    free(s);
    return st;
}

void poei_opt_points_free(opt_points *pt)
{
    free(pt->s);
    free(pt->first);
    free(pt->B);
}

const poe_real *poei_opt_point_basis(const opt_points *pt, const poe_bspline *b, int k)
{
    return pt->B + (size_t)k * DERIVATIVES * (size_t)(b->degree + 1);
}
