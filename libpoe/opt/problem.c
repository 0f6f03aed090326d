/* The problem (poe/opt.h): its defaults, its checks, and the two questions
 * answered from a problem alone (its number of variables, a solution's
 * trajectory). The checks common to every path are here; each path checks
 * what it refuses (opt_path_ops.check). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "nlp.h"

poe_status poe_opt_problem_defaults(poe_opt_problem *pb, const poe_model *m)
{
    poe_opt_trajectory *t;
    int j;
    if (!pb || !m)
        return POE_ERR_NULL;
    memset(pb, 0, sizeof *pb);
    pb->model = m;
    t = &pb->trajectory;
    t->degree = 3;
    t->control_points = 8;
    t->duration = t->duration_min = t->duration_max = 1;
    t->rest_start = t->rest_end = 1;
    pb->cost.effort = 1;
    pb->cost.quadrature_points = 8;
    for (j = 0; j < POE_MAX_JOINTS; ++j)
        pb->cost.weights[j] = 1;
    pb->limits.position = 1;
    pb->limits.check_points = 50;
    pb->limits.refine = 10;
    pb->payload.link = -1;
    pb->drives.coulomb_speed = (poe_real)0.05;
    pb->path = POE_PATH_SPLINES;
    return POE_OK;
}

const opt_path_ops *poei_opt_path_of(const poe_opt_problem *pb)
{
    static const opt_path_ops *const paths[] = {&poei_opt_path_splines, &poei_opt_path_integrated};
    return paths[pb->path];
}

/* The B-spline basis, the duration and the quadrature. */
static poe_status check_shape(const poe_opt_problem *pb, const char **why)
{
    const poe_opt_trajectory *t = &pb->trajectory;
    if (t->degree != 3 && t->degree != 5)
        return poei_opt_refuse(why, "degree must be 3 or 5", POE_ERR_ARGUMENT);
    if ((t->rest_start != 0 && t->rest_start != 1) || (t->rest_end != 0 && t->rest_end != 1))
        return poei_opt_refuse(why, "rest_start and rest_end must be 0 or 1", POE_ERR_ARGUMENT);
    if (t->control_points < t->degree + 1 || t->control_points > POE_MAX_CONTROL_POINTS ||
        t->control_points < t->degree + 1 + (t->degree == 5))
        return poei_opt_refuse(why, "control_points out of range (at least degree + 1, at most "
                                    "POE_MAX_CONTROL_POINTS)", POE_ERR_SIZE);
    if (!(t->duration > 0) || !isfinite(t->duration))
        return poei_opt_refuse(why, "duration must be positive", POE_ERR_ARGUMENT);
    if (t->duration_min < t->duration_max &&
        (!(t->duration_min > 0) || !isfinite(t->duration_max) || t->duration < t->duration_min ||
         t->duration > t->duration_max))
        return poei_opt_refuse(why, "duration bounds must be positive and contain the initial "
                                    "duration", POE_ERR_ARGUMENT);
    if (pb->cost.quadrature_points < 1 || pb->cost.quadrature_points > POE_MAX_GAUSS_POINTS)
        return poei_opt_refuse(why, "quadrature_points out of range", POE_ERR_SIZE);
    if (pb->limits.check_points < 2 || pb->limits.check_points > 100000)
        return poei_opt_refuse(why, "check_points must be at least 2", POE_ERR_SIZE);
    if (pb->limits.method != POE_LIMITS_HULL && pb->limits.method != POE_LIMITS_SAMPLED)
        return poei_opt_refuse(why, "limits.method is not POE_LIMITS_HULL or _SAMPLED",
                               POE_ERR_ARGUMENT);
    if (pb->limits.refine < 0 || pb->limits.refine > 1000)
        return poei_opt_refuse(why, "limits.refine (passes) must be within 0 .. 1000",
                               POE_ERR_ARGUMENT);
    return POE_OK;
}

/* Joint j's ends, weights and boundary velocities. */
static poe_status check_joint(const poe_opt_problem *pb, int j, const char **why)
{
    const poe_opt_trajectory *t = &pb->trajectory;
    const poe_model *m = pb->model;
    if (!isfinite(t->q_start[j]) || !isfinite(t->q_end[j]) || !isfinite(pb->cost.weights[j]) ||
        !isfinite(pb->cost.terminal_weight[j]) || !isfinite(pb->cost.terminal_target[j]))
        return poei_opt_refuse(why, "non-finite start, end, weight or terminal target",
                               POE_ERR_NONFINITE);
    if (pb->limits.position && (t->q_start[j] < m->lower[j] || t->q_start[j] > m->upper[j]))
        return poei_opt_refuse(why, "the start configuration is outside the joint limits",
                               POE_ERR_LIMITS);
    if (pb->limits.position && (t->q_end[j] < m->lower[j] || t->q_end[j] > m->upper[j]))
        return poei_opt_refuse(why, "the end configuration is outside the joint limits",
                               POE_ERR_LIMITS);
    if (t->locked[j] != 0 && t->locked[j] != 1)
        return poei_opt_refuse(why, "locked flags must be 0 or 1", POE_ERR_ARGUMENT);
    if (t->locked[j] && t->q_end[j] != t->q_start[j])
        return poei_opt_refuse(why, "a locked joint must end where it starts", POE_ERR_ARGUMENT);
    if ((t->start_velocity_set[j] && t->rest_start) || (t->end_velocity_set[j] && t->rest_end))
        return poei_opt_refuse(why, "a velocity is given at an end that is at rest",
                               POE_ERR_ARGUMENT);
    if (!isfinite(t->start_velocity[j]) || !isfinite(t->end_velocity[j]))
        return poei_opt_refuse(why, "non-finite boundary velocity", POE_ERR_NONFINITE);
    return POE_OK;
}

poe_status poei_opt_check_joints(const poe_opt_problem *pb, const char **why)
{
    poe_status st = POE_OK;
    int j;
    for (j = 0; j < pb->model->n && st == POE_OK; ++j)
        st = check_joint(pb, j, why);
    return st;
}

/* The payload, the passive weight and the drives. */
static poe_status check_payload(const poe_opt_problem *pb, const char **why)
{
    const poe_opt_payload *p = &pb->payload;
    if (p->link >= pb->model->n || p->link < -1)
        return poei_opt_refuse(why, "payload.link is not a link of the model", POE_ERR_SIZE);
    if (p->link >= 0 && (poe_inertia_check(&p->unit) != POE_OK || !(p->unit.m > 0)))
        return poei_opt_refuse(why, "the payload's unit inertia is not physical",
                               POE_ERR_INERTIA);
    if (p->link >= 0 && (!(p->min >= 0) || !(p->min <= p->max) || !isfinite(p->max) ||
                         p->mass < p->min || p->mass > p->max))
        return poei_opt_refuse(why, "payload bounds must satisfy 0 <= min <= mass <= max",
                               POE_ERR_LIMITS);
    if (!isfinite(pb->cost.passive) || pb->cost.passive < 0)
        return poei_opt_refuse(why, "the passive weight (cost.passive) must be finite and >= 0",
                               POE_ERR_ARGUMENT);
    if (pb->drives.enabled && pb->drives.coulomb_speed <= 0)
        return poei_opt_refuse(why, "the drives' coulomb_speed must be positive",
                               POE_ERR_ARGUMENT);
    return POE_OK;
}

int poei_opt_limited(poe_real limit)
{
    return limit > 0 && isfinite(limit);
}

int poei_opt_any_limit(const poe_real *limit, int n)
{
    int j;
    for (j = 0; j < n; ++j)
        if (poei_opt_limited(limit[j]))
            return 1;
    return 0;
}

int poei_opt_has_limits(const poe_opt_problem *pb)
{
    const poe_opt_limits *l = &pb->limits;
    const int n = pb->model->n;
    return poei_opt_any_limit(l->velocity, n) || poei_opt_any_limit(l->acceleration, n) ||
           poei_opt_any_limit(l->jerk, n) || poei_opt_any_limit(l->torque, n);
}

const poe_real *poei_opt_derivative_limits(const poe_opt_problem *pb, int order)
{
    return order == 1 ? pb->limits.velocity
                      : (order == 2 ? pb->limits.acceleration : pb->limits.jerk);
}

int poei_opt_derivative_limited(const poe_opt_problem *pb, int order, int method)
{
    return pb->limits.method == method &&
           poei_opt_any_limit(poei_opt_derivative_limits(pb, order), pb->model->n);
}

/* Every limit 0, positive or infinite. */
static poe_status check_limits(const poe_opt_problem *pb, const char **why)
{
    const poe_opt_limits *l = &pb->limits;
    int j;
    for (j = 0; j < pb->model->n; ++j)
        if (!(l->velocity[j] >= 0) || !(l->acceleration[j] >= 0) || !(l->jerk[j] >= 0) ||
            !(l->torque[j] >= 0))
            return poei_opt_refuse(why, "a velocity, acceleration, jerk or torque limit is "
                                        "negative or NaN (0 or an infinity: none)",
                                   POE_ERR_LIMITS);
    return POE_OK;
}

poe_status poe_opt_model_limits(poe_opt_problem *pb, const poe_model *m, int velocity,
                                int torque)
{
    int j;
    if (!pb || !m)
        return POE_ERR_NULL;
    for (j = 0; j < m->n; ++j) {
        pb->limits.velocity[j] = velocity && isfinite(m->velocity[j]) ? m->velocity[j] : 0;
        pb->limits.torque[j] = torque && isfinite(m->effort[j]) ? m->effort[j] : 0;
    }
    return POE_OK;
}

static poe_status check_cartesian(const poe_opt_problem *pb, const char **why)
{
    int c;
    if (pb->ncartesian < 0 || pb->ncartesian > POE_MAX_CARTESIAN)
        return poei_opt_refuse(why, "too many Cartesian constraints", POE_ERR_SIZE);
    for (c = 0; c < pb->ncartesian; ++c) {
        const poe_cartesian *k = &pb->cartesian[c];
        if (k->link < 0 || k->link >= pb->model->n)
            return poei_opt_refuse(why, "a Cartesian constraint names a link the model does "
                                        "not have", POE_ERR_SIZE);
        if (k->at_end ? !pb->trajectory.free_end : !pb->trajectory.free_start)
            return poei_opt_refuse(why, "a Cartesian constraint at an end needs that end to be "
                                        "free", POE_ERR_ARGUMENT);
        if (k->position_axes < 0 || k->position_axes > 7 || k->rotation_axes < 0 ||
            k->rotation_axes > 7 || (k->position_axes == 0 && k->rotation_axes == 0))
            return poei_opt_refuse(why, "a Cartesian constraint's axes must be bit masks 0..7, "
                                        "not both 0", POE_ERR_ARGUMENT);
    }
    return POE_OK;
}

/* The largest closure error of the loops at q relative to its loop's
 * tolerance, or -1 if it cannot be computed. */
static double loop_gap(const poe_opt_problem *pb, const poe_real *q)
{
    poe_real e[POE_MAX_LOOP_ROWS];
    poe_data *d = malloc(sizeof *d);
    double worst = -1;
    int rows, l, r, row = 0;
    if (d && poe_loops_check(pb->model, pb->loops.loop, pb->loops.count, &rows) == POE_OK &&
        poe_loop_error(pb->model, d, pb->loops.loop, pb->loops.count, q, e, NULL) == POE_OK) {
        worst = 0;
        for (l = 0; l < pb->loops.count; ++l)
            for (r = 0; r < 6; ++r)
                if ((r < 3 ? pb->loops.loop[l].rotation_axes : pb->loops.loop[l].axes) >> (r % 3) &
                    1) {
                    const double gap = fabs((double)e[row++]) / (double)pb->loops.tolerance[l];
                    worst = gap > worst ? gap : worst;
                }
    }
    free(d);
    return worst;
}

/* The loops: on joint B-splines, valid for the model, no more rows than
 * joints, positive tolerances, the extra times in (0, 1) increasing, and
 * closed (within their tolerances) at the ends that are fixed. */
static poe_status check_loops(const poe_opt_problem *pb, const char **why)
{
    const poe_opt_loops *L = &pb->loops;
    poe_status st;
    int l, k, rows;
    if (L->count == 0)
        return POE_OK;
    if (pb->path != POE_PATH_SPLINES)
        return poei_opt_refuse(why, "loops need every joint a B-spline (POE_PATH_SPLINES)",
                               POE_ERR_ARGUMENT);
    if ((st = poe_loops_check(pb->model, L->loop, L->count, &rows)) != POE_OK)
        return poei_opt_refuse(why, "a loop is not valid for the model (poe_loops_check)", st);
    if (rows > pb->model->n)
        return poei_opt_refuse(why, "the loops hold more components than the model has joints",
                               POE_ERR_SINGULAR);
    for (l = 0; l < L->count; ++l)
        if (!(L->tolerance[l] > 0) || !isfinite(L->tolerance[l]))
            return poei_opt_refuse(why, "a loop's tolerance must be positive", POE_ERR_ARGUMENT);
    if (L->nextra < 0 || (L->nextra > 0 && !L->extra))
        return poei_opt_refuse(why, "the loops' extra times", POE_ERR_NULL);
    for (k = 0; k < L->nextra; ++k)
        if (!(L->extra[k] > 0 && L->extra[k] < 1) || (k > 0 && !(L->extra[k] > L->extra[k - 1])))
            return poei_opt_refuse(why, "the loops' extra times must increase within (0, 1)",
                                   POE_ERR_ARGUMENT);
    if (!pb->trajectory.free_start && !(loop_gap(pb, pb->trajectory.q_start) <= 1))
        return poei_opt_refuse(why, "the start configuration does not close the loops (within "
                                    "their tolerances)", POE_ERR_ARGUMENT);
    if (!pb->trajectory.free_end && !(loop_gap(pb, pb->trajectory.q_end) <= 1))
        return poei_opt_refuse(why, "the end configuration does not close the loops (within "
                                    "their tolerances)", POE_ERR_ARGUMENT);
    return POE_OK;
}

poe_status poe_opt_check(const poe_opt_problem *pb, const char **why)
{
    const char *dummy;
    poe_status st;
    if (!why)
        why = &dummy;
    *why = "";
    if (!pb || !pb->model)
        return poei_opt_refuse(why, "no problem or no model", POE_ERR_NULL);
    if ((st = poe_model_validate(pb->model)) != POE_OK)
        return poei_opt_refuse(why, "the model is not valid (poe_model_validate)", st);
    if (pb->path != POE_PATH_SPLINES && pb->path != POE_PATH_INTEGRATED)
        return poei_opt_refuse(why, "path must be POE_PATH_SPLINES or POE_PATH_INTEGRATED",
                               POE_ERR_ARGUMENT);
    if ((st = check_shape(pb, why)) != POE_OK ||
        (st = poei_opt_path_of(pb)->check(pb, why)) != POE_OK ||
        (st = check_payload(pb, why)) != POE_OK || (st = check_cartesian(pb, why)) != POE_OK ||
        (st = check_limits(pb, why)) != POE_OK || (st = check_loops(pb, why)) != POE_OK)
        return st;
    return POE_OK;
}

int poe_opt_num_variables(const poe_opt_problem *pb)
{
    poe_nlp *nlp = poe_nlp_create(pb, NULL, NULL);
    const int nx = nlp ? poe_nlp_num_variables(nlp) : -1;
    poe_nlp_destroy(nlp);
    return nx;
}

poe_status poe_opt_decode(const poe_opt_problem *pb, const poe_real *x, poe_real *P,
                          poe_real *duration, poe_real *payload)
{
    poe_status st;
    poe_nlp *nlp;
    opt_view v;
    double *xd;
    if ((st = poe_opt_check(pb, NULL)) != POE_OK)
        return st;
    if (!x)
        return POE_ERR_NULL;
    st = poei_opt_nlp_solution(pb, x, &nlp, &xd, &v);
    if (st == POE_OK && P)
        memcpy(P, v.P, sizeof(poe_real) * (size_t)(v.tr->basis.m * v.tr->n));
    if (st == POE_OK && duration)
        *duration = v.T;
    if (st == POE_OK && payload)
        *payload = v.mass;
    free(xd);
    poe_nlp_destroy(nlp);
    return st;
}
