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
 *     dqdd_p = -M_pp^-1 G_p,   dtau_a = G_a + M_ap dqdd_p. */
#include <math.h>
#include <string.h>
#include "dense.h"
#include "flight.h"
#include "node.h"

#define N POE_MAX_JOINTS

size_t poe_flight_work_size(int n, int nx)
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
        if (m->passive[j])
            s->slot[j] = s->np, s->p[s->np++] = j;
        else
            s->slot[j] = s->na, s->a[s->na++] = j;
}

/* One evaluation of F at time t and state z (and, with dz not NULL, of its
 * sensitivity dk = dF/dx given dz/dx); the full state goes to the optional
 * q, qd, qdd, tau. */
typedef struct stage_io {
    double *k, *dk;                 /* out: F (nz) and dF/dx (nz x nx) */
    poe_real *q, *qd, *qdd, *tau;   /* out (n each): the full state, may be NULL */
} stage_io;

static poe_status stage(const poe_flight *f, const split *sp, const poe_real *P, poe_real T,
                        double t, const double *z, const double *dz, stage_io *io)
{
    const poe_model *m = f->m;
    const int n = m->n, np = sp->np, na = sp->na, nx = f->nx, nz = 2 * np + 1;
    const int p = f->tr->basis.degree;
    poe_real B[3 * (POE_MAX_DEGREE + 1)], q[N], qd[N], qdd[N], tau[N], Mq[N * N];
    poe_real Dq[N * N], Dv[N * N];
    double Mpp[N * N], ap[N];
    int piv[N], first, i, j, r, c;
    poe_status st;
    const double s = t / T < 0 ? 0 : (t / T > 1 ? 1 : t / T);
    if ((st = poe_bspline_basis(&f->tr->basis, (poe_real)s, 2, &first, B)) != POE_OK)
        return st;
    poei_opt_node_state(P, n, p, first, B, T, q, qd, qdd);
    for (j = 0; j < n; ++j)
        if (m->passive[j]) {
            q[j] = (poe_real)z[sp->slot[j]];
            qd[j] = (poe_real)z[np + sp->slot[j]];
            qdd[j] = 0;
        }
    /* qdd_p from M_pp qdd_p = -tau_p(q, qd, (qdd_a, 0)) */
    if (np > 0) {
        if ((st = poe_rnea(m, f->d, q, qd, qdd, tau)) != POE_OK ||
            (st = poe_crba(m, f->d, q, Mq)) != POE_OK)
            return st;
        for (i = 0; i < np; ++i) {
            ap[i] = -tau[sp->p[i]];
            for (j = 0; j < np; ++j)
                Mpp[i * np + j] = Mq[sp->p[i] * n + sp->p[j]];
        }
        if ((st = poei_opt_lu(np, Mpp, piv)) != POE_OK)
            return st;
        poei_opt_lu_solve(np, Mpp, piv, ap, 1);
        for (i = 0; i < np; ++i)
            qdd[sp->p[i]] = (poe_real)ap[i];
    }
    if (io->dk) {
        if ((st = poe_rnea_derivatives_fext(m, f->d, q, qd, qdd, NULL, tau, Dq, Dv, Mq)) != POE_OK)
            return st;
    } else if ((st = poe_rnea(m, f->d, q, qd, qdd, tau)) != POE_OK) {
        return st;
    }
    for (i = 0; i < np; ++i) {
        io->k[i] = (double)qd[sp->p[i]];
        io->k[np + i] = (double)qdd[sp->p[i]];
    }
    io->k[2 * np] = 0;
    for (i = 0; i < na; ++i) {
        const double wt = (f->weight ? (double)f->weight[sp->a[i]] : 1) * (double)tau[sp->a[i]];
        io->k[2 * np] += wt * wt / 2;
    }
    if (io->q)
        for (j = 0; j < n; ++j)
            io->q[j] = q[j], io->qd[j] = qd[j], io->qdd[j] = qdd[j], io->tau[j] = tau[j];
    if (!io->dk)
        return POE_OK;
    {
        /* work: dq, dqd, dqdd (n x nx), then G (n x nx) */
        double *dq = f->work + (size_t)nz * nx * 7, *dqd = dq + (size_t)n * nx;
        double *dqdd = dqd + (size_t)n * nx, *G = dqdd + (size_t)n * nx;
        memset(dq, 0, sizeof(double) * (size_t)n * nx * 3);
        for (j = 0; j < n; ++j) {
            if (m->passive[j]) {
                memcpy(dq + (size_t)j * nx, dz + (size_t)sp->slot[j] * nx, sizeof(double) * nx);
                memcpy(dqd + (size_t)j * nx, dz + (size_t)(np + sp->slot[j]) * nx,
                       sizeof(double) * nx);
                continue;
            }
            for (r = 0; r <= p; ++r) {
                const int col = poe_trajectory_variable_index(f->tr, first + r, j);
                if (col < 0)
                    continue;
                dq[(size_t)j * nx + col] += (double)B[r];
                dqd[(size_t)j * nx + col] += (double)(B[p + 1 + r] / T);
                dqdd[(size_t)j * nx + col] += (double)(B[2 * (p + 1) + r] / (T * T));
            }
        }
        /* G = Dq dq + Dv dqd + M dqdd (dqdd is zero on the passive rows) */
        for (i = 0; i < n; ++i) {
            double *g = G + (size_t)i * nx;
            memset(g, 0, sizeof(double) * nx);
            for (j = 0; j < n; ++j) {
                const double a = (double)Dq[i * n + j], b = (double)Dv[i * n + j];
                const double mm = m->passive[j] ? 0 : (double)Mq[i * n + j];
                const double *x1 = dq + (size_t)j * nx, *x2 = dqd + (size_t)j * nx;
                const double *x3 = dqdd + (size_t)j * nx;
                for (c = 0; c < nx; ++c)
                    g[c] += a * x1[c] + b * x2[c] + mm * x3[c];
            }
        }
        /* dqdd_p = -M_pp^-1 G_p: into rows np.. of dk */
        for (i = 0; i < np; ++i) {
            double *row = io->dk + (size_t)(np + i) * nx;
            const double *g = G + (size_t)sp->p[i] * nx;
            for (c = 0; c < nx; ++c)
                row[c] = -g[c];
            memcpy(io->dk + (size_t)i * nx, dz + (size_t)(np + i) * nx, sizeof(double) * nx);
        }
        if (np > 0)
            poei_opt_lu_solve(np, Mpp, piv, io->dk + (size_t)np * nx, nx);
        /* dc = sum_a w_a^2 tau_a (G_a + M_ap dqdd_p) */
        {
            double *dc = io->dk + (size_t)(2 * np) * nx;
            memset(dc, 0, sizeof(double) * nx);
            for (i = 0; i < na; ++i) {
                const int a = sp->a[i];
                const double w = f->weight ? (double)f->weight[a] : 1;
                const double gw = w * w * (double)tau[a];
                const double *g = G + (size_t)a * nx;
                for (c = 0; c < nx; ++c)
                    dc[c] += gw * g[c];
                for (j = 0; j < np; ++j) {
                    const double coef = gw * (double)Mq[a * n + sp->p[j]];
                    const double *dp = io->dk + (size_t)(np + j) * nx;
                    for (c = 0; c < nx; ++c)
                        dc[c] += coef * dp[c];
                }
            }
        }
    }
    return POE_OK;
}

poe_status poe_flight_run(const poe_flight *f, const poe_real *P, poe_real T, poe_real *J,
                          poe_real *qT, double *dJ_dx, double *dqT_dx,
                          const poe_flight_samples *samples)
{
    const int n = f->m->n, nx = f->nx, grad = dJ_dx || dqT_dx;
    const double h = (double)T / f->steps;
    double z[2 * N + 1], zs[2 * N + 1], kk[4][2 * N + 1];
    double *S = f->work, *Zs = S + 0, *dK[4];
    split sp;
    stage_io io;
    poe_status st;
    int step, s, i, c, nz;
    static const double cin[4] = {0, 0.5, 0.5, 1}, wout[4] = {1, 2, 2, 1};
    split_joints(f->m, &sp);
    nz = 2 * sp.np + 1;
    Zs = S + (size_t)nz * nx;
    for (s = 0; s < 4; ++s)
        dK[s] = Zs + (size_t)nz * nx * (size_t)(s + 1);
    for (i = 0; i < sp.np; ++i) {
        z[i] = (double)f->q0[sp.p[i]];
        z[sp.np + i] = (double)f->qd0[sp.p[i]];
    }
    z[2 * sp.np] = 0;
    if (grad)
        memset(S, 0, sizeof(double) * (size_t)nz * nx);
    for (step = 0; step <= f->steps; ++step) {
        const double t0 = step * h;
        if (samples) { /* the state at the grid time (the first stage's) */
            const size_t o = (size_t)step * n;
            memset(&io, 0, sizeof io);
            io.k = kk[0];
            io.q = samples->q + o, io.qd = samples->qd + o;
            io.qdd = samples->qdd + o, io.tau = samples->tau + o;
            if ((st = stage(f, &sp, P, T, t0, z, NULL, &io)) != POE_OK)
                return st;
        }
        if (step == f->steps)
            break;
        for (s = 0; s < 4; ++s) { /* z_s = z + c_s h k_{s-1} */
            for (i = 0; i < nz; ++i)
                zs[i] = z[i] + (s ? cin[s] * h * kk[s - 1][i] : 0);
            if (grad)
                for (i = 0; i < nz * nx; ++i)
                    Zs[i] = S[i] + (s ? cin[s] * h * dK[s - 1][i] : 0);
            memset(&io, 0, sizeof io);
            io.k = kk[s];
            io.dk = grad ? dK[s] : NULL;
            if ((st = stage(f, &sp, P, T, t0 + cin[s] * h, zs, grad ? Zs : NULL, &io)) != POE_OK)
                return st;
        }
        for (i = 0; i < nz; ++i)
            z[i] += h / 6 * (kk[0][i] + 2 * kk[1][i] + 2 * kk[2][i] + kk[3][i]);
        if (grad)
            for (i = 0; i < nz * nx; ++i) {
                double sum = 0;
                for (s = 0; s < 4; ++s)
                    sum += wout[s] * dK[s][i];
                S[i] += h / 6 * sum;
            }
    }
    *J = (poe_real)z[2 * sp.np];
    for (i = 0; i < n; ++i)
        qT[i] = f->m->passive[i] ? (poe_real)z[sp.slot[i]]
                                 : P[(f->tr->basis.m - 1) * n + i];
    if (dJ_dx)
        memcpy(dJ_dx, S + (size_t)(2 * sp.np) * nx, sizeof(double) * nx);
    if (dqT_dx)
        for (i = 0; i < n; ++i) {
            double *row = dqT_dx + (size_t)i * nx;
            if (f->m->passive[i]) {
                memcpy(row, S + (size_t)sp.slot[i] * nx, sizeof(double) * nx);
            } else {
                const int col = poe_trajectory_variable_index(f->tr, f->tr->basis.m - 1, i);
                for (c = 0; c < nx; ++c)
                    row[c] = 0;
                if (col >= 0)
                    row[col] = 1;
            }
        }
    return isfinite(*J) ? POE_OK : POE_ERR_NONFINITE;
}
