/* internal.h - what the files of libpoe share besides the kernels of lie.h:
 * the tolerances, the checks on entry (finiteness, the model's tree, the
 * arguments of the dynamics algorithms) and the functions that one file
 * defines for others. Not installed. Internal names carry the prefix
 * poei_ (POEI_ for macros), and the functions are hidden: libpoe.so
 * exports the documented poe_ API only (tests/check_exports.sh). */
#ifndef POEI_INTERNAL_H
#define POEI_INTERNAL_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include "poe/bspline.h"
#include "poe/config.h"
#include "poe/data.h"
#include "poe/loops.h"
#include "poe/model.h"

/* Not exported from a shared library (ELF visibility; elsewhere the
 * prefix alone says so). */
#if defined(__GNUC__) || defined(__clang__)
#define POEI_HIDDEN __attribute__((visibility("hidden")))
#else
#define POEI_HIDDEN
#endif

#ifdef POE_FLOAT
#define POEI_EPS FLT_EPSILON
#define POEI_TOL_UNIT 1e-5f /* |axis| - 1, R^T R - 1 */
#else
#define POEI_EPS DBL_EPSILON
#define POEI_TOL_UNIT 1e-9
#endif

/* A pivot of the mass matrix (Cholesky, ABA) at most this fraction of its
 * diagonal entry is rounding noise: the matrix is singular to working
 * precision, and a solve with it would return accelerations without a
 * correct digit. n is the number of joints. (Measured: two joints on one
 * axis with a massless link between them leave pivots of up to 150 eps
 * times the diagonal in the CRBA matrix and 92 eps in ABA, where they are
 * 0 in exact arithmetic; a ZYZ wrist at q2 from gimbal lock has
 * 2 q2^2.) */
#define POEI_TOL_SINGULAR(n) ((poe_real)(100 * (n)) * POEI_EPS)

/* 1 if no entry is NaN or Inf. A NaN or Inf makes the sum NaN or Inf; the
 * sum of finite entries is finite unless it overflows, which only entries
 * near DBL_MAX / count can make it do: such arrays are refused too. */
static inline int poei_all_finite(const poe_real *x, int count)
{
    poe_real s = 0;
    int k;
    for (k = 0; k < count; ++k)
        s += x[k];
    return isfinite(s);
}

static inline int poei_transform_finite(const poe_transform *T)
{
    int i;
    for (i = 0; i < 3; ++i)
        if (!isfinite(T->R[i][0]) || !isfinite(T->R[i][1]) || !isfinite(T->R[i][2]) ||
            !isfinite(T->p[i]))
            return 0;
    return 1;
}

/* The checks every algorithm makes on entry: the sizes and the tree, cheap
 * enough for each call (the numbers are poe_model_validate()'s job). */
static inline poe_status poei_check_topology(const poe_model *m)
{
    int i;
    if (m->n < 1 || m->n > POE_MAX_JOINTS)
        return POE_ERR_SIZE;
    for (i = 0; i < m->n; ++i)
        if (m->parent[i] < -1 || m->parent[i] >= i)
            return POE_ERR_PARENT;
    return POE_OK;
}

/* The checks on entry of an algorithm on the model m with the scratch d:
 * POE_ERR_NULL for a NULL m or d, then the sizes and the tree. */
static inline poe_status poei_check_model(const poe_model *m, const poe_data *d)
{
    if (!m || !d)
        return POE_ERR_NULL;
    return poei_check_topology(m);
}

/* The checks on entry of a dynamics algorithm on the model m with the
 * scratch d, the state q, qd and x (qdd or tau), n values each, and the
 * output out that it writes (tau or qdd), in this order: POE_ERR_NULL for
 * a NULL m, d, q, qd, x or out; the sizes and the tree
 * (poei_check_topology); POE_ERR_NONFINITE for a NaN or Inf in q, qd, x or
 * the external wrenches fext (6 n values, NULL: none). An algorithm whose
 * outputs may be NULL, or are checked after these, passes x as out. */
static inline poe_status poei_check_dynamics(const poe_model *m, const poe_data *d,
                                             const poe_real *q, const poe_real *qd,
                                             const poe_real *x, const poe_real *fext,
                                             const poe_real *out)
{
    poe_status st;
    if (!m || !d || !q || !qd || !x || !out)
        return POE_ERR_NULL;
    if ((st = poei_check_topology(m)) != POE_OK)
        return st;
    if (!poei_all_finite(q, m->n) || !poei_all_finite(qd, m->n) || !poei_all_finite(x, m->n) ||
        (fext && !poei_all_finite(fext, 6 * m->n)))
        return POE_ERR_NONFINITE;
    return POE_OK;
}

/* 1 if T's rotation is orthonormal with det +1, to POEI_TOL_UNIT, as
 * poe_model_validate requires of every M_i (model.c). */
POEI_HIDDEN int poei_transform_is_rigid(const poe_transform *T);

/* Internal functions without the argument checks of the public ones, for
 * callers that checked once (poe_effort). */

/* The nonzero basis functions of knot span i (b->degree <= i < b->m) and
 * their derivatives up to order nd <= b->degree at t in that span, laid out
 * as by poe_bspline_basis (bspline.c). */
POEI_HIDDEN void poei_bspline_span_ders(const poe_bspline *b, int i, poe_real t, int nd,
                                        poe_real *B);

/* poe_rnea_linearize without the composites that only the matrices use:
 * enough for poei_rnea_vjp_core, not a linearization for the public
 * functions (it voids one). tau may be NULL (rnea_derivatives.c). */
POEI_HIDDEN void poei_rnea_linearize_core(const poe_model *m, poe_data *d, const poe_real *q,
                                          const poe_real *qd, const poe_real *qdd,
                                          const poe_real *fext, poe_real *tau);

/* After forward kinematics at q, any of the loops' closure error e, its
 * derivative dedq, the Jacobian J, the velocity nu = J qd and the bias
 * acceleration dJ/dt qd (loop.c; NULL: not wanted; qd is read for nu and
 * bias only). The loops are checked (poe_loops_check). */
POEI_HIDDEN poe_status poei_loops_eval(const poe_model *m, const poe_data *d,
                                       const poe_loop *loops, int count, const poe_real *qd,
                                       poe_real *e, poe_real *dedq, poe_real *J, poe_real *nu,
                                       poe_real *bias);

/* Moves the linearization in d (poe_rnea_linearize, with its composites)
 * from the accelerations qdd it was made at to qdd + dqdd: the
 * accelerations a_i, the vectors g_i and the subtree wrenches W_i, which
 * are all that depend on qdd (rnea_derivatives.c). Uses d->sigma and d->Y
 * as scratch. */
POEI_HIDDEN void poei_rnea_linearization_add_qdd(const poe_model *m, poe_data *d,
                                                 const poe_real *dqdd);

/* poe_rnea_linearization_matrices after poe_rnea_linearize, without its
 * checks on entry; 1 if every entry is finite (as poei_all_finite of
 * each matrix), else 0. */
POEI_HIDDEN int poei_rnea_matrices(const poe_model *m, const poe_data *d, poe_real *dq,
                                   poe_real *dqd, poe_real *dqdd);

/* poe_rnea_linearization_vjp after either linearization. */
POEI_HIDDEN void poei_rnea_vjp_core(const poe_model *m, poe_data *d, const poe_real *g,
                                    poe_real *gq, poe_real *gqd, poe_real *gqdd);

#endif
