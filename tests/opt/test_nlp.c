/* The optimizer's NLP: exact cost gradient and constraint Jacobian against
 * central differences with every feature on (free ends and duration,
 * payload, drives, velocity and torque limits, a passive joint, the
 * derivative and duration costs, Cartesian waypoints with position and
 * orientation, path constraints with bounds and tilts), the whole and term
 * by term (each cost term's gradient, each row term's Jacobian block); the
 * Hessians of hessian.c against J_R^T J_R from central differences of
 * independently computed residuals (Gauss-Newton), central differences of
 * the exact gradient (Newton) and of lambda^T J (the rows: all, and term by
 * term); loops (a five-bar with passive joints, an over-actuated pair of
 * arms): the same derivatives with the cut wrenches in the torques, and
 * what they refuse; then Ipopt solves small problems (a 3R
 * arm with every Hessian, a planar 2R problem whose constraints are checked
 * on the result, ...). */
#include <stdlib.h>
#include <string.h>
#include "poe/opt.h"
#include "../check.h"
#include "../models.h"
#include "../../libpoe/opt/nlp.h" /* the NLP's terms */
#include "../../libpoe/opt/cartesian_rows.h" /* a waypoint's instant */

/* An NLP's derivatives at a point away from its initial guess: x, and
 * the Jacobian's exact values, its structure and its central differences. */
typedef struct probe {
    poe_nlp *nlp;
    int nx, ng, nnz, *row, *col;
    double *x, *xs, *gp, *gm, *J, *Jfd;
} probe;

static double fd_step(double x)
{
    return 1e-6 * (1 + fabs(x));
}

/* The cost of term t (t < 0: the whole cost) at x, and its gradient. */
static double cost_at(probe *p, int t, const double *x, double *grad)
{
    double f = 0;
    if (t < 0)
        check_status(poe_nlp_cost(p->nlp, x, &f, grad), POE_OK, "cost");
    else
        check_status(poei_opt_nlp_term_cost(p->nlp, t, x, &f, grad), POE_OK, "term cost");
    return f;
}

/* The gradient of term t's cost (t < 0: the whole cost) against central
 * differences. */
static void check_gradient(probe *p, const char *name, int t, const char *what)
{
    double *grad = calloc((size_t)p->nx, sizeof *grad), scale = 0, worst = 0;
    int k;
    cost_at(p, t, p->x, grad);
    for (k = 0; k < p->nx; ++k) {
        const double h = fd_step(p->x[k]);
        double fd;
        memcpy(p->xs, p->x, sizeof(double) * (size_t)p->nx);
        p->xs[k] += h;
        fd = cost_at(p, t, p->xs, NULL);
        p->xs[k] -= 2 * h;
        fd = (fd - cost_at(p, t, p->xs, NULL)) / (2 * h);
        scale = fmax(scale, fabs(fd));
        worst = fmax(worst, fabs(fd - grad[k]));
    }
    check_true(worst <= 1e-6 * fmax(scale, 1e-6), "%s: %s gradient vs central differences: "
               "%.3g of %.3g", name, what, worst, scale);
    free(grad);
}

/* p->Jfd by central differences of the constraints, and no row depending
 * on a variable outside the structure. */
static void jacobian_differences(probe *p, const char *name)
{
    int k, z, r;
    for (k = 0; k < p->nx; ++k) {
        const double h = fd_step(p->x[k]);
        memcpy(p->xs, p->x, sizeof(double) * (size_t)p->nx);
        p->xs[k] += h;
        poe_nlp_constraints(p->nlp, p->xs, p->gp);
        p->xs[k] -= 2 * h;
        poe_nlp_constraints(p->nlp, p->xs, p->gm);
        for (z = 0; z < p->nnz; ++z)
            if (p->col[z] == k)
                p->Jfd[z] = (p->gp[p->row[z]] - p->gm[p->row[z]]) / (2 * h);
        for (r = 0; r < p->ng; ++r) {
            int in = 0;
            if (fabs(p->gp[r] - p->gm[r]) / (2 * h) < 1e-7)
                continue;
            for (z = 0; z < p->nnz; ++z)
                in |= p->row[z] == r && p->col[z] == k;
            check_true(in, "%s: row %d depends on variable %d outside the structure", name, r, k);
        }
    }
}

/* The Jacobian entries of the rows of term (NULL: every row) against
 * their differences. */
static void check_block(const probe *p, const char *name, const opt_term *term)
{
    double worst = 0;
    int z, local, entries = 0;
    for (z = 0; z < p->nnz; ++z)
        if (!term || poei_opt_nlp_row(p->nlp, p->row[z], &local) == term) {
            worst = fmax(worst, fabs(p->Jfd[z] - p->J[z]) / (1 + fabs(p->Jfd[z])));
            ++entries;
        }
    check_true(worst <= 1e-6 && (!term || entries > 0), "%s: %s Jacobian (%d rows, %d entries) "
               "vs central differences: %.3g", name, term ? term->ops->name : "the whole",
               term ? term->rows : p->ng, entries, worst);
}

/* The path rows come by time, then the point rows. */
static void check_row_order(const probe *p, const char *name)
{
    double last = -1;
    int r, local, point_rows = 0;
    for (r = 0; r < p->ng; ++r) {
        const opt_term *tm = poei_opt_nlp_row(p->nlp, r, &local);
        if (!tm->ops->row_time) {
            ++point_rows;
            continue;
        }
        check_true(point_rows == 0 && tm->ops->row_time(tm->self, local) >= last,
                   "%s: row %d (%s) in time order after the path rows before it", name, r,
                   tm->ops->name);
        last = tm->ops->row_time(tm->self, local);
    }
}

/* The NLP of pb; with refined, rows added by each term that refines (for
 * each of its entries, at three times, for joints 0, 2 and 3 of the torque
 * rows, the x and z bounds of a path constraint and the tilt where it has
 * them), as a refinement pass adds them. */
static poe_nlp *create_nlp(const poe_opt_problem *pb, int refined, poe_status *st,
                           const char **why)
{
    static const poe_real s[3] = {(poe_real)0.137, (poe_real)0.55, (poe_real)0.91};
    static const int index[2][3] = {{0, 2, 3}, {0, 2, 6}};
    poe_nlp *nlp = poe_nlp_create(pb, st, why);
    const opt_term *term;
    opt_checks c;
    opt_dense e[8];
    int t, k, nterms, added, before, term_of[8];
    if (!nlp || !refined)
        return nlp;
    term = poei_opt_nlp_terms(nlp, &nterms);
    for (t = 0; t < nterms; ++t) {
        const int cartesian = term[t].ops == &poei_opt_cartesian_path;
        if (!term[t].ops->refine || !(c.count = term[t].ops->dense_entries(term[t].self)))
            continue;
        memset(e, 0, sizeof e);
        for (k = 0; k < c.count && k < 8; ++k) {
            e[k].count = e[k].max = 3;
            e[k].s = (poe_real *)s;
            e[k].index = (int *)index[cartesian];
            term_of[k] = t;
        }
        c.entry = e;
        c.term = term_of;
        before = term[t].rows;
        check_status(poei_opt_refine(nlp, &c, &added), POE_OK, "refine");
        term = poei_opt_nlp_terms(nlp, &nterms);
        check_true(added >= 3 && term[t].rows == before + added, "%s: rows added (%d)",
                   term[t].ops->name, added);
    }
    return nlp;
}

/* The exact cost gradient and constraint Jacobian against central
 * differences, the whole and term by term (libpoe/opt/nlp.h): each cost
 * term's gradient against differences of its cost alone, each row term's
 * Jacobian block (its rows); and the row order. */
static void check_derivatives(const char *name, const poe_opt_problem *pb, int refined)
{
    poe_status st;
    const char *why;
    const opt_term *term;
    probe p;
    int k, t, nterms;
    rng r = {77};
    memset(&p, 0, sizeof p);
    p.nlp = create_nlp(pb, refined, &st, &why);
    check_true(p.nlp != NULL, "%s: create: %s (%s)", name, why, poe_status_string(st));
    if (!p.nlp)
        return;
    p.nx = poe_nlp_num_variables(p.nlp);
    p.ng = poe_nlp_num_constraints(p.nlp);
    p.nnz = poe_nlp_jacobian_nonzeros(p.nlp);
    p.x = calloc((size_t)p.nx, sizeof(double));
    p.xs = calloc((size_t)p.nx, sizeof(double));
    p.gp = calloc((size_t)p.ng + 1, sizeof(double));
    p.gm = calloc((size_t)p.ng + 1, sizeof(double));
    p.J = calloc((size_t)p.nnz + 1, sizeof(double));
    p.Jfd = calloc((size_t)p.nnz + 1, sizeof(double));
    p.row = calloc((size_t)p.nnz + 1, sizeof(int));
    p.col = calloc((size_t)p.nnz + 1, sizeof(int));
    poe_nlp_initial(p.nlp, p.x);
    for (k = 0; k < p.nx; ++k) /* away from the straight line */
        p.x[k] += 0.05 * rng_uniform(&r);
    check_gradient(&p, name, -1, "cost");
    term = poei_opt_nlp_terms(p.nlp, &nterms);
    for (t = 0; t < nterms; ++t)
        if (term[t].ops->cost)
            check_gradient(&p, name, t, term[t].ops->name);
    check_status(poe_nlp_constraints(p.nlp, p.x, p.gp), POE_OK, "constraints");
    check_status(poe_nlp_jacobian(p.nlp, p.x, p.J), POE_OK, "jacobian");
    poe_nlp_jacobian_structure(p.nlp, p.row, p.col);
    jacobian_differences(&p, name);
    check_block(&p, name, NULL);
    for (t = 0; t < nterms; ++t)
        if (term[t].rows)
            check_block(&p, name, &term[t]);
    check_row_order(&p, name);
    free(p.x);
    free(p.xs);
    free(p.gp);
    free(p.gm);
    free(p.J);
    free(p.Jfd);
    free(p.row);
    free(p.col);
    poe_nlp_destroy(p.nlp);
}

/* The residuals R_k,j = sqrt(dt_k omega_j^2) tau_j(t_k) of the effort at x,
 * computed here from the public pieces (poe_opt_decode, the trajectory,
 * RNEA with the payload added to its link, the drive terms) on the
 * quadrature of poe/effort.h, and those of the derivative costs,
 * sqrt(dt_k w_j) times the derivative (exact on that quadrature); sum 1/2
 * R^2 = cost.effort J + cost.passive Jp + Jv + Ja + Jj. Returns their
 * number. */
static int residuals(const poe_opt_problem *pb, const double *x, int nx, double *R)
{
    static poe_model lm;
    static poe_data d;
    poe_real xr[512], P[POE_MAX_CONTROL_POINTS * 8], T, mass, q[8], qd[8], qdd[8], qddd[8];
    poe_real tau[8];
    const poe_real *gx, *gw;
    poe_trajectory tr;
    poe_actuators act;
    int span, k, j, count = 0;
    for (k = 0; k < nx; ++k)
        xr[k] = (poe_real)x[k];
    poe_opt_decode(pb, xr, P, &T, &mass);
    lm = *pb->model;
    if (pb->payload.link >= 0) {
        poe_inertia G = pb->payload.unit;
        G.m *= mass;
        for (k = 0; k < 3; ++k)
            G.h[k] *= mass;
        for (k = 0; k < 6; ++k)
            G.I[k] *= mass;
        poe_inertia_add(&pb->model->G[pb->payload.link], &G, &lm.G[pb->payload.link]);
    }
    act.armature = pb->drives.armature, act.viscous = pb->drives.viscous, act.coulomb = pb->drives.coulomb;
    act.eps = pb->drives.coulomb_speed;
    poe_trajectory_init(&tr, pb->trajectory.degree, pb->trajectory.control_points, lm.n, pb->trajectory.free_start,
                        pb->trajectory.free_end);
    poe_gauss_legendre(pb->cost.quadrature_points, &gx, &gw);
    for (span = pb->trajectory.degree; span < pb->trajectory.control_points; ++span) {
        const double u0 = (double)tr.basis.knots[span], u1 = (double)tr.basis.knots[span + 1];
        if (!(u1 > u0))
            continue;
        for (k = 0; k < pb->cost.quadrature_points; ++k) {
            const double u = (u0 + u1) / 2 + (u1 - u0) / 2 * (double)gx[k];
            const double dt = (u1 - u0) / 2 * (double)gw[k] * (double)T;
            poe_trajectory_eval(&tr, P, T, (poe_real)(u * (double)T), q, qd, qdd, NULL);
            poe_rnea(&lm, &d, q, qd, qdd, tau);
            if (pb->drives.enabled)
                poe_actuator_torque(&act, lm.n, qd, qdd, tau);
            for (j = 0; j < pb->mimic.count; ++j) { /* the independent joints': C^T tau */
                const int i = pb->mimic.joint[j], master = pb->mimic.master[j];
                if (master >= 0)
                    tau[master] += pb->mimic.multiplier[j] * tau[i];
                tau[i] = 0;
            }
            for (j = 0; j < lm.n; ++j) {
                const double w2 = lm.passive[j] ? (double)pb->cost.passive
                                                : (double)(pb->cost.effort * pb->cost.weights[j] *
                                                           pb->cost.weights[j]);
                R[count++] = sqrt(dt * w2) * (double)tau[j];
            }
            /* the derivative costs: sqrt(dt w_j) d^r q_j / dt^r */
            poe_trajectory_eval(&tr, P, T, (poe_real)(u * (double)T), q, qd, qdd, qddd);
            for (j = 0; j < lm.n; ++j) {
                R[count++] = sqrt(dt * (double)pb->cost.velocity[j]) * (double)qd[j];
                R[count++] = sqrt(dt * (double)pb->cost.acceleration[j]) * (double)qdd[j];
                R[count++] = sqrt(dt * (double)pb->cost.jerk[j]) * (double)qddd[j];
            }
        }
    }
    return count;
}

/* The Hessian's values Hv (nh entries at (hr, hc), lower triangle) against
 * the lower triangle of a dense reference fd (nx x nx): the largest
 * difference, the reference's largest entry, and its largest entry outside
 * the structure (in: 1 where the structure has an entry). H: nx x nx
 * scratch. */
typedef struct hessian_diff {
    double worst, scale, outside;
} hessian_diff;

static hessian_diff compare_hessian(int nx, int nh, const int *hr, const int *hc,
                                    const double *Hv, const int *in, const double *fd, double *H)
{
    hessian_diff d = {0, 0, 0};
    int a, b, z;
    memset(H, 0, sizeof(double) * (size_t)(nx * nx));
    for (z = 0; z < nh; ++z)
        H[hr[z] * nx + hc[z]] = Hv[z];
    for (a = 0; a < nx; ++a)
        for (b = 0; b <= a; ++b) {
            d.scale = fmax(d.scale, fabs(fd[a * nx + b]));
            d.worst = fmax(d.worst, fabs(fd[a * nx + b] - H[a * nx + b]));
            if (!in[a * nx + b])
                d.outside = fmax(d.outside, fabs(fd[a * nx + b]));
        }
    return d;
}

/* The Gauss-Newton Hessian (hessian.c) against J_R^T J_R with J_R the
 * central differences of the residuals above, plus Phi's diagonal; the
 * rows' curvature (all, then each row term's) against central differences
 * of the exact Jacobian's lambda^T J; and the structure against both. */
static void check_hessian(const char *name, const poe_opt_problem *pb, int refined)
{
    poe_status st;
    const char *why;
    poe_nlp *nlp = create_nlp(pb, refined, &st, &why);
    poe_nlp_hessian *h = nlp ? poe_nlp_hessian_create(nlp, 0, &st, &why) : NULL;
    int nx, ng, nnz, nh, nr, k, z, a, b, r, jn, t, nterms, *row, *col, *hr, *hc, *in;
    double *x, *xs, *R, *Rp, *Rm, *JR, *H, *Hv, *fd, *lambda, *lambda_t, *Jp, *Jm, *gp, *gm, f;
    double sr = 0;
    const opt_term *term;
    hessian_diff d;
    check_true(h != NULL, "%s: Hessian: %s (%s)", name, why, poe_status_string(st));
    if (!h) {
        poe_nlp_destroy(nlp);
        return;
    }
    nx = poe_nlp_num_variables(nlp), ng = poe_nlp_num_constraints(nlp);
    nnz = poe_nlp_jacobian_nonzeros(nlp), nh = poe_nlp_hessian_nonzeros(h);
    x = calloc((size_t)nx, sizeof *x), xs = calloc((size_t)nx, sizeof *x);
    R = calloc(20000, sizeof *R), Rp = calloc(20000, sizeof *R), Rm = calloc(20000, sizeof *R);
    JR = calloc((size_t)nx * 20000, sizeof *R);
    H = calloc((size_t)(nx * nx), sizeof *H), fd = calloc((size_t)(nx * nx), sizeof *H);
    Hv = calloc((size_t)nh + 1, sizeof *H), lambda = calloc((size_t)ng + 1, sizeof *H);
    lambda_t = calloc((size_t)ng + 1, sizeof *H);
    Jp = calloc((size_t)nnz + 1, sizeof *H), Jm = calloc((size_t)nnz + 1, sizeof *H);
    gp = calloc((size_t)nx, sizeof *H), gm = calloc((size_t)nx, sizeof *H);
    row = calloc((size_t)nnz + 1, sizeof *row), col = calloc((size_t)nnz + 1, sizeof *row);
    hr = calloc((size_t)nh + 1, sizeof *row), hc = calloc((size_t)nh + 1, sizeof *row);
    in = calloc((size_t)(nx * nx), sizeof *in);
    poe_nlp_initial(nlp, x);
    {
        rng g = {91};
        for (k = 0; k < nx; ++k)
            x[k] += 0.05 * rng_uniform(&g);
        for (r = 0; r < ng; ++r)
            lambda[r] = poei_opt_nlp_row(nlp, r, &jn)->ops->curvature == OPT_CURVATURE_EXACT
                            ? rng_uniform(&g)
                            : 0;
    }
    poe_nlp_hessian_structure(h, hr, hc);
    for (z = 0; z < nh; ++z) {
        check_true(hr[z] >= hc[z] && hc[z] >= 0 && hr[z] < nx && !in[hr[z] * nx + hc[z]],
                   "%s: Hessian entry %d (%d, %d) in the lower triangle, once", name, z, hr[z],
                   hc[z]);
        in[hr[z] * nx + hc[z]] = 1;
    }
    /* the effort's Gauss-Newton matrix and Phi */
    nr = residuals(pb, x, nx, R);
    {
        double phi = 0, J;
        poe_real P[POE_MAX_CONTROL_POINTS * 8], xr[512], mass, T;
        const int n = pb->model->n, last = pb->trajectory.control_points - 1;
        for (k = 0; k < nx; ++k)
            xr[k] = (poe_real)x[k];
        poe_opt_decode(pb, xr, P, &T, &mass);
        for (k = 0; k < n; ++k) {
            const double e = (double)(P[last * n + k] - pb->cost.terminal_target[k]);
            phi += (double)pb->cost.terminal_weight[k] * e * e / 2;
        }
        for (k = 0; k < nr; ++k)
            sr += R[k] * R[k] / 2;
        poe_nlp_cost(nlp, x, &f, NULL);
        J = f - phi + (double)(pb->cost.payload * mass) - (double)(pb->cost.duration * T);
        check_true(fabs(sr - J) <= 1e-9 * fabs(J), "%s: the residuals' 1/2 |R|^2 %.12g = "
                   "the effort terms of the cost %.12g", name, sr, J);
    }
    for (k = 0; k < nx; ++k) {
        const double hh = 1e-6 * (1 + fabs(x[k]));
        memcpy(xs, x, sizeof(double) * (size_t)nx);
        xs[k] += hh;
        residuals(pb, xs, nx, Rp);
        xs[k] -= 2 * hh;
        residuals(pb, xs, nx, Rm);
        for (r = 0; r < nr; ++r)
            JR[(size_t)r * nx + k] = (Rp[r] - Rm[r]) / (2 * hh);
    }
    for (a = 0; a < nx; ++a)
        for (b = 0; b <= a; ++b) {
            double s = 0;
            for (r = 0; r < nr; ++r)
                s += JR[(size_t)r * nx + a] * JR[(size_t)r * nx + b];
            fd[a * nx + b] = s;
        }
    {
        poe_trajectory tr;
        poe_trajectory_init(&tr, pb->trajectory.degree, pb->trajectory.control_points, pb->model->n, pb->trajectory.free_start,
                            pb->trajectory.free_end);
        poe_trajectory_set_rest(&tr, pb->trajectory.rest_start, pb->trajectory.rest_end);
        for (k = 0; k < pb->model->n; ++k) {
            const int c = poe_trajectory_variable_index(&tr, pb->trajectory.control_points - 1, k);
            if (c >= 0)
                fd[c * nx + c] += (double)pb->cost.terminal_weight[k];
        }
    }
    check_status(poe_nlp_hessian_values(h, x, 1, NULL, Hv), POE_OK, "Hessian values");
    d = compare_hessian(nx, nh, hr, hc, Hv, in, fd, H);
    check_true(d.worst <= 1e-6 * d.scale && d.outside <= 1e-9 * d.scale,
               "%s: Gauss-Newton Hessian (%d x %d, %d nonzeros) vs J_R^T J_R by central "
               "differences: %.3g of %.3g, %.3g outside the structure", name, nx, nx, nh,
               d.worst, d.scale, d.outside);
    /* the rows' curvature, d/dx (lambda^T J): all rows, then term by term */
    poe_nlp_jacobian_structure(nlp, row, col);
    term = poei_opt_nlp_terms(nlp, &nterms);
    for (t = -1; t < nterms; ++t) {
        if (t >= 0 && (!term[t].rows || term[t].ops->curvature != OPT_CURVATURE_EXACT))
            continue;
        for (r = 0; r < ng; ++r)
            lambda_t[r] = t < 0 || poei_opt_nlp_row(nlp, r, &jn) == &term[t] ? lambda[r] : 0;
        memset(fd, 0, sizeof(double) * (size_t)(nx * nx));
        for (k = 0; k < nx; ++k) {
            const double hh = 1e-6 * (1 + fabs(x[k]));
            memcpy(xs, x, sizeof(double) * (size_t)nx);
            xs[k] += hh;
            poe_nlp_jacobian(nlp, xs, Jp);
            xs[k] -= 2 * hh;
            poe_nlp_jacobian(nlp, xs, Jm);
            memset(gp, 0, sizeof(double) * (size_t)nx);
            for (z = 0; z < nnz; ++z)
                gp[col[z]] += lambda_t[row[z]] * (Jp[z] - Jm[z]) / (2 * hh);
            for (a = k; a < nx; ++a)
                fd[a * nx + k] = gp[a];
        }
        check_status(poe_nlp_hessian_values(h, x, 0, lambda_t, Hv), POE_OK, "Hessian values");
        d = compare_hessian(nx, nh, hr, hc, Hv, in, fd, H);
        check_true(d.worst <= 1e-6 * (1 + d.scale) && d.outside <= 1e-9 * (1 + d.scale),
                   "%s: %s curvature vs central differences of lambda^T J: %.3g of %.3g, %.3g "
                   "outside the structure", name, t < 0 ? "the rows'" : term[t].ops->name,
                   d.worst, d.scale, d.outside);
    }
    /* Newton's: the whole Hessian of the cost, against central differences
     * of its exact gradient (the residual curvature comes from forward
     * differences inside, about 1e-8 relative) */
    poe_nlp_hessian_destroy(h);
    h = poe_nlp_hessian_create(nlp, 1, &st, &why);
    check_true(h != NULL && poe_nlp_hessian_nonzeros(h) == nh, "%s: second-order Hessian: %s",
               name, why);
    for (k = 0; h && k < nx; ++k) {
        const double hh = 1e-5 * (1 + fabs(x[k]));
        memcpy(xs, x, sizeof(double) * (size_t)nx);
        xs[k] += hh;
        poe_nlp_cost(nlp, xs, &f, gp);
        xs[k] -= 2 * hh;
        poe_nlp_cost(nlp, xs, &f, gm);
        for (a = 0; a < nx; ++a)
            fd[a * nx + k] = (gp[a] - gm[a]) / (2 * hh);
    }
    for (a = 0; a < nx; ++a) /* the differences' symmetric part, in the lower triangle */
        for (b = 0; b < a; ++b)
            fd[a * nx + b] = (fd[a * nx + b] + fd[b * nx + a]) / 2;
    if (h) {
        check_status(poe_nlp_hessian_values(h, x, 1, NULL, Hv), POE_OK, "Hessian values");
        d = compare_hessian(nx, nh, hr, hc, Hv, in, fd, H);
        check_true(d.worst <= 1e-5 * d.scale && d.outside <= 1e-7 * d.scale,
                   "%s: Newton Hessian vs central differences of the exact gradient: %.3g of "
                   "%.3g, %.3g outside the structure", name, d.worst, d.scale, d.outside);
    }
    /* safeguarded: Newton's values or Gauss-Newton's, as the counts say */
    {
        poe_nlp_hessian *h0 = poe_nlp_hessian_create(nlp, 0, &st, &why);
        poe_nlp_hessian *h2 = poe_nlp_hessian_create(nlp, 2, &st, &why);
        double *v0 = calloc((size_t)nh + 1, sizeof *v0), *v2 = calloc((size_t)nh + 1, sizeof *v2);
        int newton = -1, gauss_newton = -1;
        double d1 = 0, d0 = 0;
        check_true(h0 && h2, "%s: Hessians with second_order 0 and 2: %s", name, why);
        if (h0 && h2 && h) {
            poe_nlp_hessian_values(h, x, 1, NULL, Hv);
            poe_nlp_hessian_values(h0, x, 1, NULL, v0);
            check_status(poe_nlp_hessian_values(h2, x, 1, NULL, v2), POE_OK, "safeguarded");
            poe_nlp_hessian_counts(h2, &newton, &gauss_newton);
            for (z = 0; z < nh; ++z)
                d1 = fmax(d1, fabs(v2[z] - Hv[z])), d0 = fmax(d0, fabs(v2[z] - v0[z]));
            check_true(newton + gauss_newton == 1 && (newton ? d1 : d0) == 0,
                       "%s: the safeguarded Hessian is %s's (counts %d, %d; %.3g, %.3g apart)",
                       name, newton ? "Newton" : "Gauss-Newton", newton, gauss_newton, d1, d0);
        }
        free(v0), free(v2);
        poe_nlp_hessian_destroy(h0);
        poe_nlp_hessian_destroy(h2);
    }
    free(x), free(xs), free(R), free(Rp), free(Rm), free(JR), free(H), free(fd), free(Hv);
    free(lambda), free(lambda_t), free(Jp), free(Jm), free(gp), free(gm), free(row), free(col);
    free(hr);
    free(hc), free(in);
    poe_nlp_hessian_destroy(h);
    poe_nlp_destroy(nlp);
}

/* poe_nlp_row_info names every row as its term lists it: of the Puma-like
 * problem with every feature, a torque row for each actuated joint and a
 * passive row for joint 4 at each check time s_k = k / (K - 1), a waypoint
 * row per constrained component at the waypoint's instant, and a path row
 * per bound (and the tilt) at times within the entry's interval. */
static void check_row_info(const poe_opt_problem *pb)
{
    poe_status st;
    const char *why, *term;
    poe_nlp *nlp = poe_nlp_create(pb, &st, &why);
    const int K = pb->limits.check_points, n = pb->model->n;
    int r, joint, entry, local, torque = 0, passive = 0, cartesian = 0, path = 0, ok = 1;
    poe_real s;
    check_true(nlp != NULL, "row info: create: %s", why);
    if (!nlp)
        return;
    for (r = 0; r < poe_nlp_num_constraints(nlp); ++r) {
        const opt_term *tm = poei_opt_nlp_row(nlp, r, &local);
        st = poe_nlp_row_info(nlp, r, &term, &joint, &entry, &s);
        ok &= st == POE_OK && term == tm->ops->name;
        if (tm->ops == &poei_opt_torque_rows || tm->ops == &poei_opt_passive_rows) {
            const double k = floor((double)s * (K - 1) + 0.5);
            ok &= joint >= 0 && joint < n && entry == -1 && fabs((double)s - k / (K - 1)) < 1e-12;
            ok &= (tm->ops == &poei_opt_passive_rows) == (joint == 4);
            torque += tm->ops == &poei_opt_torque_rows;
            passive += tm->ops == &poei_opt_passive_rows;
        } else if (tm->ops == &poei_opt_cartesian_waypoints) {
            const poe_cartesian *c = &pb->cartesian[entry >= 0 && entry < 3 ? entry : 0];
            ok &= entry >= 0 && entry < 3 && joint >= 0 && joint < 6 &&
                  ((c->position_axes | c->rotation_axes << 3) & (1 << joint)) &&
                  s == poei_opt_cartesian_instant(pb, c);
            ++cartesian;
        } else if (tm->ops == &poei_opt_cartesian_path) {
            /* entry 3: lower z, upper x and y, the tilt; entry 4: the tilt */
            const int comps = entry == 3 ? 0x47 : 0x40;
            ok &= (entry == 3 || entry == 4) && joint >= 0 && (comps & (1 << joint)) &&
                  s >= pb->cartesian[entry].time[0] && s <= pb->cartesian[entry].time[1];
            path += 1;
        } else if (tm->ops == &poei_opt_velocity_rows) {
            ok &= joint >= 0 && joint < n && entry == -1 && s >= 0 && s <= 1;
        }
    }
    check_true(ok, "row info: every row's term, joint, entry and time as its term has them");
    check_true(torque == K * (n - 1) && passive == K && cartesian == 15 && path > 0,
               "row info: %d torque rows (%d), %d passive (%d), %d waypoint rows (15), %d path",
               torque, K * (n - 1), passive, K, cartesian, path);
    check_true(poe_nlp_row_info(nlp, r, &term, &joint, &entry, &s) == POE_ERR_SIZE,
               "row info: no row %d", r);
    poe_nlp_destroy(nlp);
}

static void all_features(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_cartesian cart[5];
    rng r = {5};
    int j;
    puma_like(&m);
    for (j = 0; j < m.n; ++j) {
        m.velocity[j] = 2, m.effort[j] = 200;
        m.lower[j] = -3, m.upper[j] = 3;
    }
    m.passive[4] = 1;
    poe_opt_problem_defaults(&pb, &m);
    pb.cost.passive = (poe_real)0.7;
    pb.trajectory.degree = 5;
    pb.trajectory.control_points = 9;
    pb.trajectory.free_start = pb.trajectory.free_end = 1;
    rng_fill(&r, pb.trajectory.q_start, m.n, 1.0);
    rng_fill(&r, pb.trajectory.q_end, m.n, 1.0);
    pb.trajectory.duration = (poe_real)1.5, pb.trajectory.duration_min = (poe_real)0.5, pb.trajectory.duration_max = 5;
    pb.cost.terminal_weight[2] = 10, pb.cost.terminal_target[2] = 1;
    poe_opt_model_limits(&pb, &m, 1, 1);
    for (j = 0; j < m.n; ++j)
        pb.limits.acceleration[j] = 20, pb.limits.jerk[j] = 300;
    pb.limits.jerk[1] = 0; /* none on joint 1 */
    pb.limits.check_points = 12;
    pb.payload.link = 5;
    {
        const poe_real Ic[6] = {(poe_real)0.01, 0, 0, (poe_real)0.01, 0, (poe_real)0.02};
        const poe_transform at = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, (poe_real)0.25}};
        poe_inertia_from_com(1, &at, Ic, &pb.payload.unit);
    }
    pb.payload.mass = 3, pb.payload.min = 0, pb.payload.max = 50, pb.cost.payload = 2;
    pb.drives.enabled = 1;
    for (j = 0; j < m.n; ++j)
        pb.drives.armature[j] = (poe_real)0.3, pb.drives.viscous[j] = 2, pb.drives.coulomb[j] = 1;
    pb.drives.coulomb_speed = (poe_real)0.3;
    memset(cart, 0, sizeof cart);
    pb.ncartesian = 5, pb.cartesian = cart;
    cart[0].link = 5, cart[0].when = POE_CARTESIAN_START;
    cart[0].position_axes = 7, cart[0].rotation_axes = 7;
    cart[0].point[2] = (poe_real)0.1;
    tf_from_axis_angle(&r, 1.0, (const double[3]){0.3, 0.2, 0.4}, &cart[0].target);
    cart[1].link = 3, cart[1].when = POE_CARTESIAN_END;
    cart[1].position_axes = 5, cart[1].rotation_axes = 2; /* x, z; about y */
    tf_from_axis_angle(&r, 1.0, (const double[3]){0.1, -0.3, 0.5}, &cart[1].target);
    cart[2].link = 5, cart[2].when = POE_CARTESIAN_FRACTION, cart[2].time[0] = (poe_real)0.37;
    cart[2].position_axes = 7, cart[2].rotation_axes = 7; /* a waypoint inside a span */
    cart[2].point[0] = (poe_real)0.05, cart[2].point[2] = (poe_real)0.1;
    tf_from_axis_angle(&r, 1.0, (const double[3]){-0.2, 0.4, 0.3}, &cart[2].target);
    cart[3].link = 4, cart[3].when = POE_CARTESIAN_DURING_FRACTION; /* a path constraint */
    cart[3].time[0] = (poe_real)0.1, cart[3].time[1] = (poe_real)0.8;
    cart[3].point[1] = (poe_real)0.07;
    cart[3].lower_axes = 4, cart[3].lower[2] = (poe_real)-0.2;
    cart[3].upper_axes = 3, cart[3].upper[0] = cart[3].upper[1] = 1;
    cart[3].tilt = (poe_real)0.5, cart[3].axis[2] = 1;
    cart[3].up[1] = (poe_real)0.3, cart[3].up[2] = 1;
    cart[4].link = 2, cart[4].when = POE_CARTESIAN_DURING_FRACTION; /* a tilt alone, all along */
    cart[4].time[1] = 1, cart[4].tilt = 3, cart[4].axis[0] = 1, cart[4].up[2] = -1;
    pb.trajectory.rest_start = 0; /* moving at t = 0, two velocities given */
    pb.trajectory.start_velocity_set[0] = pb.trajectory.start_velocity_set[3] = 1;
    pb.trajectory.start_velocity[0] = (poe_real)0.3, pb.trajectory.start_velocity[3] = (poe_real)-0.2;
    check_derivatives("Puma-like, every feature", &pb, 0);
    check_hessian("Puma-like, every feature", &pb, 0);
    check_derivatives("Puma-like, every feature, refined", &pb, 1);
    check_hessian("Puma-like, every feature, refined", &pb, 1);
    pb.cost.effort = pb.cost.passive = 0; /* the derivative costs (and the duration's) alone */
    check_hessian("Puma-like, the derivative costs", &pb, 0);
    pb.cost.effort = 1, pb.cost.passive = (poe_real)0.7;
    pb.limits.method = POE_LIMITS_SAMPLED;
    check_derivatives("Puma-like, every feature, sampled limits", &pb, 0);
    check_hessian("Puma-like, every feature, sampled limits", &pb, 0);
    pb.limits.method = POE_LIMITS_HULL;
    check_row_info(&pb);
    pb.trajectory.rest_start = 1, pb.trajectory.start_velocity_set[0] = pb.trajectory.start_velocity_set[3] = 0;
    pb.trajectory.duration_min = pb.trajectory.duration_max = pb.trajectory.duration; /* fixed T, fixed ends */
    pb.cost.duration = 0;
    pb.trajectory.free_start = pb.trajectory.free_end = 0;
    pb.cartesian = cart + 2, pb.ncartesian = 3; /* the waypoint inside, the path constraints */
    cart[3].when = POE_CARTESIAN_DURING, cart[3].time[0] = (poe_real)0.15;
    cart[3].time[1] = (poe_real)1.2;
    pb.trajectory.degree = 3;
    check_derivatives("Puma-like, fixed ends and duration", &pb, 0);
    check_hessian("Puma-like, fixed ends and duration", &pb, 0);
    pb.trajectory.free_end = 1, pb.trajectory.rest_end = 0; /* a moving free end */
    check_hessian("Puma-like, a free end in motion", &pb, 0);
}

/* A quintic path of 9 control points with free ends (uniform within
 * +-scale) and a free duration (1.5 s within [0.5, 5] s), under the model's
 * velocity and effort limits. */
static void free_quintic(poe_opt_problem *pb, const poe_model *m, rng *r, double scale)
{
    pb->trajectory.degree = 5;
    pb->trajectory.control_points = 9;
    pb->trajectory.free_start = pb->trajectory.free_end = 1;
    rng_fill(r, pb->trajectory.q_start, m->n, scale);
    rng_fill(r, pb->trajectory.q_end, m->n, scale);
    pb->trajectory.duration = (poe_real)1.5, pb->trajectory.duration_min = (poe_real)0.5;
    pb->trajectory.duration_max = 5;
    poe_opt_model_limits(pb, m, 1, 1);
}

/* Mimic joints (poe_opt_mimic) on the Puma-like arm: joint 3 follows
 * joint 1 and joint 5 joint 0, with a free duration, free ends, a payload,
 * drives, torque limits and a Cartesian waypoint: the derivatives of the
 * coupled torques and of the mimic rows against central differences (the
 * residuals' reference projects RNEA's torques itself); then what
 * poe_opt_check refuses. */
static void mimic_features(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_cartesian cart;
    poe_opt_mimic *mc = &pb.mimic;
    rng r = {19};
    const char *why;
    int j;
    puma_like(&m);
    for (j = 0; j < m.n; ++j) {
        m.velocity[j] = 2, m.effort[j] = 200;
        m.lower[j] = -3, m.upper[j] = 3;
    }
    poe_opt_problem_defaults(&pb, &m);
    free_quintic(&pb, &m, &r, 1.0);
    pb.limits.check_points = 12;
    pb.payload.link = 5;
    pb.payload.unit.m = 1, pb.payload.unit.I[0] = pb.payload.unit.I[3] = pb.payload.unit.I[5] = (poe_real)0.01;
    pb.payload.mass = 3, pb.payload.min = 0, pb.payload.max = 50, pb.cost.payload = 2;
    pb.drives.enabled = 1;
    for (j = 0; j < m.n; ++j)
        pb.drives.armature[j] = (poe_real)0.3, pb.drives.viscous[j] = 2, pb.drives.coulomb[j] = 1;
    pb.drives.coulomb_speed = (poe_real)0.3;
    memset(&cart, 0, sizeof cart);
    cart.link = 5, cart.when = POE_CARTESIAN_FRACTION, cart.time[0] = (poe_real)0.37;
    cart.position_axes = 7, cart.point[2] = (poe_real)0.1;
    tf_from_axis_angle(&r, 1.0, (const double[3]){-0.2, 0.4, 0.3}, &cart.target);
    pb.ncartesian = 1, pb.cartesian = &cart;
    mc->count = 2;
    mc->joint[0] = 3, mc->master[0] = 1, mc->multiplier[0] = (poe_real)-0.7, mc->offset[0] = (poe_real)0.2;
    mc->joint[1] = 5, mc->master[1] = 0, mc->multiplier[1] = (poe_real)1.3, mc->offset[1] = (poe_real)-0.1;
    check_status(poe_opt_check(&pb, &why), POE_OK, "mimic: check");
    check_derivatives("Puma-like, mimic joints", &pb, 0);
    check_hessian("Puma-like, mimic joints", &pb, 0);
    check_derivatives("Puma-like, mimic joints, refined", &pb, 1);
    pb.trajectory.free_start = 0; /* the fixed start must follow the masters' */
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "mimic: a start that does not follow");
    pb.trajectory.q_start[3] = mc->multiplier[0] * pb.trajectory.q_start[1] + mc->offset[0];
    pb.trajectory.q_start[5] = mc->multiplier[1] * pb.trajectory.q_start[0] + mc->offset[1];
    check_status(poe_opt_check(&pb, &why), POE_OK, "mimic: a start that follows");
    mc->master[1] = 3; /* a master that mimics */
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "mimic: a chain");
    mc->master[1] = 5;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "mimic: itself");
    mc->master[1] = 0, m.passive[5] = 1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "mimic: passive");
    m.passive[5] = 0, pb.trajectory.locked[0] = 1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "mimic: of a locked joint");
}

/* A planar five-bar (links along z, joints about y): arm A (motor,
 * elbow, wrist carrying a plate) and arm B (motor, elbow), the plate welded
 * in the plane to arm B's tip; the elbows and the wrist passive. */
static void fivebar(poe_model *m, poe_loop *l)
{
    const poe_real y[3] = {0, 1, 0};
    const double len[5] = {0.25, 0.35, 0.05, 0.25, 0.35}, mass[5] = {0.8, 0.6, 0.5, 0.8, 0.6};
    const int parent[5] = {0, 1, 2, 0, 4}; /* bodies: 0 the base, joint i makes body i + 1 */
    poe_builder b;
    int i;
    poe_builder_init(&b, m, NULL);
    for (i = 0; i < 5; ++i) {
        const poe_real rod = (poe_real)(mass[i] * len[i] * len[i] / 12);
        const poe_real Ic[6] = {rod, 0, 0, rod, 0, (poe_real)(mass[i] * 2e-4)};
        const poe_transform c = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, (poe_real)(len[i] / 2)}};
        poe_transform M = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, 0}};
        poe_inertia G;
        if (parent[i] == 0)
            M.p[0] = i ? (poe_real)0.1 : (poe_real)-0.1;
        else
            M.p[2] = (poe_real)len[parent[i] - 1];
        poe_inertia_from_com((poe_real)mass[i], &c, Ic, &G);
        poe_builder_add(&b, parent[i], POE_JOINT_REVOLUTE, &M, y, &G, NULL);
    }
    check_status(poe_builder_finish(&b), POE_OK, "five-bar");
    m->passive[1] = m->passive[2] = m->passive[4] = 1;
    memset(l, 0, sizeof *l);
    l->frame[0].link = 2;
    l->frame[1].link = 4;
    tf_set(NULL, 0, 0, 0, &l->frame[0].placement);
    tf_set(NULL, 0, 0, 0.35, &l->frame[1].placement);
    l->axes = POE_LOOP_X | POE_LOOP_Z;
    l->rotation_axes = POE_LOOP_Y;
}

/* Two Puma-like arms 1 m apart, their last links welded (a 6-D loop). */
static void puma_pair(poe_model *m, poe_loop *l)
{
    static poe_model a;
    int i;
    puma_like(&a);
    *m = a;
    m->n = 12;
    for (i = 0; i < 6; ++i) {
        m->parent[6 + i] = a.parent[i] < 0 ? -1 : a.parent[i] + 6;
        m->M[6 + i] = a.M[i];
        memcpy(m->S[6 + i], a.S[i], sizeof a.S[i]);
        m->G[6 + i] = a.G[i];
        m->lower[6 + i] = a.lower[i], m->upper[6 + i] = a.upper[i];
        m->velocity[6 + i] = a.velocity[i], m->effort[6 + i] = a.effort[i];
    }
    m->M[6].p[0] += 1;
    check_status(poe_model_validate(m), POE_OK, "Puma-like pair");
    memset(l, 0, sizeof *l);
    l->frame[0].link = 5;
    l->frame[1].link = 11;
    tf_set(NULL, 0.5, 0, 0.1, &l->frame[0].placement);
    tf_set(NULL, -0.5, 0, 0.1, &l->frame[1].placement);
    l->axes = l->rotation_axes = 7;
}

/* Loops: the five-bar with every feature its path takes (free ends and
 * duration, a payload on the plate, drives, velocity and torque rows) and
 * the over-actuated Puma pair; the derivatives of every term, the loop
 * rows' included, against central differences. No Newton Hessian. */
static void loop_features(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_status st;
    const char *why = NULL;
    poe_nlp *nlp;
    rng r = {11};
    int j;
    fivebar(&m, &pb.loops.loop[0]);
    {
        const poe_loop l = pb.loops.loop[0];
        poe_opt_problem_defaults(&pb, &m);
        pb.loops.loop[0] = l;
    }
    pb.loops.count = 1;
    pb.loops.tolerance[0] = (poe_real)1e-6;
    for (j = 0; j < m.n; ++j)
        m.velocity[j] = 5, m.effort[j] = 30, m.lower[j] = -3, m.upper[j] = 3;
    free_quintic(&pb, &m, &r, 0.5);
    pb.limits.check_points = 9;
    pb.cost.weights[3] = 2;
    pb.payload.link = 2;
    poe_inertia_from_com(1, NULL, (const poe_real[6]){(poe_real)1e-3, 0, 0, (poe_real)1e-3, 0,
                                                      (poe_real)1e-3},
                         &pb.payload.unit);
    pb.payload.mass = (poe_real)0.5, pb.payload.min = 0, pb.payload.max = 5, pb.cost.payload = 1;
    pb.drives.enabled = 1;
    for (j = 0; j < m.n; ++j)
        pb.drives.armature[j] = (poe_real)0.01, pb.drives.viscous[j] = (poe_real)0.1;
    pb.drives.coulomb_speed = (poe_real)0.3;
    check_derivatives("five-bar, loops and every feature", &pb, 0);
    nlp = poe_nlp_create(&pb, &st, &why);
    check_true(nlp && !poe_nlp_hessian_complete(nlp), "five-bar: the Hessian is incomplete");
    check_true(!poe_nlp_hessian_create(nlp, 0, &st, &why) && st == POE_ERR_ARGUMENT &&
                   strstr(why, "loops") != NULL,
               "five-bar: no Gauss-Newton Hessian with loops: %s", why);
    poe_nlp_destroy(nlp);
    m.passive[3] = 1; /* four passive joints, three loop rows */
    nlp = poe_nlp_create(&pb, &st, &why);
    check_true(!nlp && st == POE_ERR_SINGULAR && strstr(why, "passive") != NULL,
               "five-bar, a motor made passive: refused: %s", why);
    m.passive[3] = 0;
    pb.loops.loop[0].axes = 7; /* y: no joint moves along it */
    nlp = poe_nlp_create(&pb, &st, &why);
    check_true(!nlp && st == POE_ERR_SINGULAR && strstr(why, "redundant") != NULL,
               "five-bar holding y: refused: %s", why);
    pb.loops.loop[0].axes = 5;
    pb.trajectory.free_start = 0;
    check_true(poe_opt_check(&pb, &why) == POE_ERR_ARGUMENT && strstr(why, "start") != NULL,
               "five-bar: an open fixed start refused: %s", why);
    pb.trajectory.free_start = 1;
    pb.loops.nextra = 2;
    pb.loops.extra = (const poe_real[2]){(poe_real)0.5, (poe_real)0.4};
    check_true(poe_opt_check(&pb, &why) == POE_ERR_ARGUMENT && strstr(why, "extra") != NULL,
               "five-bar: extra times out of order refused: %s", why);
    pb.loops.extra = (const poe_real[2]){(poe_real)0.4, (poe_real)0.5};
    check_derivatives("five-bar, two extra times", &pb, 0);

    puma_pair(&m, &pb.loops.loop[0]);
    {
        const poe_loop l = pb.loops.loop[0];
        poe_opt_problem_defaults(&pb, &m);
        pb.loops.loop[0] = l;
    }
    pb.loops.count = 1;
    pb.loops.tolerance[0] = (poe_real)1e-6;
    pb.trajectory.control_points = 7;
    pb.trajectory.free_start = pb.trajectory.free_end = 1;
    rng_fill(&r, pb.trajectory.q_start, m.n, 0.5);
    rng_fill(&r, pb.trajectory.q_end, m.n, 0.5);
    pb.limits.check_points = 6;
    for (j = 0; j < m.n; ++j)
        m.effort[j] = 100, pb.cost.weights[j] = (poe_real)(1 + 0.1 * j);
    poe_opt_model_limits(&pb, &m, 0, 1);
    check_derivatives("Puma-like pair, a 6-D loop", &pb, 0);
}

/* The Cartesian entries a problem refuses, each with its status. */
static void cartesian_errors(poe_opt_problem *pb)
{
    poe_cartesian k[1];
    const char *why;
    memset(k, 0, sizeof k);
    pb->trajectory.duration_min = pb->trajectory.duration_max = pb->trajectory.duration = 1;
    pb->ncartesian = 1, pb->cartesian = NULL;
    check_status(poe_opt_check(pb, &why), POE_ERR_NULL, "Cartesian entries without an array");
    pb->cartesian = k;
    k[0].link = 1, k[0].position_axes = 7;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "a waypoint a fixed start misses");
    check_true(strstr(why, "start") != NULL, "the message names the start: %s", why);
    {
        double gap = -1;
        int end = -2;
        check_status(poe_opt_cartesian_gap(pb, 0, &gap, &end), POE_OK, "the gap");
        check_true(fabs(gap - 0.4) < 1e-12 && end == 0, "the gap at the start: %.17g m (0.4), "
                   "end %d", gap, end);
        k[0].position_axes = 1, k[0].target.p[0] = (poe_real)(0.4 + 1e-7);
        check_status(poe_opt_cartesian_gap(pb, 0, &gap, &end), POE_OK, "a small gap");
        check_true(fabs(gap - 1e-7) < 1e-12 && end == -1, "a gap of 1e-7 m holds: %.3g, %d",
                   gap, end);
        k[0].position_axes = 7, k[0].target.p[0] = 0;
    }
    k[0].position_axes = 1, k[0].target.p[0] = (poe_real)0.4; /* link 1 is at x = 0.4 there */
    check_status(poe_opt_check(pb, &why), POE_OK, "a waypoint a fixed start meets");
    pb->trajectory.free_start = 1, k[0].position_axes = 0;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "Cartesian with no axes");
    pb->trajectory.free_start = 0, k[0].position_axes = 7;
    k[0].when = POE_CARTESIAN_TIME, k[0].time[0] = 2;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "a waypoint after T");
    k[0].when = POE_CARTESIAN_FRACTION, k[0].time[0] = (poe_real)-0.1;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "a negative fraction");
    k[0].time[0] = (poe_real)0.5, k[0].link = 7;
    check_status(poe_opt_check(pb, &why), POE_ERR_SIZE, "a link the model lacks");
    k[0].link = 1, k[0].when = 9;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "a `when` out of range");
    k[0].when = POE_CARTESIAN_DURING, k[0].time[0] = (poe_real)0.5, k[0].time[1] = (poe_real)0.2;
    k[0].upper_axes = 4, k[0].upper[2] = 1;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "an interval backwards");
    k[0].time[0] = (poe_real)0.1, k[0].time[1] = (poe_real)0.9;
    check_status(poe_opt_check(pb, &why), POE_OK, "a path constraint");
    k[0].lower_axes = 4, k[0].lower[2] = 2;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "lower above upper");
    k[0].lower_axes = k[0].upper_axes = 0;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "a path constraint with no bound");
    k[0].tilt = (poe_real)0.2, k[0].axis[2] = 1;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "a tilt without up");
    k[0].up[2] = 1, k[0].tilt = 4;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "a tilt above pi");
    k[0].tilt = (poe_real)0.2, k[0].time[0] = 0;
    k[0].axis[2] = 0, k[0].axis[0] = 1; /* link 1's x axis is horizontal at the fixed start */
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "a tilt the fixed start breaks");
    pb->trajectory.duration_min = (poe_real)0.5, pb->trajectory.duration_max = 2;
    k[0].time[0] = (poe_real)0.1;
    check_status(poe_opt_check(pb, &why), POE_ERR_ARGUMENT, "seconds with a free duration");
    k[0].when = POE_CARTESIAN_DURING_FRACTION;
    check_status(poe_opt_check(pb, &why), POE_OK, "fractions with a free duration");
    pb->trajectory.duration_min = pb->trajectory.duration_max = 1;
    pb->ncartesian = 0, pb->cartesian = NULL;
}

static void check_errors(void)
{
    static poe_model m;
    poe_opt_problem pb;
    const char *why = NULL;
    poe_real x[64];
    poe_opt_options o;
    poe_opt_result res;
    planar_chain(2, &m);
    m.lower[0] = -1, m.upper[0] = 1;
    poe_opt_options_defaults(&o);
    poe_opt_problem_defaults(&pb, &m);
    pb.trajectory.q_start[0] = 2;
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_ERR_LIMITS, "start outside limits");
    check_true(why && strstr(why, "start") != NULL, "message names the start: %s", why);
    pb.trajectory.q_start[0] = 0;
    pb.trajectory.duration_min = 2, pb.trajectory.duration_max = 1;
    check_status(poe_opt_check(&pb, &why), POE_OK, "min > max: fixed duration");
    pb.trajectory.duration_min = (poe_real)0.5, pb.trajectory.duration_max = 3, pb.trajectory.duration = 4;
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_ERR_ARGUMENT,
                 "initial duration outside its bounds");
    pb.trajectory.duration = 1;
    pb.payload.link = 1, pb.payload.min = 5, pb.payload.max = 1;
    pb.payload.unit.m = 1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_LIMITS, "infeasible payload bounds");
    pb.payload.link = -1;
    cartesian_errors(&pb);
    pb.limits.velocity[1] = -1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_LIMITS, "a negative velocity limit");
    check_true(why && strstr(why, "negative") != NULL, "message names it: %s", why);
    pb.limits.velocity[1] = (poe_real)NAN;
    check_status(poe_opt_check(&pb, &why), POE_ERR_LIMITS, "a NaN velocity limit");
    pb.limits.velocity[1] = (poe_real)INFINITY; /* none */
    check_status(poe_opt_check(&pb, &why), POE_OK, "an infinite velocity limit: none");
    pb.limits.method = 7;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "limits.method 7");
    pb.limits.method = POE_LIMITS_HULL, pb.limits.refine = -1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "limits.refine -1");
    pb.limits.refine = 10;
    m.G[0].m = -1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_INERTIA, "bad model");
}

/* A planar 2R arm (m) swinging up in 1.5 s: the problem pb, no limits
 * but the joints'. */
static void swing_2r(poe_model *m, poe_opt_problem *pb)
{
    planar_chain(2, m);
    poe_opt_problem_defaults(pb, m);
    pb->trajectory.q_end[0] = (poe_real)-1.5;
    pb->trajectory.q_end[1] = 1;
    pb->trajectory.duration = (poe_real)1.5;
}

/* A planar 2R arm swinging up; the solution is re-checked. */
static void solve_2r(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result res;
    const char *why;
    poe_real x[64], P[64 * 2], q[2], qd[2], qdd[2], tau[2];
    poe_trajectory tr;
    static poe_data d;
    int k, ok = 1;
    swing_2r(&m, &pb);
    m.velocity[0] = m.velocity[1] = 3;
    m.effort[0] = m.effort[1] = 60;
    poe_opt_model_limits(&pb, &m, 1, 1);
    poe_opt_options_defaults(&o);
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_OK, "solve 2R");
    check_true(res.status == 0, "2R: Ipopt status %s", res.status_name);
    check_true(res.cost < res.initial_cost, "2R: cost %.6g below the initial %.6g", res.cost,
               res.initial_cost);
    printf("2R swing-up: %s in %d iterations, %.3f s; cost %.6g -> %.6g\n", res.status_name,
           res.iterations, res.solve_time, res.initial_cost, res.cost);
    poe_opt_decode(&pb, x, P, NULL, NULL);
    poe_trajectory_init(&tr, pb.trajectory.degree, pb.trajectory.control_points, 2, 0, 0);
    for (k = 0; k <= 1000; ++k) { /* limits on a grid 20x denser than the check points */
        poe_trajectory_eval(&tr, P, pb.trajectory.duration, pb.trajectory.duration * (poe_real)k / 1000, q, qd, qdd, NULL);
        poe_rnea(&m, &d, q, qd, qdd, tau);
        ok &= fabs((double)qd[0]) <= 3 * 1.01 && fabs((double)qd[1]) <= 3 * 1.01;
        ok &= fabs((double)tau[0]) <= 60 * 1.01 && fabs((double)tau[1]) <= 60 * 1.01;
    }
    check_true(ok, "2R: velocity and torque limits hold (1%%) on a dense grid");
    check_true(res.violation < 1e-6, "2R: constraint violation %.3g", res.violation);
}

/* The largest |qd_j| / L_j - 1 and |tau_j| / L_j - 1 of a 2R solution at
 * 2 kHz (the limits of pb), from the public trajectory and RNEA (not the
 * rows' code). */
static void excess_2k(const poe_model *m, const poe_opt_problem *pb, const poe_real *x,
                      double *velocity, double *torque)
{
    static poe_data d;
    poe_real P[64 * 2], q[2], qd[2], qdd[2], tau[2];
    const poe_real T = pb->trajectory.duration;
    const int N = (int)ceil((double)T * 2000) + 1;
    poe_trajectory tr;
    int k, j;
    *velocity = *torque = -1;
    poe_opt_decode(pb, x, P, NULL, NULL);
    poe_trajectory_init(&tr, pb->trajectory.degree, pb->trajectory.control_points, 2, 0, 0);
    for (k = 0; k < N; ++k) {
        poe_trajectory_eval(&tr, P, T, T * (poe_real)k / (poe_real)(N - 1), q, qd, qdd, NULL);
        poe_rnea(m, &d, q, qd, qdd, tau);
        for (j = 0; j < 2; ++j) {
            if (pb->limits.velocity[j] > 0)
                *velocity = fmax(*velocity, fabs((double)qd[j]) / (double)pb->limits.velocity[j] - 1);
            if (pb->limits.torque[j] > 0)
                *torque = fmax(*torque, fabs((double)tau[j]) / (double)pb->limits.torque[j] - 1);
        }
    }
}

static double torque_excess(const poe_model *m, const poe_opt_problem *pb, const poe_real *x)
{
    double velocity, torque;
    excess_2k(m, pb, x, &velocity, &torque);
    return torque;
}

/* Velocity limits by the hull hold at every instant (to Ipopt's tolerance,
 * 1e-8 of the limit); sampled at the check
 * times they are exceeded between them, for a lower cost. */
static void solve_hull(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result hull, sampled;
    poe_opt_dense dense[2];
    poe_status st;
    const char *why;
    poe_real x[64];
    double vh, vs, torque;
    int count;
    swing_2r(&m, &pb);
    pb.limits.velocity[0] = pb.limits.velocity[1] = (poe_real)1.6;
    pb.limits.check_points = 10;
    poe_opt_options_defaults(&o);
    pb.limits.method = POE_LIMITS_SAMPLED;
    check_status(poe_opt_solve(&pb, &o, x, &sampled, &why), POE_OK, "2R, sampled velocity");
    excess_2k(&m, &pb, x, &vs, &torque);
    pb.limits.method = POE_LIMITS_HULL;
    check_status(poe_opt_solve(&pb, &o, x, &hull, &why), POE_OK, "2R, hull velocity");
    excess_2k(&m, &pb, x, &vh, &torque);
    printf("2R, velocity limits 1.6 rad/s: sampled at 10 times, %d rows, cost %.6g, %.3g "
           "beyond at 2 kHz; hull, %d rows, cost %.6g, %.3g\n", sampled.rows, sampled.cost, vs,
           hull.rows, hull.cost, vh);
    check_true(sampled.status == 0 && hull.status == 0 && vs > 1e-3 && vh <= 1e-7 &&
                   hull.cost >= sampled.cost,
               "2R: sampled velocity limits exceeded between the check times (%.3g), the "
               "hull's not (%.3g), at a higher cost (%.9g >= %.9g)", vs, vh, hull.cost,
               sampled.cost);
    count = poe_opt_dense_violation(&pb, x, 2000, dense, 2, &st);
    check_true(st == POE_OK && count == 1 && strcmp(dense[0].label, "velocity") == 0 &&
                   dense[0].violation <= 1e-7,
               "2R, hull: dense_violation %s %.3g", count ? dense[0].label : "", count ? dense[0].violation : -1);
}

/* The rows of term name at s (within 1e-12) with joint j (a torque row's
 * joint, a path row's component) among the NLP's rows. */
static int rows_at(const poe_nlp *nlp, const char *name, int j, double s)
{
    int r, count = 0;
    for (r = 0; r < poe_nlp_num_constraints(nlp); ++r) {
        const char *term;
        int joint, entry;
        poe_real at;
        if (poe_nlp_row_info(nlp, r, &term, &joint, &entry, &at) == POE_OK &&
            strcmp(term, name) == 0 && joint == j && fabs((double)at - s) < 1e-12)
            ++count;
    }
    return count;
}

static int torque_rows_at(const poe_nlp *nlp, int j, double s)
{
    return rows_at(nlp, "torque rows", j, s);
}

/* Two refinement passes of the term ops of nlp, each with one maximum (at
 * s, its index: a torque row's joint, a path row's component), the rows
 * they added into *added and *again; 0 when nlp has no such term. */
static int refine_twice(poe_nlp *nlp, const opt_term_ops *ops, poe_real s, int index,
                        int *added, int *again)
{
    const opt_term *term;
    opt_checks c;
    opt_dense e;
    int t, nterms;
    term = poei_opt_nlp_terms(nlp, &nterms);
    for (t = 0; t < nterms && term[t].ops != ops; ++t)
        ;
    if (t == nterms)
        return 0;
    memset(&e, 0, sizeof e);
    e.count = e.max = 1;
    e.s = &s;
    e.index = &index;
    c.count = 1;
    c.entry = &e;
    c.term = &t;
    check_status(poei_opt_refine(nlp, &c, added), POE_OK, ops->name);
    check_status(poei_opt_refine(nlp, &c, again), POE_OK, ops->name);
    return 1;
}

/* A refinement pass at a torque maximum between two rows: rows for its
 * joint at the maximum and halfway to its rows on either side (the 2R
 * swing's rows at s = 0, 0.2, ..., 1), none for the other joint; a maximum
 * where the joint has a row adds nothing. */
static void refine_halves(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_status st;
    const char *why;
    poe_nlp *nlp;
    int added = -1, again = -1;
    swing_2r(&m, &pb);
    m.effort[0] = m.effort[1] = 18;
    poe_opt_model_limits(&pb, &m, 0, 1);
    pb.limits.check_points = 6;
    nlp = poe_nlp_create(&pb, &st, &why);
    check_true(nlp != NULL, "2R, 6 check times: %s", why);
    if (!nlp)
        return;
    check_true(poe_nlp_num_constraints(nlp) == 12, "2R: 12 torque rows");
    check_true(refine_twice(nlp, &poei_opt_torque_rows, (poe_real)0.3, 1, &added, &again),
               "2R: torque rows");
    check_true(added == 3 && torque_rows_at(nlp, 1, 0.3) == 1 &&
                   torque_rows_at(nlp, 1, 0.25) == 1 && torque_rows_at(nlp, 1, 0.35) == 1 &&
                   torque_rows_at(nlp, 0, 0.3) == 0 && torque_rows_at(nlp, 0, 0.25) == 0 &&
                   again == 0,
               "2R: a maximum of joint 1 at s = 0.3 adds %d rows (3: at 0.3, 0.25, 0.35), "
               "again %d (0)", added, again);
    poe_nlp_destroy(nlp);
}

/* The same for a path constraint: a maximum of the 2R tip's lower z bound
 * (held all along, rows at the check times s = 0.2, ..., 0.8 inside the
 * fixed ends) at s = 0.3 adds rows on z at 0.3 and halfway to 0.2 and 0.4,
 * none on the other bound (x), nothing when repeated. */
static void refine_path_halves(void)
{
    static const char *path = "Cartesian path constraints";
    static poe_model m;
    poe_opt_problem pb;
    poe_cartesian cart;
    poe_status st;
    const char *why;
    poe_nlp *nlp;
    int added = -1, again = -1, before;
    swing_2r(&m, &pb);
    pb.limits.check_points = 6;
    memset(&cart, 0, sizeof cart);
    cart.link = 1, cart.when = POE_CARTESIAN_DURING_FRACTION, cart.time[1] = 1;
    cart.lower_axes = 4, cart.lower[2] = -10; /* z, and x, far from the arm */
    cart.upper_axes = 1, cart.upper[0] = 10;
    pb.ncartesian = 1, pb.cartesian = &cart;
    nlp = poe_nlp_create(&pb, &st, &why);
    check_true(nlp != NULL, "2R, a path constraint: %s", why);
    if (!nlp)
        return;
    before = poe_nlp_num_constraints(nlp);
    check_true(rows_at(nlp, path, 2, 0.2) == 1 && rows_at(nlp, path, 2, 0.4) == 1 &&
                   rows_at(nlp, path, 0, 0.2) == 1,
               "2R: path rows on z and x at the check times");
    check_true(refine_twice(nlp, &poei_opt_cartesian_path, (poe_real)0.3, OPT_POINT_X + 2,
                            &added, &again),
               "2R: path rows");
    check_true(added == 3 && poe_nlp_num_constraints(nlp) == before + 3 &&
                   rows_at(nlp, path, 2, 0.3) == 1 && rows_at(nlp, path, 2, 0.25) == 1 &&
                   rows_at(nlp, path, 2, 0.35) == 1 && rows_at(nlp, path, 0, 0.3) == 0 &&
                   again == 0,
               "2R: a maximum of the z bound at s = 0.3 adds %d path rows (3: at 0.3, 0.25, "
               "0.35), again %d (0)", added, again);
    poe_nlp_destroy(nlp);
}

/* A violation that bends at a knot, as a cubic's torques do (its
 * acceleration is piecewise linear): e = 1 - |s - 0.5|, 4 times as steep
 * after 0.5, on the grid 0.3 .. 0.7. Fed as a kink there, its maximum is
 * recorded at the knot; fed as smooth, the parabola through 0.4, 0.5, 0.6
 * puts it beside the knot, where a row leaves the peak violated pass after
 * pass. poei_opt_kink: a uniform cubic's interior knot bends functions of
 * the acceleration (order 2) and the jerk, not of q (order 0); a
 * quintic's bend only from order 4; the ends are no kinks. */
static void peaks_at_a_kink(void)
{
    static const poe_real grid[] = {0.3, 0.4, 0.5, 0.6, 0.7};
    poe_real s[2];
    int index[2], i, kink;
    poe_bspline cubic, quintic;
    for (kink = 0; kink <= 1; ++kink) {
        opt_peaks peak;
        opt_dense out;
        memset(&peak, 0, sizeof peak);
        memset(&out, 0, sizeof out);
        out.max = 1, out.s = s + kink, out.index = index + kink;
        for (i = 0; i < 5; ++i) {
            const double d = (double)grid[i] - 0.5;
            poei_opt_peaks_feed(&peak, grid[i], 1 - (d < 0 ? -d : 4 * d), kink && i == 2, 7,
                                &out);
        }
        poei_opt_peaks_end(&peak, 7, &out);
        check_true(out.count == 1 && out.index[0] == 7 && fabs(out.violation - 1) < 1e-12,
                   "a kink fed as %s: one maximum, of joint 7, violation 1 (%d, %g)",
                   kink ? "a kink" : "smooth", out.count, out.violation);
    }
    check_true(s[1] == (poe_real)0.5 && fabs((double)s[0] - 0.5) > 1e-3,
               "the maximum at the kink: at %g (0.5); fed as smooth at %g (beside it)",
               (double)s[1], (double)s[0]);
    poe_bspline_uniform(&cubic, 3, 7, 0, 1);   /* knots 0, 0.25, 0.5, 0.75, 1 */
    poe_bspline_uniform(&quintic, 5, 9, 0, 1); /* the same */
    check_true(poei_opt_kink(&cubic, 2, (poe_real)0.5, 2) &&
                   poei_opt_kink(&cubic, 1, (poe_real)0.25, 3) &&
                   !poei_opt_kink(&cubic, 2, (poe_real)0.5, 0) &&
                   !poei_opt_kink(&cubic, 2, (poe_real)0.55, 2) && !poei_opt_kink(&cubic, 0, 0, 2) &&
                   !poei_opt_kink(&quintic, 2, (poe_real)0.5, 2) &&
                   poei_opt_kink(&quintic, 2, (poe_real)0.5, 4),
               "poei_opt_kink: a cubic's interior knots bend order 2 and 3, not 0; a "
               "quintic's order 4, not 2; an end is no kink");
}

/* Torque limits from few check times: the refinement adds rows until
 * they hold on the dense grid; without it they do not. */
static void solve_refined(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result res, once;
    poe_opt_dense dense[4];
    poe_opt_added_row added[64];
    int k, ok = 1;
    poe_status st;
    const char *why;
    poe_real x[64];
    double excess;
    int count;
    swing_2r(&m, &pb);
    m.effort[0] = m.effort[1] = 18;
    poe_opt_model_limits(&pb, &m, 0, 1);
    pb.limits.check_points = 6;
    poe_opt_options_defaults(&o);
    pb.limits.refine = 0;
    check_status(poe_opt_solve(&pb, &o, x, &once, &why), POE_OK, "2R, 6 check times");
    excess = torque_excess(&m, &pb, x);
    check_true(once.status == 0 && !once.refined && once.refine_passes == 0 && excess > 1e-3,
               "2R, 6 check times, no refinement: %s, the torques %.3g beyond their limits "
               "between them (refined %d)", once.status_name, excess, once.refined);
    pb.limits.refine = 10;
    o.added = added;
    o.added_max = 64;
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_OK, "2R, refined");
    for (k = 0; k < res.added_rows && k < 64; ++k)
        ok &= strcmp(added[k].term, "torque rows") == 0 && added[k].joint >= 0 &&
              added[k].joint < 2 && added[k].s > 0 && added[k].s < 1;
    check_true(res.added_rows == res.rows - 12 && ok, "2R: the %d rows added are reported "
               "(torque rows of joints 0, 1 inside the motion)", res.added_rows);
    excess = torque_excess(&m, &pb, x);
    printf("2R, torque limits from 6 check times: %d refinement passes, %d rows (12 before), "
           "%d iterations (%d unrefined); the torques %.3g of their limits beyond them at "
           "2 kHz\n", res.refine_passes, res.rows, res.iterations, once.iterations, excess);
    check_true(res.status == 0 && res.refined && res.refine_passes >= 1 && res.rows > 12 &&
                   excess <= 1e-4,
               "2R, refined: %s, %d passes, %d rows; the torques hold at 2 kHz to %.3g "
               "(1e-4)", res.status_name, res.refine_passes, res.rows, excess);
    check_true(res.cost > once.cost, "2R: the refined optimum costs more (%.9g > %.9g)",
               res.cost, once.cost);
    count = poe_opt_dense_violation(&pb, x, 2000, dense, 4, &st);
    check_true(st == POE_OK && count == 1 && strcmp(dense[0].label, "torque") == 0 &&
                   fabs(dense[0].violation - fmax(excess, 0)) <= 1e-9 &&
                   dense[0].tolerance == 1e-4 && dense[0].item == -1,
               "2R: poe_opt_dense_violation: %d kind, %s %.6g (the independent %.6g)", count,
               count ? dense[0].label : "", count ? dense[0].violation : 0, fmax(excess, 0));
}

/* The derivative costs' optima in closed form: rest to rest with the jerk
 * cost alone on a quintic, Flash & Hogan's minimum-jerk polynomial
 * q = q0 + (q1 - q0)(10 s^3 - 15 s^4 + 6 s^5), s = t / T, whose squared
 * jerk integrates to 720 (q1 - q0)^2 / T^5; with the acceleration cost
 * alone on a cubic, q0 + (q1 - q0)(3 s^2 - 2 s^3), 12 (q1 - q0)^2 / T^3.
 * Both are in the B-splines' space, so the solve must end on them. Then
 * the minimum time: no effort, a weight on T and velocity limits. */
static void solve_derivative_costs(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result res;
    const char *why;
    poe_real x[128], P[64 * 2], q[2], qd[2];
    poe_trajectory tr;
    const double dq[2] = {1, -0.5}, T = 2;
    double worst, want, vmax;
    int k, j, order;
    planar_chain(2, &m);
    for (order = 2; order <= 3; ++order) {
        const char *name = order == 3 ? "jerk" : "acceleration";
        poe_opt_problem_defaults(&pb, &m);
        pb.trajectory.degree = order == 3 ? 5 : 3;
        pb.trajectory.control_points = 12;
        pb.trajectory.duration = pb.trajectory.duration_min = pb.trajectory.duration_max = T;
        pb.cost.effort = 0;
        for (j = 0; j < 2; ++j) {
            pb.trajectory.q_end[j] = (poe_real)dq[j];
            if (order == 3)
                pb.cost.jerk[j] = 1;
            else
                pb.cost.acceleration[j] = 1;
        }
        poe_opt_options_defaults(&o);
        o.hessian = POE_HESSIAN_AUTO;
        o.tol = 1e-12;
        check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_OK, name);
        want = (order == 3 ? 720 / pow(T, 5) : 12 / pow(T, 3)) * (dq[0] * dq[0] + dq[1] * dq[1]) / 2;
        poe_opt_decode(&pb, x, P, NULL, NULL);
        poe_trajectory_init(&tr, pb.trajectory.degree, 12, 2, 0, 0);
        worst = 0;
        for (k = 0; k <= 200; ++k) {
            const double u = k / 200.0;
            const double shape = order == 3 ? u * u * u * (10 - 15 * u + 6 * u * u)
                                            : u * u * (3 - 2 * u);
            poe_trajectory_eval(&tr, P, (poe_real)T, (poe_real)(u * T), q, NULL, NULL, NULL);
            for (j = 0; j < 2; ++j)
                worst = fmax(worst, fabs((double)q[j] - dq[j] * shape));
        }
        printf("minimum %s: %s in %d iterations; cost %.12g (closed form %.12g), %.2g rad from "
               "the polynomial\n", name, res.status_name, res.iterations, res.cost, want, worst);
        check_true(res.status == 0 && res.hessian == POE_HESSIAN_NEWTON,
                   "minimum %s: Newton's Hessian (%d), status %s", name, res.hessian,
                   res.status_name);
        check_true(fabs(res.cost - want) <= 1e-9 * want && worst < 1e-7,
                   "minimum %s: cost %.12g vs %.12g, %.3g rad from the closed form", name,
                   res.cost, want, worst);
    }
    /* the minimum time under velocity limits, a little acceleration cost */
    for (j = 0; j < 2; ++j)
        m.velocity[j] = 2;
    poe_opt_problem_defaults(&pb, &m);
    pb.cost.effort = 0;
    pb.cost.duration = 1;
    pb.cost.acceleration[0] = pb.cost.acceleration[1] = (poe_real)1e-4;
    pb.trajectory.q_end[0] = 1, pb.trajectory.q_end[1] = (poe_real)-0.5;
    pb.trajectory.duration = 2, pb.trajectory.duration_min = (poe_real)0.1;
    pb.trajectory.duration_max = 5;
    poe_opt_model_limits(&pb, &m, 1, 0);
    pb.limits.method = POE_LIMITS_SAMPLED; /* active at the check times */
    poe_opt_options_defaults(&o);
    o.hessian = POE_HESSIAN_AUTO;
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_OK, "minimum time");
    poe_opt_decode(&pb, x, P, NULL, NULL);
    poe_trajectory_init(&tr, pb.trajectory.degree, pb.trajectory.control_points, 2, 0, 0);
    vmax = 0;
    for (k = 0; k < pb.limits.check_points; ++k) {
        const poe_real t = res.duration * (poe_real)k / (poe_real)(pb.limits.check_points - 1);
        poe_trajectory_eval(&tr, P, res.duration, t, q, qd, NULL, NULL);
        vmax = fmax(vmax, fmax(fabs((double)qd[0]), fabs((double)qd[1])));
    }
    printf("minimum time: %s in %d iterations, T = %.6g s, max |qd| %.9g at the check times\n",
           res.status_name, res.iterations, res.duration, vmax);
    check_true(res.status == 0 && res.duration > 0.5 && res.duration < 1.5 &&
                   fabs(vmax - 2) < 1e-6,
               "minimum time: %s, T = %.6g s (1 rad at 2 rad/s: > 0.5), the velocity limit "
               "active (%.9g)", res.status_name, res.duration, vmax);
    pb.trajectory.duration_max = pb.trajectory.duration_min = pb.trajectory.duration;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "a duration weight, fixed T");
    pb.cost.duration = 0, pb.cost.jerk[1] = -1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "a negative jerk weight");
}

/* The point (0, 0, 0.1) of the Puma-like arm's last link and the angle of
 * its z axis from straight down, at q. */
static void puma_hand(const poe_model *m, poe_data *d, const poe_real *q, double p[3], double *tilt)
{
    const poe_transform *X;
    int a;
    poe_forward_kinematics(m, d, q);
    X = &d->X[5];
    for (a = 0; a < 3; ++a)
        p[a] = (double)(X->p[a] + X->R[a][2] * (poe_real)0.1);
    *tilt = acos(fmax(-1, fmin(1, -(double)X->R[2][2])));
}

/* The highest hand and its largest tilt along the solution x (N + 1 times,
 * the ends included), and the hand at s. */
static void hand_extremes(const poe_opt_problem *pb, const poe_real *x, int N, double s,
                          double *zmax, double *tmax, double at[3])
{
    static poe_data d;
    poe_real P[POE_MAX_CONTROL_POINTS * 6], q[6], T;
    poe_trajectory tr;
    double p[3], tilt;
    int k;
    poe_opt_decode(pb, x, P, &T, NULL);
    poe_trajectory_init(&tr, pb->trajectory.degree, pb->trajectory.control_points, 6, 0, 0);
    *zmax = -INFINITY, *tmax = 0;
    for (k = 0; k <= N; ++k) {
        poe_trajectory_eval(&tr, P, T, T * (poe_real)k / (poe_real)N, q, NULL, NULL, NULL);
        puma_hand(pb->model, &d, q, p, &tilt);
        *zmax = fmax(*zmax, p[2]);
        *tmax = fmax(*tmax, tilt);
    }
    poe_trajectory_eval(&tr, P, T, T * (poe_real)s, q, NULL, NULL, NULL);
    puma_hand(pb->model, &d, q, at, &tilt);
}

/* Cartesian rows in a solve: the Puma-like arm from rest to rest through a
 * waypoint at half time (a point reached by another configuration), then
 * also with the hand kept below a height and its axis within a tilt of
 * straight down that the first motion breaks. The waypoint holds to 1e-6 m,
 * the bounds at 2 kHz to 1e-5 (refined), the height actively; Newton's
 * Hessian (complete with Cartesian rows) ends at a point L-BFGS keeps. */
static void solve_cartesian(void)
{
    static poe_model m;
    static poe_data d;
    static const char *names[] = {"Newton (auto)", "L-BFGS"};
    const poe_real q1[6] = {1, -0.5, 0.8, 0.3, -0.4, 0.6}, qm[6] = {0.2, -1.1, 1.4, 0.6, 0.5, 0};
    const int N = 2000; /* samples per second */
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result res[2];
    poe_cartesian k[2];
    static poe_real x[2][512];
    double target[3], p0[3], p1[3], at[3], t0, t1, zmax, tmax, zhigh, tilt, gap;
    const char *why;
    int h, j, a;
    puma_like(&m);
    poe_opt_problem_defaults(&pb, &m);
    for (j = 0; j < 6; ++j)
        pb.trajectory.q_end[j] = q1[j];
    pb.trajectory.duration = 2, pb.trajectory.control_points = 10;
    for (j = 0; j < 6; ++j) /* the wrist joints hardly cost effort: smooth them */
        pb.cost.acceleration[j] = (poe_real)1e-2;
    memset(k, 0, sizeof k);
    puma_hand(&m, &d, qm, target, &tilt);
    puma_hand(&m, &d, pb.trajectory.q_start, p0, &t0);
    puma_hand(&m, &d, q1, p1, &t1);
    k[0].link = 5, k[0].point[2] = (poe_real)0.1, k[0].position_axes = 7;
    k[0].when = POE_CARTESIAN_FRACTION, k[0].time[0] = (poe_real)0.5;
    for (a = 0; a < 3; ++a)
        k[0].target.p[a] = (poe_real)target[a];
    pb.cartesian = k, pb.ncartesian = 1;
    poe_opt_options_defaults(&o);
    o.hessian = POE_HESSIAN_AUTO;
    check_status(poe_opt_solve(&pb, &o, x[0], &res[0], &why), POE_OK, "a waypoint");
    hand_extremes(&pb, x[0], N, 0.5, &zmax, &tmax, at);
    gap = fmax(fabs(at[0] - target[0]), fmax(fabs(at[1] - target[1]), fabs(at[2] - target[2])));
    printf("Puma-like through a waypoint: %s in %d iterations (%s), %.3f s; %.2g m from it; "
           "highest hand %.4f m, largest tilt %.4f rad\n", res[0].status_name,
           res[0].iterations, res[0].hessian == POE_HESSIAN_NEWTON ? "Newton" : "not Newton",
           res[0].solve_time, gap, zmax, tmax);
    check_true(res[0].status == 0 && res[0].hessian == POE_HESSIAN_NEWTON && gap < 1e-6,
               "a waypoint: %s, Newton's Hessian (%d), %.3g m from it", res[0].status_name,
               res[0].hessian, gap);
    /* the hand below zhigh, its axis within tilt of straight down: bounds the
     * first motion breaks and the ends and the waypoint keep */
    zhigh = zmax + 0.5 * (fmax(fmax(p0[2], p1[2]), target[2]) - zmax);
    tilt = fmax(fmax(t0, t1), fmax(tilt, 0.9 * tmax));
    k[1].link = 5, k[1].point[2] = (poe_real)0.1, k[1].when = POE_CARTESIAN_DURING_FRACTION;
    k[1].time[1] = 1, k[1].upper_axes = 4, k[1].upper[2] = (poe_real)zhigh;
    k[1].tilt = (poe_real)tilt, k[1].axis[2] = 1, k[1].up[2] = -1;
    pb.ncartesian = 2;
    for (h = 0; h < 2; ++h) {
        poe_opt_dense dense[2];
        poe_status st;
        int count;
        o.hessian = h ? POE_HESSIAN_LIMITED_MEMORY : POE_HESSIAN_AUTO;
        check_status(poe_opt_solve(&pb, &o, x[h], &res[h], &why), POE_OK, names[h]);
        hand_extremes(&pb, x[h], N * 2, 0.5, &zmax, &tmax, at); /* 2 kHz */
        gap = fmax(fabs(at[0] - target[0]), fmax(fabs(at[1] - target[1]),
                                                 fabs(at[2] - target[2])));
        count = poe_opt_dense_violation(&pb, x[h], 2000, dense, 2, &st);
        printf("Puma-like, waypoint, height <= %.4f m, tilt <= %.4f rad, %s: %s in %d "
               "iterations, %d refinement passes (%d rows), %.3f s; cost %.10g; at 2 kHz: "
               "highest %.7f, tilt %.6f; %.2g m from the waypoint\n", zhigh, tilt, names[h],
               res[h].status_name, res[h].iterations, res[h].refine_passes, res[h].rows,
               res[h].solve_time, res[h].cost, zmax, tmax, gap);
        check_true(res[h].status == 0 && res[h].refined && gap < 1e-6 && zmax < zhigh + 1e-5 &&
                       tmax < tilt + 1e-5 && zmax > zhigh - 1e-5,
                   "%s: %s, refined %d; at 2 kHz the bounds hold to 1e-5 and the height is "
                   "active (highest %.9f <= %.9f, tilt %.9f <= %.9f), the waypoint %.3g m",
                   names[h], res[h].status_name, res[h].refined, zmax, zhigh, tmax, tilt, gap);
        check_true(st == POE_OK && count == 1 && strcmp(dense[0].label, "cartesian") == 0 &&
                       dense[0].item == 1 && dense[0].tolerance == 1e-5 &&
                       fabs(dense[0].violation - fmax(0, fmax(zmax - zhigh, tmax - tilt))) <
                           1e-9,
                   "%s: poe_opt_dense_violation of the path constraint (entry %d): %.3g, as "
                   "the independent check's %.3g", names[h], count ? dense[0].item : -1,
                   count ? dense[0].violation : -1, fmax(0, fmax(zmax - zhigh, tmax - tilt)));
    }
    /* the optima may differ (Newton's was lower here): L-BFGS from Newton's
     * stays there */
    pb.trajectory.initial = x[0];
    check_status(poe_opt_solve(&pb, &o, x[1], &res[1], &why), POE_OK, "L-BFGS from Newton's");
    printf("Puma-like, L-BFGS from Newton's optimum: %s in %d iterations, cost %.10g\n",
           res[1].status_name, res[1].iterations, res[1].cost);
    check_true(res[0].hessian == POE_HESSIAN_NEWTON && res[1].status == 0 &&
                   fabs(res[0].cost - res[1].cost) <= 1e-7 * fabs(res[0].cost),
               "with Cartesian rows auto picks Newton's (%d), whose optimum L-BFGS keeps "
               "(%.10g, %.10g)", res[0].hessian, res[0].cost, res[1].cost);
}

/* A planar free-floating body: passive x, z and pitch, then two actuated
 * joints about y (a trunk with an arm and a leg). */
static void floating_body(poe_model *m)
{
    const poe_real x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 1};
    const poe_real Ic[6] = {(poe_real)0.3, 0, 0, (poe_real)0.3, 0, (poe_real)0.1};
    const poe_transform I = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, 0}};
    const poe_transform up = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, (poe_real)0.5}};
    const poe_transform c1 = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, (poe_real)0.25}};
    const poe_transform c2 = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0, 0, (poe_real)-0.2}};
    poe_inertia G, Ga, Gl;
    poe_builder b;
    int body;
    poe_inertia_from_com(30, &c1, Ic, &G);
    poe_inertia_from_com(5, &c1, Ic, &Ga);
    poe_inertia_from_com(10, &c2, Ic, &Gl);
    poe_builder_init(&b, m, NULL);
    poe_builder_add(&b, 0, POE_JOINT_PRISMATIC, &I, x, NULL, &body);
    poe_builder_add(&b, body, POE_JOINT_PRISMATIC, &I, z, NULL, &body);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &I, y, &G, &body);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &up, y, &Ga, NULL);
    poe_builder_add(&b, body, POE_JOINT_REVOLUTE, &I, y, &Gl, NULL);
    m->passive[0] = m->passive[1] = m->passive[2] = 1;
    check_status(poe_builder_finish(&b), POE_OK, "floating body");
}

static void flight_problem(const poe_model *m, poe_opt_problem *pb)
{
    poe_opt_problem_defaults(pb, m);
    pb->path = POE_PATH_INTEGRATED;
    pb->trajectory.control_points = 12;
    pb->trajectory.duration = 1;
    pb->trajectory.rest_start = 0, pb->trajectory.rest_end = 0, pb->trajectory.free_end = 1;
    pb->trajectory.start_velocity_set[3] = pb->trajectory.start_velocity_set[4] = 1; /* actuated start at rest */
    pb->trajectory.start_velocity[0] = 1, pb->trajectory.start_velocity[1] = 4, pb->trajectory.start_velocity[2] = 3;
    pb->trajectory.q_end[2] = 5, pb->trajectory.q_end[1] = -1;
    pb->cost.terminal_weight[2] = 1e4, pb->cost.terminal_target[2] = 5;
    pb->cost.terminal_weight[3] = pb->cost.terminal_weight[4] = 100;
    pb->integrated.steps = 100;
}

/* Integrated passive joints: exact gradient, and torques that vanish at
 * every integration step, not only at check times. */
static void solve_flight(void)
{
    static poe_model m;
    static poe_data d;
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result res;
    const char *why;
    static poe_real x[512], x2[512], t[512], q[512 * 5], qd[512 * 5], qdd[512 * 5], tau[512 * 5];
    int count = 0, k, j;
    double worst = 0, scale = 0;
    floating_body(&m);
    flight_problem(&m, &pb);
    check_derivatives("integrated passive joints", &pb, 0);
    poe_opt_options_defaults(&o);
    o.hessian = POE_HESSIAN_AUTO;
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_OK, "solve the flight");
    check_true(res.status == 0 || res.status == 1, "flight: Ipopt status %s", res.status_name);
    check_true(res.hessian == POE_HESSIAN_LIMITED_MEMORY, "flight: auto picks L-BFGS (%d)",
               res.hessian);
    check_true(res.cost < res.initial_cost, "flight: cost %.6g below %.6g", res.cost,
               res.initial_cost);
    check_status(poe_opt_flight_samples(&pb, x, 512, &count, t, q, qd, qdd, tau), POE_OK,
                 "flight samples");
    check_true(count == 101, "flight samples: %d", count);
    for (k = 0; k < count; ++k) { /* an independent RNEA on the samples */
        poe_real tr[5];
        poe_rnea(&m, &d, q + 5 * k, qd + 5 * k, qdd + 5 * k, tr);
        for (j = 0; j < 3; ++j)
            worst = fmax(worst, fabs((double)tr[j]));
        for (j = 3; j < 5; ++j)
            scale = fmax(scale, fabs((double)tr[j]));
    }
    check_true(worst < 1e-9 * (1 + scale), "flight: passive torques at most %.3g (actuated %.3g)",
               worst, scale);
    check_true(fabs((double)q[5 * 100 + 2] - 5) < 0.05, "flight: pitch(T) = %g, target 5",
               (double)q[5 * 100 + 2]);
    o.hessian = POE_HESSIAN_NEWTON;
    check_status(poe_opt_solve(&pb, &o, x2, &res, &why), POE_ERR_ARGUMENT,
                 "flight with Newton's Hessian");
    check_true(strstr(why, "integrated") != NULL, "it says why: %s", why);
    o.hessian = 7;
    check_status(poe_opt_solve(&pb, &o, x2, &res, &why), POE_ERR_ARGUMENT,
                 "options.hessian out of range");
    pb.limits.velocity[0] = 2;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "flight with velocity limits");
    pb.limits.velocity[0] = 0;
    pb.payload.link = 4;
    pb.payload.unit.m = 1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "flight with a payload");
    check_true(strstr(why, "payload") != NULL, "it says why: %s", why);
}

/* A throw: the arm leaves at a given speed (not at rest at T). */
static void solve_throw(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result res;
    const char *why;
    poe_real x[64], P[64 * 2], q[2], qd[2];
    poe_trajectory tr;
    planar_chain(2, &m);
    poe_opt_problem_defaults(&pb, &m);
    pb.trajectory.q_end[0] = -1, pb.trajectory.q_end[1] = (poe_real)0.5;
    pb.trajectory.rest_end = 0;
    pb.trajectory.end_velocity_set[0] = pb.trajectory.end_velocity_set[1] = 1;
    pb.trajectory.end_velocity[0] = -2, pb.trajectory.end_velocity[1] = 1;
    poe_opt_options_defaults(&o);
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_OK, "solve a throw");
    check_true(res.status == 0, "throw: Ipopt status %s", res.status_name);
    poe_opt_decode(&pb, x, P, NULL, NULL);
    poe_trajectory_init(&tr, pb.trajectory.degree, pb.trajectory.control_points, 2, 0, 0);
    poe_trajectory_set_rest(&tr, 1, 0);
    poe_trajectory_eval(&tr, P, pb.trajectory.duration, pb.trajectory.duration, q, qd, NULL, NULL);
    check_true(fabs((double)qd[0] + 2) < 1e-7 && fabs((double)qd[1] - 1) < 1e-7,
               "throw: qd(T) = (%g, %g), want (-2, 1)", (double)qd[0], (double)qd[1]);
    check_true(fabs((double)q[0] + 1) < 1e-12, "throw: q(T) is the goal");
    pb.trajectory.rest_end = 1;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "a velocity at an end at rest");
}

/* A locked joint stays where it starts. */
static void solve_locked(void)
{
    static poe_model m;
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result res;
    const char *why;
    poe_real x[64], P[64 * 3];
    int i, still = 1;
    planar_chain(3, &m);
    poe_opt_problem_defaults(&pb, &m);
    pb.trajectory.q_start[1] = pb.trajectory.q_end[1] = (poe_real)0.4;
    pb.trajectory.q_end[0] = 1, pb.trajectory.q_end[2] = -1;
    pb.trajectory.locked[1] = 1;
    poe_opt_options_defaults(&o);
    check_status(poe_opt_solve(&pb, &o, x, &res, &why), POE_OK, "solve with a locked joint");
    check_true(res.status == 0, "locked: Ipopt status %s", res.status_name);
    poe_opt_decode(&pb, x, P, NULL, NULL);
    for (i = 0; i < pb.trajectory.control_points; ++i)
        still &= P[i * 3 + 1] == (poe_real)0.4;
    check_true(still, "the locked joint's control points stay at its start");
    pb.trajectory.q_end[1] = 0;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "a locked joint that moves");
}

/* The Hessians reach the same optimum: a planar 3R arm with a free
 * duration, a payload to carry and velocity limits (rows whose curvature the
 * Newton Hessian has exactly), solved with L-BFGS, Gauss-Newton and Newton;
 * the automatic choice is Newton's; then with torque limits that hold at
 * the optimum, Newton's (with the rows' curvature) against L-BFGS. */
static void solve_hessians(void)
{
    static poe_model m;
    static const char *names[] = {"auto", "L-BFGS", "Gauss-Newton", "Newton"};
    poe_opt_problem pb;
    poe_opt_options o;
    poe_opt_result res[4];
    const char *why;
    poe_real x[4][64];
    int h, k;
    planar_chain(3, &m);
    for (k = 0; k < 3; ++k)
        m.velocity[k] = 2;
    poe_opt_problem_defaults(&pb, &m);
    pb.trajectory.q_end[0] = -1, pb.trajectory.q_end[1] = (poe_real)0.8, pb.trajectory.q_end[2] = (poe_real)0.5;
    pb.trajectory.duration = (poe_real)1.5, pb.trajectory.duration_min = (poe_real)0.5, pb.trajectory.duration_max = 4;
    poe_opt_model_limits(&pb, &m, 1, 0);
    pb.limits.check_points = 20;
    {
        const poe_real Ic[6] = {(poe_real)0.001, 0, 0, (poe_real)0.001, 0, (poe_real)0.001};
        const poe_transform at = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {(poe_real)0.3, 0, 0}};
        poe_inertia_from_com(1, &at, Ic, &pb.payload.unit);
    }
    pb.payload.link = 2;
    pb.payload.mass = 2, pb.payload.min = 0, pb.payload.max = 5, pb.cost.payload = 5;
    pb.trajectory.control_points = 7;
    poe_opt_options_defaults(&o);
    o.tol = 1e-10;
    for (h = 0; h < 4; ++h) {
        o.hessian = h;
        check_status(poe_opt_solve(&pb, &o, x[h], &res[h], &why), POE_OK, names[h]);
        printf("3R, free duration, %s: %s in %d iterations, %.3f s; cost %.12g, T = %.6g\n",
               names[h], res[h].status_name, res[h].iterations, res[h].solve_time, res[h].cost,
               res[h].duration);
    }
    check_true(res[0].hessian == POE_HESSIAN_NEWTON, "auto picks Newton's Hessian (%d)",
               res[0].hessian);
    check_true(res[3].iterations < res[1].iterations,
               "3R: Newton's Hessian takes fewer iterations (%d) than L-BFGS (%d)",
               res[3].iterations, res[1].iterations);
    for (h = 0; h < 4; ++h)
        if (h != POE_HESSIAN_GAUSS_NEWTON) /* it may stop at the acceptable level */
            check_true(res[h].status == 0, "3R, %s: Ipopt status %s", names[h],
                       res[h].status_name);
    for (h = 0; h < 4; ++h) {
        double dx = 0;
        for (k = 0; k < poe_opt_num_variables(&pb); ++k)
            dx = fmax(dx, fabs((double)(x[h][k] - x[1][k])));
        check_true(fabs(res[h].cost - res[1].cost) <= 1e-8 * fabs(res[1].cost) && dx < 1e-3,
                   "3R, %s: cost %.12g and variables (%.2g apart) as L-BFGS's %.12g",
                   names[h], res[h].cost, dx, res[1].cost);
    }
    /* torque limits that hold at the optimum: Newton's has their curvature */
    for (k = 0; k < 3; ++k)
        pb.limits.torque[k] = 60;
    for (h = 0; h < 2; ++h) {
        o.hessian = h;
        check_status(poe_opt_solve(&pb, &o, x[h], &res[h], &why), POE_OK, names[h]);
        printf("3R, free duration, torque limits, %s: %s in %d iterations, %.3f s; cost %.12g, "
               "T = %.6g\n", names[h], res[h].status_name, res[h].iterations,
               res[h].solve_time, res[h].cost, res[h].duration);
    }
    check_true(res[0].hessian == POE_HESSIAN_NEWTON, "with torque rows auto picks Newton's (%d)",
               res[0].hessian);
    check_true(res[0].status == 0 && res[1].status == 0 &&
                   fabs(res[0].cost - res[1].cost) <= 1e-8 * fabs(res[1].cost) &&
                   res[0].iterations < res[1].iterations,
               "3R, torque limits: Newton's %s, cost %.12g in %d iterations; L-BFGS %s, %.12g "
               "in %d", res[0].status_name, res[0].cost, res[0].iterations, res[1].status_name,
               res[1].cost, res[1].iterations);
    {
        poe_status st;
        poe_nlp *nlp = poe_nlp_create(&pb, &st, &why);
        const int ng = poe_nlp_num_constraints(nlp), nx = poe_nlp_num_variables(nlp);
        double g[512], xd[64], tmax = 0;
        int r, j;
        for (k = 0; k < nx; ++k)
            xd[k] = (double)x[0][k];
        check_status(poe_nlp_constraints(nlp, xd, g), POE_OK, "3R torque rows");
        for (r = 0; r < ng; ++r)
            if (strcmp(poei_opt_nlp_row(nlp, r, &j)->ops->name, "torque rows") == 0)
                tmax = fmax(tmax, fabs(g[r]));
        check_true(fabs(tmax - 60) < 1e-6, "3R: a torque limit is active at the optimum "
                   "(max |tau| %.9g of 60)", tmax);
        poe_nlp_destroy(nlp);
    }
}

int main(void)
{
    solve_hessians();
    all_features();
    mimic_features();
    loop_features();
    solve_derivative_costs();
    solve_cartesian();
    solve_locked();
    solve_throw();
    solve_flight();
    check_errors();
    solve_2r();
    refine_halves();
    refine_path_halves();
    peaks_at_a_kink();
    solve_refined();
    solve_hull();
    return check_summary("test_nlp");
}
