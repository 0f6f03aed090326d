/* The effort integral and its gradient by Gauss-Legendre quadrature. */
#include "poe/effort.h"
#include "poe/rnea.h"
#include "internal.h"

#define P1 (POE_MAX_DEGREE + 1)

static poe_status check_args(const poe_model *m, const poe_data *d, const poe_bspline *b,
                             const poe_real *P, poe_real T, const poe_effort_config *cfg,
                             const poe_effort_value *out)
{
    poe_status st;
    if (!b || !P || !cfg || !out)
        return POE_ERR_NULL;
    if ((st = poei_check_model(m, d)) != POE_OK)
        return st;
    if ((st = poe_bspline_check(b)) != POE_OK)
        return st;
    if (cfg->points < 1 || cfg->points > POE_MAX_GAUSS_POINTS)
        return POE_ERR_SIZE;
    if (!isfinite(T) || !poei_all_finite(P, b->m * m->n) ||
        (cfg->weight && !poei_all_finite(cfg->weight, m->n)) ||
        (cfg->fext && !poei_all_finite(cfg->fext, 6 * m->n)))
        return POE_ERR_NONFINITE;
    if (cfg->dmodel && (st = poei_check_topology(cfg->dmodel)) != POE_OK)
        return st;
    if (cfg->dmodel && cfg->dmodel->n != m->n)
        return POE_ERR_SIZE;
    return T > 0 ? POE_OK : POE_ERR_ARGUMENT;
}

/* On a knot span the p + 1 nonzero basis functions are polynomials of
 * degree p. C receives their Taylor coefficients at um in the span,
 * C[k (p + 1) + r] = B_r^(k)(um) / k!, for k = 0..p. */
static void span_taylor(const poe_bspline *b, int span, poe_real um, poe_real *C)
{
    const int p = b->degree;
    poe_real f = 1;
    int k, r;
    poei_bspline_span_ders(b, span, um, p, C);
    for (k = 2; k <= p; ++k) {
        f *= (poe_real)k;
        for (r = 0; r <= p; ++r)
            C[k * (p + 1) + r] /= f;
    }
}

/* The basis functions at um + x and their first two derivatives, times f1
 * and f2, from the Taylor coefficients C at um, by Horner's rule. */
static void basis_at(const poe_real *C, int p, poe_real x, poe_real f1, poe_real f2,
                     poe_real *B)
{
    int k, r;
    for (r = 0; r <= p; ++r) {
        poe_real b0 = C[p * (p + 1) + r], b1 = 0, b2 = 0; /* value, slope, half curvature */
        for (k = p - 1; k >= 0; --k) {
            b2 = b2 * x + b1;
            b1 = b1 * x + b0;
            b0 = b0 * x + C[k * (p + 1) + r];
        }
        B[r] = b0;
        B[p + 1 + r] = f1 * b1;
        B[2 * (p + 1) + r] = 2 * f2 * b2;
    }
}

/* Adds c * (gq B0 + gqd B1 + gqdd B2) to the rows first..first+p of G. */
static void add_basis_gradient(int n, int p, int first, const poe_real *B, poe_real c,
                               const poe_real *gq, const poe_real *gqd, const poe_real *gqdd,
                               poe_real *G)
{
    int r, j;
    for (r = 0; r <= p; ++r) {
        const poe_real b0 = c * B[r], b1 = c * B[p + 1 + r], b2 = c * B[2 * (p + 1) + r];
        poe_real *row = G + (first + r) * n;
        for (j = 0; j < n; ++j)
            row[j] += gq[j] * b0 + gqd[j] * b1 + gqdd[j] * b2;
    }
}

/* One quadrature node: its basis (derivatives in t), velocities, the
 * derivatives of the drive terms (NULL: none), dtau/dparam, and the
 * quadrature weight times dt/du. */
typedef struct node {
    int n, p, first;
    const poe_real *B, *qd, *qdd, *act_dqd, *act_dqdd, *tau_param;
    poe_real c;
} node;

/* The partial sums of one quadratic form over the nodes. */
typedef struct form {
    poe_real value, rate_T, rate_param;
} form;

/* Adds one node's share of a quadratic form 1/2 g^T tau, g = (weights) tau:
 * to its value, and, when G is not NULL, to its P gradient G and to the
 * integrands of its T and parameter derivatives (d holds the node's
 * linearization). */
static void add_form(const poe_model *m, poe_data *d, const node *nd, const poe_real *g,
                     const poe_real *tau, poe_real *G, form *f)
{
    poe_real gq[POE_MAX_JOINTS], gqd[POE_MAX_JOINTS], gqdd[POE_MAX_JOINTS], e = 0, dedT = 0;
    int j;
    for (j = 0; j < nd->n; ++j)
        e += g[j] * tau[j] / 2;
    f->value += nd->c * e;
    if (!G)
        return;
    poei_rnea_vjp_core(m, d, g, gq, gqd, gqdd);
    if (nd->act_dqd)
        for (j = 0; j < nd->n; ++j) { /* the drive terms are diagonal */
            gqd[j] += g[j] * nd->act_dqd[j];
            gqdd[j] += g[j] * nd->act_dqdd[j];
        }
    add_basis_gradient(nd->n, nd->p, nd->first, nd->B, nd->c, gq, gqd, gqdd, G);
    /* at fixed s: dqd/dT = -qd/T, dqdd/dT = -2 qdd/T; dt = T ds */
    for (j = 0; j < nd->n; ++j)
        dedT -= gqd[j] * nd->qd[j] + 2 * gqdd[j] * nd->qdd[j];
    f->rate_T += nd->c * (e + dedT); /* the caller divides by T */
    if (nd->tau_param)
        for (j = 0; j < nd->n; ++j)
            f->rate_param += nd->c * g[j] * nd->tau_param[j];
}

poe_status poe_effort(const poe_model *m, poe_data *d, const poe_bspline *b, const poe_real *P,
                      poe_real T, const poe_effort_config *cfg, poe_effort_value *out,
                      poe_real *dJ_dP, poe_real *dJp_dP)
{
    const poe_real *gx, *gw;
    poe_real C[P1 * P1], B[3 * P1], q[POE_MAX_JOINTS], qd[POE_MAX_JOINTS], qdd[POE_MAX_JOINTS];
    poe_real tau[POE_MAX_JOINTS], g[POE_MAX_JOINTS], gp[POE_MAX_JOINTS];
    poe_real act_dqd[POE_MAX_JOINTS], act_dqdd[POE_MAX_JOINTS], tau_param[POE_MAX_JOINTS];
    poe_real L;
    form fa = {0, 0, 0}, fp = {0, 0, 0};
    const int grad = dJ_dP || dJp_dP;
    int n, p, span, k, j, r, has_passive = 0;
    poe_status st;
    if ((st = check_args(m, d, b, P, T, cfg, out)) != POE_OK)
        return st;
    n = m->n;
    p = b->degree;
    poe_gauss_legendre(cfg->points, &gx, &gw);
    for (j = 0; j < n; ++j)
        has_passive |= m->passive[j];
    for (k = 0; k < b->m * n; ++k) {
        if (dJ_dP)
            dJ_dP[k] = 0;
        if (dJp_dP)
            dJp_dP[k] = 0;
    }
    L = b->knots[b->m] - b->knots[p];
    for (span = p; span < b->m; ++span) {
        const poe_real u0 = b->knots[span], u1 = b->knots[span + 1];
        const int first = span - p;
        if (!(u1 > u0))
            continue;
        span_taylor(b, span, (u0 + u1) / 2, C);
        for (k = 0; k < cfg->points; ++k) {
            /* node u = (u0 + u1) / 2 + x in the span; t = T (u - u_start) / L,
             * so dt = (T / L) du, d/dt = (L / T) d/du */
            const poe_real x = (u1 - u0) / 2 * gx[k];
            const poe_real c = (u1 - u0) / 2 * gw[k] * T / L, f1 = L / T, f2 = f1 * f1;
            const node nd = {n, p, first, B, qd, qdd, cfg->actuators ? act_dqd : NULL, act_dqdd,
                             cfg->dmodel ? tau_param : NULL, c};
            basis_at(C, p, x, f1, f2, B);
            for (j = 0; j < n; ++j) {
                poe_real s0 = 0, s1 = 0, s2 = 0;
                for (r = 0; r <= p; ++r) {
                    const poe_real x = P[(first + r) * n + j];
                    s0 += B[r] * x;
                    s1 += B[p + 1 + r] * x;
                    s2 += B[2 * (p + 1) + r] * x;
                }
                q[j] = s0;
                qd[j] = s1;
                qdd[j] = s2;
            }
            /* unchecked: the arguments were checked above, and a non-finite
             * tau shows in J */
            if (grad)
                poei_rnea_linearize_core(m, d, q, qd, qdd, cfg->fext, tau);
            else if ((st = poe_rnea_fext(m, d, q, qd, qdd, cfg->fext, tau)) != POE_OK)
                return st;
            if (cfg->actuators &&
                ((st = poe_actuator_torque(cfg->actuators, n, qd, qdd, tau)) != POE_OK ||
                 (grad && (st = poe_actuator_derivatives(cfg->actuators, n, qd, act_dqd,
                                                         act_dqdd)) != POE_OK)))
                return st;
            /* dtau/dparam: RNEA of the derivative model (leaves the
             * linearization in d alone: RNEA writes only link-frame fields) */
            if (grad && cfg->dmodel &&
                (st = poe_rnea(cfg->dmodel, d, q, qd, qdd, tau_param)) != POE_OK)
                return st;
            for (j = 0; j < n; ++j) {
                const poe_real w = cfg->weight ? cfg->weight[j] : 1;
                g[j] = m->passive[j] ? 0 : w * w * tau[j];
                gp[j] = m->passive[j] ? tau[j] : 0;
            }
            add_form(m, d, &nd, g, tau, dJ_dP, &fa);
            if (has_passive)
                add_form(m, d, &nd, gp, tau, dJp_dP, &fp);
        }
    }
    out->J = fa.value;
    out->dJ_dT = fa.rate_T / T;
    out->dJ_dparam = fa.rate_param;
    out->Jp = fp.value;
    out->dJp_dT = fp.rate_T / T;
    out->dJp_dparam = fp.rate_param;
    return isfinite(out->J) && isfinite(out->Jp) && isfinite(out->dJ_dT) &&
                   isfinite(out->dJp_dT) && isfinite(out->dJ_dparam) &&
                   (!dJ_dP || poei_all_finite(dJ_dP, b->m * n)) &&
                   (!dJp_dP || poei_all_finite(dJp_dP, b->m * n))
               ? POE_OK
               : POE_ERR_NONFINITE;
}
