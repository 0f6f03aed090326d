/* Fuzz target: SO(3) and SE(3) (poe/se3.h) on any input, with rotations
 * made to sit at and near the angle pi, where the logarithm is hardest.
 * Besides the invariants of fuzz.h: log returns |w| <= pi and
 * exp(log(R)) = R for every R it accepts. */
#include "fuzz.h"

#ifdef POE_FLOAT
#define TOL_ROUND 2e-3
#else
#define TOL_ROUND 1e-7
#endif

/* A rotation-like matrix: exp([w]) of any w, exp of an angle at or near pi
 * about a unit axis, the exact half-turn 2 n n^T - 1, or 9 raw numbers. */
static void read_matrix(fz *f, poe_real R[9])
{
    const unsigned form = fz_u8(f) % 4;
    poe_real w[3];
    double n[3], nn;
    int k;
    if (form == 3) {
        fz_fill(f, R, 9, 1);
        return;
    }
    fz_fill(f, w, 3, 2);
    if (form == 0) {
        if (poe_so3_exp(w, R) != POE_OK)
            fz_fill(f, R, 9, 1);
        return;
    }
    for (k = 0; k < 3; ++k)
        n[k] = (double)w[k];
    nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(nn > 0) || !isfinite(nn)) {
        n[0] = 1;
        n[1] = n[2] = 0;
        nn = 1;
    }
    for (k = 0; k < 3; ++k)
        n[k] /= nn;
    if (form == 1) { /* pi - delta, delta from 0 to about 0.1, or negative */
        const double delta = ldexp((double)((int)fz_u8(f) - 128), -(int)(fz_u8(f) % 64));
        for (k = 0; k < 3; ++k)
            w[k] = fz_real_of(n[k] * (3.14159265358979323846 - delta));
        if (poe_so3_exp(w, R) != POE_OK)
            fz_fill(f, R, 9, 1);
        return;
    }
    for (k = 0; k < 9; ++k)
        R[k] = fz_real_of(2 * n[k / 3] * n[k % 3] - (k % 4 == 0));
}

static int tf_fin(const poe_transform *T)
{
    return fz_finite(T->R[0], 3) && fz_finite(T->R[1], 3) && fz_finite(T->R[2], 3) &&
           fz_finite(T->p, 3);
}

static void check_log(const poe_real R[9])
{
    poe_real w[3], E[9];
    poe_status st;
    double err = 0, t;
    int k;
    fz_poison(w, 3);
    st = poe_so3_log(R, w);
    FUZZ_OK_FINITE(st, w, 3, "poe_so3_log");
    if (st != POE_OK)
        return;
    t = sqrt((double)w[0] * w[0] + (double)w[1] * w[1] + (double)w[2] * w[2]);
    FUZZ_CHECK(t <= 3.14159265358979323846 * (1 + TOL_ROUND), "log: angle above pi");
    st = poe_so3_exp(w, E);
    FUZZ_OK_FINITE(st, E, 9, "poe_so3_exp of a log");
    for (k = 0; k < 9; ++k)
        err = fmax(err, fabs((double)E[k] - (double)R[k]));
    FUZZ_CHECK(err <= TOL_ROUND, "exp(log(R)) is not R");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    poe_real R[9], x[6], V[6], out[6], A[36], J[9], theta, H[16];
    poe_transform T, U;
    poe_status st;
    fz f;
    int k;
    f.p = data;
    f.n = size;
    read_matrix(&f, R);
    check_log(R);

    for (k = 0; k < 9; ++k)
        T.R[k / 3][k % 3] = R[k];
    fz_fill(&f, T.p, 3, 2);
    fz_poison(x, 6);
    st = poe_se3_log(&T, x);
    FUZZ_OK_FINITE(st, x, 6, "poe_se3_log");
    if (st == POE_OK) {
        /* rounding mixes the entries of p: errors relative to |p| */
        const double pscale = fmax(1, fmax(fabs((double)T.p[0]),
                                           fmax(fabs((double)T.p[1]), fabs((double)T.p[2]))));
        double err = 0;
        st = poe_se3_exp(x, 1, &U);
        FUZZ_STATUS(st, "poe_se3_exp of a log");
        for (k = 0; st == POE_OK && k < 12; ++k) {
            const double a = k < 9 ? (double)U.R[k / 3][k % 3] : (double)U.p[k - 9];
            const double b = k < 9 ? (double)T.R[k / 3][k % 3] : (double)T.p[k - 9];
            err = fmax(err, fabs(a - b) / (k < 9 ? 1 : pscale));
        }
        FUZZ_CHECK(st != POE_OK || err <= 10 * TOL_ROUND, "exp(log(T)) is not T");
    }

    fz_fill(&f, x, 6, 2);
    theta = fz_real(&f, 1);
    st = poe_se3_exp(x, theta, &U);
    FUZZ_STATUS(st, "poe_se3_exp");
    FUZZ_CHECK(st != POE_OK || tf_fin(&U), "poe_se3_exp: POE_OK with a result not finite");
    fz_poison(J, 9);
    st = poe_so3_exp(x, J);
    FUZZ_OK_FINITE(st, J, 9, "poe_so3_exp");
    fz_poison(J, 9);
    st = poe_so3_left_jacobian(x, J);
    FUZZ_OK_FINITE(st, J, 9, "poe_so3_left_jacobian");
    fz_poison(J, 9);
    st = poe_so3_left_jacobian_inv(x, J);
    FUZZ_OK_FINITE(st, J, 9, "poe_so3_left_jacobian_inv");
    fz_poison(A, 36);
    st = poe_se3_left_jacobian(x, A);
    FUZZ_OK_FINITE(st, A, 36, "poe_se3_left_jacobian");
    fz_poison(A, 36);
    st = poe_se3_left_jacobian_inv(x, A);
    FUZZ_OK_FINITE(st, A, 36, "poe_se3_left_jacobian_inv");

    fz_fill(&f, V, 6, 3);
    st = poe_se3_Ad(&T, V, out);
    FUZZ_OK_FINITE(st, out, 6, "poe_se3_Ad");
    st = poe_se3_Ad_inv(&T, V, out);
    FUZZ_OK_FINITE(st, out, 6, "poe_se3_Ad_inv");
    st = poe_se3_Ad_dual(&T, V, out);
    FUZZ_OK_FINITE(st, out, 6, "poe_se3_Ad_dual");
    st = poe_se3_ad(x, V, out);
    FUZZ_OK_FINITE(st, out, 6, "poe_se3_ad");
    st = poe_se3_ad_dual(x, V, out);
    FUZZ_OK_FINITE(st, out, 6, "poe_se3_ad_dual");
    fz_poison(A, 36);
    st = poe_se3_Ad_matrix(&T, A);
    FUZZ_OK_FINITE(st, A, 36, "poe_se3_Ad_matrix");
    fz_poison(A, 36);
    st = poe_se3_ad_matrix(x, A);
    FUZZ_OK_FINITE(st, A, 36, "poe_se3_ad_matrix");
    st = poe_se3_mul(&T, &T, &U);
    FUZZ_STATUS(st, "poe_se3_mul");
    FUZZ_CHECK(st != POE_OK || tf_fin(&U), "poe_se3_mul: POE_OK with a result not finite");
    st = poe_se3_inv(&T, &U);
    FUZZ_STATUS(st, "poe_se3_inv");
    FUZZ_CHECK(st != POE_OK || tf_fin(&U), "poe_se3_inv: POE_OK with a result not finite");
    fz_poison(H, 16);
    st = poe_transform_to_matrix(&T, H);
    FUZZ_OK_FINITE(st, H, 16, "poe_transform_to_matrix");
    if (st == POE_OK) {
        st = poe_transform_from_matrix(H, &U);
        FUZZ_STATUS(st, "poe_transform_from_matrix");
        /* NONFINITE: entries whose sum overflows are refused (internal.h, poei_all_finite) */
        FUZZ_CHECK(st == POE_ERR_NONFINITE || (st == POE_OK && memcmp(&U, &T, sizeof U) == 0),
                   "matrix round trip");
    }
    return 0;
}
