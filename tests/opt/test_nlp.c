/* The optimizer's NLP: exact cost gradient and constraint Jacobian against
 * central differences with every feature on (free ends and duration,
 * payload, drives, velocity and torque limits, a passive joint, Cartesian
 * position and orientation constraints), the whole and term by term (each
 * cost term's gradient, each row term's Jacobian block); the Hessians of hessian.c against
 * J_R^T J_R from central differences of independently computed residuals
 * (Gauss-Newton), central differences of the exact gradient (Newton) and
 * of lambda^T J (the velocity, torque and passive rows); loops (a five-bar
 * with passive joints, an over-actuated pair of arms): the same derivatives
 * with the cut wrenches in the torques, and what they refuse; then Ipopt solves small problems (a 3R
 * arm with every Hessian, a planar 2R problem whose constraints are checked
 * on the result, ...). */
#include <stdlib.h>
#include <string.h>
#include "poe/opt.h"
#include "../check.h"
#include "../models.h"
#include "../../libpoe/opt/nlp.h" /* the NLP's terms */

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

/* The NLP of pb; with refined, rows added by each term that refines (at
 * three times, for joints 0, 2 and 3), as a refinement pass adds them. */
static poe_nlp *create_nlp(const poe_opt_problem *pb, int refined, poe_status *st,
                           const char **why)
{
    static const poe_real s[3] = {(poe_real)0.137, (poe_real)0.55, (poe_real)0.91};
    static const int joint[3] = {0, 2, 3};
    poe_nlp *nlp = poe_nlp_create(pb, st, why);
    const opt_term *term;
    opt_checks c;
    int t, nterms, added, before;
    if (!nlp || !refined)
        return nlp;
    term = poei_opt_nlp_terms(nlp, &nterms);
    for (t = 0; t < nterms; ++t) {
        opt_dense e;
        if (!term[t].ops->refine || !term[t].ops->dense_entries(term[t].self))
            continue;
        memset(&e, 0, sizeof e);
        e.count = e.max = 3;
        e.s = (poe_real *)s;
        e.index = (int *)joint;
        c.count = 1;
        c.entry = &e;
        c.term = &t;
        before = term[t].rows;
        check_status(poei_opt_refine(nlp, &c, &added), POE_OK, "refine");
        term = poei_opt_nlp_terms(nlp, &nterms);
        check_true(added == 3 && term[t].rows == before + 3, "%s: 3 rows added (%d)",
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
 * quadrature of poe/effort.h; sum 1/2 R^2 = cost.effort J +
 * cost.passive Jp. Returns their number. */
static int residuals(const poe_opt_problem *pb, const double *x, int nx, double *R)
{
    static poe_model lm;
    static poe_data d;
    poe_real xr[512], P[POE_MAX_CONTROL_POINTS * 8], T, mass, q[8], qd[8], qdd[8], tau[8];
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
            for (j = 0; j < lm.n; ++j) {
                const double w2 = lm.passive[j] ? (double)pb->cost.passive
                                                : (double)(pb->cost.effort * pb->cost.weights[j] *
                                                           pb->cost.weights[j]);
                R[count++] = sqrt(dt * w2) * (double)tau[j];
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
 * curvature of the velocity, torque and passive rows against central
 * differences of the exact Jacobian's lambda^T J; and the structure
 * against both. */
static void check_hessian(const char *name, const poe_opt_problem *pb, int refined)
{
    poe_status st;
    const char *why;
    poe_nlp *nlp = create_nlp(pb, refined, &st, &why);
    poe_nlp_hessian *h = nlp ? poe_nlp_hessian_create(nlp, 0, &st, &why) : NULL;
    int nx, ng, nnz, nh, nr, k, z, a, b, r, jn, *row, *col, *hr, *hc, *in;
    double *x, *xs, *R, *Rp, *Rm, *JR, *H, *Hv, *fd, *lambda, *Jp, *Jm, *gp, *gm, f, sr = 0;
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
        poe_real P[POE_MAX_CONTROL_POINTS * 8], xr[512], mass;
        const int n = pb->model->n, last = pb->trajectory.control_points - 1;
        for (k = 0; k < nx; ++k)
            xr[k] = (poe_real)x[k];
        poe_opt_decode(pb, xr, P, NULL, &mass);
        for (k = 0; k < n; ++k) {
            const double e = (double)(P[last * n + k] - pb->cost.terminal_target[k]);
            phi += (double)pb->cost.terminal_weight[k] * e * e / 2;
        }
        for (k = 0; k < nr; ++k)
            sr += R[k] * R[k] / 2;
        poe_nlp_cost(nlp, x, &f, NULL);
        J = f - phi + (double)(pb->cost.payload * mass);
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
    /* the velocity, torque and passive rows: d/dx (lambda^T J) */
    poe_nlp_jacobian_structure(nlp, row, col);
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
            gp[col[z]] += lambda[row[z]] * (Jp[z] - Jm[z]) / (2 * hh);
        for (a = k; a < nx; ++a)
            fd[a * nx + k] = gp[a];
    }
    check_status(poe_nlp_hessian_values(h, x, 0, lambda, Hv), POE_OK, "Hessian values");
    d = compare_hessian(nx, nh, hr, hc, Hv, in, fd, H);
    check_true(d.worst <= 1e-6 * (1 + d.scale) && d.outside <= 1e-9 * (1 + d.scale),
               "%s: the rows' curvature vs central differences of lambda^T J: %.3g of "
               "%.3g, %.3g outside the structure", name, d.worst, d.scale, d.outside);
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
    free(lambda), free(Jp), free(Jm), free(gp), free(gm), free(row), free(col), free(hr);
    free(hc), free(in);
    poe_nlp_hessian_destroy(h);
    poe_nlp_destroy(nlp);
}

/* poe_nlp_row_info names every row as its term lists it: of the Puma-like
 * problem with every feature, a torque row for each actuated joint and a
 * passive row for joint 4 at each check time s_k = k / (K - 1), and the
 * Cartesian rows' constraints and components. */
static void check_row_info(const poe_opt_problem *pb)
{
    poe_status st;
    const char *why, *term;
    poe_nlp *nlp = poe_nlp_create(pb, &st, &why);
    const int K = pb->limits.check_points, n = pb->model->n;
    int r, joint, entry, local, torque = 0, passive = 0, cartesian = 0, ok = 1;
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
        } else if (tm->ops == &poei_opt_cartesian_rows) {
            const poe_cartesian *c = &pb->cartesian[entry >= 0 && entry < 2 ? entry : 0];
            ok &= s == -1 && entry >= 0 && entry < pb->ncartesian && joint >= 0 && joint < 6 &&
                  ((c->position_axes | c->rotation_axes << 3) & (1 << joint));
            ++cartesian;
        } else if (tm->ops == &poei_opt_velocity_rows) {
            ok &= joint >= 0 && joint < n && entry == -1 && s >= 0 && s <= 1;
        }
    }
    check_true(ok, "row info: every row's term, joint, entry and time as its term has them");
    check_true(torque == K * (n - 1) && passive == K && cartesian == 9,
               "row info: %d torque rows (%d), %d passive (%d), %d Cartesian (9)", torque,
               K * (n - 1), passive, K, cartesian);
    check_true(poe_nlp_row_info(nlp, r, &term, &joint, &entry, &s) == POE_ERR_SIZE,
               "row info: no row %d", r);
    poe_nlp_destroy(nlp);
}

static void all_features(void)
{
    static poe_model m;
    poe_opt_problem pb;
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
    pb.ncartesian = 2;
    pb.cartesian[0].link = 5, pb.cartesian[0].at_end = 0;
    pb.cartesian[0].position_axes = 7, pb.cartesian[0].rotation_axes = 7;
    pb.cartesian[0].point[2] = (poe_real)0.1;
    tf_from_axis_angle(&r, 1.0, (const double[3]){0.3, 0.2, 0.4}, &pb.cartesian[0].target);
    pb.cartesian[1].link = 3, pb.cartesian[1].at_end = 1;
    pb.cartesian[1].position_axes = 5, pb.cartesian[1].rotation_axes = 2; /* x, z; about y */
    tf_from_axis_angle(&r, 1.0, (const double[3]){0.1, -0.3, 0.5}, &pb.cartesian[1].target);
    pb.trajectory.rest_start = 0; /* moving at t = 0, two velocities given */
    pb.trajectory.start_velocity_set[0] = pb.trajectory.start_velocity_set[3] = 1;
    pb.trajectory.start_velocity[0] = (poe_real)0.3, pb.trajectory.start_velocity[3] = (poe_real)-0.2;
    check_derivatives("Puma-like, every feature", &pb, 0);
    check_hessian("Puma-like, every feature", &pb, 0);
    check_derivatives("Puma-like, every feature, refined", &pb, 1);
    check_hessian("Puma-like, every feature, refined", &pb, 1);
    pb.limits.method = POE_LIMITS_SAMPLED;
    check_derivatives("Puma-like, every feature, sampled limits", &pb, 0);
    check_hessian("Puma-like, every feature, sampled limits", &pb, 0);
    pb.limits.method = POE_LIMITS_HULL;
    check_row_info(&pb);
    pb.trajectory.rest_start = 1, pb.trajectory.start_velocity_set[0] = pb.trajectory.start_velocity_set[3] = 0;
    pb.trajectory.duration_min = pb.trajectory.duration_max = pb.trajectory.duration; /* fixed T, fixed ends */
    pb.trajectory.free_start = pb.trajectory.free_end = 0;
    pb.ncartesian = 0;
    pb.trajectory.degree = 3;
    check_derivatives("Puma-like, fixed ends and duration", &pb, 0);
    check_hessian("Puma-like, fixed ends and duration", &pb, 0);
    pb.trajectory.free_end = 1, pb.trajectory.rest_end = 0; /* a moving free end */
    check_hessian("Puma-like, a free end in motion", &pb, 0);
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
    pb.trajectory.degree = 5;
    pb.trajectory.control_points = 9;
    pb.trajectory.free_start = pb.trajectory.free_end = 1;
    rng_fill(&r, pb.trajectory.q_start, m.n, 0.5);
    rng_fill(&r, pb.trajectory.q_end, m.n, 0.5);
    pb.trajectory.duration = (poe_real)1.5, pb.trajectory.duration_min = (poe_real)0.5;
    pb.trajectory.duration_max = 5;
    poe_opt_model_limits(&pb, &m, 1, 1);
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
    pb.ncartesian = 1, pb.cartesian[0].link = 1, pb.cartesian[0].position_axes = 7;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "Cartesian at a fixed end");
    pb.trajectory.free_start = 1, pb.cartesian[0].position_axes = 0;
    check_status(poe_opt_check(&pb, &why), POE_ERR_ARGUMENT, "Cartesian with no axes");
    pb.trajectory.free_start = 0;
    pb.ncartesian = 0;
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
    loop_features();
    solve_locked();
    solve_throw();
    solve_flight();
    check_errors();
    solve_2r();
    solve_refined();
    solve_hull();
    return check_summary("test_nlp");
}
