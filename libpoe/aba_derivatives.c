/* Derivatives of forward dynamics, by the route Pinocchio's
 * computeABADerivatives takes (Carpentier & Mansard, "Analytical
 * derivatives of rigid body dynamics algorithms", RSS 2018): inverse
 * dynamics undoes forward dynamics, RNEA(q, qd, qdd(q, qd, tau)) = tau for
 * all (q, qd, tau), so differentiating both sides gives
 *   dqdd/dq = -M^-1 dtau/dq,  dqdd/dqd = -M^-1 dtau/dqd,  dqdd/dtau = M^-1,
 * with the derivatives of RNEA (rnea_derivatives.c) at the accelerations
 * qdd. Those come from the same linearization: RNEA is affine in qdd,
 * tau = M qdd + b, so one linearization at qdd = 0 gives b and, from its
 * composite inertias, M; then qdd = M^-1 (tau - b), and the linearization
 * moves to qdd (poei_rnea_linearization_add_qdd) for the matrices.
 *
 * M^-1 is applied through M = L^T L factored in the sparsity of the tree
 * (Featherstone, "Rigid Body Dynamics Algorithms", 6.5): eliminating the
 * joints from the leaves to the base, L_ij is nonzero only for j = i or an
 * ancestor of i, without fill-in, so that M^-1 X costs O(n d) row
 * operations on X for a tree of depth d, each over the columns of one
 * subtree of the base. */
#include "poe/aba_derivatives.h"
#include "poe/rnea_derivatives.h"
#include "internal.h"
#include "lie.h"

/* The lower triangle of M, entries (i, j) with j = i or an ancestor of i,
 * from the composites of a linearization: M_ij = s_j . Ic_i s_i. */
static void mass_matrix(const poe_model *m, const poe_data *d, poe_real *M)
{
    const int n = m->n;
    int i, j;
    for (i = 0; i < n; ++i) {
        poe_real beta[6];
        inertia_apply(&d->Ic[i], d->s[i], beta);
        for (j = i; j >= 0; j = m->parent[j])
            M[i * n + j] = v6_dot(beta, d->s[j]);
    }
}

/* H = L^T L in place: H (n x n, row-major) receives L in the entries
 * (i, j), j = i or an ancestor of i, of its lower triangle (Featherstone's
 * table 6.3). A pivot not above POEI_TOL_SINGULAR times its diagonal entry
 * of H is rounding noise (as in poe_cholesky). */
static poe_status ltl_factor(const poe_model *m, poe_real *H)
{
    const int n = m->n;
    const poe_real tol = POEI_TOL_SINGULAR(n);
    poe_real diag[POE_MAX_JOINTS];
    int i, j, k;
    for (k = 0; k < n; ++k)
        diag[k] = H[k * n + k];
    for (k = n - 1; k >= 0; --k) {
        const poe_real pivot = H[k * n + k];
        poe_real Lkk;
        if (!(pivot > tol * diag[k]) || !(pivot > 0))
            return isfinite(pivot) ? POE_ERR_SINGULAR : POE_ERR_NONFINITE;
        Lkk = SQRT(pivot);
        H[k * n + k] = Lkk;
        for (i = m->parent[k]; i >= 0; i = m->parent[i])
            H[k * n + i] /= Lkk;
        for (i = m->parent[k]; i >= 0; i = m->parent[i])
            for (j = i; j >= 0; j = m->parent[j])
                H[i * n + j] -= H[k * n + i] * H[k * n + j];
    }
    return POE_OK;
}

/* x -= l y over the entries a..b (rows of one matrix: they do not
 * overlap); the same for x2 and y2, rows of a second matrix, if x2 is not
 * NULL (one loop over both: the rows are short, a subtree's span). */
static void row_axpy(int a, int b, poe_real l, const poe_real *restrict y, poe_real *restrict x,
                     const poe_real *restrict y2, poe_real *restrict x2)
{
    int k;
    if (x2)
        for (k = a; k <= b; ++k) {
            x[k] -= l * y[k];
            x2[k] -= l * y2[k];
        }
    else
        for (k = a; k <= b; ++k)
            x[k] -= l * y[k];
}

/* x *= r over the entries a..b, and x2 if not NULL. */
static void row_scale(int a, int b, poe_real r, poe_real *restrict x, poe_real *restrict x2)
{
    int k;
    if (x2)
        for (k = a; k <= b; ++k) {
            x[k] *= r;
            x2[k] *= r;
        }
    else
        for (k = a; k <= b; ++k)
            x[k] *= r;
}

/* The spans of columns that the solves below visit: root[k], the root of
 * k's subtree, and last[k], the largest index in k's subtree, which lies
 * between k and last[k]; a fixed base decouples the subtrees of its
 * children (M, dtau/dx and M^-1 are block diagonal), so that a row of k is
 * zero outside root[k]..last[root[k]]. */
static void subtree_spans(const poe_model *m, int *root, int *last)
{
    int k;
    for (k = 0; k < m->n; ++k) {
        root[k] = m->parent[k] < 0 ? k : root[m->parent[k]];
        last[k] = k;
    }
    for (k = m->n - 1; k > 0; --k)
        if (m->parent[k] >= 0 && last[k] > last[m->parent[k]])
            last[m->parent[k]] = last[k];
}

/* X = sign M^-1 X in place for M = L^T L (L from ltl_factor), X n x n with
 * the tree's pattern: its row k nonzero in the columns of k's ancestors
 * and subtree at most (dtau/dq, dtau/dqd), or, if identity, X = 1. L^T Z =
 * X from the leaves to the base, then L X = Z from the base to the leaves,
 * as operations on rows. The row of k in Z keeps the pattern of X (a
 * descendant adds its own, within it), so that the first pass visits the
 * columns root[k]..last[k] (identity: k..last[k]); the second fills the
 * block root[k]..last[root[k]], or for X = 1, whose M^-1 is symmetric, its
 * part k..last[root[k]] right of the diagonal (which needs only the same
 * part of the ancestors' rows). The first pass leaves sign Z (its row of
 * k scaled by sign / L_kk, the rows it updates by the same sign), which
 * the second, linear, turns into sign X. X2, if not NULL, is a second X
 * of the same pattern, solved in the same pass. */
static void ltl_solve(const poe_model *m, const poe_real *L, const int *root, const int *last,
                      int identity, poe_real sign, poe_real *X, poe_real *X2)
{
    const int n = m->n;
    int i, k;
    for (k = n - 1; k >= 0; --k) {
        const int a = identity ? k : root[k], b = last[k];
        poe_real *xk = X + k * n, *x2k = X2 ? X2 + k * n : NULL;
        row_scale(a, b, sign / L[k * n + k], xk, x2k);
        for (i = m->parent[k]; i >= 0; i = m->parent[i])
            row_axpy(a, b, sign * L[k * n + i], xk, X + i * n, x2k, X2 ? X2 + i * n : NULL);
    }
    for (k = 0; k < n; ++k) {
        const int a = identity ? k : root[k], b = last[root[k]];
        poe_real *xk = X + k * n, *x2k = X2 ? X2 + k * n : NULL;
        for (i = m->parent[k]; i >= 0; i = m->parent[i])
            row_axpy(a, b, L[k * n + i], X + i * n, xk, X2 ? X2 + i * n : NULL, x2k);
        row_scale(a, b, 1 / L[k * n + k], xk, x2k);
    }
}

/* x = M^-1 x for a vector x. */
static void ltl_solve_vector(const poe_model *m, const poe_real *L, poe_real *x)
{
    const int n = m->n;
    int i, k;
    for (k = n - 1; k >= 0; --k) {
        x[k] /= L[k * n + k];
        for (i = m->parent[k]; i >= 0; i = m->parent[i])
            x[i] -= L[k * n + i] * x[k];
    }
    for (k = 0; k < n; ++k) {
        for (i = m->parent[k]; i >= 0; i = m->parent[i])
            x[k] -= L[k * n + i] * x[i];
        x[k] /= L[k * n + k];
    }
}

poe_status poe_aba_derivatives_fext(const poe_model *m, poe_data *d, const poe_real *q,
                                    const poe_real *qd, const poe_real *tau,
                                    const poe_real *fext, poe_real *qdd, poe_real *dqdd_dq,
                                    poe_real *dqdd_dqd, poe_real *Minv)
{
    const poe_real zero[POE_MAX_JOINTS] = {0};
    poe_real a[POE_MAX_JOINTS];
    int root[POE_MAX_JOINTS] = {0}, last[POE_MAX_JOINTS] = {0}; /* subtree_spans fills them */
    poe_status st;
    int i, k, n;
    if (!dqdd_dq || !dqdd_dqd || !Minv)
        return POE_ERR_NULL;
    if ((st = poei_check_dynamics(m, d, q, qd, tau, fext, tau)) != POE_OK ||
        (st = poe_rnea_linearize(m, d, q, qd, zero, fext, a)) != POE_OK)
        return st;
    n = m->n;
    mass_matrix(m, d, d->Mq);
    if ((st = ltl_factor(m, d->Mq)) != POE_OK)
        return st;
    for (i = 0; i < n; ++i) /* qdd = M^-1 (tau - b), b = RNEA(q, qd, 0) */
        a[i] = tau[i] - a[i];
    ltl_solve_vector(m, d->Mq, a);
    if (!poei_all_finite(a, n))
        return POE_ERR_NONFINITE;
    poei_rnea_linearization_add_qdd(m, d, a);
    /* Minv receives M, then the identity */
    if (!poei_rnea_matrices(m, d, dqdd_dq, dqdd_dqd, Minv))
        return POE_ERR_NONFINITE;
    for (i = 0; i < n * n; ++i)
        Minv[i] = 0;
    for (i = 0; i < n; ++i)
        Minv[i * n + i] = 1;
    subtree_spans(m, root, last);
    ltl_solve(m, d->Mq, root, last, 0, -1, dqdd_dq, dqdd_dqd);
    ltl_solve(m, d->Mq, root, last, 1, 1, Minv, NULL);
    for (i = 0; i < n; ++i) /* the lower triangle of M^-1 from its upper */
        for (k = 0; k < i; ++k)
            Minv[i * n + k] = Minv[k * n + i];
    if (qdd)
        for (i = 0; i < n; ++i)
            qdd[i] = a[i];
    return poei_all_finite(dqdd_dq, n * n) && poei_all_finite(dqdd_dqd, n * n) &&
                   poei_all_finite(Minv, n * n)
               ? POE_OK
               : POE_ERR_NONFINITE;
}

poe_status poe_aba_derivatives(const poe_model *m, poe_data *d, const poe_real *q,
                               const poe_real *qd, const poe_real *tau, poe_real *dqdd_dq,
                               poe_real *dqdd_dqd, poe_real *Minv)
{
    return poe_aba_derivatives_fext(m, d, q, qd, tau, NULL, NULL, dqdd_dq, dqdd_dqd, Minv);
}
