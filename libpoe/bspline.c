/* B-spline basis functions and their derivatives by the Cox-de Boor
 * recursion, and knot insertion: Piegl & Tiller, "The NURBS Book" (2nd
 * ed.), algorithms A2.1 (FindSpan), A2.3 (DersBasisFuns) and A5.1
 * (CurveKnotIns, Boehm's algorithm). */
#include "poe/bspline.h"
#include "internal.h"

#define P1 (POE_MAX_DEGREE + 1)

poe_status poe_bspline_check(const poe_bspline *b)
{
    int k, run = 1;
    if (!b)
        return POE_ERR_NULL;
    if (b->degree < 1 || b->degree > POE_MAX_DEGREE || b->m < b->degree + 1 ||
        b->m > POE_MAX_CONTROL_POINTS)
        return POE_ERR_SIZE;
    if (!poei_all_finite(b->knots, b->m + b->degree + 1))
        return POE_ERR_NONFINITE;
    for (k = 1; k < b->m + b->degree + 1; ++k) {
        /* a span is empty or of a normal size: the basis divides by it,
         * and by subnormal differences loses every digit (and overflows) */
        const poe_real h = b->knots[k] - b->knots[k - 1];
        if (h < 0 || (h != 0 && !isnormal(h)))
            return POE_ERR_KNOTS;
        run = h == 0 ? run + 1 : 1;
        if (run > b->degree + 1)
            return POE_ERR_KNOTS;
    }
    return b->knots[b->degree] < b->knots[b->m] ? POE_OK : POE_ERR_KNOTS;
}

poe_status poe_bspline_init(poe_bspline *b, int degree, int m, const poe_real *knots)
{
    int k;
    if (!b || !knots)
        return POE_ERR_NULL;
    if (degree < 1 || degree > POE_MAX_DEGREE || m < degree + 1 || m > POE_MAX_CONTROL_POINTS)
        return POE_ERR_SIZE;
    b->degree = degree;
    b->m = m;
    for (k = 0; k < m + degree + 1; ++k)
        b->knots[k] = knots[k];
    return poe_bspline_check(b);
}

poe_status poe_bspline_uniform(poe_bspline *b, int degree, int m, poe_real t0, poe_real t1)
{
    int k;
    if (!b)
        return POE_ERR_NULL;
    if (degree < 1 || degree > POE_MAX_DEGREE || m < degree + 1 || m > POE_MAX_CONTROL_POINTS)
        return POE_ERR_SIZE;
    if (!isfinite(t0) || !isfinite(t1))
        return POE_ERR_NONFINITE;
    if (!(t0 < t1))
        return POE_ERR_KNOTS;
    b->degree = degree;
    b->m = m;
    for (k = 0; k <= degree; ++k) {
        b->knots[k] = t0;
        b->knots[m + k] = t1;
    }
    for (k = 1; k < m - degree; ++k) /* interior knots, m - p - 1 of them */
        b->knots[degree + k] = t0 + (t1 - t0) * (poe_real)k / (poe_real)(m - degree);
    /* a domain too wide (t1 - t0 overflows) or too narrow (interior knots
     * that round together) gives no valid basis */
    return poe_bspline_check(b);
}

poe_status poe_bspline_domain(const poe_bspline *b, poe_real *t0, poe_real *t1)
{
    poe_status st;
    if (!t0 || !t1)
        return POE_ERR_NULL;
    if ((st = poe_bspline_check(b)) != POE_OK)
        return st;
    *t0 = b->knots[b->degree];
    *t1 = b->knots[b->m];
    return POE_OK;
}

/* The span index i with knots[i] <= t < knots[i + 1], p <= i < m; the last
 * nonempty span for t at the end of the domain (A2.1). */
static int find_span(const poe_bspline *b, poe_real t)
{
    const poe_real *U = b->knots;
    int lo = b->degree, hi = b->m, mid;
    if (t >= U[b->m]) {
        mid = b->m - 1;
        while (U[mid] == U[mid + 1])
            --mid;
        return mid;
    }
    while (hi - lo > 1) { /* invariant: U[lo] <= t < U[hi] */
        mid = (lo + hi) / 2;
        if (t < U[mid])
            hi = mid;
        else
            lo = mid;
    }
    return lo;
}

/* Basis functions of span i and their derivatives up to nd (A2.3). The
 * triangle ndu holds the functions of every degree (upper part) and the
 * knot differences (lower part); the derivative recursion divides by those
 * differences, which vanish only where the corresponding term does (a
 * repeated knot), so a zero difference contributes zero. */
void poei_bspline_span_ders(const poe_bspline *b, int i, poe_real t, int nd, poe_real *B)
{
    const int p = b->degree;
    const poe_real *U = b->knots;
    poe_real ndu[P1][P1], a[2][P1], left[P1], right[P1];
    int j, r, k;
    ndu[0][0] = 1;
    for (j = 1; j <= p; ++j) {
        poe_real saved = 0;
        left[j] = t - U[i + 1 - j];
        right[j] = U[i + j] - t;
        for (r = 0; r < j; ++r) {
            const poe_real den = right[r + 1] + left[j - r];
            const poe_real temp = den != 0 ? ndu[r][j - 1] / den : 0;
            ndu[j][r] = den;
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    for (j = 0; j <= p; ++j)
        B[j] = ndu[j][p];
    for (r = 0; r <= p; ++r) {
        int s1 = 0, s2 = 1;
        a[0][0] = 1;
        for (k = 1; k <= nd; ++k) {
            const int rk = r - k, pk = p - k;
            const int j1 = rk >= -1 ? 1 : -rk, j2 = r - 1 <= pk ? k - 1 : p - r;
            poe_real dd = 0;
            if (r >= k) {
                a[s2][0] = ndu[pk + 1][rk] != 0 ? a[s1][0] / ndu[pk + 1][rk] : 0;
                dd = a[s2][0] * ndu[rk][pk];
            }
            for (j = j1; j <= j2; ++j) {
                a[s2][j] = ndu[pk + 1][rk + j] != 0
                               ? (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j]
                               : 0;
                dd += a[s2][j] * ndu[rk + j][pk];
            }
            if (r <= pk) {
                a[s2][k] = ndu[pk + 1][r] != 0 ? -a[s1][k - 1] / ndu[pk + 1][r] : 0;
                dd += a[s2][k] * ndu[r][pk];
            }
            B[k * (p + 1) + r] = dd;
            s1 = 1 - s1;
            s2 = 1 - s2;
        }
    }
    { /* multiply by p! / (p - k)! */
        poe_real f = (poe_real)p;
        for (k = 1; k <= nd; ++k) {
            for (j = 0; j <= p; ++j)
                B[k * (p + 1) + j] *= f;
            f *= (poe_real)(p - k);
        }
    }
}

poe_status poe_bspline_basis(const poe_bspline *b, poe_real t, int nderiv, int *first,
                             poe_real *B)
{
    poe_status st;
    int span, r, k, nd;
    if (!first || !B)
        return POE_ERR_NULL;
    if ((st = poe_bspline_check(b)) != POE_OK)
        return st;
    if (nderiv < 0 || nderiv > 3)
        return POE_ERR_ARGUMENT;
    if (!isfinite(t))
        return POE_ERR_NONFINITE;
    if (t < b->knots[b->degree] || t > b->knots[b->m])
        return POE_ERR_ARGUMENT;
    span = find_span(b, t);
    nd = nderiv < b->degree ? nderiv : b->degree;
    poei_bspline_span_ders(b, span, t, nd, B);
    for (k = nd + 1; k <= nderiv; ++k) /* above the degree */
        for (r = 0; r <= b->degree; ++r)
            B[k * (b->degree + 1) + r] = 0;
    *first = span - b->degree;
    /* derivatives grow as 1 / span^k: short spans can overflow them */
    return poei_all_finite(B, (nderiv + 1) * (b->degree + 1)) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_bspline_eval(const poe_bspline *b, const poe_real *P, int n, poe_real t,
                            poe_real *q, poe_real *qd, poe_real *qdd, poe_real *qddd)
{
    poe_real B[4 * P1];
    poe_real *out[4];
    poe_status st;
    int first, j, k, r, nd;
    if (!P)
        return POE_ERR_NULL;
    if (n < 1 || n > POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    out[0] = q;
    out[1] = qd;
    out[2] = qdd;
    out[3] = qddd;
    nd = qddd ? 3 : (qdd ? 2 : (qd ? 1 : 0));
    if ((st = poe_bspline_basis(b, t, nd, &first, B)) != POE_OK)
        return st;
    if (!poei_all_finite(P, b->m * n)) /* all of P, not only the points in use at t */
        return POE_ERR_NONFINITE;
    for (k = 0; k <= nd; ++k) {
        const poe_real *Bk = B + k * (b->degree + 1);
        if (!out[k])
            continue;
        for (j = 0; j < n; ++j) {
            poe_real s = 0;
            for (r = 0; r <= b->degree; ++r)
                s += Bk[r] * P[(first + r) * n + j];
            out[k][j] = s;
        }
    }
    for (k = 0; k <= nd; ++k)
        if (out[k] && !poei_all_finite(out[k], n))
            return POE_ERR_NONFINITE;
    return POE_OK;
}

/* Boehm's insertion in place: P holds m + 1 rows, the last one free, and
 * becomes Q; U (m + p + 2 values) gains u after knots[k]. Descending, each
 * Q_i reads P_i and P_{i-1} before either is overwritten. */
static void insert_in_place(poe_real *U, int p, int m, poe_real *P, int n, poe_real u, int k,
                            int s)
{
    int i, j;
    for (i = m; i > k - s; --i) /* Q_i = P_{i-1} after the affected points */
        for (j = 0; j < n; ++j)
            P[i * n + j] = P[(i - 1) * n + j];
    for (i = k - s; i > k - p; --i) { /* the p - s affected points */
        const poe_real a = (u - U[i]) / (U[i + p] - U[i]);
        for (j = 0; j < n; ++j)
            P[i * n + j] = a * P[i * n + j] + (1 - a) * P[(i - 1) * n + j];
    }
    for (i = m + p + 1; i > k + 1; --i)
        U[i] = U[i - 1];
    U[k + 1] = u;
}

/* The span k of u (knots[k] <= u < knots[k + 1]) and its multiplicity s. */
static int span_of(const poe_bspline *b, poe_real u, int *s)
{
    const int k = find_span(b, u);
    int i = k;
    while (i >= 0 && b->knots[i] == u)
        --i;
    *s = k - i;
    return k;
}

static poe_status insertion_args(const poe_bspline *b, const poe_real *P, int n,
                                 const poe_bspline *out, const poe_real *Q)
{
    poe_status st;
    if (!P || !out || !Q)
        return POE_ERR_NULL;
    if ((st = poe_bspline_check(b)) != POE_OK)
        return st;
    if (n < 1 || n > POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    return poei_all_finite(P, b->m * n) ? POE_OK : POE_ERR_NONFINITE;
}

static void copy_rows(poe_real *Q, const poe_real *P, int count)
{
    int k;
    if (Q != P)
        for (k = 0; k < count; ++k)
            Q[k] = P[k];
}

poe_status poe_bspline_insert_knot(const poe_bspline *b, const poe_real *P, int n, poe_real u,
                                   poe_bspline *out, poe_real *Q)
{
    poe_real U[POE_MAX_KNOTS + 1];
    poe_status st;
    int k, s, i;
    if ((st = insertion_args(b, P, n, out, Q)) != POE_OK)
        return st;
    if (!isfinite(u))
        return POE_ERR_NONFINITE;
    if (!(u > b->knots[b->degree] && u < b->knots[b->m]))
        return POE_ERR_ARGUMENT;
    if (b->m + 1 > POE_MAX_CONTROL_POINTS)
        return POE_ERR_SIZE;
    k = span_of(b, u, &s);
    if (s >= b->degree) /* a knot of multiplicity p + 1 inside would cut the curve */
        return POE_ERR_KNOTS;
    for (i = 0; i < b->m + b->degree + 1; ++i)
        U[i] = b->knots[i];
    copy_rows(Q, P, b->m * n);
    insert_in_place(U, b->degree, b->m, Q, n, u, k, s);
    return poe_bspline_init(out, b->degree, b->m + 1, U);
}

poe_status poe_bspline_subdivide(const poe_bspline *b, const poe_real *P, int n, int parts,
                                 poe_bspline *out, poe_real *Q)
{
    poe_real U[POE_MAX_KNOTS];
    poe_status st;
    int spans = 0, k, m, i;
    if ((st = insertion_args(b, P, n, out, Q)) != POE_OK)
        return st;
    if (parts < 1)
        return POE_ERR_ARGUMENT;
    for (k = b->degree; k < b->m; ++k)
        spans += b->knots[k + 1] > b->knots[k];
    if (b->m + (parts - 1) * spans > POE_MAX_CONTROL_POINTS)
        return POE_ERR_SIZE;
    m = b->m;
    for (i = 0; i < m + b->degree + 1; ++i)
        U[i] = b->knots[i];
    copy_rows(Q, P, m * n);
    /* from the last span down, so that the spans still to split keep
     * their indices; inside one, its new knots in increasing order */
    for (k = b->m - 1; k >= b->degree; --k) {
        const poe_real u0 = b->knots[k], h = b->knots[k + 1] - u0;
        if (!(h > 0))
            continue;
        for (i = 1; i < parts; ++i) /* each u strictly inside: multiplicity 0 */
            insert_in_place(U, b->degree, m++, Q, n, u0 + h * (poe_real)i / (poe_real)parts,
                            k + i - 1, 0);
    }
    return poe_bspline_init(out, b->degree, m, U);
}
