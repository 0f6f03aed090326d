/* Closed loops (poe/loops.h): closure error, Jacobian, velocity, bias
 * acceleration and the cut wrenches' torques, from the base-frame joint
 * screws s_j of forward kinematics. A frame at the point p on link i moves
 * with the spatial twist V = sum over the path from the base to i of
 * s_j qd_j; its columns of the world Jacobian are (s_w, s_v + s_w x p). */
#include "poe/loops.h"
#include "poe/kinematics.h"
#include "internal.h"
#include "lie.h"

static int axis_count(int mask)
{
    return (mask & 1) + (mask >> 1 & 1) + (mask >> 2 & 1);
}

/* 1 if loop l holds component r of (rotation x, y, z, translation x, y, z) */
static int holds(const poe_loop *l, int r)
{
    return r < 3 ? l->rotation_axes >> r & 1 : l->axes >> (r - 3) & 1;
}

static poe_status check_frame(const poe_model *m, const poe_loop_frame *f)
{
    if (f->link < -1 || f->link >= m->n)
        return POE_ERR_SIZE;
    if (!poei_transform_finite(&f->placement))
        return POE_ERR_NONFINITE;
    return poei_transform_is_rigid(&f->placement) ? POE_OK : POE_ERR_TRANSFORM;
}

poe_status poe_loops_check(const poe_model *m, const poe_loop *loops, int count, int *rows)
{
    poe_status st;
    int l, k, total = 0;
    if (!m || (count > 0 && !loops))
        return POE_ERR_NULL;
    if ((st = poei_check_topology(m)) != POE_OK)
        return st;
    if (count < 0 || count > POE_MAX_LOOPS)
        return POE_ERR_SIZE;
    for (l = 0; l < count; ++l) {
        const poe_loop *c = &loops[l];
        for (k = 0; k < 2; ++k)
            if ((st = check_frame(m, &c->frame[k])) != POE_OK)
                return st;
        if (c->axes < 0 || c->axes > 7 || c->rotation_axes < 0 || c->rotation_axes > 7 ||
            (c->axes == 0 && c->rotation_axes == 0))
            return POE_ERR_ARGUMENT;
        total += axis_count(c->axes) + axis_count(c->rotation_axes);
    }
    if (rows)
        *rows = total;
    return POE_OK;
}

/* The pose of frame f in the base frame, after forward kinematics. */
static void frame_pose(const poe_data *d, const poe_loop_frame *f, poe_transform *X)
{
    if (f->link < 0)
        *X = f->placement;
    else
        tf_mul(&d->X[f->link], &f->placement, X);
}

/* col = the world Jacobian's column of the point p for the screw s */
static void point_column(const poe_real s[6], const poe_real p[3], poe_real col[6])
{
    int k;
    for (k = 0; k < 3; ++k) {
        col[k] = s[k];
        col[3 + k] = s[3 + k];
    }
    v3_cross_add(s, p, col + 3);
}

/* J6 (6 x n) += sign times the world Jacobian of the point p on link. */
static void add_jacobian(const poe_model *m, const poe_data *d, int link, const poe_real p[3],
                         poe_real sign, poe_real *J6)
{
    const int n = m->n;
    int j, r;
    for (j = link; j >= 0; j = m->parent[j]) {
        poe_real col[6];
        point_column(d->s[j], p, col);
        for (r = 0; r < 6; ++r)
            J6[r * n + j] += sign * col[r];
    }
}

/* The twist V = (w, pd) of the point p on link (base axes, pd its
 * velocity) and its acceleration A = (wd, pdd) at qdd = 0. Walking up from
 * the link, D sums s_j qd_j below j on the path, and the spatial
 * acceleration sum_{k before j} [s_k qd_k, s_j qd_j] gains [s_j qd_j, D]. */
static void point_motion(const poe_model *m, const poe_data *d, int link, const poe_real p[3],
                         const poe_real *qd, poe_real V[6], poe_real A[6])
{
    poe_real D[6] = {0, 0, 0, 0, 0, 0}, acc[6] = {0, 0, 0, 0, 0, 0};
    int j, k;
    for (j = link; j >= 0; j = m->parent[j]) {
        poe_real u[6], b[6];
        for (k = 0; k < 6; ++k)
            u[k] = d->s[j][k] * qd[j];
        twist_ad(u, D, b);
        for (k = 0; k < 6; ++k) {
            acc[k] += b[k];
            D[k] += u[k];
        }
    }
    /* pd = v + w x p; pdd = a + wd x p + w x pd */
    point_column(D, p, V);
    point_column(acc, p, A);
    v3_cross_add(V, V + 3, A + 3);
}

/* The closure error of one loop, all six components, and the rotation R_B R_A^T. */
static poe_status loop_error6(const poe_transform *XA, const poe_transform *XB, poe_real e[6],
                              poe_real Rrel[9])
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j)
            Rrel[3 * i + j] = XB->R[i][0] * XA->R[j][0] + XB->R[i][1] * XA->R[j][1] +
                              XB->R[i][2] * XA->R[j][2];
        e[3 + i] = XB->p[i] - XA->p[i];
    }
    return poe_so3_log(Rrel, e);
}

/* The exact de/dq of one loop's six components (6 x n): the rotation rows
 * J_l^-1(e_r) (Jw_B - R_rel Jw_A), the translation rows Jv_B - Jv_A. */
static poe_status loop_error_jacobian(const poe_model *m, const poe_data *d, const poe_loop *l,
                                      const poe_transform *XA, const poe_transform *XB,
                                      const poe_real e[6], const poe_real Rrel[9], poe_real *J6)
{
    const int n = m->n;
    poe_real Jinv[9];
    poe_status st;
    int j, r, k;
    for (k = 0; k < 6 * n; ++k)
        J6[k] = 0;
    /* -J_A, its angular rows turned by R_rel, then + J_B */
    add_jacobian(m, d, l->frame[0].link, XA->p, -1, J6);
    for (j = 0; j < n; ++j) {
        const poe_real c[3] = {J6[j], J6[n + j], J6[2 * n + j]};
        for (r = 0; r < 3; ++r)
            J6[r * n + j] = Rrel[3 * r] * c[0] + Rrel[3 * r + 1] * c[1] + Rrel[3 * r + 2] * c[2];
    }
    add_jacobian(m, d, l->frame[1].link, XB->p, 1, J6);
    if ((st = poe_so3_left_jacobian_inv(e, Jinv)) != POE_OK)
        return st;
    for (j = 0; j < n; ++j) {
        const poe_real c[3] = {J6[j], J6[n + j], J6[2 * n + j]};
        for (r = 0; r < 3; ++r)
            J6[r * n + j] = Jinv[3 * r] * c[0] + Jinv[3 * r + 1] * c[1] + Jinv[3 * r + 2] * c[2];
    }
    return POE_OK;
}

/* Copies the held rows of a 6 x cols block to out. */
static void held_rows(const poe_loop *l, const poe_real *full, int cols, poe_real *out)
{
    int r, k, rows = 0;
    for (r = 0; r < 6; ++r) {
        if (!holds(l, r))
            continue;
        for (k = 0; k < cols; ++k)
            out[rows * cols + k] = full[r * cols + k];
        ++rows;
    }
}

poe_status poei_loops_eval(const poe_model *m, const poe_data *d, const poe_loop *loops,
                           int count, const poe_real *qd, poe_real *e, poe_real *dedq,
                           poe_real *J, poe_real *nu, poe_real *bias)
{
    const int n = m->n;
    poe_real J6[6 * POE_MAX_JOINTS];
    int l, k, row = 0;
    for (l = 0; l < count; ++l) {
        const poe_loop *c = &loops[l];
        poe_transform XA, XB;
        poe_real e6[6], Rrel[9];
        poe_status st;
        frame_pose(d, &c->frame[0], &XA);
        frame_pose(d, &c->frame[1], &XB);
        if (e || dedq) {
            if ((st = loop_error6(&XA, &XB, e6, Rrel)) != POE_OK)
                return st;
            if (e)
                held_rows(c, e6, 1, e + row);
        }
        if (dedq) {
            if ((st = loop_error_jacobian(m, d, c, &XA, &XB, e6, Rrel, J6)) != POE_OK)
                return st;
            held_rows(c, J6, n, dedq + (size_t)row * n);
        }
        if (J) {
            for (k = 0; k < 6 * n; ++k)
                J6[k] = 0;
            add_jacobian(m, d, c->frame[0].link, XA.p, -1, J6);
            add_jacobian(m, d, c->frame[1].link, XB.p, 1, J6);
            held_rows(c, J6, n, J + (size_t)row * n);
        }
        if (nu || bias) {
            poe_real VA[6], AA[6], VB[6], AB[6];
            point_motion(m, d, c->frame[0].link, XA.p, qd, VA, AA);
            point_motion(m, d, c->frame[1].link, XB.p, qd, VB, AB);
            for (k = 0; k < 6; ++k) {
                VB[k] -= VA[k];
                AB[k] -= AA[k];
            }
            if (nu)
                held_rows(c, VB, 1, nu + row);
            if (bias)
                held_rows(c, AB, 1, bias + row);
        }
        row += axis_count(c->axes) + axis_count(c->rotation_axes);
    }
    return POE_OK;
}

/* The checks of the public functions, then forward kinematics. */
static poe_status start(const poe_model *m, poe_data *d, const poe_loop *loops, int count,
                        const poe_real *q, int *rows)
{
    poe_status st;
    if (!d || !q)
        return POE_ERR_NULL;
    if ((st = poe_loops_check(m, loops, count, rows)) != POE_OK)
        return st;
    return poe_forward_kinematics(m, d, q);
}

poe_status poe_loop_error(const poe_model *m, poe_data *d, const poe_loop *loops, int count,
                          const poe_real *q, poe_real *e, poe_real *dedq)
{
    poe_status st;
    int rows;
    if (!e)
        return POE_ERR_NULL;
    if ((st = start(m, d, loops, count, q, &rows)) != POE_OK ||
        (st = poei_loops_eval(m, d, loops, count, NULL, e, dedq, NULL, NULL, NULL)) != POE_OK)
        return st;
    if (!poei_all_finite(e, rows) || (dedq && !poei_all_finite(dedq, rows * m->n)))
        return POE_ERR_NONFINITE;
    return POE_OK;
}

poe_status poe_loop_jacobian(const poe_model *m, poe_data *d, const poe_loop *loops, int count,
                             const poe_real *q, poe_real *J)
{
    poe_status st;
    int rows;
    if (!J)
        return POE_ERR_NULL;
    if ((st = start(m, d, loops, count, q, &rows)) != POE_OK ||
        (st = poei_loops_eval(m, d, loops, count, NULL, NULL, NULL, J, NULL, NULL)) != POE_OK)
        return st;
    return poei_all_finite(J, rows * m->n) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_loop_motion(const poe_model *m, poe_data *d, const poe_loop *loops, int count,
                           const poe_real *q, const poe_real *qd, poe_real *e, poe_real *nu,
                           poe_real *bias)
{
    poe_status st;
    int rows;
    if (!qd)
        return POE_ERR_NULL;
    if ((st = start(m, d, loops, count, q, &rows)) != POE_OK)
        return st;
    if (!poei_all_finite(qd, m->n))
        return POE_ERR_NONFINITE;
    if ((st = poei_loops_eval(m, d, loops, count, qd, e, NULL, NULL, nu, bias)) != POE_OK)
        return st;
    if ((e && !poei_all_finite(e, rows)) || (nu && !poei_all_finite(nu, rows)) ||
        (bias && !poei_all_finite(bias, rows)))
        return POE_ERR_NONFINITE;
    return POE_OK;
}

/* D6 (6 x n) += sign d(J_F qd)/dq at fixed qd for the point p on link:
 * with the columns (s_w, s_v + s_w x p), ds_j/dq_l = [s_l, s_j] for l
 * before j on the path, and dp/dq_l = s_lv + s_lw x p, whose term sums to
 * w x dp/dq_l (w the link's angular velocity). */
static void add_velocity_derivative(const poe_model *m, const poe_data *d, int link,
                                    const poe_real p[3], const poe_real *qd, poe_real sign,
                                    poe_real *D6)
{
    const int n = m->n;
    poe_real w[3] = {0, 0, 0};
    int j, l, r;
    for (j = link; j >= 0; j = m->parent[j])
        for (r = 0; r < 3; ++r)
            w[r] += d->s[j][r] * qd[j];
    for (l = link; l >= 0; l = m->parent[l]) {
        poe_real dp[6], wx[3];
        point_column(d->s[l], p, dp);
        v3_cross(w, dp + 3, wx);
        for (r = 0; r < 3; ++r)
            D6[(3 + r) * n + l] += sign * wx[r];
    }
    for (j = link; j >= 0; j = m->parent[j])
        for (l = m->parent[j]; l >= 0; l = m->parent[l]) {
            poe_real ad[6], col[6];
            twist_ad(d->s[l], d->s[j], ad);
            point_column(ad, p, col);
            for (r = 0; r < 6; ++r)
                D6[r * n + l] += sign * qd[j] * col[r];
        }
}

poe_status poe_loop_velocity_derivative(const poe_model *m, poe_data *d, const poe_loop *loops,
                                        int count, const poe_real *q, const poe_real *qd,
                                        poe_real *dnu_dq)
{
    const int n = m ? m->n : 0;
    poe_real D6[6 * POE_MAX_JOINTS];
    poe_status st;
    int l, k, rows, row = 0;
    if (!qd || !dnu_dq)
        return POE_ERR_NULL;
    if ((st = start(m, d, loops, count, q, &rows)) != POE_OK)
        return st;
    if (!poei_all_finite(qd, n))
        return POE_ERR_NONFINITE;
    for (l = 0; l < count; ++l) {
        const poe_loop *c = &loops[l];
        poe_transform XA, XB;
        frame_pose(d, &c->frame[0], &XA);
        frame_pose(d, &c->frame[1], &XB);
        for (k = 0; k < 6 * n; ++k)
            D6[k] = 0;
        add_velocity_derivative(m, d, c->frame[0].link, XA.p, qd, -1, D6);
        add_velocity_derivative(m, d, c->frame[1].link, XB.p, qd, 1, D6);
        held_rows(c, D6, n, dnu_dq + (size_t)row * n);
        row += axis_count(c->axes) + axis_count(c->rotation_axes);
    }
    return poei_all_finite(dnu_dq, rows * n) ? POE_OK : POE_ERR_NONFINITE;
}

/* tau += sign J_F^T w for the frame F at p on link, and its q-derivative:
 * with W = (n + p x f, f), the wrench at the base origin, tau_j = s_j . W
 * for j on the path, and
 *   d tau_j / d q_k = [k before j] (ad_{s_k} s_j) . W
 *                     + s_jw . ((s_kv + s_kw x p) x f)   (dp/dq_k x f).  */
static void add_wrench_torque(const poe_model *m, const poe_data *d, int link,
                              const poe_real p[3], const poe_real w[6], poe_real sign,
                              poe_real *tau, poe_real *dtau)
{
    const int n = m->n;
    poe_real W[6];
    int j, k;
    v3_copy(w, W);
    v3_cross_add(p, w + 3, W);
    v3_copy(w + 3, W + 3);
    for (j = link; j >= 0; j = m->parent[j]) {
        tau[j] += sign * v6_dot(d->s[j], W);
        if (!dtau)
            continue;
        for (k = link; k >= 0; k = m->parent[k]) {
            poe_real dp[6], pxf[3];
            point_column(d->s[k], p, dp); /* dp + 3 = dp/dq_k */
            v3_cross(dp + 3, w + 3, pxf);
            dtau[j * n + k] += sign * v3_dot(d->s[j], pxf);
        }
        for (k = m->parent[j]; k >= 0; k = m->parent[k]) {
            poe_real ad[6];
            twist_ad(d->s[k], d->s[j], ad);
            dtau[j * n + k] += sign * v6_dot(ad, W);
        }
    }
}

poe_status poe_loop_wrench_torque(const poe_model *m, poe_data *d, const poe_loop *loops,
                                  int count, const poe_real *q, const poe_real *w,
                                  poe_real *tau, poe_real *dtau_dq)
{
    poe_status st;
    int l, k;
    if (!w || !tau)
        return POE_ERR_NULL;
    if ((st = start(m, d, loops, count, q, NULL)) != POE_OK)
        return st;
    if (!poei_all_finite(w, 6 * count))
        return POE_ERR_NONFINITE;
    for (l = 0; l < count; ++l)
        for (k = 0; k < 6; ++k)
            if (!holds(&loops[l], k) && w[6 * l + k] != 0)
                return POE_ERR_ARGUMENT;
    for (k = 0; k < m->n; ++k)
        tau[k] = 0;
    for (k = 0; dtau_dq && k < m->n * m->n; ++k)
        dtau_dq[k] = 0;
    for (l = 0; l < count; ++l) {
        const poe_loop *c = &loops[l];
        poe_transform XA, XB;
        frame_pose(d, &c->frame[0], &XA);
        frame_pose(d, &c->frame[1], &XB);
        add_wrench_torque(m, d, c->frame[0].link, XA.p, w + 6 * l, -1, tau, dtau_dq);
        add_wrench_torque(m, d, c->frame[1].link, XB.p, w + 6 * l, 1, tau, dtau_dq);
    }
    if (!poei_all_finite(tau, m->n) || (dtau_dq && !poei_all_finite(dtau_dq, m->n * m->n)))
        return POE_ERR_NONFINITE;
    return POE_OK;
}
