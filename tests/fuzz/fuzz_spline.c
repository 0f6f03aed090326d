/* Fuzz target: B-spline bases and curves (poe/bspline.h) and the
 * trajectories built on them (poe/trajectory.h); see fuzz.h for the
 * invariants. Besides "a status, and POE_OK only with finite outputs" it
 * checks what holds for any valid basis: the nonzero functions at t are
 * those of the span poe_bspline_basis names, they are nonnegative and sum
 * to 1; and the variable map of a trajectory round-trips. */
#include "fuzz.h"

#define MAXP (POE_MAX_CONTROL_POINTS * POE_MAX_JOINTS)

#ifdef POE_FLOAT
#define TOL_UNITY 1e-4
#else
#define TOL_UNITY 1e-10
#endif

static poe_real P[MAXP], dP[MAXP], x[MAXP], x2[MAXP], xl[MAXP], xu[MAXP];

/* A time: usually a fraction of the domain [t0, t1], sometimes any number. */
static poe_real read_time(fz *f, poe_real t0, poe_real t1)
{
    const unsigned form = fz_u8(f);
    if (form < 200) {
        const double s = (double)fz_u16(f) / 65535.0;
        return fz_real_of((double)t0 + s * ((double)t1 - (double)t0));
    }
    if (form < 220)
        return form & 1 ? t0 : t1;
    return fz_real(f, 1);
}

/* A knot vector of `count` knots: non-decreasing steps (repeats included),
 * or raw numbers. */
static void read_knots(fz *f, poe_real *U, int count)
{
    int k;
    if (fz_u8(f) & 1) {
        fz_fill(f, U, count, 2);
        return;
    }
    U[0] = fz_real(f, 1);
    for (k = 1; k < count; ++k) {
        const unsigned step = fz_u8(f) % 4;
        poe_real h = step == 0 ? 0 : (step == 1 ? 1 : fz_real(f, 0.5));
        U[k] = U[k - 1] + (h < 0 ? -h : h);
    }
}

/* o: the outputs of an evaluation, out[r] where bit r of which is set and
 * NULL elsewhere (q, qd, qdd, qddd), each poisoned with NaN over count
 * values. */
static void pick_outputs(unsigned which, int count, poe_real *const out[4], poe_real *o[4])
{
    int r;
    for (r = 0; r < 4; ++r)
        if ((o[r] = which & (1u << r) ? out[r] : NULL))
            fz_poison(o[r], count);
}

static void check_basis(fz *f, const poe_bspline *b)
{
    poe_real B[4 * (POE_MAX_DEGREE + 1)], t0 = 0, t1 = 1, q[POE_MAX_JOINTS],
        qd[POE_MAX_JOINTS], qdd[POE_MAX_JOINTS], qddd[POE_MAX_JOINTS];
    poe_status st, valid;
    int evals, e;
    valid = poe_bspline_check(b);
    FUZZ_STATUS(valid, "poe_bspline_check");
    st = poe_bspline_domain(b, &t0, &t1);
    FUZZ_CHECK(st == valid, "poe_bspline_domain and poe_bspline_check disagree");
    FUZZ_CHECK(st != POE_OK || (isfinite(t0) && isfinite(t1) && t0 < t1), "domain");
    evals = (int)(fz_u8(f) % 8) + 1;
    for (e = 0; e < evals && f->n; ++e) {
        const poe_real t = read_time(f, t0, t1);
        const int nderiv = (int)(fz_u8(f) % 6) - 1, p = b->degree;
        const int nb = (nderiv >= 0 && nderiv <= 3 && p >= 0 && p <= POE_MAX_DEGREE)
                           ? (nderiv + 1) * (p + 1)
                           : 0;
        int first = -99, r;
        fz_poison(B, 4 * (POE_MAX_DEGREE + 1));
        st = poe_bspline_basis(b, t, nderiv, &first, B);
        FUZZ_OK_FINITE(st, B, nb, "poe_bspline_basis");
        FUZZ_CHECK(st == POE_OK || valid != POE_OK || nderiv < 0 || nderiv > 3 ||
                       !(t >= t0 && t <= t1) || (st == POE_ERR_NONFINITE && nderiv > 0),
                   "poe_bspline_basis refuses a valid call");
        if (st == POE_OK) {
            double sum = 0;
            FUZZ_CHECK(first >= 0 && first + p < b->m, "first nonzero function out of range");
            for (r = 0; r <= p; ++r) {
                FUZZ_CHECK(B[r] >= -TOL_UNITY, "negative basis function");
                sum += (double)B[r];
            }
            FUZZ_CHECK(fabs(sum - 1) <= TOL_UNITY * (p + 1), "basis is no partition of unity");
        }
        {
            const int n = (int)(fz_u8(f) % (POE_MAX_JOINTS + 3)) - 1;
            const unsigned which = fz_u8(f);
            const int count = n >= 1 && n <= POE_MAX_JOINTS ? n : 1;
            poe_real *o[4];
            if (valid == POE_OK && n >= 1 && n <= POE_MAX_JOINTS)
                fz_fill(f, P, b->m * n, 2);
            pick_outputs(which, count, (poe_real *const[4]){q, qd, qdd, qddd}, o);
            st = poe_bspline_eval(b, P, n, t, o[0], o[1], o[2], o[3]);
            FUZZ_STATUS(st, "poe_bspline_eval");
            for (r = 0; r < 4; ++r)
                FUZZ_CHECK(st != POE_OK || !o[r] || fz_finite(o[r], count),
                           "poe_bspline_eval: POE_OK with an output not finite");
        }
    }
}

static void bspline(fz *f)
{
    static poe_bspline b;
    const unsigned form = fz_u8(f) % 3;
    const int degree = (int)(fz_u8(f) % 8) - 1;
    const int m = (int)(fz_u8(f) % (POE_MAX_CONTROL_POINTS + 4)) - 2;
    poe_status st;
    memset(&b, 0, sizeof b); /* no state from the previous input */
    if (form == 0) {
        poe_real U[POE_MAX_KNOTS];
        const int count = m + degree + 1;
        read_knots(f, U, count >= 1 && count <= POE_MAX_KNOTS ? count : 1);
        st = poe_bspline_init(&b, degree, m, U);
        FUZZ_STATUS(st, "poe_bspline_init");
        FUZZ_CHECK(st != POE_OK || poe_bspline_check(&b) == POE_OK, "init OK, check not");
    } else if (form == 1) {
        const poe_real t0 = fz_real(f, 1), t1 = fz_real(f, 4);
        st = poe_bspline_uniform(&b, degree, m, t0, t1);
        FUZZ_STATUS(st, "poe_bspline_uniform");
        FUZZ_CHECK(st != POE_OK || poe_bspline_check(&b) == POE_OK,
                   "poe_bspline_uniform OK but the basis is not valid");
    } else { /* a basis as a static initializer could have it */
        int k;
        b.degree = degree;
        b.m = m;
        for (k = 0; k < POE_MAX_KNOTS; ++k)
            b.knots[k] = 0;
        read_knots(f, b.knots, m + degree + 1 >= 1 && m + degree + 1 <= POE_MAX_KNOTS
                                   ? m + degree + 1
                                   : POE_MAX_KNOTS);
    }
    check_basis(f, &b);
}

static void trajectory(fz *f)
{
    static poe_trajectory tr;
    static const int degrees[8] = {3, 3, 5, 5, 1, 2, 4, 6};
    const int degree = degrees[fz_u8(f) % 8];
    const int m = (int)(fz_u8(f) % (POE_MAX_CONTROL_POINTS + 4)) - 2;
    const int n = (int)(fz_u8(f) % (POE_MAX_JOINTS + 3)) - 1;
    const int fs = (int)(fz_u8(f) % 3), fe = (int)(fz_u8(f) % 3);
    poe_real q0[POE_MAX_JOINTS], q1[POE_MAX_JOINTS], lo[POE_MAX_JOINTS], hi[POE_MAX_JOINTS];
    poe_real q[POE_MAX_JOINTS], qd[POE_MAX_JOINTS], qdd[POE_MAX_JOINTS], qddd[POE_MAX_JOINTS];
    poe_real T, t;
    poe_status st;
    int nv, k, evals;
    memset(&tr, 0, sizeof tr);
    st = poe_trajectory_init(&tr, degree, m, n, fs, fe);
    FUZZ_STATUS(st, "poe_trajectory_init");
    if (st != POE_OK)
        return;
    if (fz_u8(f) & 1) {
        st = poe_trajectory_set_rest(&tr, (int)(fz_u8(f) % 3), (int)(fz_u8(f) % 3));
        FUZZ_STATUS(st, "poe_trajectory_set_rest");
    }
    nv = poe_trajectory_num_variables(&tr);
    FUZZ_CHECK(nv >= 0 && nv <= m * n, "number of variables");
    if (nv < 0 || nv > MAXP)
        return;
    fz_fill(f, q0, n, 2);
    fz_fill(f, q1, n, 2);
    fz_fill(f, x, nv, 2);
    for (k = 0; k < 4; ++k) { /* a few indices */
        const int i = (int)(fz_u8(f) % (unsigned)(m + 2)) - 1;
        const int j = (int)(fz_u8(f) % (unsigned)(n + 2)) - 1;
        const int v = poe_trajectory_variable_index(&tr, i, j);
        FUZZ_CHECK(v >= -1 && v < nv, "poe_trajectory_variable_index out of range");
    }
    fz_poison(P, m * n);
    st = poe_trajectory_control_points(&tr, x, fz_u8(f) == 255 ? NULL : q0, q1, P);
    FUZZ_OK_FINITE(st, P, m * n, "poe_trajectory_control_points");
    if (st == POE_OK) {
        fz_poison(x2, nv);
        st = poe_trajectory_variables(&tr, P, x2);
        FUZZ_OK_FINITE(st, x2, nv, "poe_trajectory_variables");
        FUZZ_CHECK(st != POE_OK || memcmp(x, x2, sizeof(poe_real) * (size_t)nv) == 0,
                   "variables of the control points of x are not x");
    }
    fz_poison(x2, nv);
    st = poe_trajectory_straight_line(&tr, q0, q1, x2);
    FUZZ_OK_FINITE(st, x2, nv, "poe_trajectory_straight_line");
    fz_fill(f, dP, m * n, 3);
    fz_poison(x2, nv);
    st = poe_trajectory_gradient(&tr, dP, x2);
    FUZZ_OK_FINITE(st, x2, nv, "poe_trajectory_gradient");
    fz_fill(f, lo, n, 3);
    fz_fill(f, hi, n, 3);
    st = poe_trajectory_bounds(&tr, lo, hi, xl, xu);
    FUZZ_STATUS(st, "poe_trajectory_bounds");
    for (k = 0; st == POE_OK && k < nv; ++k)
        FUZZ_CHECK(xl[k] <= xu[k], "bounds: lower above upper");

    if (poe_trajectory_control_points(&tr, x, q0, q1, P) != POE_OK)
        fz_fill(f, P, m * n, 2);
    T = fz_real(f, 1);
    if (T < 0)
        T = -T;
    evals = (int)(fz_u8(f) % 6) + 1;
    for (k = 0; k < evals && f->n; ++k) {
        const unsigned which = fz_u8(f);
        poe_real *o[4];
        int r;
        t = read_time(f, 0, T);
        pick_outputs(which, n, (poe_real *const[4]){q, qd, qdd, qddd}, o);
        st = poe_trajectory_eval(&tr, P, T, t, o[0], o[1], o[2], o[3]);
        FUZZ_STATUS(st, "poe_trajectory_eval");
        for (r = 0; r < 4; ++r)
            FUZZ_CHECK(st != POE_OK || !o[r] || fz_finite(o[r], n),
                       "poe_trajectory_eval: POE_OK with an output not finite");
        fz_poison(q, n);
        fz_poison(qd, n);
        fz_poison(qdd, n);
        st = poe_trajectory_eval_dT(&tr, P, T, t, q, qd, qdd);
        FUZZ_OK_FINITE(st, q, n, "poe_trajectory_eval_dT dq/dT");
        FUZZ_OK_FINITE(st, qd, n, "poe_trajectory_eval_dT dqd/dT");
        FUZZ_OK_FINITE(st, qdd, n, "poe_trajectory_eval_dT dqdd/dT");
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz f;
    f.p = data;
    f.n = size;
    if (fz_u8(&f) % 3 < 2)
        bspline(&f);
    else
        trajectory(&f);
    return 0;
}
