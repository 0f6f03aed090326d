/* The effort J = integral 1/2 |W tau|^2 dt (effort.c) and the drive terms
 * it can add (actuator.c): J against a dense Simpson sum of RNEA along the
 * sampled path, and its gradient (control points and T) against central
 * differences, on a 5R chain, a 6R arm and a tree, with weights, external
 * wrenches, passive joints, drives and a payload parameter; bad input; and
 * NaN and Inf in every input. */
#include <string.h>
#include "models.h"

#define N POE_MAX_JOINTS
static poe_data data;
static poe_real P[POE_MAX_CONTROL_POINTS * N], Pp[POE_MAX_CONTROL_POINTS * N];
static poe_real G[POE_MAX_CONTROL_POINTS * N], Gp[POE_MAX_CONTROL_POINTS * N];
static poe_real fd[POE_MAX_CONTROL_POINTS * N + 1], an[POE_MAX_CONTROL_POINTS * N + 1];

/* Simpson's rule on every knot span (the integrand is smooth inside one),
 * 2 * half intervals each; e = 0 actuated, 1 passive. */
static double simpson(const poe_model *m, const poe_trajectory *tr, const poe_real *Pc, double T,
                      const poe_effort_config *cfg, int e)
{
    const int half = 400;
    poe_real q[N], qd[N], qdd[N], tau[N];
    double total = 0;
    int span, k, j;
    for (span = tr->basis.degree; span < tr->basis.m; ++span) {
        const double u0 = (double)tr->basis.knots[span], u1 = (double)tr->basis.knots[span + 1];
        const double h = (u1 - u0) * T / (2 * half);
        if (!(u1 > u0))
            continue;
        for (k = 0; k <= 2 * half; ++k) {
            const double t = u0 * T + k * h;
            double f = 0;
            poe_trajectory_eval(tr, Pc, (poe_real)T, (poe_real)(t < T ? t : T), q, qd, qdd, NULL);
            poe_rnea_fext(m, &data, q, qd, qdd, cfg->fext, tau);
            for (j = 0; j < m->n; ++j) {
                const double w = cfg->weight ? (double)cfg->weight[j] : 1;
                if (m->passive[j] == e)
                    f += 0.5 * (e ? 1 : w * w) * (double)tau[j] * (double)tau[j];
            }
            total += f * h / 3 * (k == 0 || k == 2 * half ? 1 : (k % 2 ? 4 : 2));
        }
    }
    return total;
}

static double value(const poe_model *m, const poe_bspline *b, const poe_real *Pc, double T,
                    const poe_effort_config *cfg, int passive)
{
    poe_effort_value v;
    poe_effort(m, &data, b, Pc, (poe_real)T, cfg, &v, NULL, NULL);
    return passive ? (double)v.Jp : (double)v.J;
}

/* max |an - fd| / max |fd| over the control points and T */
static void check_gradient(const char *name, const poe_model *m, const poe_bspline *b,
                           const poe_real *grad, double dT, double T,
                           const poe_effort_config *cfg, int passive)
{
    const int count = b->m * m->n;
    double scale = 0, worst = 0;
    int k;
    char what[160];
    for (k = 0; k <= count; ++k) {
        double h, jp, jm;
        memcpy(Pp, P, sizeof(poe_real) * count);
        if (k < count) {
            h = 1e-5 * (1 + fabs((double)P[k]));
            Pp[k] = (poe_real)(P[k] + h);
            jp = value(m, b, Pp, T, cfg, passive);
            Pp[k] = (poe_real)(P[k] - h);
            jm = value(m, b, Pp, T, cfg, passive);
            an[k] = grad[k];
        } else {
            h = 1e-5 * T;
            jp = value(m, b, P, T + h, cfg, passive);
            jm = value(m, b, P, T - h, cfg, passive);
            an[k] = (poe_real)dT;
        }
        fd[k] = (poe_real)((jp - jm) / (2 * h));
        scale = fmax(scale, fabs((double)fd[k]));
        worst = fmax(worst, fabs((double)an[k] - (double)fd[k]));
    }
    snprintf(what, sizeof what, "%s: %s gradient vs central differences, relative %.3g", name,
             passive ? "passive effort" : "effort", worst / scale);
#ifdef POE_FLOAT
    check_true(worst <= 5e-2 * scale, "%s", what);
#else
    check_true(worst <= 1e-6 * scale, "%s", what);
#endif
}

static void check_problem(const char *name, poe_model *m, rng *r, int degree, int cps,
                          int with_extras)
{
    const int n = m->n;
    const double T = 1.7;
    poe_trajectory tr;
    poe_real w[N], fext[6 * N], x[POE_MAX_CONTROL_POINTS * N], q0[N], q1[N];
    poe_effort_config cfg;
    poe_effort_value v;
    double ref;
    int k;
    char what[160];
    poe_trajectory_init(&tr, degree, cps, n, 0, 0);
    rng_fill(r, q0, n, 1.0);
    rng_fill(r, q1, n, 1.0);
    poe_trajectory_straight_line(&tr, q0, q1, x);
    for (k = 0; k < poe_trajectory_num_variables(&tr); ++k) /* bend the line */
        x[k] = (poe_real)(x[k] + 0.4 * rng_uniform(r));
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    for (k = 0; k < n; ++k)
        w[k] = (poe_real)(1.0 + 0.5 * rng_uniform(r));
    rng_fill(r, fext, 6 * n, 3.0);
    memset(&cfg, 0, sizeof cfg);
    cfg.points = 8;
    cfg.weight = with_extras ? w : NULL;
    cfg.fext = with_extras ? fext : NULL;
    check_status(poe_effort(m, &data, &tr.basis, P, (poe_real)T, &cfg, &v, G, Gp), POE_OK, name);
    ref = simpson(m, &tr, P, T, &cfg, 0);
    snprintf(what, sizeof what, "%s: J = %.10g vs dense Simpson %.10g", name, (double)v.J, ref);
#ifdef POE_FLOAT
    check_true(fabs((double)v.J - ref) <= 1e-3 * fabs(ref), "%s", what);
#else
    check_true(fabs((double)v.J - ref) <= 1e-8 * fabs(ref), "%s", what);
#endif
    check_gradient(name, m, &tr.basis, G, (double)v.dJ_dT, T, &cfg, 0);
    { /* the value-only call (link-frame RNEA) gives the same J as the
       * gradient call (base-frame linearization), to rounding */
        poe_effort_value v2;
        poe_effort(m, &data, &tr.basis, P, (poe_real)T, &cfg, &v2, NULL, NULL);
        check_true(fabs((double)(v2.J - v.J)) <= TOL_ID * fabs((double)v.J),
                   "%s: J without the gradient %.17g vs %.17g", name, (double)v2.J, (double)v.J);
    }
    if (with_extras) { /* make every third joint passive */
        for (k = 0; k < n; k += 3)
            m->passive[k] = 1;
        poe_effort(m, &data, &tr.basis, P, (poe_real)T, &cfg, &v, G, Gp);
        ref = simpson(m, &tr, P, T, &cfg, 1);
        check_true(fabs((double)v.Jp - ref) <= 1e-6 * fabs(ref) + 1e-12,
                   "%s: passive Jp = %.10g vs Simpson %.10g", name, (double)v.Jp, ref);
        ref = simpson(m, &tr, P, T, &cfg, 0);
        check_true(fabs((double)v.J - ref) <= 1e-6 * fabs(ref),
                   "%s: J over actuated joints only = %.10g vs Simpson %.10g", name,
                   (double)v.J, ref);
        check_gradient(name, m, &tr.basis, Gp, (double)v.dJp_dT, T, &cfg, 1);
        check_gradient(name, m, &tr.basis, G, (double)v.dJ_dT, T, &cfg, 0);
        for (k = 0; k < n; ++k)
            m->passive[k] = 0;
    }
}

/* How the Gauss-Legendre order converges on one problem (printed) and
 * that 8 points per span reach 1e-8. */
static void check_convergence(poe_model *m, rng *r)
{
    poe_trajectory tr;
    poe_real x[POE_MAX_CONTROL_POINTS * N], q0[N], q1[N];
    poe_effort_config cfg;
    poe_effort_value v;
    double ref;
    int k;
    memset(&cfg, 0, sizeof cfg);
    poe_trajectory_init(&tr, 3, 10, m->n, 0, 0);
    rng_fill(r, q0, m->n, 1.5);
    rng_fill(r, q1, m->n, 1.5);
    poe_trajectory_straight_line(&tr, q0, q1, x);
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    ref = simpson(m, &tr, P, 1.0, &cfg, 0);
    printf("effort quadrature, 6R arm, 10 control points, T = 1 s: J = %.12g\n", ref);
    for (k = 2; k <= POE_MAX_GAUSS_POINTS; k += 2) {
        cfg.points = k;
        poe_effort(m, &data, &tr.basis, P, 1, &cfg, &v, NULL, NULL);
        printf("  %2d points per span: relative error %.2e\n", k, fabs((double)v.J - ref) / ref);
        if (k == 8) {
#ifndef POE_FLOAT
            check_true(fabs((double)v.J - ref) <= 1e-8 * ref, "8 points per span reach 1e-8");
#endif
        }
    }
}

/* Drive terms and a payload parameter: the gradient through the armature
 * and smoothed friction, and dJ/dmass against differences of the model's
 * payload mass. */
static void check_drives_and_payload(poe_model *m, rng *r)
{
    static poe_model unit, heavy, light;
    const int n = m->n, link = n - 1;
    const double T = 1.3, mass = 2.0, h = 1e-5;
    poe_real arm[N], visc[N], coul[N], x[POE_MAX_CONTROL_POINTS * N], q0[N], q1[N];
    poe_trajectory tr;
    poe_actuators act;
    poe_effort_config cfg;
    poe_effort_value v;
    poe_inertia plate, scaled;
    const poe_real Ic[6] = {(poe_real)0.02, 0, 0, (poe_real)0.02, 0, (poe_real)0.04};
    const poe_transform at = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, (poe_real)0.25}};
    double jp = 0, jm = 0;
    int k;
    for (k = 0; k < n; ++k) {
        arm[k] = (poe_real)(0.5 + 0.3 * rng_uniform(r));
        visc[k] = (poe_real)(2.0 + rng_uniform(r));
        coul[k] = (poe_real)(1.5 + rng_uniform(r));
    }
    act.armature = arm;
    act.viscous = visc;
    act.coulomb = coul;
    act.eps = (poe_real)0.2;
    /* a 1 kg plate 0.25 m out along z of the last link, as the unit payload */
    poe_inertia_from_com(1, &at, Ic, &plate);
    unit = *m;
    for (k = 0; k < n; ++k)
        memset(&unit.G[k], 0, sizeof unit.G[k]);
    unit.G[link] = plate;
    heavy = *m;
    scaled = plate;
    scaled.m *= (poe_real)mass;
    for (k = 0; k < 3; ++k)
        scaled.h[k] *= (poe_real)mass;
    for (k = 0; k < 6; ++k)
        scaled.I[k] *= (poe_real)mass;
    poe_inertia_add(&m->G[link], &scaled, &heavy.G[link]);

    poe_trajectory_init(&tr, 5, 9, n, 0, 0);
    rng_fill(r, q0, n, 1.0);
    rng_fill(r, q1, n, 1.0);
    poe_trajectory_straight_line(&tr, q0, q1, x);
    poe_trajectory_control_points(&tr, x, q0, q1, P);
    memset(&cfg, 0, sizeof cfg);
    cfg.points = 8;
    cfg.actuators = &act;
    cfg.dmodel = &unit;
    check_status(poe_effort(&heavy, &data, &tr.basis, P, (poe_real)T, &cfg, &v, G, NULL), POE_OK,
                 "effort with drives and payload");
    check_gradient("6R arm with drives and payload", &heavy, &tr.basis, G, (double)v.dJ_dT, T,
                   &cfg, 0);
    /* d/dmass by central differences of the payload mass in the model */
    light = heavy;
    for (k = 0; k < 2; ++k) {
        const double mm = mass + (k ? -h : h);
        poe_inertia s2 = plate;
        int c;
        s2.m *= (poe_real)mm;
        for (c = 0; c < 3; ++c)
            s2.h[c] *= (poe_real)mm;
        for (c = 0; c < 6; ++c)
            s2.I[c] *= (poe_real)mm;
        poe_inertia_add(&m->G[link], &s2, &light.G[link]);
        if (k)
            jm = value(&light, &tr.basis, P, T, &cfg, 0);
        else
            jp = value(&light, &tr.basis, P, T, &cfg, 0);
    }
    {
        const double fdm = (jp - jm) / (2 * h);
#ifdef POE_FLOAT
        check_true(fabs((double)v.dJ_dparam - fdm) <= 5e-2 * fabs(fdm), "dJ/dmass");
#else
        check_true(fabs((double)v.dJ_dparam - fdm) <= 1e-6 * fabs(fdm),
                   "dJ/dmass %.12g vs central differences %.12g", (double)v.dJ_dparam, fdm);
#endif
    }
    /* friction without a smoothing speed is refused */
    act.eps = 0;
    check_status(poe_effort(&heavy, &data, &tr.basis, P, (poe_real)T, &cfg, &v, NULL, NULL),
                 POE_ERR_ARGUMENT, "Coulomb friction with eps = 0");
}

static void check_errors(const poe_model *m)
{
    poe_trajectory tr;
    poe_effort_config cfg;
    poe_effort_value v;
    memset(&cfg, 0, sizeof cfg);
    cfg.points = 8;
    poe_trajectory_init(&tr, 3, 6, m->n, 0, 0);
    memset(P, 0, sizeof P);
    check_status(poe_effort(m, &data, &tr.basis, P, 0, &cfg, &v, NULL, NULL), POE_ERR_ARGUMENT,
                 "effort T = 0");
    check_status(poe_effort(m, &data, &tr.basis, P, (poe_real)NAN, &cfg, &v, NULL, NULL),
                 POE_ERR_NONFINITE, "effort T NaN");
    cfg.points = 11;
    check_status(poe_effort(m, &data, &tr.basis, P, 1, &cfg, &v, NULL, NULL), POE_ERR_SIZE,
                 "11 quadrature points");
    cfg.points = 8;
    P[3] = (poe_real)NAN;
    check_status(poe_effort(m, &data, &tr.basis, P, 1, &cfg, &v, G, NULL), POE_ERR_NONFINITE,
                 "NaN control point");
    P[3] = 0;
    check_status(poe_effort(m, &data, &tr.basis, P, 1, NULL, &v, NULL, NULL), POE_ERR_NULL,
                 "no config");
}

/* Inputs of the calls below, valid until a case poisons one entry. */
static poe_real nP[8 * 3], nT, ng[3], nfext[18], narm[3], nvisc[3], ncoul[3], nqd[3], nqdd[3],
    ntau[3], nout[6], ngrad[8 * 3];
static poe_model nm, chain;
static poe_trajectory ntr;

static void drives(poe_actuators *act)
{
    act->armature = narm;
    act->viscous = nvisc;
    act->coulomb = ncoul;
    act->eps = (poe_real)0.1;
}
static poe_status c_effort(void)
{
    poe_effort_config cfg;
    poe_effort_value v;
    poe_actuators act;
    drives(&act);
    memset(&cfg, 0, sizeof cfg);
    cfg.points = 4;
    cfg.weight = ng;
    cfg.fext = nfext;
    cfg.actuators = &act;
    return poe_effort(&nm, &data, &ntr.basis, nP, nT, &cfg, &v, ngrad, NULL);
}
static poe_status c_actuator(void)
{
    poe_actuators act;
    drives(&act);
    memcpy(nout, ntau, sizeof(poe_real) * 3);
    return poe_actuator_torque(&act, 3, nqd, nqdd, nout);
}
static poe_status c_actuator_d(void)
{
    poe_actuators act;
    drives(&act);
    return poe_actuator_derivatives(&act, 3, nqd, nout, nout + 3);
}

static void reset_inputs(rng *r, void *unused)
{
    (void)unused;
    nm = chain;
    rng_fill(r, nP, 24, 1);
    rng_fill(r, ng, 3, 1);
    rng_fill(r, nfext, 18, 1);
    rng_fill(r, narm, 3, 0.1);
    rng_fill(r, nvisc, 3, 0.1);
    rng_fill(r, ncoul, 3, 0.1);
    rng_fill(r, nqd, 3, 1);
    rng_fill(r, nqdd, 3, 1);
    rng_fill(r, ntau, 3, 1);
    nT = 2;
    poe_trajectory_init(&ntr, 3, 8, 3, 0, 0);
}

static void check_nonfinite_inputs(rng *r)
{
    const nonfinite_case cases[] = {
        {"effort P", nP, 24, c_effort, 0}, {"effort T", &nT, 1, c_effort, 0},
        {"effort weight", ng, 3, c_effort, 0}, {"effort fext", nfext, 18, c_effort, 0},
        {"effort armature", narm, 3, c_effort, 0}, {"effort viscous", nvisc, 3, c_effort, 0},
        {"effort coulomb", ncoul, 3, c_effort, 0}, {"actuator qd", nqd, 3, c_actuator, 0},
        {"actuator armature", narm, 3, c_actuator, 0},
        {"actuator coulomb", ncoul, 3, c_actuator, 0},
        {"actuator derivatives qd", nqd, 3, c_actuator_d, 0},
    };
    planar_chain(3, &chain);
    check_nonfinite(cases, (int)(sizeof cases / sizeof cases[0]), reset_inputs, NULL, r);
}

int main(void)
{
    static poe_model m;
    rng r = {0x0123456789abcdefULL};
    planar_chain(5, &m);
    check_problem("5R chain, cubic", &m, &r, 3, 8, 1);
    check_problem("5R chain, quintic", &m, &r, 5, 10, 0);
    puma_like(&m);
    check_problem("6R arm, cubic", &m, &r, 3, 10, 1);
    check_problem("6R arm, quintic", &m, &r, 5, 9, 0);
    check_convergence(&m, &r);
    check_drives_and_payload(&m, &r);
    check_errors(&m);
    random_tree(&r, 12, &m);
    check_problem("12-joint tree, cubic", &m, &r, 3, 7, 1);
    check_problem("12-joint tree, quintic", &m, &r, 5, 8, 1);
    check_nonfinite_inputs(&r);
    return check_summary("test_effort");
}
