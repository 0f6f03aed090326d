/* The loops over N states of poepy.h, one core call per state (row), and
 * their entry points, each under the Model's lock. */
#include <math.h>
#include <string.h>
#include "poepy_internal.h"

long long glue_code(poe_status st, int arg, int row, int col)
{
    return (long long)st | (long long)(arg + 1) << 8 | (long long)(col + 1) << 16 |
           (long long)(row + 1) << 32;
}

/* A core call that failed on row r. */
static long long fail(poe_status st, int r)
{
    return glue_code(st, -1, r, -1);
}

long long glue_check_row(const double *a, const double *b, const double *c, int n, int r)
{
    const double *in[3];
    int i, k;
    in[0] = a;
    in[1] = b;
    in[2] = c;
    for (i = 0; i < 3 && in[i]; ++i) {
        const double *x = in[i] + (size_t)r * n;
        for (k = 0; k < n; ++k)
            if (!isfinite(x[k]))
                return glue_code(POE_ERR_NONFINITE, i, r, k);
    }
    return 0;
}

/* The algorithms of the one-call-per-row loop, their inputs (n values
 * each per row; unused ones NULL) and outputs (n or n x n per row). */
typedef enum { RNEA, GRAVITY, DERIVATIVES, CRBA, ABA, ABA_DERIVATIVES } algorithm;
typedef struct rows_io {
    const double *in[3];
    double *out[3];
} rows_io;

/* Row r of algorithm a. */
static inline poe_status row(algorithm a, const poe_model *m, poe_data *d, const rows_io *x,
                             int r)
{
    const size_t o = (size_t)r * m->n, oo = o * (size_t)m->n;
    const double *const *in = x->in;
    double *const *out = x->out;
    switch (a) {
    case RNEA: return poe_rnea(m, d, in[0] + o, in[1] + o, in[2] + o, out[0] + o);
    case GRAVITY: return poe_gravity_torque(m, d, in[0] + o, out[0] + o);
    case DERIVATIVES:
        return poe_rnea_derivatives(m, d, in[0] + o, in[1] + o, in[2] + o, out[0] + oo,
                                    out[1] + oo, out[2] + oo);
    case CRBA: return poe_crba(m, d, in[0] + o, out[0] + oo);
    case ABA: return poe_aba(m, d, in[0] + o, in[1] + o, in[2] + o, out[0] + o);
    case ABA_DERIVATIVES:
        return poe_aba_derivatives(m, d, in[0] + o, in[1] + o, in[2] + o, out[0] + oo,
                                   out[1] + oo, out[2] + oo);
    }
    return POE_ERR_ARGUMENT;
}

/* Rows r0..N-1 of algorithm a, each checked, then one core call. */
static inline long long rows(algorithm a, const poe_model *m, poe_data *d, const rows_io *x,
                             int r0, int N)
{
    long long e;
    int r;
    for (r = r0; r < N; ++r) {
        poe_status st;
        if ((e = glue_check_row(x->in[0], x->in[1], x->in[2], m->n, r)) != 0)
            return e;
        if ((st = row(a, m, d, x, r)) != POE_OK)
            return fail(st, r);
    }
    return 0;
}

long long glue_rnea_rows(const poe_model *m, poe_data *d, int r0, int N, const double *q,
                         const double *qd, const double *qdd, double *tau)
{
    const rows_io x = {{q, qd, qdd}, {tau, NULL, NULL}};
    return rows(RNEA, m, d, &x, r0, N);
}

/* Pose of a frame fixed on link `link` (-1: the base) at `offset` in that
 * link's frame: H = T_{0,link}(q) offset, 4x4 row-major per row of q. */
static long long pose_rows(const poe_model *m, poe_data *d, int N, const double *q, int link,
                           const poe_transform *offset, double *H)
{
    const int n = m->n;
    long long e;
    int r;
    for (r = 0; r < N; ++r) {
        poe_transform T;
        poe_status st;
        if ((e = glue_check_row(q, NULL, NULL, n, r)) != 0)
            return e;
        if (link < 0) {
            T = *offset;
        } else {
            if ((st = poe_forward_kinematics(m, d, q + (size_t)r * n)) != POE_OK)
                return fail(st, r);
            if ((st = poe_se3_mul(&d->X[link], offset, &T)) != POE_OK)
                return fail(st, r);
        }
        if ((st = poe_transform_to_matrix(&T, H + (size_t)r * 16)) != POE_OK)
            return fail(st, r);
    }
    return 0;
}

/* From the link's axes to those of the frame at `offset` on it: both
 * halves of each column of J (6 x n) times R^T. */
static void to_frame_axes(const poe_transform *offset, int n, double *J)
{
    int i, j, k;
    for (j = 0; j < n; ++j)
        for (k = 0; k < 6; k += 3) {
            double c[3];
            for (i = 0; i < 3; ++i)
                c[i] = J[(k + i) * n + j];
            for (i = 0; i < 3; ++i)
                J[(k + i) * n + j] = offset->R[0][i] * c[0] + offset->R[1][i] * c[1] +
                                     offset->R[2][i] * c[2];
        }
}

/* Jacobian (6 x n, rows (w, v)) of the point `point` of the frame at
 * `offset` on link `link`. A frame on the base (link -1) does not move:
 * J = 0. */
static long long jacobian_rows(const poe_model *m, poe_data *d, int N, const double *q,
                               int link, const poe_transform *offset, const double *point,
                               int frame, double *J)
{
    const int n = m->n;
    double p[3];
    long long e;
    int r, j, k;
    for (k = 0; k < 3; ++k) {
        p[k] = offset->p[k];
        if (point)
            for (j = 0; j < 3; ++j)
                p[k] += offset->R[k][j] * point[j];
    }
    for (r = 0; r < N; ++r) {
        double *Jr = J + (size_t)r * 6 * n;
        poe_status st;
        if ((e = glue_check_row(q, NULL, NULL, n, r)) != 0)
            return e;
        if (link < 0) {
            memset(Jr, 0, sizeof(double) * 6 * (size_t)n);
            continue;
        }
        st = poe_jacobian(m, d, q + (size_t)r * n, link, p, (poe_frame)frame, Jr);
        if (st != POE_OK)
            return fail(st, r);
        if (frame == POE_FRAME_BODY)
            to_frame_axes(offset, n, Jr);
    }
    return 0;
}

/* The entry points: each loop under the Model's lock. */
#define LOCKED(l, call)                    \
    do {                                   \
        long long result_;                 \
        pthread_mutex_lock(&(l)->mutex);   \
        result_ = (call);                  \
        pthread_mutex_unlock(&(l)->mutex); \
        return result_;                    \
    } while (0)

long long poepy_rnea(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                     const double *qd, const double *qdd, double *tau)
{
    const rows_io x = {{q, qd, qdd}, {tau, NULL, NULL}};
    if (N < 2) /* one state (or none): poe_rnea */
        LOCKED(l, rows(RNEA, m, d, &x, 0, N));
    LOCKED(l, glue_rnea_batch(l, m, d, N, q, qd, qdd, tau));
}

long long poepy_gravity_torque(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                               const double *q, double *tau)
{
    const rows_io x = {{q, NULL, NULL}, {tau, NULL, NULL}};
    LOCKED(l, rows(GRAVITY, m, d, &x, 0, N));
}

long long poepy_rnea_derivatives(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                                 const double *q, const double *qd, const double *qdd,
                                 double *dtau_dq, double *dtau_dqd, double *dtau_dqdd)
{
    const rows_io x = {{q, qd, qdd}, {dtau_dq, dtau_dqd, dtau_dqdd}};
    LOCKED(l, rows(DERIVATIVES, m, d, &x, 0, N));
}

long long poepy_crba(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                     double *M)
{
    const rows_io x = {{q, NULL, NULL}, {M, NULL, NULL}};
    LOCKED(l, rows(CRBA, m, d, &x, 0, N));
}

long long poepy_aba(poepy_lock *l, const poe_model *m, poe_data *d, int N, const double *q,
                    const double *qd, const double *tau, double *qdd)
{
    const rows_io x = {{q, qd, tau}, {qdd, NULL, NULL}};
    LOCKED(l, rows(ABA, m, d, &x, 0, N));
}

long long poepy_aba_derivatives(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                                const double *q, const double *qd, const double *tau,
                                double *dqdd_dq, double *dqdd_dqd, double *Minv)
{
    const rows_io x = {{q, qd, tau}, {dqdd_dq, dqdd_dqd, Minv}};
    LOCKED(l, rows(ABA_DERIVATIVES, m, d, &x, 0, N));
}

long long poepy_frame_pose(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                           const double *q, int link, const poe_transform *offset, double *H)
{
    LOCKED(l, pose_rows(m, d, N, q, link, offset, H));
}

long long poepy_jacobian(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                         const double *q, int link, const poe_transform *offset,
                         const double *point, int frame, double *J)
{
    LOCKED(l, jacobian_rows(m, d, N, q, link, offset, point, frame, J));
}

/* Rows of inverse dynamics with external wrenches (6 n values per row). */
static long long rnea_fext_rows(const poe_model *m, poe_data *d, int N, const double *q,
                                const double *qd, const double *qdd, const double *fext,
                                double *tau)
{
    const int n = m->n;
    long long e;
    int r;
    for (r = 0; r < N; ++r) {
        const size_t o = (size_t)r * n;
        poe_status st;
        if ((e = glue_check_row(q, qd, qdd, n, r)) != 0)
            return e;
        if ((e = glue_check_row(fext, NULL, NULL, 6 * n, r)) != 0)
            return glue_code(POE_ERR_NONFINITE, 3, r, (int)((e >> 16) & 0xFFFF) - 1);
        st = poe_rnea_fext(m, d, q + o, qd + o, qdd + o, fext + 6 * o, tau + o);
        if (st != POE_OK)
            return fail(st, r);
    }
    return 0;
}

/* Rows of the centre of mass (3 per row) and its Jacobian (3 x n per row,
 * NULL: none). */
static long long com_rows(const poe_model *m, poe_data *d, int N, const double *q, double *c,
                          double *Jc)
{
    const int n = m->n;
    long long e;
    int r;
    for (r = 0; r < N; ++r) {
        poe_status st;
        if ((e = glue_check_row(q, NULL, NULL, n, r)) != 0)
            return e;
        st = poe_center_of_mass(m, d, q + (size_t)r * n, c + 3 * (size_t)r,
                                Jc ? Jc + (size_t)r * 3 * n : NULL, NULL);
        if (st != POE_OK)
            return fail(st, r);
    }
    return 0;
}

long long poepy_rnea_fext(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                          const double *q, const double *qd, const double *qdd,
                          const double *fext, double *tau)
{
    LOCKED(l, rnea_fext_rows(m, d, N, q, qd, qdd, fext, tau));
}

long long poepy_center_of_mass(poepy_lock *l, const poe_model *m, poe_data *d, int N,
                               const double *q, double *c, double *Jc)
{
    LOCKED(l, com_rows(m, d, N, q, c, Jc));
}
