/* The torques at a node of a B-spline path and their derivatives (node.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "loop_wrench.h"
#include "mimic.h"
#include "node.h"

#define N POE_MAX_JOINTS

void poei_opt_node_state(const poe_real *P, int n, int p, int first, const poe_real *B,
                         poe_real T, poe_real *q, poe_real *qd, poe_real *qdd)
{
    int j, r;
    for (j = 0; j < n; ++j) {
        poe_real s0 = 0, s1 = 0, s2 = 0;
        for (r = 0; r <= p; ++r) {
            const poe_real x = P[(first + r) * n + j];
            s0 += B[r] * x;
            s1 += B[p + 1 + r] * x;
            s2 += B[2 * (p + 1) + r] * x;
        }
        q[j] = s0;
        qd[j] = s1 / T;
        qdd[j] = s2 / (T * T);
    }
}

poe_status poei_opt_node_torque(const opt_view *v, const poe_real *q, const poe_real *qd,
                                const poe_real *qdd, poe_real *tau, poe_real *w)
{
    poe_status st = poe_rnea(v->model, v->d, q, qd, qdd, tau);
    if (st == POE_OK && v->cfg->actuators)
        st = poe_actuator_torque(v->cfg->actuators, v->model->n, qd, qdd, tau);
    if (st == POE_OK)
        poei_opt_mimic_torque(&v->pb->mimic, tau);
    if (st != POE_OK || !v->wrench)
        return st;
    return poei_opt_loop_wrench_solve(v->wrench, v->model, v->d, q, tau, w);
}

poe_status poei_opt_node_init(opt_node *nd, const opt_view *v)
{
    const int n = v->model->n, nc = (v->tr->basis.degree + 1) * n + 2; /* T and m free */
    memset(nd, 0, sizeof *nd);
    nd->n = n;
    nd->p = v->tr->basis.degree;
    nd->dq = malloc(sizeof(poe_real) * (size_t)(n * n));
    nd->dqd = malloc(sizeof(poe_real) * (size_t)(n * n));
    nd->dqdd = malloc(sizeof(poe_real) * (size_t)(n * n));
    nd->K = malloc(sizeof(double) * (size_t)(9 * n * n));
    nd->KY = malloc(sizeof(double) * (size_t)(3 * n * nc));
    nd->Y = malloc(sizeof(double) * (size_t)(nc * nc));
    if (!nd->dq || !nd->dqd || !nd->dqdd || !nd->K || !nd->KY || !nd->Y)
        return POE_ERR_SIZE;
    return POE_OK;
}

void poei_opt_node_free(opt_node *nd)
{
    free(nd->dq);
    free(nd->dqd);
    free(nd->dqdd);
    free(nd->K);
    free(nd->KY);
    free(nd->Y);
}

/* The tree's torques (RNEA and the drive terms) and their derivatives. */
static poe_status linearize_tree(opt_node *nd, const opt_view *v, const poe_real *q,
                                 const poe_real *qd, const poe_real *qdd, poe_real *tau)
{
    const poe_actuators *act = v->cfg->actuators;
    const int n = nd->n;
    poe_real a1[N], a2[N];
    poe_status st;
    int j;
    if ((st = poe_rnea_linearize(v->model, v->d, q, qd, qdd, v->cfg->fext, tau)) != POE_OK ||
        (st = poe_rnea_linearization_matrices(v->model, v->d, nd->dq, nd->dqd, nd->dqdd)) !=
            POE_OK)
        return st;
    /* the drive terms: diagonal in qd and qdd */
    if (act && ((tau && (st = poe_actuator_torque(act, n, qd, qdd, tau)) != POE_OK) ||
                (st = poe_actuator_derivatives(act, n, qd, a1, a2)) != POE_OK))
        return st;
    for (j = 0; act && j < n; ++j) {
        nd->dqd[j * n + j] += a1[j];
        nd->dqdd[j * n + j] += a2[j];
    }
    /* the independent joints' (mimic.h) */
    if (tau)
        poei_opt_mimic_torque(&v->pb->mimic, tau);
    poei_opt_mimic_rows_of(&v->pb->mimic, n, nd->dq);
    poei_opt_mimic_rows_of(&v->pb->mimic, n, nd->dqd);
    poei_opt_mimic_rows_of(&v->pb->mimic, n, nd->dqdd);
    return POE_OK;
}

poe_status poei_opt_node_linearize(opt_node *nd, const opt_view *v, const poe_real *q,
                                   const poe_real *qd, const poe_real *qdd, poe_real *tau)
{
    poe_real t0[N], *out = tau ? tau : t0;
    poe_status st;
    if (!v->wrench)
        return linearize_tree(nd, v, q, qd, qdd, tau);
    /* the loops: the cut wrenches at the tree's torques, then the total derivatives */
    if ((st = linearize_tree(nd, v, q, qd, qdd, out)) != POE_OK ||
        (st = poei_opt_loop_wrench_solve(v->wrench, v->model, v->d, q, out, NULL)) != POE_OK)
        return st;
    return poei_opt_loop_wrench_linearize(v->wrench, v->model, v->d, q, nd->dq, nd->dqd,
                                          nd->dqdd);
}

poe_status poei_opt_node_mass_torque(const opt_view *v, const poe_real *q, const poe_real *qd,
                                     const poe_real *qdd, poe_real *tau_m)
{
    const poe_status st = poe_rnea(v->cfg->dmodel, v->d, q, qd, qdd, tau_m);
    if (st == POE_OK)
        poei_opt_mimic_torque(&v->pb->mimic, tau_m);
    if (st == POE_OK && v->wrench)
        poei_opt_loop_wrench_project(v->wrench, tau_m);
    return st;
}

/* out = g^T dtau/dy (3n values: the q, qd, qdd parts) at y for the model
 * (the drive terms too when drives is set). */
static poe_status vjp(const opt_view *v, const poe_model *model, const poe_real *q,
                      const poe_real *qd, const poe_real *qdd, const poe_real *g, int drives,
                      poe_real *out)
{
    const int n = model->n;
    poe_real a1[N], a2[N];
    poe_status st;
    int j;
    if ((st = poe_rnea_vjp(model, v->d, q, qd, qdd, v->cfg->fext, g, NULL, out, out + n,
                           out + 2 * n)) != POE_OK)
        return st;
    if (drives && v->cfg->actuators) {
        if ((st = poe_actuator_derivatives(v->cfg->actuators, n, qd, a1, a2)) != POE_OK)
            return st;
        for (j = 0; j < n; ++j) {
            out[n + j] += g[j] * a1[j];
            out[2 * n + j] += g[j] * a2[j];
        }
    }
    return POE_OK;
}

/* nd->K = d2phi/dy2 (symmetric), and v0 = g^T dtau/dy at y from the
 * node's matrices: the columns q_l, qd_l by forward differences of the
 * product (gt^T dtau_tree/dy, gt = C g the tree's weights, mimic.h), the
 * (q, qd) block averaged with its transpose, the qdd columns from the qdd
 * rows, d2phi/dqdd2 = 0. */
static poe_status second_derivatives(opt_node *nd, const opt_view *v, const poe_real *q,
                                     const poe_real *qd, const poe_real *qdd,
                                     const poe_real *g, const poe_real *gt, poe_real *v0)
{
    const int n = nd->n, n3 = 3 * n;
    poe_real v1[3 * N], y[2][N];
    double *K = nd->K;
    poe_status st;
    int a, b, j, l, dir;
    for (l = 0; l < n; ++l) {
        poe_real s0 = 0, s1 = 0, s2 = 0;
        for (j = 0; j < n; ++j) {
            s0 += g[j] * nd->dq[j * n + l];
            s1 += g[j] * nd->dqd[j * n + l];
            s2 += g[j] * nd->dqdd[j * n + l];
        }
        v0[l] = s0;
        v0[n + l] = s1;
        v0[2 * n + l] = s2;
    }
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
        if ((st = vjp(v, v->model, y[0], y[1], qdd, gt, 1, v1)) != POE_OK)
            return st;
        for (a = 0; a < n3; ++a)
            K[a * n3 + dir] = (double)(v1[a] - v0[a]) / (double)hh;
    }
    for (a = 0; a < 2 * n; ++a)
        for (b = 0; b < a; ++b)
            K[a * n3 + b] = K[b * n3 + a] = (K[a * n3 + b] + K[b * n3 + a]) / 2;
    for (a = 2 * n; a < n3; ++a)
        for (b = 0; b < 2 * n; ++b)
            K[b * n3 + a] = K[a * n3 + b];
    return POE_OK;
}

/* nd->Y = y_z^T K y_z through KY = K y_z: column (r, l) of y_z is
 * B_r e_q_l + B'_r e_qd_l + B''_r e_qdd_l, its T column (0, dqd/dT, dqdd/dT)
 * = (0, -qd / T, -2 qdd / T). */
static void chain_rule(opt_node *nd, const opt_view *v, const poe_real *B, const double *yT1,
                       const double *yT2)
{
    const int n = nd->n, p = nd->p, nc = poei_opt_local_columns(v), np = (p + 1) * n, n3 = 3 * n;
    double b0[POE_MAX_DEGREE + 1], b1[POE_MAX_DEGREE + 1], b2[POE_MAX_DEGREE + 1];
    const double *K = nd->K;
    double *KY = nd->KY, *Y = nd->Y;
    int a, b, l, r;
    for (r = 0; r <= p; ++r) {
        b0[r] = (double)B[r];
        b1[r] = (double)B[p + 1 + r];
        b2[r] = (double)B[2 * (p + 1) + r];
    }
    for (a = 0; a < n3; ++a) {
        const double *restrict Ka = K + a * n3;
        double *restrict row = KY + a * nc;
        for (r = 0; r <= p; ++r)
            for (l = 0; l < n; ++l)
                row[r * n + l] = Ka[l] * b0[r] + Ka[n + l] * b1[r] + Ka[2 * n + l] * b2[r];
        for (b = np; b < nc; ++b)
            row[b] = 0;
        if (v->ixT >= 0)
            for (l = 0; l < n; ++l)
                row[np] += Ka[n + l] * yT1[l] + Ka[2 * n + l] * yT2[l];
    }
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
    if (v->ixT >= 0)
        for (l = 0; l < n; ++l) {
            const double *restrict k1 = KY + (n + l) * nc, *restrict k2 = KY + (2 * n + l) * nc;
            double *restrict row = Y + np * nc;
            for (b = 0; b < nc; ++b)
                row[b] += yT1[l] * k1[b] + yT2[l] * k2[b];
        }
}

/* Adds the curvature of the time scaling, sum_i dphi/dy_i d2y_i/dz2 (v0 =
 * dphi/dy), to the T row and column of nd->Y. */
static void time_scaling(opt_node *nd, const opt_view *v, const poe_real *B, const poe_real *qd,
                         const poe_real *qdd, const poe_real *v0)
{
    const int n = nd->n, p = nd->p, nc = poei_opt_local_columns(v), np = (p + 1) * n;
    const double T = (double)v->T;
    double *Y = nd->Y, tt = 0;
    int l, r;
    for (r = 0; r <= p; ++r)
        for (l = 0; l < n; ++l) {
            const double e = -((double)v0[n + l] * (double)B[p + 1 + r] +
                               2 * (double)v0[2 * n + l] * (double)B[2 * (p + 1) + r]) / T;
            Y[(r * n + l) * nc + np] += e;
            Y[np * nc + r * n + l] += e;
        }
    for (l = 0; l < n; ++l)
        tt += (2 * (double)v0[n + l] * (double)qd[l] + 6 * (double)v0[2 * n + l] * (double)qdd[l]) /
              (T * T);
    Y[np * nc + np] += tt;
}

/* The mass row and column of nd->Y: (gt^T dtau_unit/dy) y_z, gt the tree's weights. */
static poe_status mass_row(opt_node *nd, const opt_view *v, const poe_real *B, const poe_real *q,
                           const poe_real *qd, const poe_real *qdd, const poe_real *g)
{
    const int n = nd->n, p = nd->p, nc = poei_opt_local_columns(v), np = (p + 1) * n, im = nc - 1;
    const double T = (double)v->T;
    poe_real um[3 * N];
    double *Y = nd->Y;
    poe_status st;
    int l, r;
    if ((st = vjp(v, v->cfg->dmodel, q, qd, qdd, g, 0, um)) != POE_OK)
        return st;
    for (r = 0; r <= p; ++r)
        for (l = 0; l < n; ++l) {
            const double e = (double)(um[l] * B[r] + um[n + l] * B[p + 1 + r] +
                                      um[2 * n + l] * B[2 * (p + 1) + r]);
            Y[im * nc + r * n + l] = Y[(r * n + l) * nc + im] = e;
        }
    if (v->ixT >= 0) {
        double e = 0;
        for (l = 0; l < n; ++l)
            e -= (double)(um[n + l] * qd[l] + 2 * um[2 * n + l] * qdd[l]) / T;
        Y[im * nc + np] = Y[np * nc + im] = e;
    }
    Y[im * nc + im] = 0;
    return POE_OK;
}

poe_status poei_opt_node_curvature(opt_node *nd, const opt_view *v, const poe_real *B,
                                   const poe_real *q, const poe_real *qd, const poe_real *qdd,
                                   const poe_real *g)
{
    const int n = nd->n;
    const double T = (double)v->T;
    poe_real v0[3 * N], gt[N];
    double yT1[N] = {0}, yT2[N] = {0}; /* y_z's T column: dqd/dT, dqdd/dT */
    poe_status st;
    int l;
    if (v->wrench) /* the cut wrenches' second derivatives are not computed */
        return POE_ERR_ARGUMENT;
    poei_opt_mimic_weights(&v->pb->mimic, n, g, gt);
    if ((st = second_derivatives(nd, v, q, qd, qdd, g, gt, v0)) != POE_OK)
        return st;
    for (l = 0; l < n; ++l) {
        yT1[l] = -(double)qd[l] / T;
        yT2[l] = -2 * (double)qdd[l] / T;
    }
    chain_rule(nd, v, B, yT1, yT2);
    if (v->ixT >= 0)
        time_scaling(nd, v, B, qd, qdd, v0);
    if (v->ixm >= 0)
        return mass_row(nd, v, B, q, qd, qdd, gt);
    return POE_OK;
}
