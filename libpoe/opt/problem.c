/* The problem (poe/opt.h): its defaults, its checks, and the two questions
 * answered from a problem alone (its number of variables, a solution's
 * trajectory). The checks common to every path are here; each path checks
 * what it refuses (opt_path_ops.check). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cartesian_rows.h"
#include "mimic.h"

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

/* The weights of the derivative costs and of the duration. */
static poe_status check_costs(const poe_opt_problem *pb, const char **why)
{
    const poe_opt_cost *c = &pb->cost;
    int j, weighted = 0;
    for (j = 0; j < pb->model->n; ++j) {
        if (!(c->velocity[j] >= 0 && c->acceleration[j] >= 0 && c->jerk[j] >= 0) ||
            !isfinite(c->velocity[j] + c->acceleration[j] + c->jerk[j]))
            return poei_opt_refuse(why, "the weights cost.velocity, cost.acceleration and "
                                        "cost.jerk must be finite and >= 0", POE_ERR_ARGUMENT);
        weighted |= c->velocity[j] != 0 || c->acceleration[j] != 0 || c->jerk[j] != 0;
    }
    if (weighted && pb->path != POE_PATH_SPLINES)
        return poei_opt_refuse(why, "the costs on the joints' velocity, acceleration and jerk "
                                    "need every joint a B-spline (POE_PATH_SPLINES)",
                               POE_ERR_ARGUMENT);
    if (!(c->duration >= 0) || !isfinite(c->duration))
        return poei_opt_refuse(why, "the duration weight (cost.duration) must be finite and "
                                    ">= 0", POE_ERR_ARGUMENT);
    if (c->duration != 0 && !(pb->trajectory.duration_min < pb->trajectory.duration_max))
        return poei_opt_refuse(why, "a duration weight (cost.duration) needs a free duration "
                                    "(duration_min < duration_max)", POE_ERR_ARGUMENT);
    return POE_OK;
}

/* A direction: finite and not 0. */
static int direction(const poe_real a[3])
{
    return isfinite(a[0] + a[1] + a[2]) && (a[0] != 0 || a[1] != 0 || a[2] != 0);
}

/* An instant entry's time and axes. */
static poe_status check_instant(const poe_opt_problem *pb, const poe_cartesian *k,
                                const char **why)
{
    const poe_opt_trajectory *t = &pb->trajectory;
    if (k->when == POE_CARTESIAN_TIME &&
        (t->duration_min < t->duration_max || !(k->time[0] >= 0 && k->time[0] <= t->duration)))
        return poei_opt_refuse(why, "a Cartesian waypoint's time must lie in [0, T] with a "
                                    "fixed duration (with a free one: a fraction of T)",
                               POE_ERR_ARGUMENT);
    if (k->when == POE_CARTESIAN_FRACTION && !(k->time[0] >= 0 && k->time[0] <= 1))
        return poei_opt_refuse(why, "a Cartesian waypoint's fraction of T must lie in [0, 1]",
                               POE_ERR_ARGUMENT);
    if (k->position_axes < 0 || k->position_axes > 7 || k->rotation_axes < 0 ||
        k->rotation_axes > 7 || (k->position_axes == 0 && k->rotation_axes == 0))
        return poei_opt_refuse(why, "a Cartesian waypoint's axes must be bit masks 0..7, not "
                                    "both 0", POE_ERR_ARGUMENT);
    if (!isfinite(k->target.p[0] + k->target.p[1] + k->target.p[2]))
        return poei_opt_refuse(why, "a Cartesian waypoint's target is not finite",
                               POE_ERR_NONFINITE);
    return POE_OK;
}

/* A path constraint's interval and bounds. */
static poe_status check_interval(const poe_opt_problem *pb, const poe_cartesian *k,
                                 const char **why)
{
    const poe_opt_trajectory *t = &pb->trajectory;
    const poe_real end = k->when == POE_CARTESIAN_DURING ? t->duration : 1;
    int a;
    if (k->when == POE_CARTESIAN_DURING && t->duration_min < t->duration_max)
        return poei_opt_refuse(why, "a Cartesian path constraint's interval in seconds needs a "
                                    "fixed duration (with a free one: fractions of T)",
                               POE_ERR_ARGUMENT);
    if (!(k->time[0] >= 0 && k->time[0] < k->time[1] && k->time[1] <= end))
        return poei_opt_refuse(why, "a Cartesian path constraint's interval must be [t0, t1] "
                                    "with 0 <= t0 < t1 <= T", POE_ERR_ARGUMENT);
    if (k->lower_axes < 0 || k->lower_axes > 7 || k->upper_axes < 0 || k->upper_axes > 7 ||
        (k->lower_axes == 0 && k->upper_axes == 0 && k->tilt == 0))
        return poei_opt_refuse(why, "a Cartesian path constraint needs bounds (bit masks 0..7) "
                                    "or a tilt", POE_ERR_ARGUMENT);
    for (a = 0; a < 3; ++a)
        if (((k->lower_axes >> a) & 1 && !isfinite(k->lower[a])) ||
            ((k->upper_axes >> a) & 1 && !isfinite(k->upper[a])) ||
            ((k->lower_axes & k->upper_axes) >> a & 1 && k->lower[a] > k->upper[a]))
            return poei_opt_refuse(why, "a Cartesian path constraint's bounds must be finite, "
                                        "lower <= upper", POE_ERR_ARGUMENT);
    if (k->tilt != 0 && (!(k->tilt > 0 && k->tilt < (poe_real)3.14159265358979) ||
                         !direction(k->axis) || !direction(k->up)))
        return poei_opt_refuse(why, "a Cartesian tilt must be in (0, pi) rad, with an axis and "
                                    "an up direction (finite, not 0)", POE_ERR_ARGUMENT);
    return POE_OK;
}

/* The gap of entry k at the fixed configuration q of time s: how far
 * the instant's components are from their targets, or the interval's
 * outside their bounds (m or rad; 0 when the entry is not at s). */
static poe_status gap_at(const poe_opt_problem *pb, poe_data *d, const poe_cartesian *k,
                         poe_real s, const poe_real *q, double *gap)
{
    poe_real value[OPT_COMPONENTS], s0, s1;
    poe_status st;
    int a;
    *gap = 0;
    if (poei_opt_cartesian_is_instant(k)) {
        if (poei_opt_cartesian_instant(pb, k) != s)
            return POE_OK;
    } else {
        poei_opt_cartesian_interval(pb, k, &s0, &s1);
        if (s < s0 || s > s1)
            return POE_OK;
    }
    if ((st = poei_opt_cartesian_values(pb->model, d, k, q, value)) != POE_OK)
        return st;
    for (a = 0; a < 3; ++a) {
        const double x = (double)value[OPT_POINT_X + a];
        if (poei_opt_cartesian_is_instant(k)) {
            if ((k->position_axes >> a) & 1)
                *gap = fmax(*gap, fabs(x - (double)k->target.p[a]));
            if ((k->rotation_axes >> a) & 1)
                *gap = fmax(*gap, fabs((double)value[OPT_ROTATION + a]));
            continue;
        }
        if ((k->lower_axes >> a) & 1)
            *gap = fmax(*gap, (double)k->lower[a] - x);
        if ((k->upper_axes >> a) & 1)
            *gap = fmax(*gap, x - (double)k->upper[a]);
    }
    if (!poei_opt_cartesian_is_instant(k) && k->tilt > 0)
        *gap = fmax(*gap, acos(fmax(-1, fmin(1, (double)value[OPT_TILT]))) - (double)k->tilt);
    return POE_OK;
}

poe_status poe_opt_cartesian_gap(const poe_opt_problem *pb, int c, double *gap, int *end)
{
    poe_data *d;
    poe_status st = POE_OK;
    double g;
    int e;
    if (!pb || !pb->model || !gap || !end || c < 0 || c >= pb->ncartesian || !pb->cartesian)
        return POE_ERR_ARGUMENT;
    *gap = 0;
    *end = -1;
    if (pb->cartesian[c].link < 0 || pb->cartesian[c].link >= pb->model->n)
        return POE_ERR_SIZE;
    if (!(d = malloc(sizeof *d)))
        return POE_ERR_SIZE;
    for (e = 0; e < 2 && st == POE_OK; ++e) {
        if (!poei_opt_cartesian_fixed(pb, (poe_real)e))
            continue;
        st = gap_at(pb, d, &pb->cartesian[c], (poe_real)e,
                    e ? pb->trajectory.q_end : pb->trajectory.q_start, &g);
        if (st == POE_OK && g > *gap) {
            *gap = g;
            *end = g > POE_CARTESIAN_FIXED_GAP ? e : -1;
        }
    }
    free(d);
    return st;
}

/* The entries at a fixed start or end hold there: nothing can move the
 * point at that instant. */
static poe_status check_fixed_ends(const poe_opt_problem *pb, const char **why)
{
    poe_status st = POE_OK;
    double gap;
    int c, end;
    for (c = 0; c < pb->ncartesian && st == POE_OK; ++c) {
        if ((st = poe_opt_cartesian_gap(pb, c, &gap, &end)) != POE_OK)
            return poei_opt_refuse(why, "the Cartesian entries at the fixed ends", st);
        if (end >= 0)
            return poei_opt_refuse(why, end ? "a Cartesian entry at the end is not met by the "
                                              "fixed end configuration (free the end, or move "
                                              "the goal)"
                                            : "a Cartesian entry at the start is not met by the "
                                              "fixed start configuration (free the start, or "
                                              "move it)", POE_ERR_ARGUMENT);
    }
    return st;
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
    poe_status st;
    int c;
    if (pb->ncartesian < 0 || (pb->ncartesian > 0 && !pb->cartesian))
        return poei_opt_refuse(why, "ncartesian Cartesian entries, and no array of them",
                               POE_ERR_NULL);
    for (c = 0; c < pb->ncartesian; ++c) {
        const poe_cartesian *k = &pb->cartesian[c];
        if (k->link < 0 || k->link >= pb->model->n)
            return poei_opt_refuse(why, "a Cartesian entry names a link the model does not "
                                        "have", POE_ERR_SIZE);
        if (!isfinite(k->point[0] + k->point[1] + k->point[2]))
            return poei_opt_refuse(why, "a Cartesian entry's point is not finite",
                                   POE_ERR_NONFINITE);
        if (k->when < POE_CARTESIAN_START || k->when > POE_CARTESIAN_DURING_FRACTION)
            return poei_opt_refuse(why, "a Cartesian entry's `when` is not a POE_CARTESIAN_ "
                                        "value", POE_ERR_ARGUMENT);
        st = poei_opt_cartesian_is_instant(k) ? check_instant(pb, k, why)
                                               : check_interval(pb, k, why);
        if (st != POE_OK)
            return st;
    }
    return pb->ncartesian > 0 ? check_fixed_ends(pb, why) : POE_OK;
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
        (st = check_payload(pb, why)) != POE_OK || (st = check_costs(pb, why)) != POE_OK ||
        (st = check_cartesian(pb, why)) != POE_OK || (st = check_limits(pb, why)) != POE_OK ||
        (st = check_loops(pb, why)) != POE_OK || (st = poei_opt_mimic_check(pb, why)) != POE_OK)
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
