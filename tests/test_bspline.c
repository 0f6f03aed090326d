/* B-spline bases and trajectories: partition of unity, the basis against a
 * direct evaluation of the Cox-de Boor recursion, derivatives against
 * central differences, rest at both ends, the convex hull, time scaling,
 * the variable map, and bad input. */
#include <string.h>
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

static void check_trajectory(rng *r, int degree)
{
    const int n = 4, m = 9;
    poe_trajectory tr;
    poe_real q0[4], q1[4], x[64 * 4], P[64 * 4], q[4], qd[4], qdd[4], back[64 * 4];
    poe_real lo[4] = {-1, -2, (poe_real)-0.5, -3}, hi[4] = {1, 2, (poe_real)0.5, 3};
    poe_real xl[64 * 4], xu[64 * 4];
    const poe_real T = (poe_real)2.5;
    const poe_real zero[4] = {0, 0, 0, 0};
    int fs, fe, k, j, nx;
    char what[128];
    for (fs = 0; fs < 2; ++fs)
        for (fe = 0; fe < 2; ++fe) {
            check_status(poe_trajectory_init(&tr, degree, m, n, fs, fe), POE_OK, "init");
            nx = poe_trajectory_num_variables(&tr);
            check_true(nx == (m - 2 * ((degree + 1) / 2) + fs + fe) * n, "variable count %d", nx);
            for (j = 0; j < n; ++j) {
                q0[j] = (poe_real)(lo[j] * 0.9 * rng_uniform(r));
                q1[j] = (poe_real)(hi[j] * 0.9 * rng_uniform(r));
            }
            /* random variables inside the bounds, stretched to the bounds */
            poe_trajectory_bounds(&tr, lo, hi, xl, xu);
            for (k = 0; k < nx; ++k)
                x[k] = xl[k] + (xu[k] - xl[k]) * (poe_real)((rng_uniform(r) + 1) / 2);
            check_status(poe_trajectory_control_points(&tr, x, q0, q1, P), POE_OK, "control points");
            poe_trajectory_variables(&tr, P, back);
            check_near_r("variables(control_points(x)) = x", back, x, nx, 0);
            /* rest at both ends: exactly */
            poe_trajectory_eval(&tr, P, T, 0, q, qd, qdd, NULL);
            snprintf(what, sizeof what, "degree %d: qd(0) = 0", degree);
            check_near_r(what, qd, zero, n, 0);
            if (degree == 5)
                check_near_r("quintic: qdd(0) = 0", qdd, zero, n, TOL_ID);
            check_near_r("q(0) = start", q, fs ? x : q0, n, TOL_ID);
            poe_trajectory_eval(&tr, P, T, T, q, qd, qdd, NULL);
            check_near_r("qd(T) = 0", qd, zero, n, TOL_ID);
            if (degree == 5)
                check_near_r("quintic: qdd(T) = 0", qdd, zero, n, TOL_ID);
            check_near_r("q(T) = end", q, fe ? x + nx - n : q1, n, TOL_ID);
            /* the convex hull: a dense sample stays within the limits */
            {
                int inside = 1;
                for (k = 0; k <= 400; ++k) {
                    poe_trajectory_eval(&tr, P, T, T * (poe_real)k / 400, q, NULL, NULL, NULL);
                    for (j = 0; j < n; ++j)
                        inside &= q[j] >= lo[j] - TOL_ID && q[j] <= hi[j] + TOL_ID;
                }
                check_true(inside, "limits on control points bound the path");
            }
            /* dJ/dx by the chain rule, for J = c . P (linear) */
            {
                poe_real c[64 * 4], dx[64 * 4], fd[64 * 4], xp[64 * 4], Pp[64 * 4];
                rng_fill(r, c, m * n, 1.0);
                poe_trajectory_gradient(&tr, c, dx);
                for (k = 0; k < nx; ++k) {
                    double Jp = 0, Jm = 0;
                    memcpy(xp, x, sizeof(poe_real) * nx);
                    xp[k] += 1;
                    poe_trajectory_control_points(&tr, xp, q0, q1, Pp);
                    for (j = 0; j < m * n; ++j)
                        Jp += (double)(c[j] * Pp[j]);
                    for (j = 0; j < m * n; ++j)
                        Jm += (double)(c[j] * P[j]);
                    fd[k] = (poe_real)(Jp - Jm);
                }
                check_near_r("trajectory gradient chain rule", dx, fd, nx, TOL_ID * 10);
            }
        }
    /* the straight line has evenly spaced control points and ends at rest */
    poe_trajectory_init(&tr, degree, m, n, 0, 0);
    poe_trajectory_straight_line(&tr, q0, q1, x);
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    poe_trajectory_eval(&tr, P, T, T / 2, q, NULL, NULL, NULL);
    for (j = 0; j < n; ++j)
        back[j] = (q0[j] + q1[j]) / 2;
    check_near_r("straight line passes the midpoint at T/2", q, back, n, TOL_ID);
    /* d/dT at fixed s against central differences */
    {
        const double h = FD_STEP;
        poe_real dq[4], dqd[4], dqdd[4], a[3][4], b[3][4], fd[8];
        const poe_real s = (poe_real)0.37;
        poe_trajectory_eval_dT(&tr, P, T, s * T, dq, dqd, dqdd);
        poe_trajectory_eval(&tr, P, (poe_real)(T + h), (poe_real)(s * (T + h)), a[0], a[1], a[2], NULL);
        poe_trajectory_eval(&tr, P, (poe_real)(T - h), (poe_real)(s * (T - h)), b[0], b[1], b[2], NULL);
        for (j = 0; j < n; ++j) {
            fd[j] = (poe_real)((a[1][j] - b[1][j]) / (2 * h));
            fd[4 + j] = (poe_real)((a[2][j] - b[2][j]) / (2 * h));
        }
        check_near_r("dqd/dT at fixed t/T", dqd, fd, n, TOL_FD);
        check_near_r("dqdd/dT at fixed t/T", dqdd, fd + 4, n, TOL_FD);
        check_near_r("dq/dT at fixed t/T", dq, zero, n, 0);
    }
}

/* An end that is not at rest: one control point tied to its configuration,
 * the next r - 1 free, so its velocity follows them. */
static void check_moving_ends(int degree)
{
    const int n = 2, m = 9, r = (degree + 1) / 2;
    poe_trajectory tr;
    poe_real q0[2] = {0, 1}, q1[2] = {2, -1}, x[64], P[64], back[64], q[2], qd[2];
    const poe_real T = 2;
    int k, nx;
    poe_trajectory_init(&tr, degree, m, n, 0, 0);
    check_status(poe_trajectory_set_rest(&tr, 0, 1), POE_OK, "set_rest");
    check_status(poe_trajectory_set_rest(&tr, 2, 1), POE_ERR_ARGUMENT, "set_rest 2");
    poe_trajectory_set_rest(&tr, 0, 1);
    nx = poe_trajectory_num_variables(&tr);
    check_true(nx == (m - 1 - r) * n, "moving start: %d variables", nx);
    check_true(poe_trajectory_variable_index(&tr, 1, 0) == 0, "row 1 is a variable");
    for (k = 0; k < nx; ++k)
        x[k] = (poe_real)(0.5 + 0.1 * k);
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    poe_trajectory_variables(&tr, P, back);
    check_near_r("moving start: variables round trip", back, x, nx, 0);
    poe_trajectory_eval(&tr, P, T, 0, q, qd, NULL, NULL);
    check_near_r("moving start: q(0) = start", q, q0, n, TOL_ID);
    check_true(fabs((double)qd[0]) > 0.1, "moving start: qd(0) = %g is free", (double)qd[0]);
    poe_trajectory_eval(&tr, P, T, T, q, qd, NULL, NULL);
    check_true(fabs((double)qd[0]) < TOL_ID, "the end is still at rest");
    poe_trajectory_straight_line(&tr, q0, q1, x);
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    poe_trajectory_eval(&tr, P, T, T, q, NULL, NULL, NULL);
    check_near_r("moving start: the straight line still ends at the goal", q, q1, n, TOL_ID);
}

static void check_errors(void)
{
    poe_bspline b;
    poe_trajectory tr;
    poe_real U[12] = {0, 0, 0, 0, 1, 2, 3, 3, 3, 3}, B[24], P[16] = {0};
    int first;
    check_status(poe_bspline_init(&b, 3, 6, U), POE_OK, "valid knots");
    U[5] = (poe_real)0.5;
    check_status(poe_bspline_init(&b, 3, 6, U), POE_ERR_KNOTS, "decreasing knots");
    U[5] = 1, U[4] = 0;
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
    check_status(poe_trajectory_init(&tr, 4, 8, 2, 0, 0), POE_ERR_ARGUMENT, "quartic trajectory");
    check_status(poe_trajectory_init(&tr, 5, 5, 2, 0, 0), POE_ERR_SIZE, "quintic, 5 points");
    poe_trajectory_init(&tr, 3, 6, 2, 0, 0);
    check_status(poe_trajectory_eval(&tr, P, -1, 0, B, NULL, NULL, NULL), POE_ERR_ARGUMENT,
                 "negative duration");
    check_status(poe_trajectory_eval(&tr, P, 1, 2, B, NULL, NULL, NULL), POE_ERR_ARGUMENT,
                 "t after T");
    check_status(poe_trajectory_control_points(&tr, P, NULL, P, B), POE_ERR_NULL,
                 "fixed start not given");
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
    check_trajectory(&r, 3);
    check_trajectory(&r, 5);
    check_moving_ends(3);
    check_moving_ends(5);
    check_errors();
    return check_summary("test_bspline");
}
