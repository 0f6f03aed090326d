/* Passive joints integrated: the hybrid dynamics of an underactuated robot.
 *
 * The actuated joints follow their B-splines q_a(t); the passive joints q_p
 * move as the dynamics makes them, with zero torque: tau_p(q, qd, qdd) = 0,
 * that is M_pp qdd_p = -tau_p(q, qd, (qdd_a, 0)) (RNEA with the passive
 * accelerations set to 0, and the passive block of the mass matrix). The
 * state z = (q_p, qd_p, c), c the running effort with
 * dc/dt = 1/2 sum over actuated j of (w_j tau_j)^2, is integrated by RK4
 * with a fixed step from the given initial passive state.
 *
 * The derivatives are those of this discrete recursion, exact (no finite
 * differences): each stage k_i = F(t_i, z_i) with z_i = z + c_i h k_{i-1}
 * carries its sensitivity dk_i/dx = F_z dz_i/dx + F_x, and so does the
 * step. F's derivatives come from the RNEA derivatives at the full state:
 * with G = dtau/dq dq + dtau/dqd dqd + M_{:,a} dqdd_a (the change of tau at
 * fixed passive accelerations),
 *     dqdd_p = -M_pp^-1 G_p,   dtau_a = G_a + M_ap dqdd_p.
 *
 * As a path (POE_PATH_INTEGRATED) it shares the joint B-splines' variables
 * (path_splines.c), the passive joints' held at their start, unused; its
 * cost, the integrated effort and the terminal cost on the integrated
 * q(T), is one term below. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "dense.h"
#include "node.h"

#define N POE_MAX_JOINTS

/* What one integration needs. */
typedef struct flight {
    const poe_model      *m;      /* passive flags: m->passive */
    const poe_trajectory *tr;     /* the B-spline paths (used for the actuated joints) */
    poe_data             *d;
    const poe_real       *weight; /* w_j of J over the actuated joints */
    const poe_real       *q0, *qd0; /* initial state (the passive entries are used) */
    int                   steps;  /* RK4 steps over [0, T] */
    int                   nx;     /* variables (the trajectory's) */
    const int            *var;    /* control point (i, j) -> variable, -1: fixed */
    double               *work;   /* work_size(n, nx) doubles */
} flight;

/* Doubles of scratch an integration needs. */
static size_t work_size(int n, int nx)
{
    const size_t nz = 2 * (size_t)n + 1;
    return nz * (size_t)nx * 7 + (size_t)n * (size_t)nx * 4;
}

/* The passive and actuated joint indices. */
typedef struct split {
    int np, na, p[N], a[N], slot[N]; /* slot[j]: position of j among its kind */
} split;

static void split_joints(const poe_model *m, split *s)
{
    int j;
    s->np = s->na = 0;
    for (j = 0; j < m->n; ++j)
        if (m->passive[j]) {
            s->slot[j] = s->np;
            s->p[s->np++] = j;
        } else {
            s->slot[j] = s->na;
            s->a[s->na++] = j;
        }
}

/* One evaluation of F at time t and state z (and, with dz not NULL, of its
 * sensitivity dk = dF/dx given dz/dx); the full state goes to the optional
 * q, qd, qdd, tau. */
typedef struct stage_io {
    double *k, *dk;                 /* out: F (nz) and dF/dx (nz x nx) */
    poe_real *q, *qd, *qdd, *tau;   /* out (n each): the full state, may be NULL */
} stage_io;

/* The full state at a stage: the basis, q, qd, qdd, tau, the mass matrix,
 * the RNEA derivatives and M_pp's factors. */
typedef struct stage_state {
    int      first, piv[N];
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[N], qd[N], qdd[N], tau[N];
    poe_real Mq[N * N], Dq[N * N], Dv[N * N];
    double   Mpp[N * N];
} stage_state;

/* q, qd from the splines (actuated) and z (passive), qdd_p from
 * M_pp qdd_p = -tau_p(q, qd, (qdd_a, 0)). */
static poe_status stage_state_at(const flight *f, const split *sp, const poe_real *P, poe_real T,
                                 double t, const double *z, stage_state *s)
{
    const poe_model *m = f->m;
    const int n = m->n, np = sp->np;
    const double u = t / T < 0 ? 0 : (t / T > 1 ? 1 : t / T);
    double ap[N];
    poe_status st;
    int i, j;
    if ((st = poe_bspline_basis(&f->tr->basis, (poe_real)u, 2, &s->first, s->B)) != POE_OK)
        return st;
    poei_opt_node_state(P, n, f->tr->basis.degree, s->first, s->B, T, s->q, s->qd, s->qdd);
    for (j = 0; j < n; ++j)
        if (m->passive[j]) {
            s->q[j] = (poe_real)z[sp->slot[j]];
            s->qd[j] = (poe_real)z[np + sp->slot[j]];
            s->qdd[j] = 0;
        }
    if (np == 0)
        return POE_OK;
    if ((st = poe_rnea(m, f->d, s->q, s->qd, s->qdd, s->tau)) != POE_OK ||
        (st = poe_crba(m, f->d, s->q, s->Mq)) != POE_OK)
        return st;
    for (i = 0; i < np; ++i) {
        ap[i] = -s->tau[sp->p[i]];
        for (j = 0; j < np; ++j)
            s->Mpp[i * np + j] = s->Mq[sp->p[i] * n + sp->p[j]];
    }
    if ((st = poei_opt_lu(np, s->Mpp, s->piv)) != POE_OK)
        return st;
    poei_opt_lu_solve(np, s->Mpp, s->piv, ap, 1);
    for (i = 0; i < np; ++i)
        s->qdd[sp->p[i]] = (poe_real)ap[i];
    return POE_OK;
}

/* The state's sensitivities dq, dqd, dqdd (n x nx each, in work) and
 * G = Dq dq + Dv dqd + M dqdd (n x nx; dqdd is zero on the passive rows). */
static double *state_sensitivity(const flight *f, const split *sp, const stage_state *s,
                                 poe_real T, const double *dz)
{
    const poe_model *m = f->m;
    const int n = m->n, np = sp->np, nx = f->nx, nz = 2 * np + 1, p = f->tr->basis.degree;
    double *dq = f->work + (size_t)nz * nx * 7, *dqd = dq + (size_t)n * nx;
    double *dqdd = dqd + (size_t)n * nx, *G = dqdd + (size_t)n * nx;
    int i, j, r, c;
    memset(dq, 0, sizeof(double) * (size_t)n * nx * 3);
    for (j = 0; j < n; ++j) {
        if (m->passive[j]) {
            memcpy(dq + (size_t)j * nx, dz + (size_t)sp->slot[j] * nx, sizeof(double) * nx);
            memcpy(dqd + (size_t)j * nx, dz + (size_t)(np + sp->slot[j]) * nx,
                   sizeof(double) * nx);
            continue;
        }
        for (r = 0; r <= p; ++r) {
            const int col = f->var[(s->first + r) * n + j];
            if (col < 0)
                continue;
            dq[(size_t)j * nx + col] += (double)s->B[r];
            dqd[(size_t)j * nx + col] += (double)(s->B[p + 1 + r] / T);
            dqdd[(size_t)j * nx + col] += (double)(s->B[2 * (p + 1) + r] / (T * T));
        }
    }
    for (i = 0; i < n; ++i) {
        double *g = G + (size_t)i * nx;
        memset(g, 0, sizeof(double) * nx);
        for (j = 0; j < n; ++j) {
            const double a = (double)s->Dq[i * n + j], b = (double)s->Dv[i * n + j];
            const double mm = m->passive[j] ? 0 : (double)s->Mq[i * n + j];
            const double *x1 = dq + (size_t)j * nx, *x2 = dqd + (size_t)j * nx;
            const double *x3 = dqdd + (size_t)j * nx;
            for (c = 0; c < nx; ++c)
                g[c] += a * x1[c] + b * x2[c] + mm * x3[c];
        }
    }
    return G;
}

/* dk: dq_p' = dqd_p, dqd_p' = dqdd_p = -M_pp^-1 G_p, and
 * dc' = sum_a w_a^2 tau_a (G_a + M_ap dqdd_p). */
static void stage_sensitivity(const flight *f, const split *sp, stage_state *s, poe_real T,
                              const double *dz, double *dk)
{
    const int n = f->m->n, np = sp->np, nx = f->nx;
    const double *G = state_sensitivity(f, sp, s, T, dz);
    double *dc = dk + (size_t)(2 * np) * nx;
    int i, j, c;
    for (i = 0; i < np; ++i) {
        double *row = dk + (size_t)(np + i) * nx;
        const double *g = G + (size_t)sp->p[i] * nx;
        for (c = 0; c < nx; ++c)
            row[c] = -g[c];
        memcpy(dk + (size_t)i * nx, dz + (size_t)(np + i) * nx, sizeof(double) * nx);
    }
    if (np > 0)
        poei_opt_lu_solve(np, s->Mpp, s->piv, dk + (size_t)np * nx, nx);
    memset(dc, 0, sizeof(double) * nx);
    for (i = 0; i < sp->na; ++i) {
        const int a = sp->a[i];
        const double w = f->weight ? (double)f->weight[a] : 1;
        const double gw = w * w * (double)s->tau[a];
        const double *g = G + (size_t)a * nx;
        for (c = 0; c < nx; ++c)
            dc[c] += gw * g[c];
        for (j = 0; j < np; ++j) {
            const double coef = gw * (double)s->Mq[a * n + sp->p[j]];
            const double *dp = dk + (size_t)(np + j) * nx;
            for (c = 0; c < nx; ++c)
                dc[c] += coef * dp[c];
        }
    }
}

static poe_status stage(const flight *f, const split *sp, const poe_real *P, poe_real T,
                        double t, const double *z, const double *dz, stage_io *io)
{
    const poe_model *m = f->m;
    const int n = m->n, np = sp->np;
    stage_state s;
    poe_status st;
    int i, j;
    if ((st = stage_state_at(f, sp, P, T, t, z, &s)) != POE_OK)
        return st;
    if (io->dk)
        st = poe_rnea_derivatives_fext(m, f->d, s.q, s.qd, s.qdd, NULL, s.tau, s.Dq, s.Dv, s.Mq);
    else
        st = poe_rnea(m, f->d, s.q, s.qd, s.qdd, s.tau);
    if (st != POE_OK)
        return st;
    for (i = 0; i < np; ++i) {
        io->k[i] = (double)s.qd[sp->p[i]];
        io->k[np + i] = (double)s.qdd[sp->p[i]];
    }
    io->k[2 * np] = 0;
    for (i = 0; i < sp->na; ++i) {
        const double wt = (f->weight ? (double)f->weight[sp->a[i]] : 1) * (double)s.tau[sp->a[i]];
        io->k[2 * np] += wt * wt / 2;
    }
    if (io->q)
        for (j = 0; j < n; ++j) {
            io->q[j] = s.q[j];
            io->qd[j] = s.qd[j];
            io->qdd[j] = s.qdd[j];
            io->tau[j] = s.tau[j];
        }
    if (io->dk)
        stage_sensitivity(f, sp, &s, T, dz, io->dk);
    return POE_OK;
}

/* The motion at every grid time k T / steps (n each in q, qd, qdd, tau). */
typedef struct flight_samples {
    poe_real *q, *qd, *qdd, *tau;
} flight_samples;

/* The RK4 recursion's state: z (nz), its sensitivity S (nz x nx), the
 * stages' k and dk. */
typedef struct rk4 {
    double z[2 * N + 1], zs[2 * N + 1], kk[4][2 * N + 1];
    double *S, *Zs, *dK[4];
} rk4;

/* One step from t0: z += h/6 (k1 + 2 k2 + 2 k3 + k4), S likewise. */
static poe_status rk4_step(const flight *f, const split *sp, const poe_real *P, poe_real T,
                           double t0, double h, int grad, rk4 *w)
{
    static const double cin[4] = {0, 0.5, 0.5, 1}, wout[4] = {1, 2, 2, 1};
    const int nz = 2 * sp->np + 1, nx = f->nx;
    stage_io io;
    poe_status st;
    int s, i;
    for (s = 0; s < 4; ++s) { /* z_s = z + c_s h k_{s-1} */
        for (i = 0; i < nz; ++i)
            w->zs[i] = w->z[i] + (s ? cin[s] * h * w->kk[s - 1][i] : 0);
        if (grad)
            for (i = 0; i < nz * nx; ++i)
                w->Zs[i] = w->S[i] + (s ? cin[s] * h * w->dK[s - 1][i] : 0);
        memset(&io, 0, sizeof io);
        io.k = w->kk[s];
        io.dk = grad ? w->dK[s] : NULL;
        if ((st = stage(f, sp, P, T, t0 + cin[s] * h, w->zs, grad ? w->Zs : NULL, &io)) != POE_OK)
            return st;
    }
    for (i = 0; i < nz; ++i)
        w->z[i] += h / 6 * (w->kk[0][i] + 2 * w->kk[1][i] + 2 * w->kk[2][i] + w->kk[3][i]);
    if (grad)
        for (i = 0; i < nz * nx; ++i) {
            double sum = 0;
            for (s = 0; s < 4; ++s)
                sum += wout[s] * w->dK[s][i];
            w->S[i] += h / 6 * sum;
        }
    return POE_OK;
}

/* The state at the grid time t0 of step `step` (its first stage's). */
static poe_status sample(const flight *f, const split *sp, const poe_real *P, poe_real T,
                         double t0, int step, rk4 *w, const flight_samples *samples)
{
    const size_t o = (size_t)step * (size_t)f->m->n;
    stage_io io;
    memset(&io, 0, sizeof io);
    io.k = w->kk[0];
    io.q = samples->q + o;
    io.qd = samples->qd + o;
    io.qdd = samples->qdd + o;
    io.tau = samples->tau + o;
    return stage(f, sp, P, T, t0, w->z, NULL, &io);
}

/* dq(T)/dx (n x nx): the passive joints' from S, the actuated joints' the
 * selection of their last control point. */
static void end_sensitivity(const flight *f, const split *sp, const double *S, double *dqT_dx)
{
    const int n = f->m->n, nx = f->nx;
    int i, c;
    for (i = 0; i < n; ++i) {
        double *row = dqT_dx + (size_t)i * nx;
        if (f->m->passive[i]) {
            memcpy(row, S + (size_t)sp->slot[i] * nx, sizeof(double) * nx);
        } else {
            const int col = f->var[(f->tr->basis.m - 1) * n + i];
            for (c = 0; c < nx; ++c)
                row[c] = 0;
            if (col >= 0)
                row[col] = 1;
        }
    }
}

/* Integrates over [0, T] with control points P: J (the effort of the
 * actuated joints, integrated with the passive state), qT (n values: the
 * configuration at T). With dJ_dx (nx) and dqT_dx (n x nx, row-major) not
 * NULL, also their exact derivatives with respect to the variables (those
 * of the discrete RK4 recursion). With samples not NULL (steps + 1 rows),
 * the state at every grid time k T / steps. */
static poe_status run(const flight *f, const poe_real *P, poe_real T, poe_real *J, poe_real *qT,
                      double *dJ_dx, double *dqT_dx, const flight_samples *samples)
{
    const int n = f->m->n, nx = f->nx, grad = dJ_dx || dqT_dx;
    const double h = (double)T / f->steps;
    split sp;
    rk4 w;
    poe_status st;
    int step, s, i, nz;
    split_joints(f->m, &sp);
    nz = 2 * sp.np + 1;
    w.S = f->work;
    w.Zs = w.S + (size_t)nz * nx;
    for (s = 0; s < 4; ++s)
        w.dK[s] = w.Zs + (size_t)nz * nx * (size_t)(s + 1);
    for (i = 0; i < sp.np; ++i) {
        w.z[i] = (double)f->q0[sp.p[i]];
        w.z[sp.np + i] = (double)f->qd0[sp.p[i]];
    }
    w.z[2 * sp.np] = 0;
    if (grad)
        memset(w.S, 0, sizeof(double) * (size_t)nz * nx);
    for (step = 0; step <= f->steps; ++step) {
        const double t0 = step * h;
        if (samples && (st = sample(f, &sp, P, T, t0, step, &w, samples)) != POE_OK)
            return st;
        if (step < f->steps && (st = rk4_step(f, &sp, P, T, t0, h, grad, &w)) != POE_OK)
            return st;
    }
    *J = (poe_real)w.z[2 * sp.np];
    for (i = 0; i < n; ++i)
        qT[i] = f->m->passive[i] ? (poe_real)w.z[sp.slot[i]] : P[(f->tr->basis.m - 1) * n + i];
    if (dJ_dx)
        memcpy(dJ_dx, w.S + (size_t)(2 * sp.np) * nx, sizeof(double) * nx);
    if (dqT_dx)
        end_sensitivity(f, &sp, w.S, dqT_dx);
    return isfinite(*J) ? POE_OK : POE_ERR_NONFINITE;
}

/* ---- the path ---------------------------------------------------------- */

typedef struct integrated {
    opt_splines *splines;
    flight       f;
    double      *work, *dJ, *dqT; /* the integration's scratch, dJ/dx, dq(T)/dx (n x nx) */
} integrated;

static void destroy(void *self)
{
    integrated *in = self;
    if (!in)
        return;
    poei_opt_splines_destroy(in->splines);
    free(in->work);
    free(in->dJ);
    free(in->dqT);
    free(in);
}

/* The B-splines with the passive joints held (not B-splines), and the
 * integration over the problem's steps (0: T / 5 ms). */
static poe_status create(opt_build *b, void **self, const char **why)
{
    const poe_opt_problem *pb = b->pb;
    const int n = pb->model->n;
    integrated *in = calloc(1, sizeof *in);
    poe_status st;
    int j;
    *self = in;
    if (!in)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    if ((st = poei_opt_splines_create(b, &in->splines, why)) != POE_OK)
        return st;
    for (j = 0; j < n; ++j)
        if (pb->model->passive[j])
            poei_opt_splines_fix(in->splines, j);
    in->f.m = b->model;
    in->f.tr = b->v->tr;
    in->f.d = b->v->d;
    in->f.weight = pb->cost.weights;
    in->f.q0 = pb->trajectory.q_start;
    in->f.qd0 = pb->trajectory.start_velocity;
    in->f.steps = pb->integrated.steps > 0
                      ? pb->integrated.steps
                      : (int)ceil((double)pb->trajectory.duration / 0.005 - 1e-9);
    in->f.nx = b->v->nxt;
    in->f.var = b->v->var;
    in->f.work = in->work = malloc(sizeof(double) * work_size(n, in->f.nx));
    in->dJ = malloc(sizeof(double) * (size_t)(in->f.nx + 1));
    in->dqT = malloc(sizeof(double) * (size_t)n * (size_t)(in->f.nx + 1));
    if (!in->work || !in->dJ || !in->dqT)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    return POE_OK;
}

static poe_status check(const poe_opt_problem *pb, const char **why)
{
    const poe_opt_trajectory *t = &pb->trajectory;
    if (t->duration_min < t->duration_max || t->free_start || pb->payload.link >= 0 ||
        pb->drives.enabled || poei_opt_has_limits(pb) || pb->ncartesian ||
        pb->integrated.steps < 0)
        return poei_opt_refuse(why, "integrated passive joints need a fixed duration and start, "
                                    "and no payload, drives, velocity, acceleration, jerk or "
                                    "torque limits or Cartesian constraints", POE_ERR_ARGUMENT);
    return poei_opt_check_joints(pb, why);
}

static void bounds(const void *self, double *xl, double *xu)
{
    poei_opt_splines_bounds(((const integrated *)self)->splines, xl, xu);
}

static void initial(const void *self, double *x)
{
    poei_opt_splines_initial(((const integrated *)self)->splines, x);
}

static poe_status unpack(void *self, const double *x, opt_view *v)
{
    return poei_opt_splines_unpack(((integrated *)self)->splines, x, v);
}

/* ---- its cost: cost.effort J + Phi(q(T)), both from one integration ---- */

static int applies(const poe_opt_problem *pb)
{
    (void)pb;
    return 1;
}

static poe_status cost_create(opt_build *b, void **self, const char **why)
{
    (void)why;
    *self = b->path;
    return POE_OK;
}

static poe_status cost(void *self, const opt_view *v, double *f, poe_real *gP, double *grad)
{
    integrated *in = self;
    const poe_opt_cost *c = &v->pb->cost;
    const int n = v->model->n, nx = in->f.nx;
    poe_real J, qT[N];
    poe_status st;
    int j, k;
    (void)gP;
    if ((st = run(&in->f, v->P, v->T, &J, qT, grad ? in->dJ : NULL, grad ? in->dqT : NULL,
                  NULL)) != POE_OK)
        return st;
    *f += c->effort * (double)J;
    for (k = 0; grad && k < nx; ++k)
        grad[k] += in->dJ[k] * c->effort;
    for (j = 0; j < n; ++j) {
        const double e = (double)(qT[j] - c->terminal_target[j]);
        *f += c->terminal_weight[j] * e * e / 2;
        if (grad && c->terminal_weight[j] != 0)
            for (k = 0; k < nx; ++k)
                grad[k] += c->terminal_weight[j] * e * in->dqT[(size_t)j * nx + k];
    }
    return POE_OK;
}

static poe_status effort(void *self, const opt_view *v, double *J)
{
    integrated *in = self;
    poe_real Jf, qT[N];
    const poe_status st = run(&in->f, v->P, v->T, &Jf, qT, NULL, NULL, NULL);
    if (st == POE_OK)
        *J += (double)Jf;
    return st;
}

static const opt_term_ops integrated_cost = {
    .name = "integrated effort and terminal cost",
    .applies = applies,
    .create = cost_create,
    .cost = cost,
    .effort = effort,
    .curvature = OPT_CURVATURE_LEFT_OUT,
};

static const opt_term_ops *const terms[] = {&integrated_cost, &poei_opt_joint_limits,
                                            &poei_opt_velocity_rows, NULL};

const opt_path_ops poei_opt_path_integrated = {
    "integrated passive joints", check, terms, create, destroy, bounds, initial, unpack,
    NULL, "the Hessian (hessian.c) does not cover integrated passive joints", NULL};

poe_status poe_opt_flight_samples(const poe_opt_problem *pb, const poe_real *x, int max,
                                  int *count, poe_real *t, poe_real *q, poe_real *qd,
                                  poe_real *qdd, poe_real *tau)
{
    flight_samples smp;
    poe_real J, qT[N];
    poe_status st;
    poe_nlp *nlp;
    integrated *in;
    opt_view v;
    double *xd;
    int k;
    if (!pb || !x || !count || !t || !q || !qd || !qdd || !tau)
        return POE_ERR_NULL;
    if (pb->path != POE_PATH_INTEGRATED)
        return POE_ERR_ARGUMENT;
    st = poei_opt_nlp_solution(pb, x, &nlp, &xd, &v);
    if (st == POE_OK) {
        in = poei_opt_nlp_path(nlp, &poei_opt_path_integrated);
        *count = in->f.steps + 1;
        st = max < *count ? POE_ERR_SIZE : POE_OK;
    }
    if (st == POE_OK) {
        smp.q = q;
        smp.qd = qd;
        smp.qdd = qdd;
        smp.tau = tau;
        st = run(&in->f, v.P, v.T, &J, qT, NULL, NULL, &smp);
        for (k = 0; k < *count; ++k)
            t[k] = v.T * (poe_real)k / (poe_real)in->f.steps;
    }
    free(xd);
    poe_nlp_destroy(nlp);
    return st;
}
