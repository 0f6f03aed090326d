/* Hessians of the trajectory NLP's Lagrangian (poe/opt.h,
 * poe_nlp_hessian_values): Gauss-Newton's, and Newton's (safeguarded).
 *
 * The effort is a nonlinear least squares. With the quadrature of
 * poe_effort (Gauss-Legendre nodes u_k on each knot span, weights c_k with
 * dt = c_k, c_k proportional to T),
 *
 *   effort_weight J + passive_weight Jp = sum_k 1/2 |R_k|^2,
 *   R_k,j = sqrt(c_k) omega_j tau_j(u_k),
 *   omega_j^2 = effort_weight w_j^2 (actuated), passive_weight (passive),
 *
 * and its Hessian is sum_k (dR_k/dx)^T dR_k/dx + sum_k R_k . d2R_k/dx2
 * (Nocedal & Wright, Numerical Optimization, 2nd ed., eq. 10.5). The first
 * sum, the Gauss-Newton matrix, needs only first derivatives, and is
 * positive semidefinite; the second is left out. With A_k = dtau/dx at
 * node k,
 *
 *   dtau/dp_(i,l) = dtau/dq_l B_i + dtau/dqd_l B_i' / T + dtau/dqdd_l B_i'' / T^2
 *
 * (paper, eq. 8: the RNEA derivatives and the drive terms' diagonal, B' the
 * derivative in s), dtau/dm = tau_unit (RNEA of the payload's unit inertia),
 * and for the duration, since R_k carries sqrt(c_k) ~ sqrt(T) and qd, qdd
 * scale as 1/T, 1/T^2 at fixed s,
 *
 *   dR_k/dT = sqrt(c_k) omega (dtau/dT + tau / (2 T)),
 *   dtau/dT = -(dtau/dqd qd + 2 dtau/dqdd qdd) / T.
 *
 * The variables map to control points by selection (repeated ends share a
 * variable), so H_x = E^T H_P E: local entries are summed into the variable
 * pairs they map to. Node k touches the p + 1 control points of its span,
 * which gives the band of the structure.
 *
 * With second_order (poe_nlp_hessian_create), the node's whole Hessian
 * instead. With g = omega^2 tau frozen, phi = g . tau(y(z), m) at the node's
 * state y = (q, qd, qdd) and local variables z = (P, T, m), and c = c' T,
 *
 *   d2/dz2 (c/2 |omega tau|^2) = c (A^T A + d2phi/dz2)
 *                               + c' (e_T dphi/dz^T + dphi/dz e_T^T),
 *   d2phi/dz2 = y_z^T K y_z + sum_i dphi/dy_i d2y_i/dz2 + (m with y_z^T K_m, symmetric),
 *
 * A = omega dtau/dz (without the T-column term of the residual form above),
 * K = d2phi/dy2 by forward differences of the exact vector-Jacobian product
 * g^T dtau/dy (poe_rnea_vjp plus the drive terms) along the
 * 2n directions q_l and qd_l (tau is linear in qdd, so d2phi/dqdd2 = 0; the
 * q-qdd and qd-qdd blocks come from the gqdd part of those differences),
 * K_m = g^T dtau_unit/dy exactly (RNEA is linear in the inertia), and the
 * curvature of the time scaling: d2qd/dp dT = -B'/T^2 (in the t-scaled
 * basis, -B1/T), d2qd/dT2 = 2 qd/T^2, d2qdd/dp dT = -2 B2/T,
 * d2qdd/dT2 = 6 qdd/T^2. That is the effort's Hessian up to the O(h)
 * error of the differences (about 1e-8 relative): Newton's method.
 * Safeguard (second_order 2): far from a minimum the cost's Hessian is
 * indefinite, and Ipopt adds delta I until it is not, which shrinks its
 * steps to gradient steps (the weightlifter's first 9 iterations); so at an
 * iterate where the cost's Hessian so assembled is not positive definite (a
 * dense Cholesky over the variables inside their bounds at the iterate,
 * the reduced Hessian, up to POE_HESSIAN_CHECK_MAX of them) its Gauss-Newton matrix, positive
 * semidefinite, stands in for it: Gauss-Newton far from the solution, Newton
 * near it, where a strict minimum's Hessian is positive definite. And as in
 * the hybrid of Fletcher & Xu (Hybrid methods for nonlinear least squares,
 * IMA J. Numer. Anal. 7, 1987), while the cost falls by a fifth or more
 * from one iterate to the next, Gauss-Newton's matrix is used without
 * computing the curvature at all (the weightlifter's first iterates, where
 * the check would reject it anyway). The constraints' curvature is added
 * after, unchecked.
 *
 * The rest: Phi = 1/2 sum tw_j (q_j(T) - target_j)^2 on the last
 * control point gives tw_j on its diagonal; a velocity row qd_j(t_k) =
 * sum_i B_i'(s_k) p_ij / T is linear in P, and with a free duration
 * d2/dp_ij dT = -B_i' / T^2, d2/dT^2 = 2 qd_j / T^2 (exact). The torque
 * (and passive) rows of check time t_k, weighted by their multipliers g_j,
 * are phi = g . tau(y(z), m) at the state of t_k: their curvature is
 * d2phi/dz2 above, the same forward differences of the exact
 * vector-Jacobian product with g = lambda in place of omega^2 tau. So with
 * velocity, torque and passive rows the matrix is the whole Hessian of the
 * Lagrangian (to about 1e-8); Cartesian rows' curvature is not computed. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "poe/opt.h"
#include "dense.h"
#include "nlp_view.h"
#include "node.h"

#define NJ POE_MAX_JOINTS
#define POE_HESSIAN_CHECK_MAX 200 /* variables; above, Newton's Hessian unchecked */

struct poe_nlp_hessian {
    poe_nlp *nlp;
    int second_order;          /* 0: Gauss-Newton; 1: Newton; 2: safeguarded Newton */
    int n, p, m, nx, nxt, ixT, ixm, nnz, nc; /* nc: columns of one span's local matrix */
    int *start;     /* column c's entries begin at start[c] (nx + 1 values) */
    int *hi;        /* the last trajectory row of column c < nxt */
    int *var;       /* the variable of control point (i, j), m x n; -1: fixed */
    double *H;      /* one span's local matrix, nc x nc */
    double *A;      /* dR/d(local variables) at a node, n x nc */
    poe_real *dq, *dqd, *dqdd; /* n x n each */
    poe_real tau[NJ];          /* at the node: the torques, */
    double omega[NJ];          /* their weights in R, */
    double *K, *KY, *Y;        /* d2phi/dy2 (3n x 3n), K y_z (3n x nc), d2phi/dz2 (nc x nc) */
    double *dphi;              /* second_order: dphi/dz at a node (nc), */
    double *HS, *sv, *tv;      /* one span's curvature (nc x nc), the
                                  curvature's values and the whole Hessian's (nnz each) */
    double *dense;             /* the positive definiteness check (free x free), or NULL */
    double *xl, *xu;           /* second_order: the variables' bounds */
    int *free_index;           /* the check's: a variable's index among those checked, or -1 */
    int nfree, newton, gauss_newton; /* not fixed by their bounds; iterates that got each */
    int have_cost;             /* safeguarded: the cost at the last iterate, */
    double cost;
};

/* Rows of column c that are trajectory variables. */
static int trajectory_rows(const poe_nlp_hessian *h, int c)
{
    return c < h->nxt ? h->hi[c] - c + 1 : 0;
}

/* Where entry (r, c) of the lower triangle (r >= c, both coupled) is. */
static int position(const poe_nlp_hessian *h, int r, int c)
{
    if (r < c) {
        const int t = r;
        r = c, c = t;
    }
    if (r < h->nxt)
        return h->start[c] + r - c;
    if (r == h->ixT)
        return h->start[c] + trajectory_rows(h, c);
    return h->start[c] + trajectory_rows(h, c) + (h->ixT >= c);
}

int poe_nlp_hessian_complete(const poe_nlp *nlp)
{
    const int ng = poe_nlp_num_constraints(nlp);
    int r, j, k;
    for (r = 0; r < ng; ++r) {
        const int kind = poe_nlp_row_kind(nlp, r, &j, &k);
        if (kind < 0 || kind > POE_ROW_PASSIVE)
            return 0;
    }
    return nlp != NULL;
}

void poe_nlp_hessian_destroy(poe_nlp_hessian *h)
{
    if (!h)
        return;
    free(h->start), free(h->hi), free(h->var);
    free(h->H), free(h->A), free(h->dq), free(h->dqd), free(h->dqdd);
    free(h->K), free(h->KY), free(h->Y);
    free(h->dphi), free(h->HS), free(h->sv), free(h->tv), free(h->dense), free(h->free_index);
    free(h->xl), free(h->xu);
    free(h);
}

poe_nlp_hessian *poe_nlp_hessian_create(poe_nlp *nlp, int second_order, poe_status *status,
                                        const char **why)
{
    const char *dummy;
    poe_status st;
    poe_nlp_view v;
    poe_nlp_hessian *h;
    int *cpmin, *cpmax, i, j, c, s, rows;
    if (!why)
        why = &dummy;
    if (!status)
        status = &st;
    *why = "";
    if (!nlp)
        return *why = "no NLP", *status = POE_ERR_NULL, NULL;
    poe_nlp_view_of(nlp, &v);
    if ((v.pb->path == POE_PATH_INTEGRATED))
        return *why = "the Gauss-Newton Hessian does not cover integrated passive joints",
               *status = POE_ERR_ARGUMENT, NULL;
    if ((v.pb->path == POE_PATH_CLOSED_CHAIN)) /* closed.c's variables are the object's path */
        return *why = "the Gauss-Newton Hessian does not cover closed chains",
               *status = POE_ERR_ARGUMENT, NULL;
    if (!(h = calloc(1, sizeof *h)))
        return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
    h->nlp = nlp;
    if (second_order < 0 || second_order > 2) {
        free(h);
        return *why = "second_order must be 0, 1 or 2", *status = POE_ERR_ARGUMENT, NULL;
    }
    h->second_order = second_order;
    h->n = v.tr->n, h->p = v.tr->basis.degree, h->m = v.tr->basis.m;
    h->nx = v.nx, h->nxt = v.nxt, h->ixT = v.ixT, h->ixm = v.ixm;
    h->nc = (h->p + 1) * h->n + (h->ixT >= 0) + (h->ixm >= 0);
    rows = h->nxt / h->n; /* rows of x that are control points */
    h->start = malloc(sizeof(int) * (size_t)(h->nx + 1));
    h->hi = malloc(sizeof(int) * (size_t)(h->nxt + 1));
    h->var = malloc(sizeof(int) * (size_t)(h->m * h->n));
    h->H = malloc(sizeof(double) * (size_t)(h->nc * h->nc));
    h->A = malloc(sizeof(double) * (size_t)(h->n * h->nc));
    h->dq = malloc(sizeof(poe_real) * (size_t)(h->n * h->n));
    h->dqd = malloc(sizeof(poe_real) * (size_t)(h->n * h->n));
    h->dqdd = malloc(sizeof(poe_real) * (size_t)(h->n * h->n));
    h->K = malloc(sizeof(double) * (size_t)(9 * h->n * h->n));
    h->KY = malloc(sizeof(double) * (size_t)(3 * h->n * h->nc));
    h->Y = malloc(sizeof(double) * (size_t)(h->nc * h->nc));
    cpmin = malloc(sizeof(int) * (size_t)(rows + 1));
    cpmax = malloc(sizeof(int) * (size_t)(rows + 1));
    if (!h->start || !h->hi || !h->var || !h->H || !h->A || !h->dq || !h->dqd || !h->dqdd ||
        !h->K || !h->KY || !h->Y || !cpmin || !cpmax) {
        free(cpmin), free(cpmax);
        poe_nlp_hessian_destroy(h);
        return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
    }
    /* the control points each row of x stands for: a range, since the
     * variable order follows the control points */
    for (s = 0; s < rows; ++s)
        cpmin[s] = h->m, cpmax[s] = -1;
    for (i = 0; i < h->m; ++i)
        for (j = 0; j < h->n; ++j) {
            c = h->var[i * h->n + j] = poe_trajectory_variable_index(v.tr, i, j);
            if (c >= 0) {
                s = c / h->n;
                cpmin[s] = cpmin[s] < i ? cpmin[s] : i;
                cpmax[s] = cpmax[s] > i ? cpmax[s] : i;
            }
        }
    /* column c couples with the rows whose control points are within p of
     * its own (they share a span), then with T and the mass */
    for (c = 0, h->nnz = 0; c < h->nx; ++c) {
        if (c < h->nxt) {
            int last = c / h->n;
            while (last + 1 < rows && cpmin[last + 1] <= cpmax[c / h->n] + h->p)
                ++last;
            h->hi[c] = (last + 1) * h->n - 1;
        }
        h->start[c] = h->nnz;
        h->nnz += trajectory_rows(h, c) + (h->ixT >= c) + (h->ixm >= c);
    }
    h->start[h->nx] = h->nnz;
    free(cpmin), free(cpmax);
    if (h->second_order) {
        const int ng = poe_nlp_num_constraints(nlp);
        double *xl = h->xl = malloc(sizeof(double) * (size_t)h->nx);
        double *xu = h->xu = malloc(sizeof(double) * (size_t)h->nx);
        double *gl = malloc(sizeof(double) * (size_t)(ng + 1));
        double *gu = malloc(sizeof(double) * (size_t)(ng + 1));
        h->HS = malloc(sizeof(double) * (size_t)(h->nc * h->nc));
        h->dphi = malloc(sizeof(double) * (size_t)h->nc);
        h->sv = malloc(sizeof(double) * (size_t)(h->nnz + 1));
        h->tv = malloc(sizeof(double) * (size_t)(h->nnz + 1));
        h->free_index = malloc(sizeof(int) * (size_t)h->nx);
        poe_status bst = xl && xu && gl && gu ? poe_nlp_bounds(nlp, xl, xu, gl, gu) : POE_OK;
        if (bst == POE_OK && xl && xu)
            for (c = 0; c < h->nx; ++c)
                h->nfree += xl[c] < xu[c];
        if (h->second_order == 2 && h->nfree <= POE_HESSIAN_CHECK_MAX)
            h->dense = malloc(sizeof(double) * (size_t)(h->nfree * h->nfree + 1));
        free(gl), free(gu);
        if (bst != POE_OK) {
            poe_nlp_hessian_destroy(h);
            return *why = "the NLP's bounds", *status = bst, NULL;
        }
        if (!xl || !xu || !h->HS || !h->dphi || !h->sv || !h->tv || !h->free_index ||
            (h->second_order == 2 && h->nfree <= POE_HESSIAN_CHECK_MAX && !h->dense)) {
            poe_nlp_hessian_destroy(h);
            return *why = "out of memory", *status = POE_ERR_SIZE, NULL;
        }
    }
    *status = POE_OK;
    return h;
}

int poe_nlp_hessian_nonzeros(const poe_nlp_hessian *h)
{
    return h ? h->nnz : 0;
}

poe_status poe_nlp_hessian_structure(const poe_nlp_hessian *h, int *row, int *col)
{
    int c, r, z = 0;
    if (!h || !row || !col)
        return POE_ERR_NULL;
    for (c = 0; c < h->nx; ++c) {
        for (r = c; r < c + trajectory_rows(h, c); ++r)
            row[z] = r, col[z++] = c;
        if (h->ixT >= c)
            row[z] = h->ixT, col[z++] = c;
        if (h->ixm >= c)
            row[z] = h->ixm, col[z++] = c;
    }
    return POE_OK;
}

/* The variable of local column a of the span starting at control point
 * first: (r, l) = (a / n, a % n), then T, then the mass. */
static int local_variable(const poe_nlp_hessian *h, int first, int a)
{
    const int np = (h->p + 1) * h->n;
    if (a < np)
        return h->var[(first + a / h->n) * h->n + a % h->n];
    return a == np && h->ixT >= 0 ? h->ixT : h->ixm;
}

/* Adds scale times the local matrix H into values: H_x = E^T H E. */
static void scatter(const poe_nlp_hessian *h, const double *H, int first, double scale,
                    double *values)
{
    int a, b;
    for (a = 0; a < h->nc; ++a) {
        const int va = local_variable(h, first, a);
        if (va < 0)
            continue;
        for (b = 0; b < h->nc; ++b) {
            const int vb = local_variable(h, first, b);
            if (vb >= 0 && vb <= va)
                values[position(h, va, vb)] += scale * H[a * h->nc + b];
        }
    }
}

/* The torques at (q, qd, qdd) into tau and their derivatives into h->dq,
 * h->dqd, h->dqdd, the drive terms included. */
static poe_status node_derivatives(poe_nlp_hessian *h, const poe_nlp_view *v, const poe_real *q,
                                   const poe_real *qd, const poe_real *qdd, poe_real *tau)
{
    const poe_effort_config *cfg = v->cfg;
    const int n = h->n;
    poe_real a1[NJ], a2[NJ];
    poe_status st;
    int j;
    if ((st = poe_rnea_linearize(v->model, v->d, q, qd, qdd, cfg->fext, tau)) != POE_OK ||
        (st = poe_rnea_linearization_matrices(v->model, v->d, h->dq, h->dqd, h->dqdd)) != POE_OK)
        return st;
    if (cfg->actuators) { /* the drive terms: diagonal in qd and qdd */
        if ((st = poe_actuator_torque(cfg->actuators, n, qd, qdd, tau)) != POE_OK ||
            (st = poe_actuator_derivatives(cfg->actuators, n, qd, a1, a2)) != POE_OK)
            return st;
        for (j = 0; j < n; ++j)
            h->dqd[j * n + j] += a1[j], h->dqdd[j * n + j] += a2[j];
    }
    return POE_OK;
}

/* One node: A = omega dtau/d(local variables) at (q, qd, qdd), and the
 * torques and weights into h->tau, h->omega. */
static poe_status node_jacobian(poe_nlp_hessian *h, const poe_nlp_view *v, const poe_real *B,
                                const poe_real *q, const poe_real *qd, const poe_real *qdd)
{
    const poe_opt_problem *pb = v->pb;
    const poe_effort_config *cfg = v->cfg;
    const int n = h->n, p = h->p, nc = h->nc, np = (p + 1) * n;
    poe_real tau[NJ], tau_m[NJ];
    poe_status st;
    int j, l, r;
    if ((st = node_derivatives(h, v, q, qd, qdd, tau)) != POE_OK)
        return st;
    if (h->ixm >= 0 && (st = poe_rnea(cfg->dmodel, v->d, q, qd, qdd, tau_m)) != POE_OK)
        return st;
    for (j = 0; j < n; ++j) {
        const poe_real w = cfg->weight ? cfg->weight[j] : 1;
        const double omega = h->omega[j] =
            sqrt(v->model->passive[j] ? pb->cost.passive : pb->cost.effort * w * w);
        double *row = h->A + j * nc;
        const poe_real *gq = h->dq + j * n, *gqd = h->dqd + j * n, *gqdd = h->dqdd + j * n;
        /* dtau_j/dp_(first + r, l) */
        for (r = 0; r <= p; ++r)
            for (l = 0; l < n; ++l)
                row[r * n + l] = omega * (double)(gq[l] * B[r] + gqd[l] * B[p + 1 + r] +
                                                  gqdd[l] * B[2 * (p + 1) + r]);
        h->tau[j] = tau[j];
        if (h->ixT >= 0) { /* dtau_j/dT */
            poe_real s = 0;
            for (l = 0; l < n; ++l)
                s -= gqd[l] * qd[l] + 2 * gqdd[l] * qdd[l];
            row[np] = omega * (double)(s / v->T);
        }
        if (h->ixm >= 0)
            row[nc - 1] = omega * (double)tau_m[j];
    }
    return POE_OK;
}

/* out = g^T dtau/dy (3n values: q, qd, qdd parts) at y for the model
 * (the drive terms too when drives is set). */
static poe_status vjp(const poe_nlp_view *v, const poe_model *model, const poe_real *q,
                      const poe_real *qd, const poe_real *qdd, const poe_real *g, int drives,
                      poe_real *out)
{
    const int n = model->n;
    poe_real a1[NJ], a2[NJ];
    poe_status st;
    int j;
    if ((st = poe_rnea_vjp(model, v->d, q, qd, qdd, v->cfg->fext, g, NULL, out, out + n,
                           out + 2 * n)) != POE_OK)
        return st;
    if (drives && v->cfg->actuators) {
        if ((st = poe_actuator_derivatives(v->cfg->actuators, n, qd, a1, a2)) != POE_OK)
            return st;
        for (j = 0; j < n; ++j)
            out[n + j] += g[j] * a1[j], out[2 * n + j] += g[j] * a2[j];
    }
    return POE_OK;
}

/* d2phi/dz2 of phi = g . tau at one node into h->Y (see the top of the
 * file); h->dq, h->dqd, h->dqdd hold the node's torque derivatives
 * (node_derivatives). */
static poe_status node_curvature(poe_nlp_hessian *h, const poe_nlp_view *v, const poe_real *B,
                                 const poe_real *q, const poe_real *qd, const poe_real *qdd,
                                 const poe_real *g)
{
    const int n = h->n, p = h->p, nc = h->nc, np = (p + 1) * n, n3 = 3 * n;
    const double T = (double)v->T;
    poe_real v0[3 * NJ], v1[3 * NJ], y[2][NJ], um[3 * NJ];
    double b0[POE_MAX_DEGREE + 1], b1[POE_MAX_DEGREE + 1], b2[POE_MAX_DEGREE + 1];
    double yT1[NJ] = {0}, yT2[NJ] = {0}; /* y_z's T column: dqd/dT, dqdd/dT */
    double *K = h->K, *KY = h->KY, *Y = h->Y;
    poe_status st;
    int a, b, j, l, r, dir;
    for (l = 0; l < n; ++l) { /* the product at y, from node_jacobian's matrices */
        poe_real s0 = 0, s1 = 0, s2 = 0;
        for (j = 0; j < n; ++j)
            s0 += g[j] * h->dq[j * n + l], s1 += g[j] * h->dqd[j * n + l],
                s2 += g[j] * h->dqdd[j * n + l];
        v0[l] = s0, v0[n + l] = s1, v0[2 * n + l] = s2;
    }
    /* K: columns q_l, qd_l by forward differences of the product */
    memset(K, 0, sizeof(double) * (size_t)(n3 * n3));
    for (dir = 0; dir < 2 * n; ++dir) {
        const int kind = dir / n;
        poe_real hh;
        l = dir % n;
        memcpy(y[0], q, sizeof(poe_real) * (size_t)n);
        memcpy(y[1], qd, sizeof(poe_real) * (size_t)n);
        hh = (poe_real)1.5e-8 * (1 + (poe_real)fabs((double)y[kind][l]));
        y[kind][l] += hh;
        hh = y[kind][l] - (kind ? qd[l] : q[l]); /* the step as represented */
        if ((st = vjp(v, v->model, y[0], y[1], qdd, g, 1, v1)) != POE_OK)
            return st;
        for (a = 0; a < n3; ++a)
            K[a * n3 + dir] = (double)(v1[a] - v0[a]) / (double)hh;
    }
    /* symmetric: the (q, qd) block averaged with its transpose, the qdd
     * columns from the qdd rows, d2phi/dqdd2 = 0 */
    for (a = 0; a < 2 * n; ++a)
        for (b = 0; b < a; ++b)
            K[a * n3 + b] = K[b * n3 + a] = (K[a * n3 + b] + K[b * n3 + a]) / 2;
    for (a = 2 * n; a < n3; ++a)
        for (b = 0; b < 2 * n; ++b)
            K[b * n3 + a] = K[a * n3 + b];
    /* KY = K y_z: column (r, l) is B0_r e_q_l + B1_r e_qd_l + B2_r e_qdd_l,
     * the T column (0, -qd / T, -2 qdd / T) */
    for (r = 0; r <= p; ++r)
        b0[r] = (double)B[r], b1[r] = (double)B[p + 1 + r], b2[r] = (double)B[2 * (p + 1) + r];
    for (l = 0; l < n; ++l)
        yT1[l] = -(double)qd[l] / T, yT2[l] = -2 * (double)qdd[l] / T;
    for (a = 0; a < n3; ++a) {
        const double *restrict Ka = K + a * n3;
        double *restrict row = KY + a * nc;
        for (r = 0; r <= p; ++r)
            for (l = 0; l < n; ++l)
                row[r * n + l] = Ka[l] * b0[r] + Ka[n + l] * b1[r] + Ka[2 * n + l] * b2[r];
        for (b = np; b < nc; ++b)
            row[b] = 0;
        if (h->ixT >= 0)
            for (l = 0; l < n; ++l)
                row[np] += Ka[n + l] * yT1[l] + Ka[2 * n + l] * yT2[l];
    }
    /* Y = y_z^T K y_z, row (r, l) = B0_r KY_q_l + B1_r KY_qd_l + B2_r KY_qdd_l */
    for (r = 0; r <= p; ++r)
        for (l = 0; l < n; ++l) {
            const double *restrict k0 = KY + l * nc, *restrict k1 = KY + (n + l) * nc;
            const double *restrict k2 = KY + (2 * n + l) * nc;
            double *restrict row = Y + (r * n + l) * nc;
            for (b = 0; b < nc; ++b)
                row[b] = b0[r] * k0[b] + b1[r] * k1[b] + b2[r] * k2[b];
        }
    for (a = np; a < nc; ++a)
        for (b = 0; b < nc; ++b)
            Y[a * nc + b] = 0;
    if (h->ixT >= 0)
        for (l = 0; l < n; ++l) {
            const double *restrict k1 = KY + (n + l) * nc, *restrict k2 = KY + (2 * n + l) * nc;
            double *restrict row = Y + np * nc;
            for (b = 0; b < nc; ++b)
                row[b] += yT1[l] * k1[b] + yT2[l] * k2[b];
        }
    if (h->ixT >= 0) { /* the curvature of the time scaling */
        double tt = 0;
        for (r = 0; r <= p; ++r)
            for (l = 0; l < n; ++l) {
                const double e = -((double)v0[n + l] * (double)B[p + 1 + r] +
                                   2 * (double)v0[2 * n + l] * (double)B[2 * (p + 1) + r]) / T;
                Y[(r * n + l) * nc + np] += e, Y[np * nc + r * n + l] += e;
            }
        for (l = 0; l < n; ++l)
            tt += (2 * (double)v0[n + l] * (double)qd[l] +
                   6 * (double)v0[2 * n + l] * (double)qdd[l]) / (T * T);
        Y[np * nc + np] += tt;
    }
    if (h->ixm >= 0) { /* d2phi/dm dz = (g^T dtau_unit/dy) y_z */
        const int im = nc - 1;
        if ((st = vjp(v, v->cfg->dmodel, q, qd, qdd, g, 0, um)) != POE_OK)
            return st;
        for (r = 0; r <= p; ++r)
            for (l = 0; l < n; ++l) {
                const double e = (double)(um[l] * B[r] + um[n + l] * B[p + 1 + r] +
                                          um[2 * n + l] * B[2 * (p + 1) + r]);
                Y[im * nc + r * n + l] = Y[(r * n + l) * nc + im] = e;
            }
        if (h->ixT >= 0) {
            double e = 0;
            for (l = 0; l < n; ++l)
                e -= (double)(um[n + l] * qd[l] + 2 * um[2 * n + l] * qdd[l]) / T;
            Y[im * nc + np] = Y[np * nc + im] = e;
        }
        Y[im * nc + im] = 0;
    }
    return POE_OK;
}

/* The effort's Gauss-Newton matrix, times scale, into values, and (svalues
 * not NULL) its residual curvature into svalues: the quadrature of
 * poe_effort, one local matrix per knot span. */
static poe_status effort_part(poe_nlp_hessian *h, const poe_nlp_view *v, double scale,
                              double *values, double *svalues)
{
    const poe_bspline *b = &v->tr->basis;
    const int n = h->n, p = h->p, nc = h->nc, np = (p + 1) * n;
    const poe_real *gx, *gw, T = v->T;
    const poe_real L = b->knots[b->m] - b->knots[p], f1 = L / T, f2 = f1 * f1;
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[NJ] = {0}, qd[NJ] = {0}, qdd[NJ] = {0};
    poe_status st;
    int span, k, j, r, a, c, first;
    if ((st = poe_gauss_legendre(v->cfg->points, &gx, &gw)) != POE_OK)
        return st;
    for (span = p; span < b->m; ++span) {
        const poe_real u0 = b->knots[span], u1 = b->knots[span + 1];
        if (!(u1 > u0))
            continue;
        memset(h->H, 0, sizeof(double) * (size_t)(nc * nc));
        if (svalues)
            memset(h->HS, 0, sizeof(double) * (size_t)(nc * nc));
        first = span - p;
        for (k = 0; k < v->cfg->points; ++k) {
            const poe_real u = (u0 + u1) / 2 + (u1 - u0) / 2 * gx[k];
            const double w = (double)((u1 - u0) / 2 * gw[k] * T / L); /* dt of the node */
            int f;
            if ((st = poe_bspline_basis(b, u, 2, &f, B)) != POE_OK)
                return st;
            if (f != first)
                return POE_ERR_KNOTS; /* a Gauss node is inside its span */
            for (r = 0; r <= p; ++r) /* derivatives in t */
                B[p + 1 + r] *= f1, B[2 * (p + 1) + r] *= f2;
            poei_opt_node_state(v->P, n, p, first, B, 1, q, qd, qdd);
            if ((st = node_jacobian(h, v, B, q, qd, qdd)) != POE_OK)
                return st;
            if (svalues && h->ixT >= 0) /* dphi/dz = A^T (omega tau), before: */
                for (a = 0; a < nc; ++a) {
                    h->dphi[a] = 0;
                    for (j = 0; j < n; ++j)
                        h->dphi[a] += h->omega[j] * (double)h->tau[j] * h->A[j * nc + a];
                }
            if (h->ixT >= 0) /* dR/dT = sqrt(c) omega (dtau/dT + tau / 2T) */
                for (j = 0; j < n; ++j)
                    h->A[j * nc + np] += h->omega[j] * (double)(h->tau[j] / (2 * T));
            /* H += w A^T A (the lower triangle, mirrored below) */
            for (j = 0; j < n; ++j) {
                const double *restrict Aj = h->A + j * nc;
                for (a = 0; a < nc; ++a) {
                    const double t = w * Aj[a];
                    double *restrict Ha = h->H + a * nc;
                    for (c = 0; c <= a; ++c)
                        Ha[c] += t * Aj[c];
                }
            }
            if (svalues) {
                poe_real g[NJ]; /* phi = omega^2 tau(frozen) . tau */
                for (j = 0; j < n; ++j)
                    g[j] = (poe_real)(h->omega[j] * h->omega[j]) * h->tau[j];
                if ((st = node_curvature(h, v, B, q, qd, qdd, g)) != POE_OK)
                    return st;
                for (a = 0; a < nc; ++a) {
                    const double *restrict Ya = h->Y + a * nc;
                    double *restrict Ha = h->HS + a * nc;
                    for (c = 0; c <= a; ++c)
                        Ha[c] += w * Ya[c];
                }
                if (h->ixT >= 0) { /* the whole Hessian less the Gauss-Newton matrix */
                    double rr = 0;
                    for (j = 0; j < n; ++j)
                        rr += h->omega[j] * h->omega[j] * (double)(h->tau[j] * h->tau[j]);
                    for (a = 0; a < nc; ++a) {
                        const double d = w / (2 * (double)T) * h->dphi[a];
                        if (a < np)
                            h->HS[np * nc + a] += d;
                        else if (a == np)
                            h->HS[np * nc + np] += 2 * d - w * rr / (4 * (double)(T * T));
                        else
                            h->HS[a * nc + np] += d;
                    }
                }
            }
        }
        for (a = 0; a < nc; ++a)
            for (c = a + 1; c < nc; ++c)
                h->H[a * nc + c] = h->H[c * nc + a];
        scatter(h, h->H, first, scale, values);
        if (svalues) {
            for (a = 0; a < nc; ++a)
                for (c = a + 1; c < nc; ++c)
                    h->HS[a * nc + c] = h->HS[c * nc + a];
            scatter(h, h->HS, first, scale, svalues);
        }
    }
    return POE_OK;
}

/* The torque (and passive) rows of check time k, times their multipliers
 * g (by joint): d2(g . tau(t_k))/dz2, node_curvature's at the state of t_k. */
static poe_status torque_rows(poe_nlp_hessian *h, const poe_nlp_view *v, int k,
                              const poe_real *g, double *values)
{
    const int n = h->n, p = h->p;
    const poe_real T = v->T;
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[NJ], qd[NJ], qdd[NJ], tau[NJ];
    const poe_real *Bs;
    poe_status st;
    int first, j, r;
    for (j = 0; j < n && g[j] == 0; ++j)
        ;
    if (j == n)
        return POE_OK;
    Bs = poe_nlp_check_basis(h->nlp, k, &first);
    for (r = 0; r <= p; ++r) { /* derivatives in t */
        B[r] = Bs[r];
        B[p + 1 + r] = Bs[p + 1 + r] / T;
        B[2 * (p + 1) + r] = Bs[2 * (p + 1) + r] / (T * T);
    }
    poei_opt_node_state(v->P, n, p, first, B, 1, q, qd, qdd);
    if ((st = node_derivatives(h, v, q, qd, qdd, tau)) != POE_OK ||
        (st = node_curvature(h, v, B, q, qd, qdd, g)) != POE_OK)
        return st;
    scatter(h, h->Y, first, 1, values);
    return POE_OK;
}

/* The constraint rows' curvature, times lambda: a velocity row qd_j(t_k)
 * with a free duration (the top of the file), the torque and passive rows
 * of a check time together (torque_rows). */
static poe_status rows_part(poe_nlp_hessian *h, const poe_nlp_view *v, const double *lambda,
                            double *values)
{
    const int n = h->n, p = h->p;
    const poe_real T = v->T;
    poe_real g[NJ] = {0};
    poe_status st;
    int r, j, k, f, i, kind, pending = -1;
    if (!lambda)
        return POE_OK;
    for (r = 0; r < v->ng; ++r) {
        kind = poe_nlp_row_kind(h->nlp, r, &j, &k);
        if (kind == POE_ROW_VELOCITY && h->ixT >= 0 && lambda[r] != 0) {
            const poe_real *B = poe_nlp_check_basis(h->nlp, k, &f);
            double qd = 0;
            for (i = 0; i <= p; ++i) {
                const int c = h->var[(f + i) * n + j];
                qd += (double)(B[p + 1 + i] * v->P[(f + i) * n + j] / T);
                if (c >= 0) /* d2 qd / dp dT = -B' / T^2 */
                    values[position(h, h->ixT, c)] -= lambda[r] * (double)(B[p + 1 + i] / (T * T));
            }
            values[position(h, h->ixT, h->ixT)] += lambda[r] * 2 * qd / (double)(T * T);
        }
        if (kind != POE_ROW_TORQUE && kind != POE_ROW_PASSIVE)
            continue;
        if (k != pending) {
            if (pending >= 0 && (st = torque_rows(h, v, pending, g, values)) != POE_OK)
                return st;
            memset(g, 0, sizeof g), pending = k;
        }
        g[j] = (poe_real)lambda[r];
    }
    return pending >= 0 ? torque_rows(h, v, pending, g, values) : POE_OK;
}

/* Variable c at x is at one of its bounds, to within POE_HESSIAN_AT_BOUND
 * relative: Ipopt's barrier term z / (x - x_bound) then outweighs the cost's
 * curvature in that direction, so the check leaves it out. */
#define POE_HESSIAN_AT_BOUND 1e-6
static int at_bound(const poe_nlp_hessian *h, const double *x, int c)
{
    const double tol = POE_HESSIAN_AT_BOUND * (1 + fabs(x[c]));
    return !(h->xl[c] < h->xu[c]) || x[c] - h->xl[c] <= tol || h->xu[c] - x[c] <= tol;
}

/* 1 when the matrix of values is positive definite on the variables inside
 * their bounds at x, the reduced Hessian of a problem with bounds (Cholesky,
 * Golub & Van Loan 4.2; pivots above 1e-12 of the largest diagonal entry).
 * With the variables at their bounds in the check, the weightlifter's optimum
 * (seven control points at joint limits) is indefinite and every iterate
 * near it fell back to Gauss-Newton's matrix, which stalls there. */
static int positive_definite(poe_nlp_hessian *h, const double *x, const double *values)
{
    double *L = h->dense, dmax = 0;
    int nf = 0, z, c, r, i;
    for (c = 0; c < h->nx; ++c)
        h->free_index[c] = at_bound(h, x, c) ? -1 : nf++;
    memset(L, 0, sizeof(double) * (size_t)(nf * nf));
    for (c = 0; c < h->nx; ++c)
        for (z = h->start[c]; z < h->start[c + 1]; ++z) {
            r = z - h->start[c] < trajectory_rows(h, c)
                    ? c + z - h->start[c]
                    : (z - h->start[c] == trajectory_rows(h, c) && h->ixT >= c ? h->ixT : h->ixm);
            if (h->free_index[r] >= 0 && h->free_index[c] >= 0)
                L[h->free_index[r] * nf + h->free_index[c]] = values[z];
        }
    for (i = 0; i < nf; ++i)
        dmax = fmax(dmax, L[i * nf + i]);
    return poei_opt_cholesky(nf, L, 1e-12 * dmax) == POE_OK;
}

poe_status poe_nlp_hessian_values(poe_nlp_hessian *h, const double *x, double obj_factor,
                                  const double *lambda, double *values)
{
    poe_nlp_view v;
    poe_status st;
    int j, z, curvature;
    double f;
    if (!h || !x || !values)
        return POE_ERR_NULL;
    curvature = h->second_order != 0;
    /* Fletcher & Xu's switch: while the cost still falls by a fifth or more
     * per iterate, Gauss-Newton's step is doing well; Newton's is tried (and
     * checked) once it does not */
    if (h->second_order == 2 && poe_nlp_cost(h->nlp, x, &f, NULL) == POE_OK) {
        curvature = !(h->have_cost && h->cost > 0 && f >= 0 && h->cost - f >= 0.2 * h->cost);
        h->cost = f, h->have_cost = 1;
    }
    if ((st = poe_nlp_view_at(h->nlp, x, &v)) != POE_OK)
        return st;
    for (z = 0; z < h->nnz; ++z)
        values[z] = 0;
    if (curvature)
        for (z = 0; z < h->nnz; ++z)
            h->sv[z] = 0;
    if (obj_factor != 0) {
        if ((st = effort_part(h, &v, obj_factor, values, curvature ? h->sv : NULL)) != POE_OK)
            return st;
        for (j = 0; j < h->n; ++j) { /* Phi: on the last control point */
            const int c = h->var[(h->m - 1) * h->n + j];
            if (c >= 0)
                values[position(h, c, c)] += obj_factor * v.pb->cost.terminal_weight[j];
        }
    }
    if (!curvature) {
        ++h->gauss_newton;
    } else if (h->second_order) { /* Newton's where positive definite, else Gauss-Newton's */
        for (z = 0; z < h->nnz; ++z)
            h->tv[z] = values[z] + h->sv[z];
        if (h->second_order == 1 || !h->dense || obj_factor <= 0 ||
            positive_definite(h, x, h->tv)) {
            memcpy(values, h->tv, sizeof(double) * (size_t)h->nnz);
            ++h->newton;
        } else {
            ++h->gauss_newton;
        }
    }
    if ((st = rows_part(h, &v, lambda, values)) != POE_OK)
        return st;
    for (z = 0; z < h->nnz; ++z)
        if (!isfinite(values[z]))
            return POE_ERR_NONFINITE;
    return POE_OK;
}

void poe_nlp_hessian_counts(const poe_nlp_hessian *h, int *newton, int *gauss_newton)
{
    *newton = h ? h->newton : 0;
    *gauss_newton = h ? h->gauss_newton : 0;
}
