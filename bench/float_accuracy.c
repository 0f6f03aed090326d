/* float_accuracy.c - one half of make float-accuracy (bench/float_accuracy.py):
 * built once in double and once in float, it computes the same things from
 * the same inputs, and the script compares the two builds' outputs.
 *
 *   float_accuracy MODEL.txt STATES.bin > OUT.bin
 *       MODEL.txt: a model in the golden format (tests/golden.h); STATES.bin:
 *       records of 4 n doubles, q, qd, qdd and tau (all representable in
 *       float, so that both builds read the same numbers). Per record it
 *       writes, as doubles: RNEA's tau (n), its derivatives dtau/dq and
 *       dtau/dqd (n x n each), CRBA's mass matrix (n x n) and ABA's qdd for
 *       the given tau (n).
 *   float_accuracy --spline COUNT > OUT.bin
 *       The servo loop's desired motion (examples/servo/path.h) at COUNT
 *       times spread over it: q, qd, qdd per time, as doubles.
 *
 * Exits 1 with a message on a bad file or a failed call. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "golden.h"
#include "poe/poe.h"
#include "servo/path.h"

#define NMAX POE_MAX_JOINTS

static golden_record rec; /* large: off the stack */
static poe_data data;

static int put(const poe_real *x, int count)
{
    double v[NMAX * NMAX];
    int k;
    for (k = 0; k < count; ++k)
        v[k] = (double)x[k];
    return fwrite(v, sizeof *v, (size_t)count, stdout) == (size_t)count;
}

static int fail(const char *what, const char *why)
{
    fprintf(stderr, "float_accuracy: %s: %s\n", what, why);
    return 1;
}

static int dynamics(const char *model_path, const char *states_path)
{
    static poe_model m;
    static poe_real dq[NMAX * NMAX], dqd[NMAX * NMAX], M[NMAX * NMAX], dqdd[NMAX * NMAX];
    double in[4 * NMAX];
    poe_real x[4][NMAX], out[NMAX];
    FILE *f = golden_open_model(model_path, &m, &rec), *s;
    int n, k, ok = 1;
    if (!f)
        return fail(model_path, "not a model file");
    fclose(f);
    if (poe_model_validate(&m) != POE_OK)
        return fail(model_path, "poe_model_validate refuses the model");
    n = m.n;
    if (!(s = fopen(states_path, "rb")))
        return fail(states_path, "cannot open");
    while (ok && fread(in, sizeof *in, (size_t)(4 * n), s) == (size_t)(4 * n)) {
        for (k = 0; k < 4 * n; ++k)
            x[k / n][k % n] = (poe_real)in[k];
        ok = poe_rnea(&m, &data, x[0], x[1], x[2], out) == POE_OK && put(out, n) &&
             poe_rnea_derivatives(&m, &data, x[0], x[1], x[2], dq, dqd, dqdd) == POE_OK &&
             put(dq, n * n) && put(dqd, n * n) && poe_crba(&m, &data, x[0], M) == POE_OK &&
             put(M, n * n) && poe_aba(&m, &data, x[0], x[1], x[3], out) == POE_OK && put(out, n);
    }
    fclose(s);
    return ok ? 0 : fail(states_path, "a call failed, or writing its result did");
}

static int spline(int count)
{
    static poe_trajectory tr;
    poe_real x[3][SERVO_PATH_N];
    int k, ok;
    ok = count > 1 && poe_trajectory_init(&tr, SERVO_PATH_DEGREE, SERVO_PATH_M,
                                          SERVO_PATH_N, 0, 0) == POE_OK;
    for (k = 0; ok && k < count; ++k) {
        /* the same time in both builds: one that float represents */
        const poe_real t = (poe_real)(float)((double)SERVO_PATH_T * k / (count - 1));
        ok = poe_trajectory_eval(&tr, SERVO_PATH_P, SERVO_PATH_T, t, x[0], x[1], x[2], NULL) ==
                 POE_OK && put(x[0], 3 * SERVO_PATH_N);
    }
    return ok ? 0 : fail("--spline", "a call failed, or writing its result did");
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--spline") == 0)
        return spline(atoi(argv[2]));
    if (argc == 3)
        return dynamics(argv[1], argv[2]);
    fprintf(stderr, "usage: float_accuracy MODEL.txt STATES.bin > OUT.bin\n"
                    "       float_accuracy --spline COUNT > OUT.bin\n");
    return 2;
}
