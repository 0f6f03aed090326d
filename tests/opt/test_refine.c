/* Refinement by knot insertion (refine_knots.c, poe_opt_solve_refined): on a
 * planar 2R swing with velocity and torque limits, each level has
 * 2 (m - p) + p control points and starts at the coarser level's cost (the
 * same motion: only the quadrature of the effort differs), ends at or below
 * it, and the refined motion keeps its limits on a dense grid; refinement
 * stops at the first change within tol; a free duration and a payload mass
 * carry over from level to level; the coarsest level of "auto"; the
 * refused inputs. */
#include <string.h>
#include "poe/opt.h"
#include "../check.h"
#include "../models.h"

#define MAXX 512

static void swing(poe_model *m, poe_opt_problem *pb)
{
    planar_chain(2, m);
    m->velocity[0] = m->velocity[1] = 3;
    m->effort[0] = m->effort[1] = 60;
    poe_opt_problem_defaults(pb, m);
    pb->trajectory.q_end[0] = (poe_real)-1.5;
    pb->trajectory.q_end[1] = 1;
    pb->trajectory.duration = (poe_real)1.5;
    pb->trajectory.control_points = 6;
    poe_opt_model_limits(pb, m, 1, 1);
}

/* Every level against the one before it. */
static void check_levels(const char *name, const poe_opt_levels *lv, int degree)
{
    int k;
    for (k = 0; k < lv->count; ++k) {
        const poe_opt_level *l = &lv->level[k];
        check_true(l->status == 0 || l->status == 1, "%s: level %d (%d points) status %d", name,
                   k, l->control_points, l->status);
        printf("%s: level %d, %2d control points: cost %.10g -> %.10g, %d iterations, %.3f s\n",
               name, k, l->control_points, l->initial_cost, l->cost, l->iterations,
               l->solve_time);
        if (k == 0)
            continue;
        check_true(l->control_points == 2 * (lv->level[k - 1].control_points - degree) + degree,
                   "%s: level %d has %d control points", name, k, l->control_points);
        /* the same motion on the finer basis: the effort's quadrature (8
         * Gauss points per span, twice the spans) is all that differs */
        check_true(fabs(l->initial_cost - lv->level[k - 1].cost) <=
                       1e-7 * fabs(lv->level[k - 1].cost),
                   "%s: level %d starts at %.12g, the coarser optimum is %.12g", name, k,
                   l->initial_cost, lv->level[k - 1].cost);
        check_true(l->cost <= l->initial_cost + 1e-9 * fabs(l->initial_cost),
                   "%s: level %d ends at %.12g above its start %.12g", name, k, l->cost,
                   l->initial_cost);
    }
}

/* poe_opt_solve_refined with the default options and the automatic
 * Hessian. */
static poe_status solve_refined(const poe_opt_problem *pb, const poe_opt_refinement *r,
                                poe_real *x, poe_opt_result *res, poe_opt_levels *lv)
{
    poe_opt_options o;
    const char *why;
    poe_opt_options_defaults(&o);
    o.hessian = POE_HESSIAN_AUTO;
    return poe_opt_solve_refined(pb, &o, r, x, res, lv, &why);
}

static void refine_swing(void)
{
    static poe_model m;
    static poe_data d;
    static poe_real x[MAXX], P[64 * 2];
    poe_opt_problem pb, last;
    poe_opt_refinement r = {0, 27};
    poe_opt_result res;
    poe_opt_levels lv = {0};
    poe_trajectory tr;
    int k, ok = 1;
    swing(&m, &pb);
    check_status(solve_refined(&pb, &r, x, &res, &lv), POE_OK, "refine 2R");
    check_true(lv.count == 4 && lv.level[3].control_points == 27,
               "2R: 6 -> 9 -> 15 -> 27 control points with tol 0 (%d levels)", lv.count);
    check_true(!lv.converged, "2R: tol 0 does not converge");
    check_levels("2R", &lv, 3);
    check_true(res.cost == lv.level[lv.count - 1].cost, "2R: the result is the last level's");
    check_true(res.initial_cost == lv.level[0].initial_cost, "2R: the first level's initial cost");
    /* the last level's motion, decoded on its own basis, within its limits */
    last = pb;
    last.trajectory.control_points = lv.level[lv.count - 1].control_points;
    check_status(poe_opt_decode(&last, x, P, NULL, NULL), POE_OK, "decode the last level");
    poe_trajectory_init(&tr, 3, last.trajectory.control_points, 2, 0, 0);
    for (k = 0; k <= 2000; ++k) {
        poe_real q[2], qd[2], qdd[2], tau[2];
        poe_trajectory_eval(&tr, P, pb.trajectory.duration,
                            pb.trajectory.duration * (poe_real)k / 2000, q, qd, qdd, NULL);
        poe_rnea(&m, &d, q, qd, qdd, tau);
        ok &= fabs((double)qd[0]) <= 3 * 1.01 && fabs((double)qd[1]) <= 3 * 1.01;
        ok &= fabs((double)tau[0]) <= 60 * 1.01 && fabs((double)tau[1]) <= 60 * 1.01;
    }
    check_true(ok, "2R refined: velocity and torque limits hold (1%%) on a dense grid");
    check_true(fabs(P[1] - pb.trajectory.q_start[1]) < 1e-12 &&
                   fabs(P[(last.trajectory.control_points - 1) * 2] - pb.trajectory.q_end[0]) <
                       1e-12,
               "2R refined: the ends stay");

    /* a tolerance that one level reaches: it stops there */
    lv.count = 0;
    r.tol = 0.05;
    check_status(solve_refined(&pb, &r, x, &res, &lv), POE_OK, "tol 5%");
    check_true(lv.converged && lv.count >= 2, "2R: converged to 5%% (%d levels)", lv.count);
    for (k = 1; k < lv.count; ++k) {
        const double change = fabs(lv.level[k].cost - lv.level[k - 1].cost) /
                              fabs(lv.level[k - 1].cost);
        check_true(k == lv.count - 1 ? change <= r.tol : change > r.tol,
                   "2R: level %d changes the cost by %.3g, tol %.3g", k, change, r.tol);
    }
}

/* A caller that solves the coarse level itself (the multi-start) and
 * refines from there: the levels go on from the one it records. */
static void refine_from_solved(void)
{
    static poe_model m;
    static poe_real x[MAXX], xi[MAXX];
    poe_opt_problem pb, fine;
    poe_opt_options o;
    poe_opt_refinement r = {0, 15};
    poe_opt_result res;
    poe_opt_levels lv = {0};
    const char *why;
    int K;
    swing(&m, &pb);
    poe_opt_options_defaults(&o);
    o.hessian = POE_HESSIAN_AUTO;
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_OK, "the coarse level");
    lv.count = 1;
    lv.level[0].control_points = 6;
    lv.level[0].cost = res.cost;
    lv.level[0].status = res.status;
    check_status(poe_opt_refine_problem(&pb, x, &fine, xi, &why), POE_OK, "refine problem");
    check_true(fine.trajectory.control_points == 9 && fine.trajectory.initial == xi &&
                   fine.limits.check_points == pb.limits.check_points,
               "the finer problem: 9 control points from xi, the check times kept (%d, %d)",
               fine.limits.check_points, pb.limits.check_points);
    K = pb.limits.check_points;
    pb.limits.check_points = 3;
    check_status(poe_opt_refine_problem(&pb, x, &fine, xi, &why), POE_OK, "refine problem");
    check_true(fine.limits.check_points == 7,
               "from 3 check times: the finer problem's at its 7 knots (%d)",
               fine.limits.check_points);
    pb.limits.check_points = K;
    check_status(poe_opt_solve_refined(&fine, &o, &r, x, &res, &lv, &why), POE_OK,
                 "refined from the solved level");
    check_true(lv.count == 3 && lv.level[0].control_points == 6 &&
                   lv.level[2].control_points == 15,
               "continued: 6 (given) -> 9 -> 15 (%d levels)", lv.count);
    check_levels("continued", &lv, 3);
    lv.count = POE_OPT_MAX_LEVELS;
    check_status(poe_opt_solve_refined(&fine, &o, &r, x, &res, &lv, &why), POE_ERR_SIZE,
                 "no room for another level");
}

/* A free duration and a payload mass to maximize: each level starts from
 * the last one's, so the cost (effort - weight x mass) starts where the
 * coarser level ended. */
static void refine_payload(void)
{
    static poe_model m;
    static poe_real x[MAXX];
    const poe_real Ic[6] = {(poe_real)0.001, 0, 0, (poe_real)0.001, 0, (poe_real)0.001};
    const poe_transform tip = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {(poe_real)0.4, 0, 0}};
    poe_opt_problem pb;
    poe_opt_refinement r = {0, 15};
    poe_opt_result res;
    poe_opt_levels lv = {0};
    swing(&m, &pb);
    pb.trajectory.duration_min = 1;
    pb.trajectory.duration_max = 3;
    pb.payload.link = 1;
    poe_inertia_from_com(1, &tip, Ic, &pb.payload.unit);
    pb.payload.mass = 0;
    pb.payload.min = 0;
    pb.payload.max = 5;
    pb.cost.payload = 200;
    check_status(solve_refined(&pb, &r, x, &res, &lv), POE_OK,
                 "refine with a free duration and a payload");
    check_true(lv.count == 3, "payload: 6 -> 9 -> 15 (%d levels)", lv.count);
    check_levels("payload", &lv, 3);
    printf("payload: T %.6g s, mass %.6g kg\n", res.duration, res.payload);
    check_true(res.duration >= 1 && res.duration <= 3 && res.payload > 0 && res.payload <= 5,
               "payload: T %.6g s in [1, 3], mass %.6g kg in (0, 5]", res.duration,
               res.payload);
}

static void check_start(void)
{
    check_true(poe_opt_refine_start(3, 40) == 21, "auto, cubic, 40: 21 control points");
    check_true(poe_opt_refine_start(3, 64) == 18, "auto, cubic, 64: 18 control points");
    check_true(poe_opt_refine_start(3, 128) == 18, "auto, cubic, 128: 18 control points");
    check_true(poe_opt_refine_start(3, 256) == 18, "auto, cubic, 256: 18 control points");
    check_true(poe_opt_refine_start(5, 256) == 20, "auto, quintic, 256: 20 control points");
    check_true(poe_opt_refine_start(5, 40) == 22, "auto, quintic, 40: 22 control points");
    check_true(poe_opt_refine_start(5, 128) == 20, "auto, quintic, 128: 20 control points");
    check_true(poe_opt_refine_start(3, 20) == 20, "auto, cubic, 20: one level");
    check_true(poe_opt_refine_start(3, 5) == 5, "auto, cubic, 5: one level");
    check_true(poe_opt_refine_start(5, 7) == 7, "auto, quintic, 7: the fewest, 7");
    check_true(poe_opt_refine_start(3, 3) == -1, "auto, cubic, 3: none");
    check_true(poe_opt_refine_start(4, 40) == -1, "auto, degree 4: none");
    check_true(poe_opt_refine_start(3, POE_MAX_CONTROL_POINTS + 1) == -1, "auto, too many");
}

static void check_errors(void)
{
    static poe_model m;
    static poe_real x[MAXX];
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_refinement r = {-1, 20};
    poe_opt_result res;
    poe_opt_levels lv = {0};
    const char *why = NULL;
    swing(&m, &pb);
    poe_opt_options_defaults(&o);
    check_status(poe_opt_solve_refined(&pb, &o, &r, x, &res, &lv, &why), POE_ERR_ARGUMENT,
                 "negative tol");
    check_true(why && strstr(why, "tol"), "the message names tol: %s", why);
    r.tol = 0.01;
    r.max_points = 5;
    check_status(poe_opt_solve_refined(&pb, &o, &r, x, &res, &lv, &why), POE_ERR_SIZE,
                 "max_points below the problem's");
    r.max_points = POE_MAX_CONTROL_POINTS + 1;
    check_status(poe_opt_solve_refined(&pb, &o, &r, x, &res, &lv, &why), POE_ERR_SIZE,
                 "max_points above POE_MAX_CONTROL_POINTS");
    check_true(why && strstr(why, "max_points"), "the message names max_points: %s", why);
    r.max_points = 20;
    check_status(poe_opt_solve_refined(&pb, &o, NULL, x, &res, &lv, &why), POE_ERR_NULL,
                 "no refinement");
    {
        poe_opt_problem fine;
        static poe_real xi[MAXX];
        pb.trajectory.control_points = POE_MAX_CONTROL_POINTS / 2 + 2; /* 2 m - 3 > max */
        check_status(poe_opt_refine_problem(&pb, x, &fine, xi, &why), POE_ERR_SIZE,
                     "a finer basis beyond POE_MAX_CONTROL_POINTS");
        check_status(poe_opt_refine_problem(&pb, x, &fine, NULL, &why), POE_ERR_NULL,
                     "no xi");
        pb.trajectory.control_points = 6;
    }
    pb.loops.count = 1;
    check_true(poe_opt_solve_refined(&pb, &o, &r, x, &res, &lv, &why) != POE_OK,
               "a problem with loops is refused");
    pb.loops.count = 0;
    pb.trajectory.degree = 4;
    check_status(poe_opt_solve_refined(&pb, &o, &r, x, &res, &lv, &why), POE_ERR_ARGUMENT,
                 "a problem poe_opt_check refuses");
}

int main(void)
{
    refine_swing();
    refine_from_solved();
    refine_payload();
    check_start();
    check_errors();
    return check_summary("test_refine");
}
