/* The evaluation times of rows along a B-spline path (nlp.h, opt_points):
 * fractions s of the duration with the basis there, computed once, so that
 * a row at a fixed s stays there when the duration is free. */
#include <stdlib.h>
#include "nlp.h"

poe_status poei_opt_points_at(opt_points *pt, const poe_bspline *b, const poe_real *s, int count)
{
    const size_t p1 = (size_t)b->degree + 1;
    int k;
    pt->count = count;
    pt->s = malloc(sizeof(poe_real) * (size_t)(count + 1));
    pt->first = malloc(sizeof(int) * (size_t)(count + 1));
    pt->B = malloc(sizeof(poe_real) * (size_t)(count + 1) * 3 * p1);
    if (!pt->s || !pt->first || !pt->B)
        return POE_ERR_SIZE;
    for (k = 0; k < count; ++k) {
        poe_status st;
        pt->s[k] = s ? s[k] : (poe_real)k / (poe_real)(count - 1);
        if ((st = poe_bspline_basis(b, pt->s[k], 2, &pt->first[k], pt->B + (size_t)k * 3 * p1)) !=
            POE_OK)
            return st;
    }
    return POE_OK;
}

poe_status poei_opt_check_times(opt_points *pt, const poe_bspline *b, int K)
{
    return poei_opt_points_at(pt, b, NULL, K);
}

void poei_opt_points_free(opt_points *pt)
{
    free(pt->s);
    free(pt->first);
    free(pt->B);
}

const poe_real *poei_opt_point_basis(const opt_points *pt, const poe_bspline *b, int k)
{
    return pt->B + (size_t)k * 3 * (size_t)(b->degree + 1);
}
