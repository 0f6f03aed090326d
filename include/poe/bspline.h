/* poe/bspline.h - B-spline curves: basis functions, their derivatives, and
 * evaluation of n curves that share one knot vector (paper, eq. 5:
 * q(t, P) = sum_i B_i(t) p_i).
 *
 * A poe_bspline is the basis: degree p and a knot vector of m + p + 1
 * non-decreasing knots for m control points. The curve is defined on
 * [knots[p], knots[m]]; at any t there, at most p + 1 basis functions are
 * nonzero, so evaluation takes bounded time (a binary search for the knot
 * span, then O(p^2)). Control points of n curves are an m x n row-major
 * array: P[i * n + j] is control point i of curve (joint) j. */
#ifndef POE_BSPLINE_H
#define POE_BSPLINE_H

#include "poe/config.h"
#include "poe/status.h"

#define POE_MAX_DEGREE 5
#define POE_MAX_KNOTS (POE_MAX_CONTROL_POINTS + POE_MAX_DEGREE + 1)

typedef struct poe_bspline {
    int      degree;                /* p, 1..POE_MAX_DEGREE */
    int      m;                     /* control points, p + 1..POE_MAX_CONTROL_POINTS */
    poe_real knots[POE_MAX_KNOTS];  /* m + p + 1 non-decreasing knots */
} poe_bspline;

/* The clamped uniform basis on [t0, t1]: p + 1 knots at each end and
 * m - p - 1 evenly spaced interior knots, so that the curve starts at the
 * first control point and ends at the last. */
poe_status poe_bspline_uniform(poe_bspline *b, int degree, int m, poe_real t0, poe_real t1);

/* The basis of any knot vector (m + degree + 1 values): non-decreasing,
 * finite, no knot repeated more than degree + 1 times, no nonzero
 * difference of neighbours below the smallest normal number (DBL_MIN or
 * FLT_MIN), and a domain knots[degree] < knots[m] (else POE_ERR_KNOTS). */
poe_status poe_bspline_init(poe_bspline *b, int degree, int m, const poe_real *knots);

/* Checks a basis however it was made (e.g. a static initializer). */
poe_status poe_bspline_check(const poe_bspline *b);

/* The domain [*t0, *t1] of the curve. */
poe_status poe_bspline_domain(const poe_bspline *b, poe_real *t0, poe_real *t1);

/* The nonzero basis functions at t and their derivatives up to order
 * nderiv (0..3): *first receives the index of the first nonzero function,
 * and B[k * (p + 1) + r] = d^k B_{first + r} / dt^k (t) for k = 0..nderiv,
 * r = 0..p (B holds (nderiv + 1)(p + 1) values). t outside the domain gives
 * POE_ERR_ARGUMENT. Derivatives above the degree are zero. Derivatives grow
 * as 1 / span^k: one that overflows gives POE_ERR_NONFINITE. */
poe_status poe_bspline_basis(const poe_bspline *b, poe_real t, int nderiv, int *first,
                             poe_real *B);

/* Position, velocity, acceleration and jerk (each n values, any may be
 * NULL) of the n curves with control points P (m x n) at t. */
poe_status poe_bspline_eval(const poe_bspline *b, const poe_real *P, int n, poe_real t,
                            poe_real *q, poe_real *qd, poe_real *qdd, poe_real *qddd);

/* Boehm's knot insertion (Piegl & Tiller, algorithm A5.1, one knot): the
 * basis out of b's knots with u added (knots[p] < u < knots[m], its
 * multiplicity in b below p) and the m + 1 control points Q (x n curves)
 * of the same curves, sum_i B'_i(t) Q_i = sum_i B_i(t) P_i for every t:
 * Q_i = a_i P_i + (1 - a_i) P_{i-1}, a_i = (u - u_i) / (u_{i+p} - u_i), on
 * the p control points whose basis functions cover u, P moved up by one
 * after them. Q may be P (in place) when it holds (m + 1) x n values, and
 * out may be b. */
poe_status poe_bspline_insert_knot(const poe_bspline *b, const poe_real *P, int n, poe_real u,
                                   poe_bspline *out, poe_real *Q);

/* Every nonempty knot span split into `parts` equal spans (parts - 1 knots
 * inserted in each): the basis out and its control points Q (out->m x n,
 * out->m = m + (parts - 1) x the number of spans) of the same curves. A
 * clamped uniform basis stays one (to rounding): m - p spans become
 * parts (m - p). Q may be P when it holds out->m x n values, and out may
 * be b. POE_ERR_SIZE when out->m would exceed POE_MAX_CONTROL_POINTS. */
poe_status poe_bspline_subdivide(const poe_bspline *b, const poe_real *P, int n, int parts,
                                 poe_bspline *out, poe_real *Q);

#endif
