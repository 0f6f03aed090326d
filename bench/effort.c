/* bench/effort.c - the effort J = integral 1/2 |tau|^2 dt and its exact
 * gradient for a 6R arm, against the same gradient by central
 * differences of J (the paper's foil). The arm is the UR5 of
 * data/golden/ur5.txt; cubic B-spline with 10 control points per joint
 * (6 x 6 free interior ones, fixed ends) and a free duration, 8
 * Gauss-Legendre points per knot span (7 spans: 56 RNEA linearizations).
 *
 *   effort GOLDEN          times the three and prints a RESULTS.md section
 *   effort GOLDEN count K  K evaluations of J and its gradient (for callgrind)
 */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "check.h"
#include "golden.h"

#define CPS 10
static golden_record rec;
static poe_data data;
static poe_model model;
static poe_trajectory tr;
static poe_effort_config cfg;
static poe_real P[CPS * 6], G[CPS * 6], x[CPS * 6], grad[CPS * 6 + 1];
static const poe_real T = 2;

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static poe_real J_at(const poe_real *xv, poe_real Tv, const poe_real *q0, const poe_real *q1)
{
    poe_effort_value v;
    poe_trajectory_control_points(&tr, xv, q0, q1, P);
    poe_effort(&model, &data, &tr.basis, P, Tv, &cfg, &v, NULL, NULL);
    return v.J;
}

static const poe_real q0[6] = {0.1, -1.2, 1.0, -0.4, 0.3, 0.0};
static const poe_real q1[6] = {1.4, -0.5, 0.2, 0.6, -0.8, 1.0};

static void analytic(void)
{
    poe_effort_value v;
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    poe_effort(&model, &data, &tr.basis, P, T, &cfg, &v, G, NULL);
    poe_trajectory_gradient(&tr, G, grad);
    grad[poe_trajectory_num_variables(&tr)] = v.dJ_dT;
}

static void finite_differences(void)
{
    const int nx = poe_trajectory_num_variables(&tr);
    int k;
    for (k = 0; k <= nx; ++k) {
        const poe_real h = (poe_real)1e-6;
        if (k < nx) {
            const poe_real xk = x[k];
            x[k] = xk + h;
            grad[k] = J_at(x, T, q0, q1);
            x[k] = xk - h;
            grad[k] = (grad[k] - J_at(x, T, q0, q1)) / (2 * h);
            x[k] = xk;
        } else {
            grad[k] = (J_at(x, T + h, q0, q1) - J_at(x, T - h, q0, q1)) / (2 * h);
        }
    }
}

static void value_only(void)
{
    grad[0] = J_at(x, T, q0, q1);
}

/* median over batches of the mean time per call [s] */
static double time_of(void (*f)(void))
{
    double t[41], tmp;
    int b, i, j, reps = 1;
    const double t0 = now();
    f();
    while (now() - t0 < 2e-3 && reps < 1000000) { /* calls per ~2 ms batch */
        for (i = 0; i < reps; ++i)
            f();
        reps *= 2;
    }
    for (b = 0; b < 41; ++b) {
        const double s = now();
        for (i = 0; i < reps; ++i)
            f();
        t[b] = (now() - s) / reps;
    }
    for (i = 1; i < 41; ++i)
        for (j = i; j > 0 && t[j] < t[j - 1]; --j)
            tmp = t[j], t[j] = t[j - 1], t[j - 1] = tmp;
    return t[20];
}

int main(int argc, char **argv)
{
    FILE *f;
    int k, nx;
    double ta, tv, tf, err = 0, scale = 0;
    poe_real exact[CPS * 6 + 1];
    if (argc < 2 || !(f = golden_open_model(argv[1], &model, &rec))) {
        fprintf(stderr, "usage: effort data/golden/ur5.txt [count K]\n");
        return 2;
    }
    fclose(f);
    poe_trajectory_init(&tr, 3, CPS, 6, 0, 0);
    poe_trajectory_straight_line(&tr, q0, q1, x);
    nx = poe_trajectory_num_variables(&tr);
    for (k = 0; k < nx; ++k) /* a bent path */
        x[k] += (poe_real)(0.3 * sin(1.7 * k));
    cfg.points = 8;
    if (argc > 3 && strcmp(argv[2], "count") == 0) {
        const int K = atoi(argv[3]);
        for (k = 0; k < K; ++k)
            analytic();
        return 0;
    }
    analytic();
    memcpy(exact, grad, sizeof exact);
    finite_differences();
    for (k = 0; k <= nx; ++k) {
        err = fmax(err, fabs((double)(exact[k] - grad[k])));
        scale = fmax(scale, fabs((double)exact[k]));
    }
    ta = time_of(analytic);
    tv = time_of(value_only);
    tf = time_of(finite_differences);
    printf("| evaluation | us per call | ratio to J alone |\n|---|---:|---:|\n");
    printf("| J alone (56 RNEA) | %.1f | 1.0 |\n", tv * 1e6);
    printf("| J and its exact gradient (%d control points + T) | %.1f | %.1f |\n", nx, ta * 1e6,
           ta / tv);
    printf("| J's gradient by central differences (%d evaluations of J) | %.0f | %.0f |\n",
           2 * (nx + 1), tf * 1e6, tf / tv);
    printf("\nExact gradient against central differences: largest difference %.1e of %.1e. "
           "The exact gradient is %.0fx faster than central differences.\n",
           err, scale, tf / ta);
    return 0;
}
