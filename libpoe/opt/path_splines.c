/* The joint B-spline path: every joint follows q(t) = sum_i B_i(t / T) p_i
 * (poe/trajectory.h), the variables x are the free control points, and a
 * gradient with respect to the control points is pulled back to x by the
 * chain rule through the repeated ends (poe_trajectory_gradient). The path
 * with the passive joints integrated (flight.c) shares this map. */
#include <math.h>
#include <stdlib.h>
#include "nlp.h"

#define N POE_MAX_JOINTS

struct opt_splines {
    const poe_opt_problem *pb;
    poe_trajectory tr;
    int nxt;
    int *var;           /* m x n: control point -> variable */
    int spline[N];      /* joint j follows its B-spline */
    int fixed[N];       /* joint j held at its start (locked, or not a B-spline) */
    poe_real *P, *xr;   /* the control points at the iterate; x in poe_real */
};

poe_status poei_opt_splines_create(opt_build *b, opt_splines **out, const char **why)
{
    const poe_opt_trajectory *t = &b->pb->trajectory;
    const int n = b->pb->model->n;
    opt_splines *s = calloc(1, sizeof *s);
    poe_status st;
    int i, j, m;
    *out = s;
    if (!s)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    s->pb = b->pb;
    st = poe_trajectory_init(&s->tr, t->degree, t->control_points, n, t->free_start, t->free_end);
    if (st == POE_OK)
        st = poe_trajectory_set_rest(&s->tr, t->rest_start, t->rest_end);
    if (st != POE_OK)
        return poei_opt_refuse(why, "the trajectory's degree or control points", st);
    m = s->tr.basis.m;
    s->nxt = poe_trajectory_num_variables(&s->tr);
    s->var = malloc(sizeof(int) * (size_t)(m * n));
    s->P = malloc(sizeof(poe_real) * (size_t)(m * n));
    s->xr = malloc(sizeof(poe_real) * (size_t)(s->nxt + 1));
    if (!s->var || !s->P || !s->xr)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (i = 0; i < m; ++i)
        for (j = 0; j < n; ++j)
            s->var[i * n + j] = poe_trajectory_variable_index(&s->tr, i, j);
    for (j = 0; j < n; ++j) {
        s->spline[j] = 1;
        s->fixed[j] = t->locked[j];
    }
    for (i = 0; i < s->nxt; ++i)
        poei_opt_add_variable(b);
    b->v->tr = &s->tr;
    b->v->var = s->var;
    b->v->spline = s->spline;
    b->v->nxt = s->nxt;
    return POE_OK;
}

void poei_opt_splines_destroy(void *self)
{
    opt_splines *s = self;
    if (!s)
        return;
    free(s->var);
    free(s->P);
    free(s->xr);
    free(s);
}

void poei_opt_splines_fix(opt_splines *s, int j)
{
    s->spline[j] = 0;
    s->fixed[j] = 1;
}

/* Free, except the fixed joints, which stay at their start (the joint
 * limits narrow these bounds, term_joint_limits.c). */
void poei_opt_splines_bounds(const void *self, double *xl, double *xu)
{
    const opt_splines *s = self;
    const int n = s->tr.n;
    int c;
    for (c = 0; c < s->nxt; ++c) {
        const int j = c % n; /* x is row-major by control point */
        xl[c] = s->fixed[j] ? (double)s->pb->trajectory.q_start[j] : -OPT_INF;
        xu[c] = s->fixed[j] ? (double)s->pb->trajectory.q_start[j] : OPT_INF;
    }
}

/* The given initial trajectory or the straight line; the joints that are
 * not B-splines at their start (their variables are unused). */
void poei_opt_splines_initial(const void *self, double *x)
{
    const opt_splines *s = self;
    const poe_opt_trajectory *t = &s->pb->trajectory;
    const int n = s->tr.n;
    int i, j;
    if (t->initial) {
        for (j = 0; j < s->nxt; ++j)
            s->xr[j] = t->initial[j];
    } else {
        poe_trajectory_straight_line(&s->tr, t->q_start, t->q_end, s->xr);
    }
    for (j = 0; j < s->nxt; ++j)
        x[j] = (double)s->xr[j];
    for (i = 0; i < s->tr.basis.m; ++i)
        for (j = 0; j < n; ++j)
            if (!s->spline[j] && s->var[i * n + j] >= 0)
                x[s->var[i * n + j]] = (double)t->q_start[j];
}

poe_status poei_opt_splines_unpack(void *self, const double *x, opt_view *v)
{
    opt_splines *s = self;
    int j;
    for (j = 0; j < s->nxt; ++j)
        s->xr[j] = (poe_real)x[j];
    v->P = s->P;
    return poe_trajectory_control_points(&s->tr, s->xr, s->pb->trajectory.q_start,
                                         s->pb->trajectory.q_end, s->P);
}

static void pullback(void *self, const poe_real *gP, double *grad)
{
    opt_splines *s = self;
    int j;
    if (poe_trajectory_gradient(&s->tr, gP, s->xr) != POE_OK)
        return; /* not for a checked trajectory */
    for (j = 0; j < s->nxt; ++j)
        grad[j] += (double)s->xr[j];
}

static poe_status create(opt_build *b, void **self, const char **why)
{
    opt_splines *s;
    const poe_status st = poei_opt_splines_create(b, &s, why);
    *self = s;
    return st;
}

static const opt_term_ops *const terms[] = {
    &poei_opt_effort,           &poei_opt_terminal,        &poei_opt_velocity_cost,
    &poei_opt_acceleration_cost, &poei_opt_jerk_cost,      &poei_opt_duration,
    &poei_opt_payload,          &poei_opt_joint_limits,    &poei_opt_velocity_rows,
    &poei_opt_acceleration_rows, &poei_opt_jerk_rows,      &poei_opt_hull_velocity,
    &poei_opt_hull_acceleration, &poei_opt_hull_jerk,      &poei_opt_torque_rows,
    &poei_opt_passive_rows,     &poei_opt_cartesian_waypoints, &poei_opt_cartesian_path,
    &poei_opt_loop_rows,        &poei_opt_mimic_rows,
    NULL};

const opt_path_ops poei_opt_path_splines = {
    "joint B-splines", poei_opt_check_joints, terms, create, poei_opt_splines_destroy,
    poei_opt_splines_bounds, poei_opt_splines_initial, poei_opt_splines_unpack, pullback,
    NULL, NULL};
