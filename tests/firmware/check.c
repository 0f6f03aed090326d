/* check.c - the host side of the emulator test (make firmware-test,
 * tests/firmware/run.sh): reads the log of one firmware program (harness.h)
 * on standard input, checks what the firmware computed against this double
 * build, and prints the instructions per call and the stack used.
 *
 *   firmware_check NAME < LOG
 *
 * Lines: "calib I C E" (I instructions took C SysTick counts, measuring
 * nothing took E), "rnea_ur5 COUNTS STACK STATUS q qd qdd tau" and "spline
 * COUNTS STACK STATUS t q qd qdd" (rnea_ur5.c, spline.c: the counts of one
 * call, less E), "tick K COUNTS STATUS ..." (servo_plant.c: the counts from
 * the SysTick interrupt to the return to thread mode; servo_loop --firmware
 * checks its torques) and "stack BYTES". Ends "firmware_check: N passed, N
 * failed". */
#include <stdlib.h>
#include <string.h>
#include "check.h"
#include "servo/ur5.h"
#include "servo/path.h"

/* The float firmware against the double build, as max |float - double|
 * over max |double|: per call for tau, over the whole motion for each of
 * q, qd, qdd. Tolerances: about twice the largest errors of the float
 * accuracy table (docs/testing.md, make float-accuracy) over 10000 states
 * and 20001 times, with another libm (newlib's sinf, cosf): RNEA on the
 * UR5 8.5e-7; the servo loop's B-spline q 3.4e-7, qd 2.7e-6, qdd 1.5e-5. */
#define TOL_RNEA 2e-6
static const double tol_spline[3] = {1e-6, 6e-6, 3e-5};

#define NJ SERVO_PATH_N

static void words_real(char **p, poe_real *x, int n)
{
    int k;
    for (k = 0; k < n; ++k)
        x[k] = (poe_real)strtod(*p, p);
}

static double max_abs_diff(const poe_real *a, const poe_real *b, int n)
{
    double e = 0;
    int k;
    for (k = 0; k < n; ++k)
        e = fmax(e, fabs((double)a[k] - (double)b[k]));
    return e;
}

static double max_abs(const poe_real *a, int n)
{
    double m = 0;
    int k;
    for (k = 0; k < n; ++k)
        m = fmax(m, fabs((double)a[k]));
    return m;
}

typedef struct counts {
    int calls, bad;       /* calls, calls with a status other than POE_OK */
    double min, max, sum; /* SysTick counts */
} counts;

static void count(counts *c, double v, unsigned status)
{
    if (c->calls == 0 || v < c->min)
        c->min = v;
    if (c->calls == 0 || v > c->max)
        c->max = v;
    c->sum += v;
    c->calls++;
    c->bad += status != POE_OK;
}

int main(int argc, char **argv)
{
    static poe_data d;
    static poe_trajectory tr;
    char line[4096];
    double insn = 0, per = 0, empty = 0; /* calibration */
    double err_tau = 0, err_s[3] = {0, 0, 0}, scale_s[3] = {0, 0, 0};
    counts c = {0, 0, 0, 0, 0};
    long stack = -1;
    const char *name = argc == 2 ? argv[1] : "";
    int k;
    if (argc != 2) {
        fprintf(stderr, "usage: firmware_check NAME < LOG\n");
        return 2;
    }
    check_true(poe_model_validate(&ur5) == POE_OK, "firmware_check: the UR5 model");
    check_true(poe_trajectory_init(&tr, SERVO_PATH_DEGREE, SERVO_PATH_M, NJ, 0, 0) == POE_OK,
               "firmware_check: the servo path");
    while (fgets(line, sizeof line, stdin)) {
        char *p = line, key[32];
        int used = 0;
        if (sscanf(p, "%31s%n", key, &used) != 1)
            continue;
        p += used;
        if (strcmp(key, "calib") == 0) {
            insn = strtod(p, &p);
            per = strtod(p, &p);
            empty = strtod(p, &p);
        } else if (strcmp(key, "stack") == 0) {
            stack = strtol(p, &p, 10);
        } else if (strcmp(key, "tick") == 0) {
            const double at = strtod(p, &p), v = strtod(p, &p);
            (void)at;
            count(&c, v, (unsigned)strtoul(p, &p, 10));
        } else if (strcmp(key, "rnea_ur5") == 0 || strcmp(key, "spline") == 0) {
            const double v = strtod(p, &p), depth = strtod(p, &p);
            const unsigned st = (unsigned)strtoul(p, &p, 10);
            stack = stack > depth ? stack : (long)depth;
            count(&c, v - empty, st);
            if (key[0] == 'r') {
                poe_real x[4][6], tau[6];
                words_real(&p, x[0], 24);
                if (poe_rnea(&ur5, &d, x[0], x[1], x[2], tau) != POE_OK)
                    c.bad++;
                err_tau = fmax(err_tau, max_abs_diff(x[3], tau, 6) / max_abs(tau, 6));
            } else {
                poe_real t, x[3][NJ], ref[3][NJ];
                words_real(&p, &t, 1);
                words_real(&p, x[0], 3 * NJ);
                if (poe_trajectory_eval(&tr, SERVO_PATH_P, SERVO_PATH_T, t, ref[0], ref[1], ref[2],
                                        NULL) != POE_OK)
                    c.bad++;
                for (k = 0; k < 3; ++k) {
                    err_s[k] = fmax(err_s[k], max_abs_diff(x[k], ref[k], NJ));
                    scale_s[k] = fmax(scale_s[k], max_abs(ref[k], NJ));
                }
            }
        }
    }
    check_true(per > empty && insn > 0, "firmware_check: %s: no calibration in the log", name);
    check_true(c.calls > 0, "firmware_check: %s: no calls in the log", name);
    check_true(c.bad == 0, "firmware_check: %s: %d calls failed", name, c.bad);
    if (per > empty && c.calls > 0) {
        const double r = insn / (per - empty); /* instructions per count */
        printf("firmware_check: %s: %d calls, instructions per call: min %.0f, mean %.0f, max %.0f",
               name, c.calls, r * c.min, r * c.sum / c.calls, r * c.max);
        if (stack >= 0)
            printf(", stack %ld bytes", stack);
        printf("\n");
    }
    if (strcmp(name, "rnea_ur5") == 0) {
        printf("firmware_check: rnea_ur5: tau against the double build: worst %.3g of max |tau| "
               "(tolerance %.3g)\n", err_tau, TOL_RNEA);
        check_true(err_tau <= TOL_RNEA, "firmware_check: rnea_ur5: tau error %.3g (tolerance %.3g)",
                   err_tau, TOL_RNEA);
    } else if (strcmp(name, "spline") == 0) {
        static const char *what[3] = {"q", "qd", "qdd"};
        for (k = 0; k < 3; ++k) {
            const double e = scale_s[k] > 0 ? err_s[k] / scale_s[k] : err_s[k];
            printf("firmware_check: spline: %s against the double build: worst %.3g of its "
                   "largest value %.3g (tolerance %.3g)\n", what[k], e, scale_s[k], tol_spline[k]);
            check_true(e <= tol_spline[k], "firmware_check: spline: %s error %.3g (tolerance %.3g)",
                       what[k], e, tol_spline[k]);
        }
    }
    return check_summary("firmware_check");
}
