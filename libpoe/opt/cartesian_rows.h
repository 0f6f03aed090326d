/* cartesian_rows.h - rows on a point of a link along a B-spline path
 * (internal to libpoe_opt): the machinery that the waypoints
 * (term_cartesian_waypoints.c) and the path constraints
 * (term_cartesian_path.c) share. Each row is one component of one
 * [[cartesian]] entry at one evaluation time s (a fraction of T):
 *
 *   OPT_POINT_X + a   the point's base-frame coordinate a (a = 0, 1, 2) [m]
 *   OPT_ROTATION + a  component a of log(target.R^T R), R the link's axes [rad]
 *   OPT_TILT          up . R axis, the cosine of the angle between the link's
 *                     axis (in the base frame) and up
 *
 * at q(s) = sum_r B_r(s) p_(first + r), so that a row depends on the
 * control points of s's span (the joints on the link's chain) and not on T.
 * Jacobians: the point's world Jacobian (rows w_l, J_l = dx/dq_l), d(up . R
 * axis)/dq_l = w_l . (R axis x up), and J_r^-1(e) times the body angular
 * velocity rows for e = log(target.R^T R) (d e = J_r(e)^-1 w_body).
 * Curvature: on the link's chain (ancestors first) the subtree beyond joint
 * i turns rigidly about its axis, so for i <= j
 *
 *   d2x/dq_i dq_j = w_i x J_j,   d2(R axis)/dq_i dq_j = w_i x (w_j x R axis)
 *
 * exactly (w_i = 0 for a prismatic joint); the rotation rows' by forward
 * differences of the exact lambda^T de/dq along each joint (about 1e-8
 * relative, as node.h does for the torques); then the chain rule through
 * the basis, d2/dp_(r, l) dp_(r', l') = B_r B_r' d2/dq_l dq_l'. */
#ifndef POE_OPT_CARTESIAN_ROWS_H
#define POE_OPT_CARTESIAN_ROWS_H

#include "nlp.h"

enum { OPT_POINT_X = 0, OPT_ROTATION = 3, OPT_TILT = 6, OPT_COMPONENTS = 7 };

/* One row: entry's component at evaluation time point, within [lo, hi]. */
typedef struct opt_cartesian_row {
    int    point, entry, component;
    double lo, hi;
} opt_cartesian_row;

typedef struct opt_cartesian_rows {
    opt_points         pt;
    opt_cartesian_row *row;
    int                count, room;
    int                n, p;
    double            *H;       /* the local matrix of one group (nc x nc) */
    double            *Hq;      /* its curvature with respect to q (n x n) */
    int                pending; /* the Hessian: the row whose group lambda holds, or -1 */
    double             lambda[OPT_COMPONENTS];
} opt_cartesian_rows;

/* Empty rows for the path of v (no times, no rows). */
poe_status poei_opt_cartesian_rows_init(opt_cartesian_rows *c, const opt_view *v);
void poei_opt_cartesian_rows_free(opt_cartesian_rows *c);
/* A time s (its index in c->pt) and a row at time `point`. */
poe_status poei_opt_cartesian_time(opt_cartesian_rows *c, const poe_bspline *b, poe_real s,
                                   int *point);
poe_status poei_opt_cartesian_row(opt_cartesian_rows *c, int point, int entry, int component,
                                  double lo, double hi);

/* Entry k is an instant (a waypoint), not an interval; the number of
 * pb's entries that are instants (instants 1) or intervals (0). */
int poei_opt_cartesian_is_instant(const poe_cartesian *k);
int poei_opt_cartesian_count(const poe_opt_problem *pb, int instants);

/* The time s of an instant entry k, and the interval [s0, s1] of a path
 * constraint (fractions of T). */
poe_real poei_opt_cartesian_instant(const poe_opt_problem *pb, const poe_cartesian *k);
void poei_opt_cartesian_interval(const poe_opt_problem *pb, const poe_cartesian *k,
                                 poe_real *s0, poe_real *s1);

/* 1 when the motion cannot move the point at time s: the start at s = 0
 * with it fixed, or the end at s = 1 (the rows there are constant). */
int poei_opt_cartesian_fixed(const poe_opt_problem *pb, poe_real s);

/* The values of the components (OPT_COMPONENTS) of entry k at q. */
poe_status poei_opt_cartesian_values(const poe_model *m, poe_data *d, const poe_cartesian *k,
                                     const poe_real *q, poe_real *value);

/* A term's operations on its rows (self: the term's opt_cartesian_rows). */
int poei_opt_cartesian_rows_count(const void *self);
poe_real poei_opt_cartesian_rows_time(const void *self, int r);
void poei_opt_cartesian_rows_bounds(const void *self, double *gl, double *gu);
/* row_entry: the row's component (as the joint) and its entry */
void poei_opt_cartesian_rows_entry(const void *self, int r, int *joint, int *entry);
void poei_opt_cartesian_rows_columns(const void *self, const opt_view *v, int r,
                                     opt_columns *c);
poe_status poei_opt_cartesian_rows_values(void *self, const opt_view *v, double *g);
poe_status poei_opt_cartesian_rows_jacobian(void *self, const opt_view *v,
                                            const opt_structure *s, double *values);
poe_status poei_opt_cartesian_rows_hessian(void *self, const opt_view *v, const opt_hessian *h,
                                           int r, double lambda, double *values);
poe_status poei_opt_cartesian_rows_done(void *self, const opt_view *v, const opt_hessian *h,
                                        double *values);

/* The operations of a term on its rows, in its table of operations. */
#define POEI_OPT_CARTESIAN_ROWS_OPS                                                               \
    .rows = poei_opt_cartesian_rows_count, .row_time = poei_opt_cartesian_rows_time,             \
    .row_bounds = poei_opt_cartesian_rows_bounds, .row_entry = poei_opt_cartesian_rows_entry,     \
    .row_columns = poei_opt_cartesian_rows_columns,                                               \
    .constraints = poei_opt_cartesian_rows_values, .jacobian = poei_opt_cartesian_rows_jacobian,  \
    .curvature = OPT_CURVATURE_EXACT, .row_hessian = poei_opt_cartesian_rows_hessian,             \
    .rows_done = poei_opt_cartesian_rows_done

#endif
