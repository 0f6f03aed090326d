/* SO(3) and SE(3) (se3.c): identities on random and near-singular inputs,
 * log(exp(x)) = x, exp(log(T)) = T, Ad_{exp(x)} = exp(ad_x), the dual
 * pairings, inverses and left Jacobians against finite differences; the
 * logarithm at and near pi (half-turns built exactly, R = 2 n n^T - 1) and
 * of matrices that are no rotation; NaN and Inf in every input. */
#include "models.h"

#define PI 3.14159265358979323846

static void twist_scaled(rng *r, poe_real x[6], double angle)
{
    poe_real n = 0;
    int k;
    rng_fill(r, x, 6, 1.0);
    for (k = 0; k < 3; ++k)
        n += x[k] * x[k];
    n = (poe_real)sqrt((double)n);
    for (k = 0; k < 3; ++k)
        x[k] = (poe_real)(x[k] / n * angle);
}

static void tf_to12(const poe_transform *T, poe_real out[12])
{
    int i;
    for (i = 0; i < 9; ++i)
        out[i] = T->R[i / 3][i % 3];
    for (i = 0; i < 3; ++i)
        out[9 + i] = T->p[i];
}

/* exp of a 6x6 matrix by scaling and squaring of a Taylor series (test only). */
static void mat6_exp(const poe_real A[36], poe_real E[36])
{
    double S[36], P[36], term[36], tmp[36];
    int i, j, k, it, sq = 6;
    for (i = 0; i < 36; ++i) {
        S[i] = A[i] / (double)(1 << sq);
        P[i] = term[i] = (i % 7 == 0);
    }
    for (it = 1; it < 30; ++it) {
        for (i = 0; i < 6; ++i)
            for (j = 0; j < 6; ++j) {
                double s = 0;
                for (k = 0; k < 6; ++k)
                    s += term[6 * i + k] * S[6 * k + j];
                tmp[6 * i + j] = s / it;
            }
        for (i = 0; i < 36; ++i)
            P[i] += (term[i] = tmp[i]);
    }
    for (it = 0; it < sq; ++it) {
        for (i = 0; i < 6; ++i)
            for (j = 0; j < 6; ++j) {
                double s = 0;
                for (k = 0; k < 6; ++k)
                    s += P[6 * i + k] * P[6 * k + j];
                tmp[6 * i + j] = s;
            }
        for (i = 0; i < 36; ++i)
            P[i] = tmp[i];
    }
    for (i = 0; i < 36; ++i)
        E[i] = (poe_real)P[i];
}

static void check_log_exp(rng *r, double angle, const char *what)
{
    poe_real x[6], y[6], a[12], b[12];
    poe_transform T, U;
    twist_scaled(r, x, angle);
    check_status(poe_se3_exp(x, 1, &T), POE_OK, "se3_exp");
    check_status(poe_se3_log(&T, y), POE_OK, "se3_log");
    /* within rounding of pi the rotation is its own antipode, and only
     * exp(log(T)) = T below is defined */
    if (!(3.14159265358979323846 - angle < 1e3 * TOL_ID && y[0] * x[0] + y[1] * x[1] + y[2] * x[2] < 0))
        check_near_r(what, y, x, 6, TOL_ID * 100);
    check_status(poe_se3_exp(y, 1, &U), POE_OK, "se3_exp");
    tf_to12(&T, a);
    tf_to12(&U, b);
    check_near_r("exp(log(T)) = T", b, a, 12, TOL_ID);
}

/* log at exactly pi: the axis is recovered up to sign, the angle exactly */
static void check_log_pi(void)
{
    const poe_real axes[4][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.48, 0.6, 0.64}};
    int a, k;
    for (a = 0; a < 4; ++a) {
        poe_real w[3], R[9], R2[9], back[3];
        for (k = 0; k < 3; ++k)
            w[k] = (poe_real)(axes[a][k] * 3.14159265358979323846);
        poe_so3_exp(w, R);
        check_status(poe_so3_log(R, back), POE_OK, "so3_log at pi");
        poe_so3_exp(back, R2);
        check_near_r("exp(log(R)) = R at pi", R2, R, 9, TOL_ID);
        check_true(fabs(sqrt((double)(back[0] * back[0] + back[1] * back[1] + back[2] * back[2])) -
                        3.14159265358979323846) < TOL_ID * 10,
                   "so3_log at pi: angle");
    }
}

static void check_Ad_exp_ad(rng *r)
{
    poe_real x[6], A[36], adx[36], E[36];
    poe_transform T;
    twist_scaled(r, x, 2.0);
    poe_se3_exp(x, 1, &T);
    poe_se3_Ad_matrix(&T, A);
    poe_se3_ad_matrix(x, adx);
    mat6_exp(adx, E);
    check_near_r("Ad_exp(x) = exp(ad_x)", A, E, 36, TOL_ID * 10);
}

static void check_duals(rng *r)
{
    poe_real x[6], V[6], F[6], AV[6], AF[6], adV[6], adF[6], back[6];
    poe_transform T, Ti;
    twist_scaled(r, x, 2.5);
    rng_fill(r, V, 6, 1.0);
    rng_fill(r, F, 6, 1.0);
    poe_se3_exp(x, 1, &T);
    poe_se3_Ad(&T, V, AV);
    poe_se3_Ad_dual(&T, F, AF);
    { /* (Ad_T V) . F = V . (Ad_T^T F) */
        double l = 0, rr = 0;
        int k;
        for (k = 0; k < 6; ++k) {
            l += (double)(AV[k] * F[k]);
            rr += (double)(V[k] * AF[k]);
        }
        check_true(fabs(l - rr) < TOL_ID * 10, "Ad dual pairing %g vs %g", l, rr);
    }
    poe_se3_ad(x, V, adV);
    poe_se3_ad_dual(x, F, adF);
    {
        double l = 0, rr = 0;
        int k;
        for (k = 0; k < 6; ++k) {
            l += (double)(adV[k] * F[k]);
            rr += (double)(V[k] * adF[k]);
        }
        check_true(fabs(l - rr) < TOL_ID * 10, "ad dual pairing %g vs %g", l, rr);
    }
    poe_se3_inv(&T, &Ti);
    poe_se3_Ad(&Ti, V, back);
    poe_se3_Ad_inv(&T, V, AV);
    check_near_r("Ad_inv = Ad of the inverse", AV, back, 6, TOL_ID);
    poe_se3_Ad(&T, AV, back);
    check_near_r("Ad Ad_inv = 1", back, V, 6, TOL_ID);
}

/* exp([x + h d]) exp(-[x]) = exp([h J_l d]) + O(h^2): central differences of
 * log(exp(x + h d) exp(x)^-1) give J_l d. */
static void check_left_jacobian(rng *r, double angle)
{
    poe_real x[6], J[36], Ji[36], I6[36], fd[36], xp[6], xm[6], lp[6], lm[6];
    const double h = FD_STEP;
    poe_transform E, Ep, Em, Ei;
    int i, j, k;
    twist_scaled(r, x, angle);
    poe_se3_left_jacobian(x, J);
    poe_se3_left_jacobian_inv(x, Ji);
    poe_se3_exp(x, 1, &E);
    poe_se3_inv(&E, &Ei);
    for (j = 0; j < 6; ++j) {
        for (k = 0; k < 6; ++k)
            xp[k] = xm[k] = x[k];
        xp[j] += (poe_real)h;
        xm[j] -= (poe_real)h;
        poe_se3_exp(xp, 1, &Ep);
        poe_se3_exp(xm, 1, &Em);
        poe_se3_mul(&Ep, &Ei, &Ep);
        poe_se3_mul(&Em, &Ei, &Em);
        poe_se3_log(&Ep, lp);
        poe_se3_log(&Em, lm);
        for (i = 0; i < 6; ++i)
            fd[6 * i + j] = (poe_real)((lp[i] - lm[i]) / (2 * h));
    }
    check_near_r("SE(3) left Jacobian vs central differences", J, fd, 36, TOL_FD);
    for (i = 0; i < 6; ++i)
        for (j = 0; j < 6; ++j) {
            double s = 0;
            for (k = 0; k < 6; ++k)
                s += (double)(J[6 * i + k] * Ji[6 * k + j]);
            I6[6 * i + j] = (poe_real)s;
        }
    for (k = 0; k < 36; ++k)
        fd[k] = (poe_real)(k % 7 == 0);
    check_near_r("J_l J_l^-1 = 1", I6, fd, 36, TOL_ID * 10);
    { /* the SO(3) block is the SO(3) left Jacobian */
        poe_real J3[9], J3i[9];
        poe_so3_left_jacobian(x, J3);
        poe_so3_left_jacobian_inv(x, J3i);
        for (i = 0; i < 9; ++i) {
            fd[i] = J[6 * (i / 3) + i % 3];
            I6[i] = Ji[6 * (i / 3) + i % 3];
        }
        check_near_r("SO(3) left Jacobian = block of SE(3)'s", J3, fd, 9, TOL_ID);
        check_near_r("SO(3) inverse left Jacobian", J3i, I6, 9, TOL_ID);
    }
}

static void check_log_at(const poe_real R[9], const double want[3], double tol, const char *what)
{
    poe_real w[3], E[9];
    double t, dot;
    char msg[160];
    check_status(poe_so3_log(R, w), POE_OK, what);
    t = sqrt((double)(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
    check_true(t <= PI + tol, "%s: |log R| = %.17g above pi", what, t);
    poe_so3_exp(w, E);
    snprintf(msg, sizeof msg, "%s: exp(log(R)) = R", what);
    check_near_r(msg, E, R, 9, tol);
    if (want) {
        const double tw = sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]);
        dot = ((double)w[0] * want[0] + (double)w[1] * want[1] + (double)w[2] * want[2]) / tw;
        check_true(fabs(t - tw) <= tol && fabs(fabs(dot) - tw) <= tol * 10,
                   "%s: log R = %g (%g %g %g), want %g about +-(%g %g %g)", what, t,
                   (double)w[0], (double)w[1], (double)w[2], tw, want[0], want[1], want[2]);
    }
}

/* Half-turns built exactly, R = 2 n n^T - 1: the axis comes back up to
 * sign (both signs are logarithms), the angle is pi. */
static void check_log_exact_pi(void)
{
    static const double axes[][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.48, 0.6, 0.64},
                                     {0, 0.6, 0.8}, {-0.6, 0, 0.8}, {0.8, -0.6, 0},
                                     {0.70710678118654752, 0.70710678118654752, 0},
                                     {0.57735026918962576, 0.57735026918962576, -0.57735026918962576}};
    int a, k;
    for (a = 0; a < (int)(sizeof axes / sizeof axes[0]); ++a) {
        poe_real R[9], xi[6];
        double want[3];
        poe_transform T, E;
        for (k = 0; k < 9; ++k)
            R[k] = (poe_real)(2 * axes[a][k / 3] * axes[a][k % 3] - (k % 4 == 0));
        for (k = 0; k < 3; ++k)
            want[k] = PI * axes[a][k];
        check_log_at(R, want, TOL_ID * 10, "so3_log of an exact half-turn");
        /* se3: translation along and across the axis */
        tf_set(R, 0.3 + axes[a][0], -0.2, 0.5 * axes[a][2], &T);
        check_status(poe_se3_log(&T, xi), POE_OK, "se3_log of a half-turn");
        poe_se3_exp(xi, 1, &E);
        {
            poe_real a12[12], b12[12];
            tf_to12(&E, a12);
            tf_to12(&T, b12);
            check_near_r("se3: exp(log(T)) = T at a half-turn", a12, b12, 12, TOL_ID * 10);
        }
    }
}

/* Angles pi - delta, from 1e-2 down to 0 and past pi: while delta is
 * resolvable the logarithm is the rotation vector itself (its sign
 * included); below that, any of the two; above pi it wraps to the other
 * side. */
static void check_log_near_pi(void)
{
    static const double deltas[] = {1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14, 1e-16, 0,
                                    -1e-12, -1e-8, -1e-4, -1e-2};
#ifdef POE_FLOAT
    const double resolvable = 1e-3, tol = 2e-5;
#else
    const double resolvable = 1e-10, tol = 1e-12;
#endif
    static const double n[3] = {0.48, 0.6, 0.64};
    int i, k;
    for (i = 0; i < (int)(sizeof deltas / sizeof deltas[0]); ++i) {
        const double d = deltas[i], angle = PI - d;
        poe_real w[3], R[9];
        double want[3];
        char what[96];
        for (k = 0; k < 3; ++k)
            w[k] = (poe_real)(n[k] * angle);
        poe_so3_exp(w, R);
        /* above pi the same rotation is (2 pi - angle) about -n */
        for (k = 0; k < 3; ++k)
            want[k] = d >= 0 ? n[k] * angle : -n[k] * (PI + d);
        snprintf(what, sizeof what, "so3_log at pi - (%g)", d);
        check_log_at(R, want, tol * (fabs(d) >= resolvable ? 1 : 10), what);
        if (fabs(d) >= resolvable) { /* the sign is determined: compare vectors */
            poe_real back[3], wv[3];
            poe_so3_log(R, back);
            for (k = 0; k < 3; ++k)
                wv[k] = (poe_real)want[k];
            snprintf(what, sizeof what, "so3_log at pi - (%g) = the rotation vector", d);
            check_near_r(what, back, wv, 3, tol / fmax(fabs(d), 1e-3) + tol);
        }
    }
}

/* Matrices that are no rotation have no logarithm (-1: the formula gives
 * NaN); NaN or Inf entries are refused as such. */
static void check_log_refused(void)
{
    static const double bad[][9] = {
        {-1, 0, 0, 0, -1, 0, 0, 0, -1},  /* det -1: a point reflection */
        {1, 0, 0, 0, 1, 0, 0, 0, -1},    /* a mirror */
        {0, 0, 0, 0, 0, 0, 0, 0, 0},
        {2, 0, 0, 0, 2, 0, 0, 0, 2},
        {1, 1e-3, 0, 0, 1, 0, 0, 0, 1},  /* sheared */
    };
    poe_real R[9], w[3], xi[6];
    poe_transform T;
    int a, k;
    for (a = 0; a < (int)(sizeof bad / sizeof bad[0]); ++a) {
        for (k = 0; k < 9; ++k)
            R[k] = (poe_real)bad[a][k];
        check_status(poe_so3_log(R, w), POE_ERR_TRANSFORM, "so3_log of no rotation");
        tf_set(R, 0, 0, 0, &T);
        check_status(poe_se3_log(&T, xi), POE_ERR_TRANSFORM, "se3_log of no rotation");
    }
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static poe_real nw[3], nR[9], nxi[6], nV[6], nX[6], nH[16], ntheta, nout[36];
static poe_transform nTf, nTf2;

static poe_status c_so3_exp(void) { return poe_so3_exp(nw, nout); }
static poe_status c_so3_log(void) { return poe_so3_log(nR, nout); }
static poe_status c_so3_jl(void) { return poe_so3_left_jacobian(nw, nout); }
static poe_status c_so3_jli(void) { return poe_so3_left_jacobian_inv(nw, nout); }
static poe_status c_se3_exp(void) { return poe_se3_exp(nxi, ntheta, &nTf2); }
static poe_status c_se3_log(void) { return poe_se3_log(&nTf, nout); }
static poe_status c_se3_mul(void) { return poe_se3_mul(&nTf, &nTf, &nTf2); }
static poe_status c_se3_inv(void) { return poe_se3_inv(&nTf, &nTf2); }
static poe_status c_Ad(void) { return poe_se3_Ad(&nTf, nV, nout); }
static poe_status c_Ad_inv(void) { return poe_se3_Ad_inv(&nTf, nV, nout); }
static poe_status c_Ad_dual(void) { return poe_se3_Ad_dual(&nTf, nV, nout); }
static poe_status c_ad(void) { return poe_se3_ad(nV, nX, nout); }
static poe_status c_ad_dual(void) { return poe_se3_ad_dual(nV, nX, nout); }
static poe_status c_Ad_matrix(void) { return poe_se3_Ad_matrix(&nTf, nout); }
static poe_status c_ad_matrix(void) { return poe_se3_ad_matrix(nV, nout); }
static poe_status c_se3_jl(void) { return poe_se3_left_jacobian(nxi, nout); }
static poe_status c_se3_jli(void) { return poe_se3_left_jacobian_inv(nxi, nout); }
static poe_status c_to_matrix(void) { return poe_transform_to_matrix(&nTf, nH); }
static poe_status c_from_matrix(void) { return poe_transform_from_matrix(nH, &nTf2); }

static void reset_inputs(rng *r, void *unused)
{
    static const double offset[3] = {0.1, 0.2, 0.3};
    int i;
    (void)unused;
    rng_fill(r, nw, 3, 1);
    rng_fill(r, nxi, 6, 1);
    rng_fill(r, nV, 6, 1);
    rng_fill(r, nX, 6, 1);
    ntheta = (poe_real)0.7;
    tf_from_axis_angle(r, 2.0, offset, &nTf);
    nTf2 = nTf;
    poe_transform_to_matrix(&nTf, nH);
    for (i = 0; i < 9; ++i)
        nR[i] = nTf.R[i / 3][i % 3];
}

/* NaN and Inf in every input of every function of poe/se3.h. */
static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"so3_exp w", nw, 3, c_so3_exp, 0}, {"so3_log R", nR, 9, c_so3_log, 0},
        {"so3 left Jacobian w", nw, 3, c_so3_jl, 0},
        {"so3 left Jacobian inverse w", nw, 3, c_so3_jli, 0},
        {"se3_exp S", nxi, 6, c_se3_exp, 0}, {"se3_exp theta", &ntheta, 1, c_se3_exp, 0},
        {"se3_log R", nTf.R[2], 3, c_se3_log, 0}, {"se3_log p", nTf.p, 3, c_se3_log, 0},
        {"se3_mul R", nTf.R[0], 3, c_se3_mul, 0}, {"se3_inv p", nTf.p, 3, c_se3_inv, 0},
        {"Ad T", nTf.R[1], 3, c_Ad, 0}, {"Ad V", nV, 6, c_Ad, 0},
        {"Ad_inv V", nV, 6, c_Ad_inv, 0}, {"Ad_dual F", nV, 6, c_Ad_dual, 0},
        {"Ad_dual T", nTf.p, 3, c_Ad_dual, 0}, {"ad V", nV, 6, c_ad, 0}, {"ad X", nX, 6, c_ad, 0},
        {"ad_dual F", nX, 6, c_ad_dual, 0}, {"Ad matrix T", nTf.p, 3, c_Ad_matrix, 0},
        {"ad matrix V", nV, 6, c_ad_matrix, 0}, {"se3 left Jacobian", nxi, 6, c_se3_jl, 0},
        {"se3 left Jacobian inverse", nxi, 6, c_se3_jli, 0},
        {"transform to matrix", nTf.R[0], 3, c_to_matrix, 0},
        {"transform from matrix", nH, 16, c_from_matrix, 0},
    };
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), reset_inputs, NULL, r);
}

static void check_errors(void)
{
    poe_real x[6] = {0, 0, 0, 0, 0, 0}, R[9], J[36];
    poe_transform T;
    check_status(poe_se3_exp(NULL, 1, &T), POE_ERR_NULL, "se3_exp NULL");
    x[2] = (poe_real)NAN;
    check_status(poe_se3_exp(x, 1, &T), POE_ERR_NONFINITE, "se3_exp NaN");
    check_status(poe_so3_exp(x, R), POE_ERR_NONFINITE, "so3_exp NaN");
    x[2] = (poe_real)INFINITY;
    check_status(poe_se3_left_jacobian(x, J), POE_ERR_NONFINITE, "left Jacobian Inf");
    check_true(poe_status_string((poe_status)1234)[0] != 0, "status string of a bad code");
}

int main(void)
{
    rng r = {0x9e3779b97f4a7c15ULL};
    const double angles[] = {0, 1e-9, 1e-5, 0.3, 0.999, 1.0, 1.001, 2.0, 3.0, 3.14159, 3.1415926};
    int a, k;
    for (a = 0; a < (int)(sizeof angles / sizeof angles[0]); ++a)
        for (k = 0; k < 5; ++k)
            check_log_exp(&r, angles[a], "log(exp(x)) = x");
    check_log_pi();
    for (k = 0; k < 10; ++k) {
        check_Ad_exp_ad(&r);
        check_duals(&r);
    }
    for (a = 0; a < (int)(sizeof angles / sizeof angles[0]) - 2; ++a)
        check_left_jacobian(&r, angles[a] < 1e-5 ? 0.0 : angles[a]);
    check_log_exact_pi();
    check_log_near_pi();
    check_log_refused();
    check_errors();
    check_nonfinite_inputs(&r);
    return check_summary("test_se3");
}
