/* The effort cost: cost.effort J + cost.passive Jp, J and Jp the integrals
 * of poe/effort.h over the joint B-splines (the drive terms and the
 * payload's mass in the torque model of the view), and its Hessian.
 *
 * Both are a nonlinear least squares. With the quadrature of poe_effort
 * (Gauss-Legendre nodes u_k on each knot span, weights c_k with dt = c_k,
 * c_k proportional to T),
 *
 *   cost.effort J + cost.passive Jp = sum_k 1/2 |R_k|^2,
 *   R_k,j = sqrt(c_k) omega_j tau_j(u_k),
 *   omega_j^2 = cost.effort w_j^2 (actuated), cost.passive (passive),
 *
 * and the Hessian is sum_k (dR_k/dx)^T dR_k/dx + sum_k R_k . d2R_k/dx2
 * (Nocedal & Wright, Numerical Optimization, 2nd ed., eq. 10.5). The first
 * sum, the Gauss-Newton matrix, needs only first derivatives and is
 * positive semidefinite. With A_k = dtau/dz at node k over its local
 * variables z (node.h),
 *
 *   dtau/dp_(i,l) = dtau/dq_l B_i + dtau/dqd_l B_i' / T + dtau/dqdd_l B_i'' / T^2
 *
 * (paper, eq. 8: the RNEA derivatives and the drive terms' diagonal, B' the
 * derivative in s), dtau/dm = tau_unit, and for the duration, since R_k
 * carries sqrt(c_k) ~ sqrt(T) and qd, qdd scale as 1/T, 1/T^2 at fixed s,
 *
 *   dR_k/dT = sqrt(c_k) omega (dtau/dT + tau / (2 T)),
 *   dtau/dT = -(dtau/dqd qd + 2 dtau/dqdd qdd) / T.
 *
 * The second sum (the residual curvature, for Newton's matrix): with
 * g = omega^2 tau frozen, phi = g . tau(y(z), m) at the node and c = c' T,
 *
 *   d2/dz2 (c/2 |omega tau|^2) = c (A^T A + d2phi/dz2)
 *                               + c' (e_T dphi/dz^T + dphi/dz e_T^T),
 *
 * A = omega dtau/dz (without the T-column term above) and d2phi/dz2 that of
 * poei_opt_node_curvature, to the O(h) error of its differences (about 1e-8
 * relative). Node k touches the p + 1 control points of its span: one local
 * matrix per span, scattered into the Hessian's band. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "node.h"

#define N POE_MAX_JOINTS

typedef struct effort {
    poe_real *G, *Gp;        /* dJ/dP, dJp/dP (m x n) */
    opt_node  node;
    double   *H, *HS;        /* one span's Gauss-Newton matrix and residual curvature */
    double   *A, *dphi;      /* dR/dz at a node (n x nc), dphi/dz (nc) */
    poe_real  tau[N];        /* the torques at the node */
    double    omega[N];      /* and their weights in R */
} effort;

static int applies(const poe_opt_problem *pb)
{
    (void)pb;
    return 1;
}

static void destroy(void *self)
{
    effort *e = self;
    if (!e)
        return;
    free(e->G);
    free(e->Gp);
    poei_opt_node_free(&e->node);
    free(e->H);
    free(e->HS);
    free(e->A);
    free(e->dphi);
    free(e);
}

/* Its scratch, the local matrices sized for a free duration and mass. */
static poe_status create(opt_build *b, void **self, const char **why)
{
    const opt_view *v = b->v;
    const int n = v->model->n, m = v->tr->basis.m, nc = (v->tr->basis.degree + 1) * n + 2;
    effort *e = calloc(1, sizeof *e);
    *self = e;
    if (!e || poei_opt_node_init(&e->node, v) != POE_OK)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    e->G = malloc(sizeof(poe_real) * (size_t)(m * n));
    e->Gp = malloc(sizeof(poe_real) * (size_t)(m * n));
    e->H = malloc(sizeof(double) * (size_t)(nc * nc));
    e->HS = malloc(sizeof(double) * (size_t)(nc * nc));
    e->A = malloc(sizeof(double) * (size_t)(n * nc));
    e->dphi = malloc(sizeof(double) * (size_t)nc);
    if (!e->G || !e->Gp || !e->H || !e->HS || !e->A || !e->dphi)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    return POE_OK;
}

/* The cost by poe_effort: the torque model of the tree. */
static poe_status cost_tree(effort *e, const opt_view *v, double *f, poe_real *gP,
                            double *grad)
{
    const poe_opt_cost *c = &v->pb->cost;
    const int size = v->tr->basis.m * v->tr->n;
    poe_effort_value ev;
    poe_status st;
    int j;
    if ((st = poe_effort(v->model, v->d, &v->tr->basis, v->P, v->T, v->cfg, &ev,
                         gP ? e->G : NULL, gP && c->passive != 0 ? e->Gp : NULL)) != POE_OK)
        return st;
    *f += (double)(c->effort * ev.J + c->passive * ev.Jp);
    if (!gP)
        return POE_OK;
    for (j = 0; j < size; ++j)
        gP[j] += c->effort * e->G[j] + (c->passive != 0 ? c->passive * e->Gp[j] : 0);
    if (v->ixT >= 0)
        grad[v->ixT] += (double)(c->effort * ev.dJ_dT + c->passive * ev.dJp_dT);
    if (v->ixm >= 0)
        grad[v->ixm] += (double)(c->effort * ev.dJ_dparam + c->passive * ev.dJp_dparam);
    return POE_OK;
}

static poe_status effort_tree(const opt_view *v, double *J)
{
    poe_effort_value ev;
    const poe_status st =
        poe_effort(v->model, v->d, &v->tr->basis, v->P, v->T, v->cfg, &ev, NULL, NULL);
    if (st == POE_OK)
        *J += (double)ev.J;
    return st;
}

/* One node: A = omega dtau/dz at (q, qd, qdd) (B in t), and the torques and
 * weights into e->tau, e->omega. */
static poe_status residual_jacobian(effort *e, const opt_view *v, const poe_real *B,
                                    const poe_real *q, const poe_real *qd, const poe_real *qdd)
{
    const poe_opt_cost *c = &v->pb->cost;
    const opt_node *nd = &e->node;
    const int n = nd->n, p = nd->p, nc = poei_opt_local_columns(v), np = (p + 1) * n;
    poe_real tau_m[N];
    poe_status st;
    int j, l, r;
    if ((st = poei_opt_node_linearize(&e->node, v, q, qd, qdd, e->tau)) != POE_OK)
        return st;
    if (v->ixm >= 0 && (st = poei_opt_node_mass_torque(v, q, qd, qdd, tau_m)) != POE_OK)
        return st;
    for (j = 0; j < n; ++j) {
        const poe_real w = v->cfg->weight ? v->cfg->weight[j] : 1;
        const double omega = e->omega[j] =
            sqrt(v->model->passive[j] ? c->passive : c->effort * w * w);
        double *row = e->A + j * nc;
        const poe_real *gq = nd->dq + j * n, *gqd = nd->dqd + j * n, *gqdd = nd->dqdd + j * n;
        for (r = 0; r <= p; ++r) /* dtau_j/dp_(first + r, l) */
            for (l = 0; l < n; ++l)
                row[r * n + l] = omega * (double)(gq[l] * B[r] + gqd[l] * B[p + 1 + r] +
                                                  gqdd[l] * B[2 * (p + 1) + r]);
        if (v->ixT >= 0) { /* dtau_j/dT */
            poe_real s = 0;
            for (l = 0; l < n; ++l)
                s -= gqd[l] * qd[l] + 2 * gqdd[l] * qdd[l];
            row[np] = omega * (double)(s / v->T);
        }
        if (v->ixm >= 0)
            row[nc - 1] = omega * (double)tau_m[j];
    }
    return POE_OK;
}

/* e->H += w A^T A (the lower triangle), after e->dphi = A^T (omega tau)
 * when curvature is wanted with a free duration, and A's T column
 * completed by the sqrt(c_k) factor's omega tau / (2 T). */
static void gauss_newton(effort *e, const opt_view *v, double w, int curvature)
{
    const int n = e->node.n, nc = poei_opt_local_columns(v), np = (e->node.p + 1) * n;
    int j, a, c;
    if (curvature && v->ixT >= 0)
        for (a = 0; a < nc; ++a) {
            e->dphi[a] = 0;
            for (j = 0; j < n; ++j)
                e->dphi[a] += e->omega[j] * (double)e->tau[j] * e->A[j * nc + a];
        }
    if (v->ixT >= 0)
        for (j = 0; j < n; ++j)
            e->A[j * nc + np] += e->omega[j] * (double)(e->tau[j] / (2 * v->T));
    for (j = 0; j < n; ++j) {
        const double *restrict Aj = e->A + j * nc;
        for (a = 0; a < nc; ++a) {
            const double t = w * Aj[a];
            double *restrict Ha = e->H + a * nc;
            for (c = 0; c <= a; ++c)
                Ha[c] += t * Aj[c];
        }
    }
}

/* e->HS += the node's residual curvature, w times: d2phi/dz2 of
 * g = omega^2 tau, and with a free duration the terms of c' (the top of
 * the file) less what the Gauss-Newton matrix has of them. */
static poe_status residual_curvature(effort *e, const opt_view *v, const poe_real *B,
                                     const poe_real *q, const poe_real *qd, const poe_real *qdd,
                                     double w)
{
    const int n = e->node.n, nc = poei_opt_local_columns(v), np = (e->node.p + 1) * n;
    const double T = (double)v->T;
    poe_real g[N];
    poe_status st;
    double rr = 0;
    int j, a, c;
    for (j = 0; j < n; ++j)
        g[j] = (poe_real)(e->omega[j] * e->omega[j]) * e->tau[j];
    if ((st = poei_opt_node_curvature(&e->node, v, B, q, qd, qdd, g)) != POE_OK)
        return st;
    for (a = 0; a < nc; ++a) {
        const double *restrict Ya = e->node.Y + a * nc;
        double *restrict Ha = e->HS + a * nc;
        for (c = 0; c <= a; ++c)
            Ha[c] += w * Ya[c];
    }
    if (v->ixT < 0)
        return POE_OK;
    for (j = 0; j < n; ++j)
        rr += e->omega[j] * e->omega[j] * (double)(e->tau[j] * e->tau[j]);
    for (a = 0; a < nc; ++a) {
        const double d = w / (2 * T) * e->dphi[a];
        if (a < np)
            e->HS[np * nc + a] += d;
        else if (a == np)
            e->HS[np * nc + np] += 2 * d - w * rr / (4 * (T * T));
        else
            e->HS[a * nc + np] += d;
    }
    return POE_OK;
}

/* The local matrices of the knot span [u0, u1) (its first control point
 * first), summed over its quadrature nodes. */
static poe_status span(effort *e, const opt_view *v, int first, poe_real u0, poe_real u1,
                       int curvature)
{
    const poe_bspline *b = &v->tr->basis;
    const int n = e->node.n, p = b->degree, nc = poei_opt_local_columns(v);
    const poe_real L = b->knots[b->m] - b->knots[p], f1 = L / v->T, f2 = f1 * f1;
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[N] = {0}, qd[N] = {0}, qdd[N] = {0};
    const poe_real *gx, *gw;
    poe_status st;
    int k, r, f;
    if ((st = poe_gauss_legendre(v->cfg->points, &gx, &gw)) != POE_OK)
        return st;
    memset(e->H, 0, sizeof(double) * (size_t)(nc * nc));
    if (curvature)
        memset(e->HS, 0, sizeof(double) * (size_t)(nc * nc));
    for (k = 0; k < v->cfg->points; ++k) {
        const poe_real u = (u0 + u1) / 2 + (u1 - u0) / 2 * gx[k];
        const double w = (double)((u1 - u0) / 2 * gw[k] * v->T / L); /* dt of the node */
        if ((st = poe_bspline_basis(b, u, 2, &f, B)) != POE_OK)
            return st;
        if (f != first)
            return POE_ERR_KNOTS; /* a Gauss node is inside its span */
        for (r = 0; r <= p; ++r) { /* derivatives in t */
            B[p + 1 + r] *= f1;
            B[2 * (p + 1) + r] *= f2;
        }
        poei_opt_node_state(v->P, n, p, first, B, 1, q, qd, qdd);
        if ((st = residual_jacobian(e, v, B, q, qd, qdd)) != POE_OK)
            return st;
        gauss_newton(e, v, w, curvature);
        if (curvature && (st = residual_curvature(e, v, B, q, qd, qdd, w)) != POE_OK)
            return st;
    }
    return POE_OK;
}

/* M's upper triangle from its lower one (nc x nc). */
static void mirror(double *M, int nc)
{
    int a, c;
    for (a = 0; a < nc; ++a)
        for (c = a + 1; c < nc; ++c)
            M[a * nc + c] = M[c * nc + a];
}

static poe_status cost_hessian(void *self, const opt_view *v, const opt_hessian *h,
                               double scale, double *values, double *second)
{
    effort *e = self;
    const poe_bspline *b = &v->tr->basis;
    const int p = b->degree, nc = poei_opt_local_columns(v);
    poe_status st;
    int s;
    for (s = p; s < b->m; ++s) {
        const poe_real u0 = b->knots[s], u1 = b->knots[s + 1];
        if (!(u1 > u0))
            continue;
        if ((st = span(e, v, s - p, u0, u1, second != NULL)) != POE_OK)
            return st;
        mirror(e->H, nc);
        poei_opt_hessian_scatter(h, e->H, s - p, scale, values);
        if (second) {
            mirror(e->HS, nc);
            poei_opt_hessian_scatter(h, e->HS, s - p, scale, second);
        }
    }
    return POE_OK;
}

/* With loops or mimic joints the torques are node.h's, which poe_effort
 * does not know (node_torques): the cost J_w = sum_k 1/2 |R_k|^2 (and the
 * effort J, weighted by w alone) at the quadrature nodes of span() and,
 * with gP, its gradient
 * sum_k A_k^T R_k, A's T column completed as in gauss_newton. */
static poe_status cost_nodes(effort *e, const opt_view *v, double *f, poe_real *gP,
                             double *grad, double *J)
{
    const poe_bspline *b = &v->tr->basis;
    const int n = e->node.n, p = b->degree, nc = poei_opt_local_columns(v), np = (p + 1) * n;
    const poe_real L = b->knots[b->m] - b->knots[p], f1 = L / v->T, f2 = f1 * f1;
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[N], qd[N], qdd[N];
    const poe_real *gx, *gw;
    poe_status st;
    int s, k, r, j, l, a, first;
    if ((st = poe_gauss_legendre(v->cfg->points, &gx, &gw)) != POE_OK)
        return st;
    for (s = p; s < b->m; ++s) {
        const poe_real u0 = b->knots[s], u1 = b->knots[s + 1];
        for (k = 0; u1 > u0 && k < v->cfg->points; ++k) {
            const poe_real u = (u0 + u1) / 2 + (u1 - u0) / 2 * gx[k];
            const double w = (double)((u1 - u0) / 2 * gw[k] * v->T / L);
            double rr = 0, jj = 0;
            if ((st = poe_bspline_basis(b, u, 2, &first, B)) != POE_OK)
                return st;
            for (r = 0; r <= p; ++r) {
                B[p + 1 + r] *= f1;
                B[2 * (p + 1) + r] *= f2;
            }
            poei_opt_node_state(v->P, n, p, first, B, 1, q, qd, qdd);
            st = gP ? residual_jacobian(e, v, B, q, qd, qdd)
                    : poei_opt_node_torque(v, q, qd, qdd, e->tau, NULL);
            if (st != POE_OK)
                return st;
            for (j = 0; j < n; ++j) {
                const poe_real wj = v->cfg->weight ? v->cfg->weight[j] : 1;
                const double omega = sqrt(v->model->passive[j] ? v->pb->cost.passive
                                                               : v->pb->cost.effort * wj * wj);
                rr += omega * omega * (double)(e->tau[j] * e->tau[j]);
                jj += v->model->passive[j] ? 0 : (double)(wj * wj * e->tau[j] * e->tau[j]);
            }
            if (f)
                *f += w * rr / 2;
            if (J)
                *J += w * jj / 2;
            if (!gP)
                continue;
            for (a = 0; a < nc; ++a) {
                double g = 0;
                for (j = 0; j < n; ++j)
                    g += (e->A[j * nc + a] + (a == np && v->ixT >= 0
                                                  ? e->omega[j] * (double)e->tau[j] / (2 * v->T)
                                                  : 0)) *
                         e->omega[j] * (double)e->tau[j];
                e->dphi[a] = w * g;
            }
            for (r = 0; r <= p; ++r)
                for (l = 0; l < n; ++l)
                    gP[(first + r) * n + l] += (poe_real)e->dphi[r * n + l];
            if (v->ixT >= 0)
                grad[v->ixT] += e->dphi[np];
            if (v->ixm >= 0)
                grad[v->ixm] += e->dphi[nc - 1];
        }
    }
    return POE_OK;
}

static int node_torques(const opt_view *v)
{
    return v->wrench || v->pb->mimic.count > 0;
}

static poe_status cost(void *self, const opt_view *v, double *f, poe_real *gP, double *grad)
{
    return node_torques(v) ? cost_nodes(self, v, f, gP, grad, NULL)
                           : cost_tree(self, v, f, gP, grad);
}

static poe_status effort_value(void *self, const opt_view *v, double *J)
{
    return node_torques(v) ? cost_nodes(self, v, NULL, NULL, NULL, J) : effort_tree(v, J);
}

const opt_term_ops poei_opt_effort = {
    .name = "effort",
    .applies = applies,
    .create = create,
    .destroy = destroy,
    .cost = cost,
    .effort = effort_value,
    .curvature = OPT_CURVATURE_EXACT,
    .cost_hessian = cost_hessian,
};
