/* The trajectory optimization problem as a nonlinear program: variables,
 * bounds, cost and gradient, constraints and their sparse Jacobian. Every
 * derivative is exact (see poe/opt.h); finite differences of these same
 * functions are the comparison option. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "poe/opt.h"
#include "closed.h"
#include "flight.h"
#include "nlp_view.h"
#include "node.h"

#define INF 1e20 /* Ipopt's infinity is 1e19 */
#define N POE_MAX_JOINTS

typedef struct row {
    int kind, joint, index; /* index: check time or Cartesian constraint */
    double lo, hi;
} row;

struct poe_nlp {
    poe_opt_problem pb;
    poe_model model;        /* with the payload at the current mass */
    poe_model unit;         /* the payload's unit inertia alone: tau_unit = dtau/dm */
    poe_inertia link0;      /* the payload link's own inertia */
    poe_trajectory tr;
    poe_actuators act;
    poe_effort_config cfg;
    poe_data d;
    int nxt, ixT, ixm, nx, ng, nnz;
    row *rows;
    int *start, *col;       /* the Jacobian's nonzeros: row r holds col[start[r] .. start[r+1]) */
    int *jrow;              /* and their rows */
    double *dense;          /* one Jacobian row, by variable */
    int *first;             /* check time k: first nonzero basis function, and its basis */
    poe_real *B;            /* (K) x 3 x (p + 1), derivatives in s */
    poe_real *P, *G, *Gp, *xr;
    poe_closed *closed;     /* with (pb.path == POE_PATH_CLOSED_CHAIN): the closed chain's NLP */
    poe_flight flight;      /* with (pb.path == POE_PATH_INTEGRATED) */
    double *fwork, *dqT;    /* its scratch, and dq(T)/dx (n x nxt) */
};

static const poe_real *check_basis(const poe_nlp *nlp, int k)
{
    return nlp->B + (size_t)k * 3 * (nlp->tr.basis.degree + 1);
}

/* ---- set-up ---------------------------------------------------------- */

poe_status poe_opt_problem_defaults(poe_opt_problem *pb, const poe_model *m)
{
    int j;
    if (!pb || !m)
        return POE_ERR_NULL;
    memset(pb, 0, sizeof *pb);
    pb->model = m;
    pb->trajectory.degree = 3;
    pb->trajectory.control_points = 8;
    pb->trajectory.duration = pb->trajectory.duration_min = pb->trajectory.duration_max = 1;
    pb->cost.effort = 1;
    pb->cost.quadrature_points = 8;
    pb->limits.position = 1;
    pb->limits.check_points = 50;
    pb->payload.link = -1;
    pb->drives.coulomb_speed = (poe_real)0.05;
    pb->trajectory.rest_start = pb->trajectory.rest_end = 1;
    for (j = 0; j < N; ++j)
        pb->cost.weights[j] = 1;
    return POE_OK;
}

poe_status poe_opt_options_defaults(poe_opt_options *o)
{
    if (!o)
        return POE_ERR_NULL;
    memset(o, 0, sizeof *o);
    o->tol = 1e-8;
    o->max_iter = 3000;
    o->max_cpu_time = 600;
    o->hessian = POE_HESSIAN_LIMITED_MEMORY; /* the paper's quasi-Newton method */
    return POE_OK;
}

static int duration_free(const poe_opt_problem *pb)
{
    return pb->trajectory.duration_min < pb->trajectory.duration_max;
}

poe_status poe_opt_check(const poe_opt_problem *pb, const char **why)
{
    const char *dummy;
    poe_status st;
    int j, c, n;
    if (!why)
        why = &dummy;
    *why = "";
    if (!pb || !pb->model)
        return *why = "no problem or no model", POE_ERR_NULL;
    if ((st = poe_model_validate(pb->model)) != POE_OK)
        return *why = "the model is not valid (poe_model_validate)", st;
    n = pb->model->n;
    if (pb->trajectory.degree != 3 && pb->trajectory.degree != 5)
        return *why = "degree must be 3 or 5", POE_ERR_ARGUMENT;
    if ((pb->trajectory.rest_start != 0 && pb->trajectory.rest_start != 1) || (pb->trajectory.rest_end != 0 && pb->trajectory.rest_end != 1))
        return *why = "rest_start and rest_end must be 0 or 1", POE_ERR_ARGUMENT;
    if (pb->trajectory.control_points < pb->trajectory.degree + 1 || pb->trajectory.control_points > POE_MAX_CONTROL_POINTS ||
        pb->trajectory.control_points < pb->trajectory.degree + 1 + (pb->trajectory.degree == 5))
        return *why = "control_points out of range (at least degree + 1, at most POE_MAX_CONTROL_POINTS)",
               POE_ERR_SIZE;
    if (!(pb->trajectory.duration > 0) || !isfinite(pb->trajectory.duration))
        return *why = "duration must be positive", POE_ERR_ARGUMENT;
    if (duration_free(pb) && (!(pb->trajectory.duration_min > 0) || !isfinite(pb->trajectory.duration_max) ||
                              pb->trajectory.duration < pb->trajectory.duration_min || pb->trajectory.duration > pb->trajectory.duration_max))
        return *why = "duration bounds must be positive and contain the initial duration",
               POE_ERR_ARGUMENT;
    if (pb->cost.quadrature_points < 1 || pb->cost.quadrature_points > POE_MAX_GAUSS_POINTS)
        return *why = "quadrature_points out of range", POE_ERR_SIZE;
    if (pb->limits.check_points < 2 || pb->limits.check_points > 100000)
        return *why = "check_points must be at least 2", POE_ERR_SIZE;
    if ((pb->path == POE_PATH_CLOSED_CHAIN) &&
        (duration_free(pb) || pb->trajectory.free_start || pb->trajectory.free_end || pb->payload.link >= 0 ||
         pb->drives.enabled || pb->limits.velocity || pb->limits.torque || pb->ncartesian ||
         (pb->path == POE_PATH_INTEGRATED) || !pb->trajectory.rest_start || !pb->trajectory.rest_end))
        return *why = "a closed chain supports a fixed duration and the effort only (no free "
                      "ends or duration, payload, drives, limits rows, Cartesian constraints)",
               POE_ERR_ARGUMENT;
    for (j = 0; j < n; ++j) {
        if ((pb->path == POE_PATH_CLOSED_CHAIN))
            break; /* its joints follow the object: start, end and limits do not apply */
        if (!isfinite(pb->trajectory.q_start[j]) || !isfinite(pb->trajectory.q_end[j]) || !isfinite(pb->cost.weights[j]) ||
            !isfinite(pb->cost.terminal_weight[j]) || !isfinite(pb->cost.terminal_target[j]))
            return *why = "non-finite start, end, weight or terminal target", POE_ERR_NONFINITE;
        if (pb->limits.position &&
            (pb->trajectory.q_start[j] < pb->model->lower[j] || pb->trajectory.q_start[j] > pb->model->upper[j]))
            return *why = "the start configuration is outside the joint limits", POE_ERR_LIMITS;
        if (pb->limits.position &&
            (pb->trajectory.q_end[j] < pb->model->lower[j] || pb->trajectory.q_end[j] > pb->model->upper[j]))
            return *why = "the end configuration is outside the joint limits", POE_ERR_LIMITS;
        if (pb->trajectory.locked[j] != 0 && pb->trajectory.locked[j] != 1)
            return *why = "locked flags must be 0 or 1", POE_ERR_ARGUMENT;
        if (pb->trajectory.locked[j] && pb->trajectory.q_end[j] != pb->trajectory.q_start[j])
            return *why = "a locked joint must end where it starts", POE_ERR_ARGUMENT;
        if ((pb->trajectory.start_velocity_set[j] && pb->trajectory.rest_start) ||
            (pb->trajectory.end_velocity_set[j] && pb->trajectory.rest_end))
            return *why = "a velocity is given at an end that is at rest", POE_ERR_ARGUMENT;
        if (!isfinite(pb->trajectory.start_velocity[j]) || !isfinite(pb->trajectory.end_velocity[j]))
            return *why = "non-finite boundary velocity", POE_ERR_NONFINITE;
    }
    if (pb->payload.link >= n || pb->payload.link < -1)
        return *why = "payload_link is not a link of the model", POE_ERR_SIZE;
    if (pb->payload.link >= 0) {
        if ((st = poe_inertia_check(&pb->payload.unit)) != POE_OK || !(pb->payload.unit.m > 0))
            return *why = "the payload's unit inertia is not physical", POE_ERR_INERTIA;
        if (!(pb->payload.min >= 0) || !(pb->payload.min <= pb->payload.max) ||
            !isfinite(pb->payload.max) || pb->payload.mass < pb->payload.min ||
            pb->payload.mass > pb->payload.max)
            return *why = "payload bounds must satisfy 0 <= min <= mass <= max", POE_ERR_LIMITS;
    }
    if (!isfinite(pb->cost.passive) || pb->cost.passive < 0)
        return *why = "the passive weight (cost.passive) must be finite and >= 0", POE_ERR_ARGUMENT;
    if (pb->drives.enabled && pb->drives.coulomb_speed <= 0)
        return *why = "the drives' coulomb_speed must be positive", POE_ERR_ARGUMENT;
    if (pb->path < POE_PATH_SPLINES || pb->path > POE_PATH_CLOSED_CHAIN)
        return *why = "path must be POE_PATH_SPLINES, _INTEGRATED or _CLOSED_CHAIN", POE_ERR_ARGUMENT;
    if ((pb->path == POE_PATH_INTEGRATED) &&
        (duration_free(pb) || pb->trajectory.free_start || pb->drives.enabled || pb->limits.velocity ||
         pb->limits.torque || pb->ncartesian || pb->integrated.steps < 0))
        return *why = "integrated passive joints need a fixed duration and start, and no "
                      "drives, velocity or torque limits or Cartesian constraints",
               POE_ERR_ARGUMENT;
    if (pb->ncartesian < 0 || pb->ncartesian > POE_MAX_CARTESIAN)
        return *why = "too many Cartesian constraints", POE_ERR_SIZE;
    for (c = 0; c < pb->ncartesian; ++c) {
        const poe_cartesian *k = &pb->cartesian[c];
        if (k->link < 0 || k->link >= n)
            return *why = "a Cartesian constraint names a link the model does not have",
                   POE_ERR_SIZE;
        if (k->at_end ? !pb->trajectory.free_end : !pb->trajectory.free_start)
            return *why = "a Cartesian constraint at an end needs that end to be free",
                   POE_ERR_ARGUMENT;
        if (k->position_axes < 0 || k->position_axes > 7 || k->rotation_axes < 0 ||
            k->rotation_axes > 7 || (k->position_axes == 0 && k->rotation_axes == 0))
            return *why = "a Cartesian constraint's axes must be bit masks 0..7, not both 0",
                   POE_ERR_ARGUMENT;
    }
    return POE_OK;
}

/* The trajectory of a checked problem. */
static poe_status init_trajectory(const poe_opt_problem *pb, poe_trajectory *tr)
{
    const poe_status st = poe_trajectory_init(tr, pb->trajectory.degree, pb->trajectory.control_points,
                                              pb->model->n, pb->trajectory.free_start, pb->trajectory.free_end);
    return st != POE_OK ? st : poe_trajectory_set_rest(tr, pb->trajectory.rest_start, pb->trajectory.rest_end);
}

int poe_opt_num_variables(const poe_opt_problem *pb)
{
    poe_trajectory tr;
    if (poe_opt_check(pb, NULL) != POE_OK)
        return -1;
    if ((pb->path == POE_PATH_CLOSED_CHAIN)) /* the object's path (3 curves) */
        return poe_trajectory_init(&tr, pb->trajectory.degree, pb->trajectory.control_points, 3, 0, 0) != POE_OK
                   ? -1
                   : poe_trajectory_num_variables(&tr);
    if (init_trajectory(pb, &tr) != POE_OK)
        return -1;
    return poe_trajectory_num_variables(&tr) + duration_free(pb) + (pb->payload.link >= 0);
}

static void add_row(poe_nlp *nlp, int kind, int joint, int index, double lo, double hi)
{
    if (nlp->rows) {
        row *r = &nlp->rows[nlp->ng];
        r->kind = kind, r->joint = joint, r->index = index, r->lo = lo, r->hi = hi;
    }
    ++nlp->ng;
}

/* All rows, in order: per check time velocity, torque, passive rows; then
 * the Cartesian rows. Called twice: to count, then to fill. */
static void enumerate_rows(poe_nlp *nlp)
{
    const poe_opt_problem *pb = &nlp->pb;
    const poe_model *m = pb->model;
    const int K = pb->limits.check_points;
    int k, j, c, a;
    nlp->ng = 0;
    for (k = 0; k < K; ++k) {
        /* at an end: the given velocity, else the limit unless at rest */
        const int end = k == 0 ? 1 : (k == K - 1 ? 2 : 0);
        const int rest = end == 1 ? pb->trajectory.rest_start : (end == 2 ? pb->trajectory.rest_end : 0);
        for (j = 0; j < m->n; ++j) {
            const int set = end == 1 ? pb->trajectory.start_velocity_set[j]
                                     : (end == 2 ? pb->trajectory.end_velocity_set[j] : 0);
            if ((pb->path == POE_PATH_INTEGRATED) && m->passive[j])
                continue; /* integrated: their start is their initial state */
            const poe_real v = end == 1 ? pb->trajectory.start_velocity[j] : pb->trajectory.end_velocity[j];
            if (set)
                add_row(nlp, POE_ROW_VELOCITY, j, k, v, v);
            else if (pb->limits.velocity && !rest && isfinite(m->velocity[j]))
                add_row(nlp, POE_ROW_VELOCITY, j, k, -m->velocity[j], m->velocity[j]);
        }
        if (pb->limits.torque)
            for (j = 0; j < m->n; ++j)
                if (!m->passive[j] && isfinite(m->effort[j]))
                    add_row(nlp, POE_ROW_TORQUE, j, k, -m->effort[j], m->effort[j]);
        for (j = 0; j < m->n; ++j)
            if (m->passive[j] && !(pb->path == POE_PATH_INTEGRATED))
                add_row(nlp, POE_ROW_PASSIVE, j, k, 0, 0);
    }
    for (c = 0; c < pb->ncartesian; ++c)
        for (a = 0; a < 6; ++a)
            if ((a < 3 ? pb->cartesian[c].position_axes : pb->cartesian[c].rotation_axes) &
                (1 << (a % 3)))
                add_row(nlp, a < 3 ? POE_ROW_POSITION : POE_ROW_ROTATION, a % 3, c, 0, 0);
}

/* The trajectory row (control point) range a row depends on. */
static void row_support(const poe_nlp *nlp, const row *r, int *i0, int *i1)
{
    const int p = nlp->tr.basis.degree, m = nlp->tr.basis.m;
    if (r->kind == POE_ROW_POSITION || r->kind == POE_ROW_ROTATION) {
        *i0 = *i1 = nlp->pb.cartesian[r->index].at_end ? m - 1 : 0;
        return;
    }
    *i0 = nlp->first[r->index];
    *i1 = *i0 + p;
}

/* The columns of every row: its control points (one joint for a velocity
 * row, all joints otherwise), then T and the payload mass. Called twice:
 * to count, then to fill. */
static void enumerate_columns(poe_nlp *nlp, int *mark)
{
    const int n = nlp->tr.n;
    int r, i, j, i0, i1, k = 0;
    for (r = 0; r < nlp->ng; ++r) {
        const row *rw = &nlp->rows[r];
        const int one = rw->kind == POE_ROW_VELOCITY;
        if (nlp->start)
            nlp->start[r] = k;
        row_support(nlp, rw, &i0, &i1);
        for (i = i0; i <= i1; ++i)
            for (j = one ? rw->joint : 0; j < (one ? rw->joint + 1 : n); ++j) {
                const int c = poe_trajectory_variable_index(&nlp->tr, i, j);
                if (c >= 0 && mark[c] != r + 1) {
                    mark[c] = r + 1;
                    if (nlp->col)
                        nlp->col[k] = c, nlp->jrow[k] = r;
                    ++k;
                }
            }
        if (nlp->ixT >= 0 && rw->kind <= POE_ROW_PASSIVE) {
            if (nlp->col)
                nlp->col[k] = nlp->ixT, nlp->jrow[k] = r;
            ++k;
        }
        if (nlp->ixm >= 0 && (rw->kind == POE_ROW_TORQUE || rw->kind == POE_ROW_PASSIVE)) {
            if (nlp->col)
                nlp->col[k] = nlp->ixm, nlp->jrow[k] = r;
            ++k;
        }
    }
    if (nlp->start)
        nlp->start[nlp->ng] = k;
    nlp->nnz = k;
}

void poe_nlp_destroy(poe_nlp *nlp)
{
    if (!nlp)
        return;
    free(nlp->rows);
    free(nlp->start);
    free(nlp->col);
    free(nlp->jrow);
    free(nlp->dense);
    free(nlp->first);
    free(nlp->B);
    free(nlp->P);
    free(nlp->G);
    free(nlp->Gp);
    free(nlp->fwork);
    free(nlp->dqT);
    poe_closed_destroy(nlp->closed);
    free(nlp->xr);
    free(nlp);
}

/* A closed chain's NLP: closed.c's variables and its reach rows (dense). */
static poe_nlp *create_closed(poe_nlp *nlp, poe_status *status, const char **why)
{
    int r, i, nv;
    if (!(nlp->closed = poe_closed_create(&nlp->pb, status, why))) {
        poe_nlp_destroy(nlp);
        return NULL;
    }
    nlp->nx = nlp->nxt = poe_closed_num_variables(nlp->closed);
    nlp->ixT = nlp->ixm = -1;
    nlp->ng = poe_closed_num_constraints(nlp->closed);
    nv = nlp->nx;
    nlp->nnz = nlp->ng * nv;
    nlp->col = malloc(sizeof(int) * (size_t)(nlp->nnz ? nlp->nnz : 1));
    nlp->jrow = malloc(sizeof(int) * (size_t)(nlp->nnz ? nlp->nnz : 1));
    nlp->dense = malloc(sizeof(double) * (size_t)(nlp->ng ? nlp->ng : 1));
    if (!nlp->col || !nlp->jrow || !nlp->dense) {
        poe_nlp_destroy(nlp);
        return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
    }
    for (r = 0; r < nlp->ng; ++r)
        for (i = 0; i < nv; ++i)
            nlp->jrow[r * nv + i] = r, nlp->col[r * nv + i] = i;
    *status = POE_OK;
    return nlp;
}

poe_nlp *poe_nlp_create(const poe_opt_problem *pb, poe_status *status, const char **why)
{
    const char *dummy;
    poe_status st;
    poe_nlp *nlp;
    int k, j, K, p1, *mark;
    if (!why)
        why = &dummy;
    if (!status)
        status = &st;
    if ((*status = poe_opt_check(pb, why)) != POE_OK)
        return NULL;
    nlp = calloc(1, sizeof *nlp);
    if (!nlp)
        return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
    nlp->pb = *pb;
    nlp->model = *pb->model;
    if ((pb->path == POE_PATH_CLOSED_CHAIN)) /* its own variables and rows */
        return create_closed(nlp, status, why);
    init_trajectory(pb, &nlp->tr);
    nlp->nxt = poe_trajectory_num_variables(&nlp->tr);
    nlp->nx = nlp->nxt;
    nlp->ixT = duration_free(pb) ? nlp->nx++ : -1;
    nlp->ixm = pb->payload.link >= 0 ? nlp->nx++ : -1;
    if (pb->payload.link >= 0) {
        nlp->link0 = pb->model->G[pb->payload.link];
        nlp->unit = *pb->model;
        memset(nlp->unit.G, 0, sizeof nlp->unit.G);
        nlp->unit.G[pb->payload.link] = pb->payload.unit;
    }
    nlp->act.armature = pb->drives.armature;
    nlp->act.viscous = pb->drives.viscous;
    nlp->act.coulomb = pb->drives.coulomb;
    nlp->act.eps = pb->drives.coulomb_speed;
    nlp->cfg.points = pb->cost.quadrature_points;
    nlp->cfg.weight = nlp->pb.cost.weights;
    nlp->cfg.actuators = pb->drives.enabled ? &nlp->act : NULL;
    nlp->cfg.dmodel = pb->payload.link >= 0 ? &nlp->unit : NULL;

    K = pb->limits.check_points;
    p1 = pb->trajectory.degree + 1;
    nlp->first = malloc(sizeof(int) * (size_t)K);
    nlp->B = malloc(sizeof(poe_real) * (size_t)K * 3 * (size_t)p1);
    nlp->P = malloc(sizeof(poe_real) * (size_t)pb->trajectory.control_points * (size_t)pb->model->n);
    nlp->G = malloc(sizeof(poe_real) * (size_t)pb->trajectory.control_points * (size_t)pb->model->n);
    nlp->Gp = malloc(sizeof(poe_real) * (size_t)pb->trajectory.control_points * (size_t)pb->model->n);
    nlp->xr = malloc(sizeof(poe_real) * (size_t)nlp->nx);
    nlp->dense = calloc((size_t)nlp->nx, sizeof(double));
    mark = calloc((size_t)nlp->nx, sizeof(int));
    if (!nlp->first || !nlp->B || !nlp->P || !nlp->G || !nlp->Gp || !nlp->xr || !nlp->dense ||
        !mark) {
        free(mark);
        poe_nlp_destroy(nlp);
        return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
    }
    for (k = 0; k < K; ++k) /* the basis at each check time, once */
        poe_bspline_basis(&nlp->tr.basis, (poe_real)k / (poe_real)(K - 1), 2, &nlp->first[k],
                          nlp->B + (size_t)k * 3 * (size_t)p1);
    enumerate_rows(nlp);
    nlp->rows = malloc(sizeof(row) * (size_t)(nlp->ng ? nlp->ng : 1));
    nlp->start = malloc(sizeof(int) * (size_t)(nlp->ng + 1));
    if (!nlp->rows || !nlp->start) {
        free(mark);
        poe_nlp_destroy(nlp);
        return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
    }
    enumerate_rows(nlp);
    enumerate_columns(nlp, mark); /* count */
    nlp->col = malloc(sizeof(int) * (size_t)(nlp->nnz ? nlp->nnz : 1));
    nlp->jrow = malloc(sizeof(int) * (size_t)(nlp->nnz ? nlp->nnz : 1));
    for (j = 0; j < nlp->nx; ++j)
        mark[j] = 0;
    if (!nlp->col || !nlp->jrow) {
        free(mark);
        poe_nlp_destroy(nlp);
        return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
    }
    enumerate_columns(nlp, mark);
    free(mark);
    if ((pb->path == POE_PATH_INTEGRATED)) {
        poe_flight *f = &nlp->flight;
        f->m = &nlp->model;
        f->tr = &nlp->tr;
        f->d = &nlp->d;
        f->weight = nlp->pb.cost.weights;
        f->q0 = nlp->pb.trajectory.q_start;
        f->qd0 = nlp->pb.trajectory.start_velocity;
        f->steps = pb->integrated.steps > 0 ? pb->integrated.steps
                                        : (int)ceil((double)pb->trajectory.duration / 0.005 - 1e-9);
        f->nx = nlp->nxt;
        nlp->fwork = malloc(sizeof(double) * poe_flight_work_size(pb->model->n, nlp->nxt));
        nlp->dqT = malloc(sizeof(double) * (size_t)pb->model->n * (size_t)(nlp->nxt + 1));
        f->work = nlp->fwork;
        if (!nlp->fwork || !nlp->dqT) {
            poe_nlp_destroy(nlp);
            return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
        }
    }
    *status = POE_OK;
    return nlp;
}

int poe_nlp_num_variables(const poe_nlp *nlp) { return nlp ? nlp->nx : 0; }
int poe_nlp_num_constraints(const poe_nlp *nlp) { return nlp ? nlp->ng : 0; }
int poe_nlp_jacobian_nonzeros(const poe_nlp *nlp) { return nlp ? nlp->nnz : 0; }

poe_status poe_nlp_bounds(const poe_nlp *nlp, double *xl, double *xu, double *gl, double *gu)
{
    const poe_opt_problem *pb;
    poe_real lo[N], hi[N];
    int j, r;
    if (!nlp || !xl || !xu || (nlp->ng && (!gl || !gu)))
        return POE_ERR_NULL;
    pb = &nlp->pb;
    if (nlp->closed) {
        for (j = 0; j < nlp->nx; ++j)
            xl[j] = -INF, xu[j] = INF;
        poe_closed_bounds(nlp->closed, gl, gu);
        return POE_OK;
    }
    for (j = 0; j < pb->model->n; ++j) {
        lo[j] = pb->limits.position ? pb->model->lower[j] : -INFINITY;
        hi[j] = pb->limits.position ? pb->model->upper[j] : INFINITY;
    }
    for (j = 0; j < pb->model->n; ++j)
        if (pb->trajectory.locked[j] || ((pb->path == POE_PATH_INTEGRATED) && pb->model->passive[j]))
            lo[j] = hi[j] = pb->trajectory.q_start[j]; /* integrated joints: their splines are unused */
    poe_trajectory_bounds(&nlp->tr, lo, hi, nlp->xr, nlp->G);
    for (j = 0; j < nlp->nxt; ++j) {
        xl[j] = isfinite(nlp->xr[j]) ? (double)nlp->xr[j] : -INF;
        xu[j] = isfinite(nlp->G[j]) ? (double)nlp->G[j] : INF;
    }
    if (nlp->ixT >= 0)
        xl[nlp->ixT] = pb->trajectory.duration_min, xu[nlp->ixT] = pb->trajectory.duration_max;
    if (nlp->ixm >= 0)
        xl[nlp->ixm] = pb->payload.min, xu[nlp->ixm] = pb->payload.max;
    for (r = 0; r < nlp->ng; ++r)
        gl[r] = nlp->rows[r].lo, gu[r] = nlp->rows[r].hi;
    return POE_OK;
}

poe_status poe_nlp_initial(const poe_nlp *nlp, double *x)
{
    const poe_opt_problem *pb;
    int j;
    if (!nlp || !x)
        return POE_ERR_NULL;
    pb = &nlp->pb;
    if (nlp->closed) {
        poe_closed_initial(nlp->closed, x);
        return POE_OK;
    }
    if (pb->trajectory.initial) {
        for (j = 0; j < nlp->nxt; ++j)
            nlp->xr[j] = pb->trajectory.initial[j];
    } else {
        poe_trajectory_straight_line(&nlp->tr, pb->trajectory.q_start, pb->trajectory.q_end, nlp->xr);
    }
    for (j = 0; j < nlp->nxt; ++j)
        x[j] = (double)nlp->xr[j];
    if ((pb->path == POE_PATH_INTEGRATED)) { /* the unused splines of integrated joints: at their bound */
        int i, k;
        for (i = 0; i < nlp->tr.basis.m; ++i)
            for (k = 0; k < pb->model->n; ++k) {
                const int c = poe_trajectory_variable_index(&nlp->tr, i, k);
                if (c >= 0 && pb->model->passive[k])
                    x[c] = (double)pb->trajectory.q_start[k];
            }
    }
    if (nlp->ixT >= 0)
        x[nlp->ixT] = pb->trajectory.duration;
    if (nlp->ixm >= 0)
        x[nlp->ixm] = pb->payload.mass;
    return POE_OK;
}

/* ---- evaluation ------------------------------------------------------- */

/* Unpacks x: the control points into nlp->P, the duration, and the payload
 * mass into the model's link inertia. */
static poe_status unpack(poe_nlp *nlp, const double *x, poe_real *T, poe_real *mass)
{
    const poe_opt_problem *pb = &nlp->pb;
    poe_status st;
    int j;
    for (j = 0; j < nlp->nx; ++j)
        if (!isfinite(x[j]))
            return POE_ERR_NONFINITE;
    for (j = 0; j < nlp->nxt; ++j)
        nlp->xr[j] = (poe_real)x[j];
    if ((st = poe_trajectory_control_points(&nlp->tr, nlp->xr, pb->trajectory.q_start, pb->trajectory.q_end,
                                            nlp->P)) != POE_OK)
        return st;
    *T = nlp->ixT >= 0 ? (poe_real)x[nlp->ixT] : pb->trajectory.duration;
    *mass = nlp->ixm >= 0 ? (poe_real)x[nlp->ixm] : 0;
    if (!(*T > 0))
        return POE_ERR_ARGUMENT;
    if (nlp->ixm >= 0) {
        poe_inertia G = pb->payload.unit;
        int k;
        G.m *= *mass;
        for (k = 0; k < 3; ++k)
            G.h[k] *= *mass;
        for (k = 0; k < 6; ++k)
            G.I[k] *= *mass;
        poe_inertia_add(&nlp->link0, &G, &nlp->model.G[pb->payload.link]);
    }
    return POE_OK;
}

poe_status poe_opt_decode(const poe_opt_problem *pb, const poe_real *x, poe_real *P,
                          poe_real *duration, poe_real *payload)
{
    poe_trajectory tr;
    poe_status st;
    int nxt;
    if ((st = poe_opt_check(pb, NULL)) != POE_OK)
        return st;
    if (!x)
        return POE_ERR_NULL;
    if ((pb->path == POE_PATH_CLOSED_CHAIN)) { /* P: the object's path (m x 3) */
        if (duration)
            *duration = pb->trajectory.duration;
        if (payload)
            *payload = 0;
        if (!P)
            return POE_OK;
        if ((st = poe_trajectory_init(&tr, pb->trajectory.degree, pb->trajectory.control_points, 3, 0, 0)) != POE_OK)
            return st;
        return poe_trajectory_control_points(&tr, x, pb->closed.start, pb->closed.goal, P);
    }
    init_trajectory(pb, &tr);
    nxt = poe_trajectory_num_variables(&tr);
    if (P && (st = poe_trajectory_control_points(&tr, x, pb->trajectory.q_start, pb->trajectory.q_end, P)) != POE_OK)
        return st;
    if (duration)
        *duration = duration_free(pb) ? x[nxt] : pb->trajectory.duration;
    if (payload)
        *payload = pb->payload.link >= 0 ? x[nxt + duration_free(pb)] : 0;
    return POE_OK;
}

poe_status poe_nlp_effort(poe_nlp *nlp, const double *x, double *J)
{
    poe_effort_value v;
    poe_real T, mass;
    poe_status st;
    if (!nlp || !x || !J)
        return POE_ERR_NULL;
    if (nlp->closed)
        return poe_closed_effort(nlp->closed, x, J, NULL);
    if ((st = unpack(nlp, x, &T, &mass)) != POE_OK)
        return st;
    if ((nlp->pb.path == POE_PATH_INTEGRATED)) {
        poe_real Jf, qT[N];
        if ((st = poe_flight_run(&nlp->flight, nlp->P, T, &Jf, qT, NULL, NULL, NULL)) != POE_OK)
            return st;
        *J = (double)Jf;
        return POE_OK;
    }
    if ((st = poe_effort(&nlp->model, &nlp->d, &nlp->tr.basis, nlp->P, T, &nlp->cfg, &v, NULL,
                         NULL)) != POE_OK)
        return st;
    *J = (double)v.J;
    return POE_OK;
}

/* The cost with integrated passive joints: J and q(T) from poe_flight_run,
 * the gradient through its sensitivities (effort_weight J + Phi(q(T))). */
static poe_status flight_cost(poe_nlp *nlp, poe_real T, double *f, double *grad)
{
    const poe_opt_problem *pb = &nlp->pb;
    const int n = pb->model->n, nx = nlp->nxt;
    poe_real J, qT[N];
    poe_status st;
    int j, c;
    if ((st = poe_flight_run(&nlp->flight, nlp->P, T, &J, qT, grad, grad ? nlp->dqT : NULL,
                             NULL)) != POE_OK)
        return st;
    *f = pb->cost.effort * (double)J;
    if (grad)
        for (c = 0; c < nx; ++c)
            grad[c] *= pb->cost.effort;
    for (j = 0; j < n; ++j) {
        const double e = (double)(qT[j] - pb->cost.terminal_target[j]);
        *f += pb->cost.terminal_weight[j] * e * e / 2;
        if (grad && pb->cost.terminal_weight[j] != 0)
            for (c = 0; c < nx; ++c)
                grad[c] += pb->cost.terminal_weight[j] * e * nlp->dqT[(size_t)j * nx + c];
    }
    return isfinite(*f) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_opt_closed_samples(const poe_opt_problem *pb, const poe_real *x, int count,
                                  const poe_real *t, poe_real *q, poe_real *qd, poe_real *qdd,
                                  poe_real *tau, poe_real *wrench)
{
    poe_status st;
    poe_nlp *nlp;
    double *xd;
    int k;
    if (!pb || !x || !t || !q || !qd || !qdd || !tau || !wrench)
        return POE_ERR_NULL;
    if (!(pb->path == POE_PATH_CLOSED_CHAIN) || count < 0)
        return POE_ERR_ARGUMENT;
    if (!(nlp = poe_nlp_create(pb, &st, NULL)))
        return st;
    xd = malloc(sizeof(double) * (size_t)nlp->nx);
    st = xd ? POE_OK : POE_ERR_SIZE;
    for (k = 0; st == POE_OK && k < nlp->nx; ++k)
        xd[k] = (double)x[k];
    if (st == POE_OK)
        st = poe_closed_samples(nlp->closed, xd, count, t, q, qd, qdd, tau, wrench);
    free(xd);
    poe_nlp_destroy(nlp);
    return st;
}

poe_status poe_opt_flight_samples(const poe_opt_problem *pb, const poe_real *x, int max,
                                  int *count, poe_real *t, poe_real *q, poe_real *qd,
                                  poe_real *qdd, poe_real *tau)
{
    poe_flight_samples smp;
    poe_real T, mass, J, qT[N];
    poe_status st;
    poe_nlp *nlp;
    double *xd;
    int k, nx;
    if (!pb || !x || !count || !t || !q || !qd || !qdd || !tau)
        return POE_ERR_NULL;
    if (!(pb->path == POE_PATH_INTEGRATED))
        return POE_ERR_ARGUMENT;
    if (!(nlp = poe_nlp_create(pb, &st, NULL)))
        return st;
    nx = nlp->nx;
    *count = nlp->flight.steps + 1;
    xd = malloc(sizeof(double) * (size_t)nx);
    st = !xd ? POE_ERR_SIZE : (max < *count ? POE_ERR_SIZE : POE_OK);
    for (k = 0; st == POE_OK && k < nx; ++k)
        xd[k] = (double)x[k];
    if (st == POE_OK)
        st = unpack(nlp, xd, &T, &mass);
    if (st == POE_OK) {
        smp.q = q, smp.qd = qd, smp.qdd = qdd, smp.tau = tau;
        st = poe_flight_run(&nlp->flight, nlp->P, T, &J, qT, NULL, NULL, &smp);
        for (k = 0; k < *count; ++k)
            t[k] = T * (poe_real)k / (poe_real)nlp->flight.steps;
    }
    free(xd);
    poe_nlp_destroy(nlp);
    return st;
}

poe_status poe_nlp_cost(poe_nlp *nlp, const double *x, double *f, double *grad)
{
    const poe_opt_problem *pb;
    const int last = nlp ? nlp->tr.basis.m - 1 : 0;
    poe_effort_value v;
    poe_real T, mass, phi = 0;
    poe_status st;
    int j, n;
    if (!nlp || !x || !f)
        return POE_ERR_NULL;
    pb = &nlp->pb;
    n = pb->model->n;
    if (nlp->closed) {
        if ((st = poe_closed_effort(nlp->closed, x, f, grad)) != POE_OK)
            return st;
        *f *= pb->cost.effort;
        for (j = 0; grad && j < nlp->nx; ++j)
            grad[j] *= pb->cost.effort;
        return POE_OK;
    }
    if ((st = unpack(nlp, x, &T, &mass)) != POE_OK)
        return st;
    if ((pb->path == POE_PATH_INTEGRATED))
        return flight_cost(nlp, T, f, grad);
    if ((st = poe_effort(&nlp->model, &nlp->d, &nlp->tr.basis, nlp->P, T, &nlp->cfg, &v,
                         grad ? nlp->G : NULL,
                         grad && pb->cost.passive != 0 ? nlp->Gp : NULL)) != POE_OK)
        return st;
    for (j = 0; j < n; ++j) { /* Phi on q(T), the last control point */
        const poe_real e = nlp->P[last * n + j] - pb->cost.terminal_target[j];
        phi += pb->cost.terminal_weight[j] * e * e / 2;
    }
    *f = (double)(pb->cost.effort * v.J + pb->cost.passive * v.Jp + phi -
                  pb->cost.payload * mass);
    if (!grad)
        return isfinite(*f) ? POE_OK : POE_ERR_NONFINITE;
    for (j = 0; j < nlp->tr.basis.m * n; ++j)
        nlp->G[j] = pb->cost.effort * nlp->G[j] +
                    (pb->cost.passive != 0 ? pb->cost.passive * nlp->Gp[j] : 0);
    for (j = 0; j < n; ++j)
        nlp->G[last * n + j] +=
            pb->cost.terminal_weight[j] * (nlp->P[last * n + j] - pb->cost.terminal_target[j]);
    if ((st = poe_trajectory_gradient(&nlp->tr, nlp->G, nlp->xr)) != POE_OK)
        return st;
    for (j = 0; j < nlp->nxt; ++j)
        grad[j] = (double)nlp->xr[j];
    if (nlp->ixT >= 0)
        grad[nlp->ixT] = (double)(pb->cost.effort * v.dJ_dT + pb->cost.passive * v.dJp_dT);
    if (nlp->ixm >= 0)
        grad[nlp->ixm] = (double)(pb->cost.effort * v.dJ_dparam +
                                  pb->cost.passive * v.dJp_dparam - pb->cost.payload);
    return isfinite(*f) ? POE_OK : POE_ERR_NONFINITE;
}

/* q, qd, qdd at check time k (basis in s, derivatives scaled to t). */
static void state_at(const poe_nlp *nlp, int k, poe_real T, poe_real *q, poe_real *qd,
                     poe_real *qdd)
{
    poei_opt_node_state(nlp->P, nlp->tr.n, nlp->tr.basis.degree, nlp->first[k],
                        check_basis(nlp, k), T, q, qd, qdd);
}

/* The position error (point - target) and orientation error
 * log(R_target^T R) of Cartesian constraint c. */
static poe_status cartesian_error(poe_nlp *nlp, int c, poe_real e[6])
{
    const poe_cartesian *k = &nlp->pb.cartesian[c];
    const int n = nlp->tr.n, i = k->at_end ? nlp->tr.basis.m - 1 : 0;
    const poe_transform *X;
    poe_real Rrel[9];
    poe_status st;
    int a, b;
    if ((st = poe_forward_kinematics(&nlp->model, &nlp->d, nlp->P + i * n)) != POE_OK)
        return st;
    X = &nlp->d.X[k->link];
    for (a = 0; a < 3; ++a)
        e[a] = X->p[a] + X->R[a][0] * k->point[0] + X->R[a][1] * k->point[1] +
               X->R[a][2] * k->point[2] - k->target.p[a];
    for (a = 0; a < 3; ++a)
        for (b = 0; b < 3; ++b)
            Rrel[3 * a + b] = k->target.R[0][a] * X->R[0][b] + k->target.R[1][a] * X->R[1][b] +
                              k->target.R[2][a] * X->R[2][b];
    return poe_so3_log(Rrel, e + 3);
}

poe_status poe_nlp_constraints(poe_nlp *nlp, const double *x, double *g)
{
    poe_real T, mass, q[N], qd[N], qdd[N], tau[N], e[6];
    poe_status st;
    int r, k = -1, c = -1;
    if (!nlp || !x || (nlp->ng && !g))
        return POE_ERR_NULL;
    if (nlp->ng == 0)
        return POE_OK;
    if (nlp->closed)
        return poe_closed_constraints(nlp->closed, x, g);
    if ((st = unpack(nlp, x, &T, &mass)) != POE_OK)
        return st;
    for (r = 0; r < nlp->ng; ++r) {
        const row *rw = &nlp->rows[r];
        if (rw->kind <= POE_ROW_PASSIVE && rw->index != k) { /* a new check time */
            k = rw->index;
            state_at(nlp, k, T, q, qd, qdd);
            if ((st = poe_rnea(&nlp->model, &nlp->d, q, qd, qdd, tau)) != POE_OK)
                return st;
            if (nlp->cfg.actuators &&
                (st = poe_actuator_torque(&nlp->act, nlp->tr.n, qd, qdd, tau)) != POE_OK)
                return st;
        }
        if (rw->kind > POE_ROW_PASSIVE && rw->index != c) { /* a new Cartesian constraint */
            c = rw->index;
            if ((st = cartesian_error(nlp, c, e)) != POE_OK)
                return st;
        }
        switch (rw->kind) {
        case POE_ROW_VELOCITY: g[r] = (double)qd[rw->joint]; break;
        case POE_ROW_TORQUE:
        case POE_ROW_PASSIVE: g[r] = (double)tau[rw->joint]; break;
        case POE_ROW_POSITION: g[r] = (double)e[rw->joint]; break;
        default: g[r] = (double)e[3 + rw->joint]; break;
        }
        if (!isfinite(g[r]))
            return POE_ERR_NONFINITE;
    }
    return POE_OK;
}

poe_status poe_nlp_jacobian_structure(const poe_nlp *nlp, int *rowi, int *coli)
{
    int k;
    if (!nlp || (nlp->nnz && (!rowi || !coli)))
        return POE_ERR_NULL;
    for (k = 0; k < nlp->nnz; ++k)
        rowi[k] = nlp->jrow[k], coli[k] = nlp->col[k];
    return POE_OK;
}

/* Everything the rows of check time k need: the torque derivatives (drive
 * terms included) and dtau/dm. */
typedef struct lin {
    poe_real q[N], qd[N], qdd[N], dq[N * N], dqd[N * N], dqdd[N * N], tau_m[N];
} lin;

static poe_status linearize_at(poe_nlp *nlp, int k, poe_real T, int torque, lin *L)
{
    const int n = nlp->tr.n;
    poe_status st;
    int j;
    state_at(nlp, k, T, L->q, L->qd, L->qdd);
    if (!torque)
        return POE_OK;
    if ((st = poe_rnea_linearize(&nlp->model, &nlp->d, L->q, L->qd, L->qdd, NULL, NULL)) !=
            POE_OK ||
        (st = poe_rnea_linearization_matrices(&nlp->model, &nlp->d, L->dq, L->dqd, L->dqdd)) !=
            POE_OK)
        return st;
    if (nlp->cfg.actuators) {
        poe_real a1[N], a2[N];
        if ((st = poe_actuator_derivatives(&nlp->act, n, L->qd, a1, a2)) != POE_OK)
            return st;
        for (j = 0; j < n; ++j) {
            L->dqd[j * n + j] += a1[j];
            L->dqdd[j * n + j] += a2[j];
        }
    }
    if (nlp->ixm >= 0 && (st = poe_rnea(&nlp->unit, &nlp->d, L->q, L->qd, L->qdd, L->tau_m)) != POE_OK)
        return st;
    return POE_OK;
}

/* The derivative of row rw into nlp->dense (by variable). */
static void row_derivative(poe_nlp *nlp, const row *rw, const lin *L, const poe_real *Jc,
                           poe_real T)
{
    const int n = nlp->tr.n, p = nlp->tr.basis.degree;
    double *D = nlp->dense;
    int r, l;
    if (rw->kind == POE_ROW_POSITION || rw->kind == POE_ROW_ROTATION) {
        const int i = nlp->pb.cartesian[rw->index].at_end ? nlp->tr.basis.m - 1 : 0;
        const int a = rw->kind == POE_ROW_POSITION ? rw->joint : 3 + rw->joint;
        for (l = 0; l < n; ++l) {
            const int c = poe_trajectory_variable_index(&nlp->tr, i, l);
            if (c >= 0)
                D[c] += (double)Jc[a * n + l];
        }
        return;
    }
    {
        const poe_real *B = check_basis(nlp, rw->index);
        const int f = nlp->first[rw->index], j = rw->joint;
        if (rw->kind == POE_ROW_VELOCITY) { /* qd_j = sum B'_r P_rj / T */
            for (r = 0; r <= p; ++r) {
                const int c = poe_trajectory_variable_index(&nlp->tr, f + r, j);
                if (c >= 0)
                    D[c] += (double)(B[p + 1 + r] / T);
            }
            if (nlp->ixT >= 0)
                D[nlp->ixT] += (double)(-L->qd[j] / T);
            return;
        }
        for (r = 0; r <= p; ++r)
            for (l = 0; l < n; ++l) {
                const int c = poe_trajectory_variable_index(&nlp->tr, f + r, l);
                if (c >= 0)
                    D[c] += (double)(L->dq[j * n + l] * B[r] +
                                     L->dqd[j * n + l] * B[p + 1 + r] / T +
                                     L->dqdd[j * n + l] * B[2 * (p + 1) + r] / (T * T));
            }
        if (nlp->ixT >= 0) { /* at fixed s: dqd/dT = -qd/T, dqdd/dT = -2 qdd/T */
            poe_real s = 0;
            for (l = 0; l < n; ++l)
                s -= L->dqd[j * n + l] * L->qd[l] / T + 2 * L->dqdd[j * n + l] * L->qdd[l] / T;
            D[nlp->ixT] += (double)s;
        }
        if (nlp->ixm >= 0)
            D[nlp->ixm] += (double)L->tau_m[j];
    }
}

/* The Jacobian (6 x n) of Cartesian constraint c's error: position rows
 * from the point's world Jacobian, orientation rows J_r^-1(e) times the
 * body angular velocity rows (e = log(R_t^T R), d e = J_r(e)^-1 w_body). */
static poe_status cartesian_jacobian(poe_nlp *nlp, int c, poe_real *Jc)
{
    const poe_cartesian *k = &nlp->pb.cartesian[c];
    const int n = nlp->tr.n, i = k->at_end ? nlp->tr.basis.m - 1 : 0;
    poe_real Jw[6 * N], Jb[6 * N], e[6], me[3], Jri[9];
    poe_status st;
    int a, b, l;
    if ((st = cartesian_error(nlp, c, e)) != POE_OK ||
        (st = poe_jacobian(&nlp->model, &nlp->d, nlp->P + i * n, k->link, k->point,
                           POE_FRAME_WORLD, Jw)) != POE_OK ||
        (st = poe_jacobian(&nlp->model, &nlp->d, nlp->P + i * n, k->link, k->point,
                           POE_FRAME_BODY, Jb)) != POE_OK)
        return st;
    me[0] = -e[3], me[1] = -e[4], me[2] = -e[5]; /* J_r^-1(e) = J_l^-1(-e) */
    poe_so3_left_jacobian_inv(me, Jri);
    for (l = 0; l < n; ++l) {
        for (a = 0; a < 3; ++a) {
            Jc[a * n + l] = Jw[(3 + a) * n + l];
            Jc[(3 + a) * n + l] = 0;
            for (b = 0; b < 3; ++b)
                Jc[(3 + a) * n + l] += Jri[3 * a + b] * Jb[b * n + l];
        }
    }
    return POE_OK;
}

poe_status poe_nlp_jacobian(poe_nlp *nlp, const double *x, double *values)
{
    static const lin zero_lin;
    poe_real T, mass, Jc[6 * N];
    poe_status st;
    lin *L;
    int r, z, k = -1, c = -1;
    if (!nlp || !x || (nlp->nnz && !values))
        return POE_ERR_NULL;
    if (nlp->ng == 0)
        return POE_OK;
    if (nlp->closed) /* the layout of create_closed */
        return poe_closed_jacobian(nlp->closed, x, nlp->dense, values);
    if ((st = unpack(nlp, x, &T, &mass)) != POE_OK)
        return st;
    L = malloc(sizeof *L);
    if (!L)
        return POE_ERR_SIZE;
    *L = zero_lin;
    for (r = 0; r < nlp->ng; ++r) {
        const row *rw = &nlp->rows[r];
        if (rw->kind <= POE_ROW_PASSIVE && rw->index != k) {
            int torque = 0, rr;
            k = rw->index;
            for (rr = r; rr < nlp->ng && nlp->rows[rr].index == k &&
                         nlp->rows[rr].kind <= POE_ROW_PASSIVE;
                 ++rr)
                torque |= nlp->rows[rr].kind != POE_ROW_VELOCITY;
            if ((st = linearize_at(nlp, k, T, torque, L)) != POE_OK)
                break;
        }
        if (rw->kind > POE_ROW_PASSIVE && rw->index != c) {
            c = rw->index;
            if ((st = cartesian_jacobian(nlp, c, Jc)) != POE_OK)
                break;
        }
        row_derivative(nlp, rw, L, Jc, T);
        for (z = nlp->start[r]; z < nlp->start[r + 1]; ++z) { /* gather, and clear */
            values[z] = nlp->dense[nlp->col[z]];
            nlp->dense[nlp->col[z]] = 0;
        }
    }
    free(L);
    for (z = 0; z < nlp->nnz && st == POE_OK; ++z)
        if (!isfinite(values[z]))
            st = POE_ERR_NONFINITE;
    return st;
}

/* ---- for the Hessian (nlp_view.h) ------------------------------------- */

void poe_nlp_view_of(poe_nlp *nlp, poe_nlp_view *v)
{
    v->pb = &nlp->pb;
    v->model = &nlp->model;
    v->tr = &nlp->tr;
    v->cfg = &nlp->cfg;
    v->d = &nlp->d;
    v->P = nlp->P;
    v->T = nlp->pb.trajectory.duration, v->mass = nlp->pb.payload.mass;
    v->nxt = nlp->nxt, v->ixT = nlp->ixT, v->ixm = nlp->ixm, v->nx = nlp->nx, v->ng = nlp->ng;
}

poe_status poe_nlp_view_at(poe_nlp *nlp, const double *x, poe_nlp_view *v)
{
    poe_real T, mass;
    const poe_status st = unpack(nlp, x, &T, &mass);
    poe_nlp_view_of(nlp, v);
    v->T = T, v->mass = mass;
    return st;
}

int poe_nlp_row_kind(const poe_nlp *nlp, int r, int *joint, int *index)
{
    if (!nlp->rows || r < 0 || r >= nlp->ng) /* a closed chain's rows are closed.c's */
        return -1;
    *joint = nlp->rows[r].joint, *index = nlp->rows[r].index;
    return nlp->rows[r].kind;
}

const poe_real *poe_nlp_check_basis(const poe_nlp *nlp, int k, int *first)
{
    *first = nlp->first[k];
    return check_basis(nlp, k);
}
