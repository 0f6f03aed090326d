/* B-spline bases (bspline.c): partition of unity, the basis against a
 * direct evaluation of the Cox-de Boor recursion on uniform and random
 * knots, derivatives against central differences, knot insertion and
 * subdivision (the same curves on a dense grid), bad input, the size
 * limits, and NaN and Inf in every input. */
#include "check.h"

/* The recursion itself (de Boor 1972), in double, as the reference:
 * N_{i,0} = [u_i <= t < u_{i+1}], N_{i,p} = (t - u_i)/(u_{i+p} - u_i) N_{i,p-1}
 * + (u_{i+p+1} - t)/(u_{i+p+1} - u_{i+1}) N_{i+1,p-1} (0/0 = 0), and
 * d^k N_{i,p} = p (d^{k-1} N_{i,p-1} / (u_{i+p} - u_i)
 *                 - d^{k-1} N_{i+1,p-1} / (u_{i+p+1} - u_{i+1})).
 * At the end of the domain the basis is its limit from the left. */
static double naive(const double *U, double tend, int i, int p, int k, double t)
{
    double a = 0, b = 0, d1 = U[i + p] - U[i], d2 = U[i + p + 1] - U[i + 1];
    if (k > p)
        return 0;
    if (p == 0) /* at the end of the domain, the limit from the left */
        return t == tend ? U[i] < t && U[i + 1] == t : U[i] <= t && t < U[i + 1];
    if (k == 0) {
        if (d1 > 0)
            a = (t - U[i]) / d1 * naive(U, tend, i, p - 1, 0, t);
        if (d2 > 0)
            b = (U[i + p + 1] - t) / d2 * naive(U, tend, i + 1, p - 1, 0, t);
        return a + b;
    }
    if (d1 > 0)
        a = naive(U, tend, i, p - 1, k - 1, t) / d1;
    if (d2 > 0)
        b = naive(U, tend, i + 1, p - 1, k - 1, t) / d2;
    return p * (a - b);
}

/* a random knot vector, clamped or not, with some knots doubled */
static void random_knots(rng *r, int p, int m, int clamped, poe_bspline *b)
{
    poe_real U[POE_MAX_KNOTS];
    int k, nk = m + p + 1;
    U[0] = 0;
    for (k = 1; k < nk; ++k) {
        const int doubled = k > p + 1 && k < m && U[k - 1] != U[k - 2] && rng_uniform(r) < -0.6;
        U[k] = doubled ? U[k - 1] : U[k - 1] + (poe_real)(0.2 + (rng_uniform(r) + 1));
    }
    if (clamped)
        for (k = 0; k < p; ++k) {
            U[k] = U[p];
            U[m + 1 + k] = U[m];
        }
    check_status(poe_bspline_init(b, p, m, U), POE_OK, "random knots");
}

static void check_basis(rng *r, const poe_bspline *b)
{
    const int p = b->degree, nk = b->m + p + 1;
    double U[POE_MAX_KNOTS], tend;
    poe_real t0, t1, B[4 * (POE_MAX_DEGREE + 1)], Bp[4 * (POE_MAX_DEGREE + 1)],
        Bm[4 * (POE_MAX_DEGREE + 1)];
    int s, k, j, first, fp, fm;
    for (k = 0; k < nk; ++k)
        U[k] = (double)b->knots[k];
    poe_bspline_domain(b, &t0, &t1);
    tend = (double)t1;
    for (s = 0; s < 40; ++s) {
        const double t = s == 0 ? t0 : (s == 1 ? t1 : t0 + (t1 - t0) * (rng_uniform(r) + 1) / 2);
        double sum = 0, worst = 0;
        check_status(poe_bspline_basis(b, (poe_real)t, 3, &first, B), POE_OK, "basis");
        for (j = 0; j <= p; ++j)
            sum += (double)B[j];
        check_true(fabs(sum - 1) < TOL_ID * 10, "partition of unity: sum %.17g at t = %g", sum, t);
        for (k = 0; k <= 3; ++k)
            for (j = 0; j <= p; ++j) {
                const double ref = naive(U, tend, first + j, p, k, t);
                worst = fmax(worst, fabs((double)B[k * (p + 1) + j] - ref) / (1 + fabs(ref)));
            }
        check_true(worst < TOL_ID * 1e3, "basis vs the Cox-de Boor recursion (p = %d, t = %g): %.3g",
                   p, t, worst);
        /* derivatives by central differences, away from knots */
        {
            const double h = FD_STEP * 10;
            int near_knot = 0;
            for (k = 0; k < nk; ++k)
                near_knot |= fabs(t - U[k]) < 4 * h;
            if (near_knot)
                continue;
            poe_bspline_basis(b, (poe_real)(t + h), 3, &fp, Bp);
            poe_bspline_basis(b, (poe_real)(t - h), 3, &fm, Bm);
            if (fp != first || fm != first)
                continue;
            worst = 0;
            for (k = 1; k <= 3; ++k)
                for (j = 0; j <= p; ++j) {
                    const double fd = ((double)Bp[(k - 1) * (p + 1) + j] -
                                       (double)Bm[(k - 1) * (p + 1) + j]) / (2 * h);
                    worst = fmax(worst, fabs((double)B[k * (p + 1) + j] - fd) /
                                            (1 + fabs(fd)));
                }
            check_true(worst < TOL_FD * 1e3, "basis derivatives vs central differences: %.3g",
                       worst);
        }
    }
}

/* max over a dense grid of the domain of |d^k (curves b, P) - d^k (curves
 * c, Q)| for k = 0..3, relative to the largest |d^k| of the first: 0 to
 * rounding when both are the same curves. */
static double curve_difference(const poe_bspline *b, const poe_real *P, const poe_bspline *c,
                               const poe_real *Q, int n)
{
    poe_real t0, t1, c0, c1, a[4][3], z[4][3];
    double scale[4] = {1, 1, 1, 1}, diff[4] = {0, 0, 0, 0}, worst = 0;
    int s, k, j;
    poe_bspline_domain(b, &t0, &t1);
    poe_bspline_domain(c, &c0, &c1); /* the same to rounding */
    for (s = 0; s <= 2000; ++s) {
        const poe_real t = fmin(fmax(t0 + (t1 - t0) * (poe_real)s / 2000, c0), c1);
        check_status(poe_bspline_eval(b, P, n, t, a[0], a[1], a[2], a[3]), POE_OK, "eval b");
        check_status(poe_bspline_eval(c, Q, n, t, z[0], z[1], z[2], z[3]), POE_OK, "eval c");
        for (k = 0; k < 4; ++k)
            for (j = 0; j < n; ++j) {
                scale[k] = fmax(scale[k], fabs((double)a[k][j]));
                diff[k] = fmax(diff[k], fabs((double)(a[k][j] - z[k][j])));
            }
    }
    for (k = 0; k < 4; ++k)
        worst = fmax(worst, diff[k] / scale[k]);
    return worst;
}

/* Boehm's insertion leaves the curves as they were (values and three
 * derivatives on a dense grid), on random knots, at random places and at
 * existing knots; subdividing a uniform basis gives the uniform basis of
 * parts (m - p) spans with the same curves. */
static void check_insertion(rng *r)
{
    poe_real P[POE_MAX_CONTROL_POINTS * 3], Q[POE_MAX_CONTROL_POINTS * 3];
    poe_bspline b, c, u;
    int p, k, parts, i;
    for (p = 1; p <= POE_MAX_DEGREE; ++p)
        for (k = 0; k < 4; ++k) {
            poe_real t0, t1, x;
            double worst;
            random_knots(r, p, p + 5 + k, k != 1, &b);
            rng_fill(r, P, b.m * 3, 1);
            poe_bspline_domain(&b, &t0, &t1);
            x = t0 + (t1 - t0) * (poe_real)(rng_uniform(r) + 1) / 2;
            if (k == 3 && p > 1 && b.knots[p + 1] > t0 && b.knots[p + 1] < t1 &&
                b.knots[p + 2] != b.knots[p + 1]) /* an existing simple interior knot */
                x = b.knots[p + 1];
            check_status(poe_bspline_insert_knot(&b, P, 3, x, &c, Q), POE_OK, "insert a knot");
            check_true(c.m == b.m + 1, "insertion: %d control points, want %d", c.m, b.m + 1);
            worst = curve_difference(&b, P, &c, Q, 3);
            check_true(worst < TOL_ID * 1e3, "insertion (p = %d, u = %g): the curves differ by "
                       "%.3g (relative)", p, (double)x, worst);
            /* in place, into b itself */
            for (i = 0; i < b.m * 3; ++i)
                Q[i] = P[i];
            c = b;
            check_status(poe_bspline_insert_knot(&c, Q, 3, x, &c, Q), POE_OK, "in place");
            worst = curve_difference(&b, P, &c, Q, 3);
            check_true(worst < TOL_ID * 1e3, "insertion in place: %.3g", worst);
        }
    for (p = 1; p <= POE_MAX_DEGREE; ++p)
        for (parts = 1; parts <= 3; ++parts) {
            const int m = p + 4;
            double worst = 0;
            poe_bspline_uniform(&b, p, m, 0, 1);
            rng_fill(r, P, m * 3, 1);
            check_status(poe_bspline_subdivide(&b, P, 3, parts, &c, Q), POE_OK, "subdivide");
            check_true(c.m == parts * (m - p) + p, "subdivide into %d: %d control points, want %d",
                       parts, c.m, parts * (m - p) + p);
            poe_bspline_uniform(&u, p, c.m, 0, 1);
            for (i = 0; i < c.m + p + 1; ++i)
                worst = fmax(worst, fabs((double)(c.knots[i] - u.knots[i])));
            check_true(worst < TOL_ID, "subdivided knots vs the uniform basis: %.3g", worst);
            worst = curve_difference(&b, P, &u, Q, 3);
            check_true(worst < TOL_ID * 1e3, "subdivided (p = %d, %d parts) on the uniform "
                       "basis: the curves differ by %.3g", p, parts, worst);
        }
    random_knots(r, 3, 9, 1, &b); /* random spans, some empty, split in place */
    rng_fill(r, P, b.m * 3, 1);
    for (i = 0; i < b.m * 3; ++i)
        Q[i] = P[i];
    c = b;
    check_status(poe_bspline_subdivide(&c, Q, 3, 2, &c, Q), POE_OK, "subdivide in place");
    check_true(curve_difference(&b, P, &c, Q, 3) < TOL_ID * 1e3, "subdivided random knots");
}

static void check_insertion_errors(void)
{
    poe_real U[10] = {0, 0, 0, 0, (poe_real)0.5, (poe_real)0.5, 1, 1, 1, 1}, P[18] = {0},
             Q[POE_MAX_CONTROL_POINTS * 3];
    poe_bspline b, c;
    poe_bspline_uniform(&b, 3, 6, 0, 1);
    check_status(poe_bspline_insert_knot(&b, P, 3, 0, &c, Q), POE_ERR_ARGUMENT,
                 "insert at the start of the domain");
    check_status(poe_bspline_insert_knot(&b, P, 3, (poe_real)1.5, &c, Q), POE_ERR_ARGUMENT,
                 "insert outside the domain");
    check_status(poe_bspline_insert_knot(&b, P, 3, (poe_real)NAN, &c, Q), POE_ERR_NONFINITE,
                 "insert NaN");
    check_status(poe_bspline_insert_knot(&b, NULL, 3, (poe_real)0.5, &c, Q), POE_ERR_NULL,
                 "insert without P");
    check_status(poe_bspline_insert_knot(&b, P, 0, (poe_real)0.5, &c, Q), POE_ERR_SIZE,
                 "insert into 0 curves");
    check_status(poe_bspline_subdivide(&b, P, 3, 0, &c, Q), POE_ERR_ARGUMENT, "0 parts");
    check_status(poe_bspline_subdivide(&b, P, 3, POE_MAX_CONTROL_POINTS, &c, Q), POE_ERR_SIZE,
                 "subdivided beyond POE_MAX_CONTROL_POINTS");
    poe_bspline_init(&b, 3, 6, U);
    U[5] = (poe_real)0.5;
    check_status(poe_bspline_insert_knot(&b, P, 3, (poe_real)0.5, &c, Q), POE_OK,
                 "a knot of multiplicity 2 becomes 3 = p");
    check_status(poe_bspline_insert_knot(&c, Q, 3, (poe_real)0.5, &c, Q), POE_ERR_KNOTS,
                 "a knot of multiplicity p");
    P[4] = (poe_real)INFINITY;
    check_status(poe_bspline_insert_knot(&b, P, 3, (poe_real)0.25, &c, Q), POE_ERR_NONFINITE,
                 "insert into an Inf control point");
}

static void check_errors(void)
{
    poe_bspline b;
    poe_real U[12] = {0, 0, 0, 0, 1, 2, 3, 3, 3, 3}, B[24], P[16] = {0};
    int first;
    check_status(poe_bspline_init(&b, 3, 6, U), POE_OK, "valid knots");
    U[5] = (poe_real)0.5;
    check_status(poe_bspline_init(&b, 3, 6, U), POE_ERR_KNOTS, "decreasing knots");
    U[5] = 1;
    U[4] = 0;
    check_status(poe_bspline_init(&b, 3, 6, U), POE_ERR_KNOTS, "knot repeated p + 2 times");
    U[4] = (poe_real)NAN;
    check_status(poe_bspline_init(&b, 3, 6, U), POE_ERR_NONFINITE, "NaN knot");
    check_status(poe_bspline_init(&b, 7, 9, U), POE_ERR_SIZE, "degree 7");
    check_status(poe_bspline_init(&b, 3, 3, U), POE_ERR_SIZE, "too few control points");
    check_status(poe_bspline_uniform(&b, 3, POE_MAX_CONTROL_POINTS + 1, 0, 1), POE_ERR_SIZE,
                 "too many control points");
    check_status(poe_bspline_uniform(&b, 3, 6, 1, 1), POE_ERR_KNOTS, "empty domain");
    poe_bspline_uniform(&b, 3, 6, 0, 1);
    check_status(poe_bspline_basis(&b, (poe_real)1.5, 1, &first, B), POE_ERR_ARGUMENT,
                 "t outside the domain");
    check_status(poe_bspline_basis(&b, (poe_real)NAN, 1, &first, B), POE_ERR_NONFINITE, "t NaN");
    check_status(poe_bspline_basis(&b, (poe_real)0.5, 4, &first, B), POE_ERR_ARGUMENT,
                 "fourth derivative");
    P[3] = (poe_real)INFINITY;
    check_status(poe_bspline_eval(&b, P, 2, (poe_real)0.5, B, NULL, NULL, NULL), POE_ERR_NONFINITE,
                 "Inf control point");
}

/* More curves than POE_MAX_JOINTS are refused. */
static void check_size_limit(void)
{
    static poe_real P[8 * (POE_MAX_JOINTS + 1)], q[POE_MAX_JOINTS + 1];
    poe_bspline bs;
    poe_bspline_uniform(&bs, 3, 8, 0, 1);
    check_status(poe_bspline_eval(&bs, P, POE_MAX_JOINTS + 1, (poe_real)0.5, q, NULL, NULL, NULL),
                 POE_ERR_SIZE, "bspline eval of N + 1 curves");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static poe_real nknots[12], nP[8 * 3], nlo, nhi, nt, nout[12];
static poe_bspline nbs;

static poe_status c_bs_uniform(void) { return poe_bspline_uniform(&nbs, 3, 8, nlo, nhi); }
static poe_status c_bs_init(void) { return poe_bspline_init(&nbs, 3, 8, nknots); }
static poe_status c_bs_basis(void)
{
    int first;
    poe_bspline_uniform(&nbs, 3, 8, 0, 1);
    return poe_bspline_basis(&nbs, nt, 2, &first, nout);
}
static poe_status c_bs_eval(void)
{
    poe_bspline_uniform(&nbs, 3, 8, 0, 1);
    return poe_bspline_eval(&nbs, nP, 3, nt, nout, nout + 3, nout + 6, nout + 9);
}

static void reset_inputs(rng *r, void *unused)
{
    int i;
    (void)unused;
    rng_fill(r, nP, 24, 1);
    nt = (poe_real)0.5;
    nlo = -1;
    nhi = 2;
    for (i = 0; i < 12; ++i)
        nknots[i] = (poe_real)(i < 4 ? 0 : (i >= 8 ? 1 : (i - 3) * 0.2));
}

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"bspline uniform t0", &nlo, 1, c_bs_uniform, 0},
        {"bspline uniform t1", &nhi, 1, c_bs_uniform, 0},
        {"bspline knots", nknots, 12, c_bs_init, 0}, {"bspline basis t", &nt, 1, c_bs_basis, 0},
        {"bspline eval P", nP, 24, c_bs_eval, 0}, {"bspline eval t", &nt, 1, c_bs_eval, 0},
    };
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), reset_inputs, NULL, r);
}

int main(void)
{
    rng r = {0x51ed270b27ee5ad1ULL};
    poe_bspline b;
    int p, k;
    for (p = 1; p <= POE_MAX_DEGREE; ++p) {
        poe_bspline_uniform(&b, p, p + 7, (poe_real)-1, (poe_real)2);
        check_basis(&r, &b);
        for (k = 0; k < 3; ++k) {
            random_knots(&r, p, p + 6 + k, k != 1, &b);
            check_basis(&r, &b);
        }
    }
    check_insertion(&r);
    check_insertion_errors();
    check_errors();
    check_size_limit();
    check_nonfinite_inputs(&r);
    return check_summary("test_bspline");
}
