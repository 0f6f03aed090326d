/* Refinement by knot insertion (poe/opt.h, poe_opt_solve_refined): a
 * problem solved on a coarse B-spline, its solution moved exactly onto the
 * basis with every span split in two (poe_bspline_subdivide), and solved
 * again from there, level by level. Each level is poe_opt_solve on a copy
 * of the problem with more control points and the last solution as its
 * initial trajectory, duration and payload mass, and check times at least
 * at every knot. A cubic's torques bend at its knots, where their maxima
 * gather: with the coarser level's check times over twice its spans, the
 * first solve of a level is free to bend its torques far beyond their
 * limits between the rows (the planar 5R at 243 points: 2.2 times them),
 * and the dense refinement then spends pass after pass (8, 480 iterations
 * there; with a row at each knot 161). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "nlp.h"

int poe_opt_refine_next(int degree, int m)
{
    return 2 * (m - degree) + degree;
}

/* The fewest knot spans of the first level of control_points = "auto". */
enum { AUTO_SPANS = 15 };

int poe_opt_refine_start(int degree, int max_points)
{
    const int least = degree + 1 + (degree == 5);
    int spans;
    if ((degree != 3 && degree != 5) || max_points < least ||
        max_points > POE_MAX_CONTROL_POINTS)
        return -1;
    /* the spans of the finest level that fits, halved while at least
     * AUTO_SPANS remain: every level of the refinement then fits */
    for (spans = max_points - degree; spans / 2 >= AUTO_SPANS; spans /= 2)
        ;
    return spans + degree < least ? least : spans + degree;
}

static int converged(const poe_opt_levels *lv, double tol)
{
    const double a = lv->level[lv->count - 2].cost, b = lv->level[lv->count - 1].cost;
    return lv->count >= 2 && fabs(b - a) <= tol * fabs(a);
}

int poe_opt_refinable(int status, double violation)
{
    return status == 0 || status == 1 || (status == -1 && violation <= 1e-6);
}

poe_status poe_opt_refine_problem(const poe_opt_problem *pb, const poe_real *x,
                                  poe_opt_problem *fine, poe_real *xi, const char **why)
{
    const char *dummy;
    poe_real *Q = NULL;
    poe_trajectory tr;
    poe_bspline b;
    poe_nlp *nlp = NULL;
    double *xd = NULL, *bounds = NULL;
    opt_view v;
    poe_status st;
    int k, nx = 0, ng = 0;
    if (!why)
        why = &dummy;
    *why = "";
    if (!pb || !x || !fine || !xi)
        return poei_opt_refuse(why, "problem, x, fine or xi missing", POE_ERR_NULL);
    if ((st = poe_opt_check(pb, why)) != POE_OK)
        return st;
    if (pb->loops.count > 0)
        return poei_opt_refuse(why, "refinement: a problem with loops is not refined by knot "
                                    "insertion", POE_ERR_ARGUMENT);
    if (poe_opt_refine_next(pb->trajectory.degree, pb->trajectory.control_points) >
        POE_MAX_CONTROL_POINTS)
        return poei_opt_refuse(why, "refinement: the finer basis would have more than "
                                    "POE_MAX_CONTROL_POINTS control points", POE_ERR_SIZE);
    st = poei_opt_nlp_solution(pb, x, &nlp, &xd, &v);
    if (st == POE_OK) {
        nx = poe_nlp_num_variables(nlp);
        ng = poe_nlp_num_constraints(nlp);
        if (!(bounds = malloc(sizeof(double) * (size_t)(2 * (nx + ng) + 1))))
            st = POE_ERR_SIZE;
    }
    /* Ipopt may end a hair outside its bounds (bound_relax_factor) */
    if (st == POE_OK)
        st = poe_nlp_bounds(nlp, bounds, bounds + nx, bounds + 2 * nx, bounds + 2 * nx + ng);
    if (st == POE_OK) {
        for (k = 0; k < nx; ++k)
            xd[k] = fmin(fmax(xd[k], bounds[k]), bounds[nx + k]);
        st = poei_opt_nlp_view(nlp, xd, &v);
    }
    if (st == POE_OK) {
        const int fine_m = poe_opt_refine_next(v.tr->basis.degree, v.tr->basis.m);
        if (!(Q = malloc(sizeof(poe_real) * (size_t)(fine_m * v.tr->n))))
            st = POE_ERR_SIZE;
    }
    if (st == POE_OK)
        st = poe_bspline_subdivide(&v.tr->basis, v.P, v.tr->n, 2, &b, Q);
    tr = *v.tr; /* the same ends, rest and free flags; the finer uniform basis */
    if (st == POE_OK)
        st = poe_bspline_uniform(&tr.basis, b.degree, b.m, 0, 1);
    if (st == POE_OK)
        st = poe_trajectory_variables(&tr, Q, xi);
    if (st == POE_OK) {
        *fine = *pb;
        fine->trajectory.control_points = b.m;
        fine->trajectory.initial = xi;
        fine->trajectory.duration = v.T;
        if (fine->limits.check_points < b.m - b.degree + 1)
            fine->limits.check_points = b.m - b.degree + 1; /* one at each knot */
        if (fine->payload.link >= 0)
            fine->payload.mass = v.mass;
    }
    free(Q);
    free(bounds);
    free(xd);
    poe_nlp_destroy(nlp);
    return st == POE_OK ? st : poei_opt_refuse(why, "refining the solution failed", st);
}

static void record(poe_opt_level *l, int m, const poe_opt_result *res)
{
    l->control_points = m;
    l->status = res->status;
    l->cost = res->cost;
    l->initial_cost = res->initial_cost;
    l->effort = res->effort;
    l->violation = res->violation;
    l->iterations = res->iterations;
    l->solve_time = res->solve_time;
}

static poe_status check(const poe_opt_problem *pb, const poe_opt_refinement *r, const char **why)
{
    poe_status st;
    if ((st = poe_opt_check(pb, why)) != POE_OK)
        return st;
    if (pb->loops.count > 0)
        return poei_opt_refuse(why, "refinement: a problem with loops is not refined by knot "
                                    "insertion", POE_ERR_ARGUMENT);
    if (!(r->tol >= 0) || !isfinite(r->tol))
        return poei_opt_refuse(why, "refinement: tol must be finite and >= 0", POE_ERR_ARGUMENT);
    if (r->max_points < pb->trajectory.control_points || r->max_points > POE_MAX_CONTROL_POINTS)
        return poei_opt_refuse(why, "refinement: max_points must be at least the problem's "
                                    "control points and at most POE_MAX_CONTROL_POINTS",
                               POE_ERR_SIZE);
    return POE_OK;
}

/* Ipopt's start for a level at the coarser optimum: its barrier small and
 * the point hardly pushed off its bounds. Ipopt's defaults (mu_init 0.1,
 * bound_push 0.01) push the optimum's active limits into the interior, far
 * enough that the level may end in another, worse optimum. */
static const char GENTLE[] = "mu_init 1e-5\nbound_push 1e-8\nbound_frac 1e-8\n"
                             "slack_bound_push 1e-8\nslack_bound_frac 1e-8\n"
                             "bound_mult_init_method mu-based\n";

/* Whether a level that started at the coarser optimum ended above it. */
static int rose(const poe_opt_result *res)
{
    return poe_opt_refinable(res->status, res->violation) &&
           res->cost > res->initial_cost + 1e-6 * fabs(res->initial_cost);
}

/* The level cur, which starts at the coarser optimum (cur's initial
 * trajectory), solved again from there with the caller's Ipopt options
 * and GENTLE after them (the start is this solve's point); res and x
 * become the second solve's where it is refinable and better. */
static poe_status solve_gently(const poe_opt_problem *cur, const poe_opt_options *o, poe_real *x,
                               poe_opt_result *res, const char **why)
{
    const size_t nx = (size_t)poe_opt_num_variables(cur);
    const size_t len = (o->ipopt ? strlen(o->ipopt) : 0) + strlen(GENTLE) + 2;
    poe_opt_options go = *o;
    poe_opt_result again;
    char *text = malloc(len);
    poe_real *y = malloc(sizeof(poe_real) * (nx + 1));
    const int room = o->added ? o->added_max : 0; /* the caller's rows, kept apart */
    poe_opt_added_row *added = room > 0 ? malloc(sizeof *added * (size_t)room) : NULL;
    poe_status st = POE_ERR_SIZE;
    if (text && y && (added || room <= 0)) {
        strcpy(text, o->ipopt ? o->ipopt : "");
        strcat(text, "\n");
        strcat(text, GENTLE);
        go.ipopt = text;
        go.added = added;
        go.added_max = room;
        st = poe_opt_solve(cur, &go, y, &again, why);
    }
    if (st == POE_OK && poe_opt_refinable(again.status, again.violation) &&
        again.cost < res->cost) {
        again.iterations += res->iterations;
        again.solve_time += res->solve_time;
        *res = again;
        memcpy(x, y, sizeof(poe_real) * nx);
        if (added)
            memcpy(o->added, added, sizeof *added * (size_t)room);
    } else if (st == POE_OK) {
        res->iterations += again.iterations;
        res->solve_time += again.solve_time;
    }
    free(added);
    free(y);
    free(text);
    return st == POE_ERR_SIZE ? poei_opt_refuse(why, "out of memory", st) : st;
}

poe_status poe_opt_solve_refined(const poe_opt_problem *pb, const poe_opt_options *o,
                                 const poe_opt_refinement *r, poe_real *x, poe_opt_result *res,
                                 poe_opt_levels *levels, const char **why)
{
    const char *dummy;
    poe_opt_problem cur;
    poe_opt_result first, one;
    poe_real *xi = NULL;
    poe_status st;
    int iterations = 0, solved = 0;
    double time = 0;
    if (!why)
        why = &dummy;
    *why = "";
    if (!pb || !o || !r || !x || !res || !levels)
        return poei_opt_refuse(why, "problem, options, refinement, x, result or levels missing",
                               POE_ERR_NULL);
    if (levels->count < 0 || levels->count >= POE_OPT_MAX_LEVELS)
        return poei_opt_refuse(why, "refinement: levels->count (the levels solved before) "
                                    "must be 0 to POE_OPT_MAX_LEVELS - 1", POE_ERR_SIZE);
    levels->converged = 0;
    memset(&first, 0, sizeof first);
    memset(&one, 0, sizeof one);
    if ((st = check(pb, r, why)) != POE_OK)
        return st;
    cur = *pb;
    for (;;) {
        const int m = cur.trajectory.control_points;
        const int next = poe_opt_refine_next(cur.trajectory.degree, m);
        if ((st = poe_opt_solve(&cur, o, x, &one, why)) != POE_OK ||
            (levels->count > 0 && rose(&one) &&
             (st = solve_gently(&cur, o, x, &one, why)) != POE_OK))
            break;
        if (solved++ == 0)
            first = one;
        record(&levels->level[levels->count++], m, &one);
        iterations += one.iterations;
        time += one.solve_time;
        if (levels->count >= 2 && converged(levels, r->tol)) {
            levels->converged = 1;
            break;
        }
        if (!poe_opt_refinable(one.status, one.violation) || next > r->max_points ||
            levels->count == POE_OPT_MAX_LEVELS)
            break;
        free(xi); /* the last level's start, solved */
        if (!(xi = malloc(sizeof(poe_real) * (size_t)(next * pb->model->n)))) {
            st = poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
            break;
        }
        if ((st = poe_opt_refine_problem(&cur, x, &cur, xi, why)) != POE_OK)
            break;
    }
    free(xi);
    if (st == POE_OK) {
        *res = one;
        res->initial_cost = first.initial_cost;
        res->initial_effort = first.initial_effort;
        res->iterations = iterations;
        res->solve_time = time;
    }
    return st;
}
