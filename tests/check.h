/* check.h - the C test harness: counts checks, prints what failed with the
 * worst error and its tolerance, and ends with "N passed, N failed".
 * Tolerances for double and float builds are set here, in one place. */
#ifndef POE_TESTS_CHECK_H
#define POE_TESTS_CHECK_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include "poe/poe.h"

#ifdef POE_FLOAT
/* From the float accuracy table of docs/testing.md (make float-accuracy:
 * the float build against the double build over 10000 random states):
 * TOL_GOLDEN about three times its largest error on the tests' models
 * (ABA on the planar 5R, 3.6e-4); TOL_ID twice the largest of one RNEA, derivative
 * or CRBA result (1.5e-5), since an identity compares two; TOL_FD the
 * rounding of a central difference, RNEA's error (at most 2.4e-6 of
 * max |tau|) over FD_STEP, 8e-4 of max |tau|, with room where the
 * derivative is small next to tau. */
#define TOL_GOLDEN 1e-3   /* against Pinocchio's double results, relative */
#define TOL_FD 5e-3       /* analytic derivative against central differences */
#define TOL_ID 3e-5       /* algebraic identities */
#define FD_STEP 3e-3
#else
#define TOL_GOLDEN 1e-10
#define TOL_FD 1e-6
#define TOL_ID 1e-11
#define FD_STEP 1e-6
#endif

static int check_passed, check_failed;

static inline void check_true(int ok, const char *fmt, ...)
{
    va_list ap;
    if (ok) {
        ++check_passed;
        return;
    }
    ++check_failed;
    printf("FAIL: ");
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    printf("\n");
}

/* max |a - b| <= tol * max(1, max |b|); prints the worst entry if not. */
static inline void check_near(const char *what, const poe_real *a, const double *b, int count,
                       double tol)
{
    double scale = 1, worst = 0;
    int k, at = 0;
    for (k = 0; k < count; ++k)
        scale = fmax(scale, fabs(b[k]));
    for (k = 0; k < count; ++k) {
        const double e = fabs((double)a[k] - b[k]);
        if (!(e <= worst)) { /* NaN counts as worst */
            worst = e;
            at = k;
        }
    }
    check_true(worst <= tol * scale, "%s: worst error %.3g at [%d] (got %.17g, want %.17g), "
               "tolerance %.3g x scale %.3g", what, worst, at, count ? (double)a[at] : 0.0,
               count ? b[at] : 0.0, tol, scale);
}

/* check_near for two poe_real arrays */
static inline void check_near_r(const char *what, const poe_real *a, const poe_real *b, int count,
                         double tol)
{
    static double bd[4096];
    int k;
    for (k = 0; k < count && k < 4096; ++k)
        bd[k] = (double)b[k];
    check_near(what, a, bd, count < 4096 ? count : 4096, tol);
}

static inline void check_status(poe_status got, poe_status want, const char *what)
{
    check_true(got == want, "%s: status %s, want %s", what, poe_status_string(got),
               poe_status_string(want));
}

static inline int check_summary(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, check_passed, check_failed);
    return check_failed != 0;
}

/* Deterministic pseudo-random numbers in [-1, 1) (xorshift64*). */
typedef struct rng {
    unsigned long long s;
} rng;

static inline double rng_uniform(rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return (double)((r->s * 2685821657736338717ULL) >> 11) / 4503599627370496.0 - 1.0;
}

static inline void rng_fill(rng *r, poe_real *x, int count, double scale)
{
    int k;
    for (k = 0; k < count; ++k)
        x[k] = (poe_real)(scale * rng_uniform(r));
}

/* One input of the calls that check_nonfinite poisons: count values at x. */
typedef struct nonfinite_case {
    const char *what;
    poe_real *x;
    int count;
    poe_status (*call)(void); /* on the file's inputs, x among them */
    int flags;
} nonfinite_case;
#define NONFINITE_INF_OK 1 /* +-Inf is a value here (a missing limit) */
#define NONFINITE_LOWER 2  /* a 3x3 of which only the lower triangle is read */

/* NaN, +Inf and -Inf in turn in each value of each case's input, one at a
 * time, after reset(r, inputs) made every input valid again: the call must return
 * POE_OK on the valid inputs and POE_ERR_NONFINITE on the poisoned ones
 * (where Inf is a value, accept it or refuse it as POE_ERR_LIMITS, never
 * turn it into a NaN result). */
static inline void check_nonfinite(const nonfinite_case *cases, int ncases,
                                   void (*reset)(rng *, void *), void *inputs, rng *r)
{
    const poe_real bad[3] = {(poe_real)NAN, (poe_real)INFINITY, (poe_real)-INFINITY};
    int c, k, v, tried = 0, wrong = 0;
    for (c = 0; c < ncases; ++c) {
        const nonfinite_case *cs = &cases[c];
        for (k = 0; k < cs->count; ++k)
            for (v = 0; v < 3 && !(cs->flags & NONFINITE_LOWER && k % 3 > k / 3); ++v) {
                poe_status st;
                poe_real keep;
                reset(r, inputs);
                check_status(cs->call(), POE_OK, cs->what); /* valid as set */
                keep = cs->x[k];
                cs->x[k] = bad[v];
                st = cs->call();
                ++tried;
                if (cs->flags & NONFINITE_INF_OK && v > 0) {
                    check_true(st == POE_OK || st == POE_ERR_LIMITS || st == POE_ERR_NONFINITE,
                               "%s[%d] = %g: status %s", cs->what, k, (double)bad[v],
                               poe_status_string(st));
                } else if (st != POE_ERR_NONFINITE) {
                    ++wrong;
                    check_true(0, "%s[%d] = %g: status %s, want %s", cs->what, k,
                               (double)bad[v], poe_status_string(st),
                               poe_status_string(POE_ERR_NONFINITE));
                }
                cs->x[k] = keep;
            }
    }
    check_true(wrong == 0, "NaN and Inf in %d inputs: %d not refused as non-finite", tried, wrong);
}

#endif
