/* SE(3) identities on random and near-singular inputs: log(exp(x)) = x,
 * exp(log(T)) = T, Ad_{exp(x)} = exp(ad_x), the dual pairings, inverses and
 * left Jacobians against finite differences. */
#include "check.h"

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
    check_errors();
    return check_summary("test_se3");
}
