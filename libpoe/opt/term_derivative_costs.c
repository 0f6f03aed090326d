/* The costs on the joints' derivatives: cost.velocity, cost.acceleration
 * and cost.jerk, the weights w_j of
 *
 *   J_r = sum_j w_j integral_0^T 1/2 (d^r q_j / dt^r)^2 dt,   r = 1, 2, 3.
 *
 * On a B-spline q_j(t) = sum_i B_i(t / T) p_ij the r-th derivative in t is
 * T^-r times the one in s = t / T, and dt = T ds, so
 *
 *   J_r = sum_j 1/2 w_j T^(1 - 2r) p_j^T G p_j,   G_ab = integral_0^1 B_a^(r) B_b^(r) ds,
 *
 * a quadratic form in each joint's control points with the Gram matrix G of
 * the basis' r-th derivatives, computed once: exactly, since on each knot
 * span B^(r) is a polynomial of degree p - r, and Gauss-Legendre of
 * p - r + 1 points integrates its square exactly. G_ab is zero unless
 * control points a and b share a span (the Hessian's band).
 *
 * The gradient is w_j T^(1-2r) G p_j, and dJ_r/dT = (1 - 2r) J_r / T. As a
 * least squares, sum_k 1/2 R_k^2 over the quadrature nodes with R linear in
 * p and proportional to T^e, e = 1/2 - r, its Hessian is the Gauss-Newton
 * matrix (dR/dx)^T dR/dx,
 *
 *   d2/dp2 = w_j T^(1-2r) G,   d2/dp dT = e w_j T^-2r G p_j,
 *   d2/dT2 = e^2 w_j T^(-1-2r) p_j^T G p_j,
 *
 * plus the residual curvature R d2R/dx2, nonzero only with a free duration:
 * e w_j T^-2r G p_j in (p, T) and e (e - 1) w_j T^(-1-2r) p_j^T G p_j in
 * (T, T). Their sum is the exact Hessian. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "nlp.h"

typedef struct derivative_cost {
    int     order; /* r */
    int     m;
    double *G;     /* m x m */
    double *Gp;    /* G p_j, one joint at a time (m) */
} derivative_cost;

/* The weights w_j of order r. */
static const poe_real *weights(const poe_opt_problem *pb, int order)
{
    const poe_opt_cost *c = &pb->cost;
    return order == 1 ? c->velocity : (order == 2 ? c->acceleration : c->jerk);
}

static int weighted(const poe_opt_problem *pb, int order)
{
    const poe_real *w = weights(pb, order);
    int j;
    for (j = 0; j < pb->model->n; ++j)
        if (w[j] != 0)
            return 1;
    return 0;
}

static int applies_velocity(const poe_opt_problem *pb) { return weighted(pb, 1); }
static int applies_acceleration(const poe_opt_problem *pb) { return weighted(pb, 2); }
static int applies_jerk(const poe_opt_problem *pb) { return weighted(pb, 3); }

static void destroy(void *self)
{
    derivative_cost *c = self;
    if (!c)
        return;
    free(c->G);
    free(c->Gp);
    free(c);
}

/* G of the basis b by Gauss-Legendre, p - r + 1 points per span. */
static poe_status gram(derivative_cost *c, const poe_bspline *b)
{
    const int p = b->degree, r = c->order, points = p - r + 1;
    poe_real B[4 * (POE_MAX_DEGREE + 1)];
    const poe_real *gx, *gw;
    poe_status st;
    int s, k, i, l, first;
    if ((st = poe_gauss_legendre(points, &gx, &gw)) != POE_OK)
        return st;
    for (s = p; s < b->m; ++s) {
        const poe_real u0 = b->knots[s], u1 = b->knots[s + 1];
        if (!(u1 > u0))
            continue;
        for (k = 0; k < points; ++k) {
            const poe_real u = (u0 + u1) / 2 + (u1 - u0) / 2 * gx[k];
            const double w = (double)((u1 - u0) / 2 * gw[k]);
            const poe_real *Br = B + r * (p + 1);
            if ((st = poe_bspline_basis(b, u, r, &first, B)) != POE_OK)
                return st;
            for (i = 0; i <= p; ++i)
                for (l = 0; l <= p; ++l)
                    c->G[(first + i) * c->m + first + l] += w * (double)(Br[i] * Br[l]);
        }
    }
    return POE_OK;
}

static poe_status create_order(opt_build *b, int order, void **self, const char **why)
{
    const poe_bspline *basis = &b->v->tr->basis;
    derivative_cost *c = calloc(1, sizeof *c);
    *self = c;
    if (!c)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    c->order = order;
    c->m = basis->m;
    c->G = calloc((size_t)(c->m * c->m), sizeof(double));
    c->Gp = malloc(sizeof(double) * (size_t)c->m);
    if (!c->G || !c->Gp)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    return gram(c, basis) == POE_OK
               ? POE_OK
               : poei_opt_refuse(why, "the basis of the derivative costs", POE_ERR_KNOTS);
}

static poe_status create_velocity(opt_build *b, void **self, const char **why)
{
    return create_order(b, 1, self, why);
}
static poe_status create_acceleration(opt_build *b, void **self, const char **why)
{
    return create_order(b, 2, self, why);
}
static poe_status create_jerk(opt_build *b, void **self, const char **why)
{
    return create_order(b, 3, self, why);
}

/* c->Gp = G p_j and its p_j^T G p_j. */
static double quadratic(derivative_cost *c, const opt_view *v, int j)
{
    const int n = v->tr->n, m = c->m;
    double pGp = 0;
    int a, b;
    for (a = 0; a < m; ++a) {
        double s = 0;
        for (b = 0; b < m; ++b)
            s += c->G[a * m + b] * (double)v->P[b * n + j];
        c->Gp[a] = s;
        pGp += s * (double)v->P[a * n + j];
    }
    return pGp;
}

static poe_status cost(void *self, const opt_view *v, double *f, poe_real *gP, double *grad)
{
    derivative_cost *c = self;
    const poe_real *w = weights(v->pb, c->order);
    const int n = v->tr->n;
    const double scale = pow((double)v->T, 1 - 2 * c->order);
    double J = 0;
    int j, a;
    for (j = 0; j < n; ++j) {
        if (w[j] == 0)
            continue;
        J += (double)w[j] * scale * quadratic(c, v, j) / 2;
        for (a = 0; gP && a < c->m; ++a)
            gP[a * n + j] += (poe_real)((double)w[j] * scale * c->Gp[a]);
    }
    *f += J;
    if (grad && v->ixT >= 0)
        grad[v->ixT] += (1 - 2 * c->order) * J / (double)v->T;
    return POE_OK;
}

/* Adds x at the entry of variables (a, b), a pair counted once: as the
 * ordered pair whose first variable is the larger (hessian.c's lower
 * triangle), so that control points sharing a variable sum up. */
static void add(const opt_hessian *h, int va, int vb, double x, double *values)
{
    if (va >= 0 && vb >= 0 && vb <= va)
        values[poei_opt_hessian_position(h, va, vb)] += x;
}

static poe_status cost_hessian(void *self, const opt_view *v, const opt_hessian *h,
                               double scale, double *values, double *second)
{
    derivative_cost *c = self;
    const poe_real *w = weights(v->pb, c->order);
    const int n = v->tr->n, m = c->m, p = v->tr->basis.degree, iT = v->ixT;
    const double T = (double)v->T, e = 0.5 - c->order, Tpow = pow(T, 1 - 2 * c->order);
    int j, a, b;
    for (j = 0; j < n; ++j) {
        const double wj = scale * (double)w[j];
        double pGp;
        if (w[j] == 0)
            continue;
        for (a = 0; a < m; ++a)
            for (b = a - p < 0 ? 0 : a - p; b < m && b <= a + p; ++b)
                add(h, v->var[a * n + j], v->var[b * n + j], wj * Tpow * c->G[a * m + b],
                    values);
        if (iT < 0)
            continue;
        pGp = quadratic(c, v, j);
        for (a = 0; a < m; ++a) {
            add(h, iT, v->var[a * n + j], e * wj * Tpow / T * c->Gp[a], values);
            if (second)
                add(h, iT, v->var[a * n + j], e * wj * Tpow / T * c->Gp[a], second);
        }
        add(h, iT, iT, e * e * wj * Tpow / (T * T) * pGp, values);
        if (second)
            add(h, iT, iT, e * (e - 1) * wj * Tpow / (T * T) * pGp, second);
    }
    return POE_OK;
}

#define DERIVATIVE_COST(label, applies_fn, create_fn)                                          \
    {                                                                                          \
        .name = label, .applies = applies_fn, .create = create_fn, .destroy = destroy,         \
        .cost = cost, .curvature = OPT_CURVATURE_EXACT, .cost_hessian = cost_hessian           \
    }

const opt_term_ops poei_opt_velocity_cost =
    DERIVATIVE_COST("velocity cost", applies_velocity, create_velocity);
const opt_term_ops poei_opt_acceleration_cost =
    DERIVATIVE_COST("acceleration cost", applies_acceleration, create_acceleration);
const opt_term_ops poei_opt_jerk_cost = DERIVATIVE_COST("jerk cost", applies_jerk, create_jerk);
