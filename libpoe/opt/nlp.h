/* nlp.h - the parts of the motion NLP (internal to libpoe_opt).
 *
 * A poe_nlp (nlp.c) is a path parameterization and a table of terms, both
 * chosen once by poe_nlp_create from the problem:
 *
 * - The path (opt_path_ops) maps the variables x to the motion, bounds and
 *   initializes its variables, and pulls gradients with respect to the
 *   control points back to x: every joint a B-spline (path_splines.c, with
 *   the loop closures of closed chains as rows), or the passive joints
 *   integrated (flight.c).
 * - Each term (opt_term_ops) owns what it adds to the NLP: variables (the
 *   duration, the payload mass) with their bounds and initial values, a
 *   cost and its gradient, rows with their bounds, their Jacobian columns
 *   and values, and its part of the Hessian of the Lagrangian (hessian.c).
 *   The path lists its terms in order: the joint B-splines' each in a
 *   term_*.c file; flight.c holds its own path's costs and rows, and shares
 *   the others.
 *
 * Rows are path rows, each at a time along the motion (a fraction s = t / T
 * of the duration, from the term's own list of evaluation times), or point
 * rows (row_time NULL). The NLP numbers the path rows of all terms by time,
 * those at one time in the table's order, so that the Jacobian stays banded
 * (the rows at t touch the control points of t's knot span); the point rows
 * follow, term by term. A new cost or row kind is one file and one line in
 * a path's table (docs/adding_a_term.md).
 *
 * Internal names: types opt_*, functions and tables poei_opt_*. */
#ifndef POE_OPT_NLP_H
#define POE_OPT_NLP_H

#include "poe/opt.h"

#define OPT_INF 1e20 /* an infinite bound for Ipopt, whose infinity is 1e19 */

/* *why = reason, and st: for a function that refuses its input. */
static inline poe_status poei_opt_refuse(const char **why, const char *reason, poe_status st)
{
    *why = reason;
    return st;
}

/* The cut wrenches of a problem's loops and their scratch (loop_wrench.h). */
typedef struct opt_loop_wrench opt_loop_wrench;

/* The NLP at an iterate: what terms read. Pointers into the NLP, valid
 * until its next evaluation. */
typedef struct opt_view {
    const poe_opt_problem   *pb;
    const poe_model         *model; /* with the payload at the iterate's mass */
    const poe_effort_config *cfg;   /* the torque model: quadrature points, weights w,
                                       drives, dtau/dm (the payload's unit inertia) */
    poe_data                *d;     /* scratch */
    const poe_trajectory    *tr;    /* the path's B-splines */
    const int               *var;   /* var[i n + j]: the variable of control point i of
                                       curve j, -1 when fixed (m x n) */
    const int               *spline;/* spline[j]: joint j follows its B-spline (model n) */
    const poe_real          *P;     /* the control points at the iterate (m x n) */
    const double            *x;     /* the iterate */
    poe_real                 T;     /* the duration */
    poe_real                 mass;  /* the payload mass, 0 without */
    int                      nx;    /* variables */
    int                      nxt;   /* the path's: the first nxt */
    int                      ixT, ixm; /* the duration's and the mass's, -1 when fixed */
    double                  *dense; /* nx doubles of scratch, 0 between uses */
    opt_loop_wrench         *wrench;/* the loops' cut wrenches in the torque model (node.h);
                                       NULL without loops */
} opt_view;

/* What a term's create may change: the view (v->nx counts the variables so
 * far), the NLP's copy of the model and the torque model; and the path's
 * state, for the terms of one path. */
typedef struct opt_build {
    const poe_opt_problem *pb;
    opt_view              *v;
    poe_model             *model;
    poe_effort_config     *cfg;
    void                  *path;
} opt_build;

/* A new variable at the end of x; its index. */
int poei_opt_add_variable(opt_build *b);

/* The columns of one row, being listed by a term. */
typedef struct opt_columns {
    int *col, count;  /* col may be NULL: count only */
    int *mark, stamp; /* mark[c] == stamp: c is listed (nx ints) */
} opt_columns;

/* Adds column c to the row unless c < 0 or it is listed already. */
void poei_opt_column(opt_columns *c, int col);

/* A term's Jacobian structure, by its own rows: row r has the columns
 * col[start[r]] .. col[start[r + 1] - 1], in the order of its values. */
typedef struct opt_structure {
    const int *start, *col;
} opt_structure;

/* Moves row r's values out of v->dense into values (in the structure's
 * order, from start[r]) and clears them there. */
void poei_opt_gather(const opt_view *v, const opt_structure *s, int r, double *values);

/* Evaluation times of a term's rows: fractions s of the duration with the
 * basis there (derivatives in s), computed once. */
typedef struct opt_points {
    int       count;
    poe_real *s;     /* count values in [0, 1] */
    int      *first; /* the first control point of each one's span */
    poe_real *B;     /* count x 4 (p + 1): B, B', B'', B''' */
} opt_points;

/* The K check times s_k = k / (K - 1) of the problem's limits. */
poe_status poei_opt_check_times(opt_points *pt, const poe_bspline *b, int K);
/* Appends count times s (each in [0, 1]) to pt: points pt->count - count
 * .. pt->count - 1 after it returns. */
poe_status poei_opt_points_add(opt_points *pt, const poe_bspline *b, const poe_real *s,
                               int count);
void poei_opt_points_free(opt_points *pt);
const poe_real *poei_opt_point_basis(const opt_points *pt, const poe_bspline *b, int k);

typedef poe_nlp_hessian opt_hessian; /* hessian.c */

/* Where entry (r, c) of the Hessian's lower triangle is in its values. */
int poei_opt_hessian_position(const opt_hessian *h, int r, int c);

/* Adds scale H into values, H (nc x nc) the local matrix of a node on the
 * span whose first control point is first: its columns are control points
 * first .. first + p by joint, then T and the mass where they are
 * variables (poei_opt_local_columns). */
void poei_opt_hessian_scatter(const opt_hessian *h, const double *H, int first, double scale,
                              double *values);
static inline int poei_opt_local_columns(const opt_view *v)
{
    return (v->tr->basis.degree + 1) * v->tr->n + (v->ixT >= 0) + (v->ixm >= 0);
}

/* How much of a term's curvature poe_nlp_hessian_values has. */
enum {
    OPT_CURVATURE_NONE,     /* none: the term is linear in x */
    OPT_CURVATURE_EXACT,    /* its Hessian ops give it */
    OPT_CURVATURE_LEFT_OUT  /* not computed: the matrix is then not the Lagrangian's Hessian */
};

/* Dense-grid checks (refine.c; docs/adding_a_term.md, "A term that
 * refines"). A row term whose rows bound a function of the motion between
 * its evaluation times (a torque, a point's height, a loop's closure)
 * evaluates that function on a grid and reports, for each of its entries (a
 * limit kind: "torque"; a Cartesian entry; ...), the largest violation
 * there and the local maxima of the violation that exceed the entry's
 * tolerance. The solve then adds rows at those maxima (refine) and solves
 * again, warm, until every entry is within its tolerance. The same check
 * on a 2 kHz grid is the result's dense_violation. */
typedef struct opt_dense {
    const char *label;     /* set by the term: the entry's kind, e.g. "torque" (a static
                              string) */
    int         item;      /* set by the term: which of its kind (a [[cartesian]] entry's
                              index), or -1 */
    double      tolerance; /* set by the term: a violation up to this holds */
    double      violation; /* the largest over the grid (0: none): relative to the limit,
                              or absolute (m, rad) for a geometric bound, as the term says */
    int         count;     /* violated local maxima found (may exceed max: the first max
                              are kept) */
    int         max;       /* room in s and index */
    poe_real   *s;         /* where they are (fractions of T, between the grid's times
                              where the term interpolates its peak) */
    int        *index;     /* what is violated there, in the term's numbering (a joint) */
} opt_dense;

/* The local maxima of one violation function along a grid (refine.c): fed
 * its values at the grid's times in order, then ended, it raises
 * out->violation to the largest value, and records (index, the time) of
 * every local maximum whose peak, interpolated by the parabola through it
 * and its neighbours, is above out->tolerance. A maximum fed as a kink
 * (the function's slope may jump there, poei_opt_kink) is its own peak:
 * a parabola through a kink overshoots it, in value and time. */
typedef struct opt_peaks {
    int      seen; /* values fed so far */
    poe_real s[3];
    double   e[3];
    int      kink[3];
} opt_peaks;
/* A refining term adds no row within this (in s) of one it has. */
#define OPT_REFINE_APART 1e-9
void poei_opt_peaks_feed(opt_peaks *p, poe_real s, double e, int kink, int index,
                         opt_dense *out);
/* 1 when s, in the span of basis function first (poe_bspline_basis), is an
 * interior knot where a function of the path's derivatives up to order
 * has a kink: the order-th derivative of a degree-p spline is C^(p-order-1)
 * there (a cubic's acceleration, and so its torques, bend at its knots). */
int poei_opt_kink(const poe_bspline *b, int first, poe_real s, int order);
void poei_opt_peaks_end(opt_peaks *p, int index, opt_dense *out);

/* One cost or row kind. Every function may be NULL where the term has
 * nothing of the kind; self is what create made (may be NULL). */
typedef struct opt_term_ops {
    const char *name;
    int (*applies)(const poe_opt_problem *pb); /* part of pb's NLP */
    poe_status (*create)(opt_build *b, void **self, const char **why);
    void (*destroy)(void *self);
    /* its variables: narrows xl, xu (nx each; any variable's), sets its own
     * initial values, reads them from x into the view */
    void (*bounds)(const void *self, const opt_view *v, double *xl, double *xu);
    void (*initial)(const void *self, const opt_view *v, double *x);
    poe_status (*unpack)(void *self, const double *x, opt_view *v);
    /* adds its cost to *f and, with gP not NULL, its gradient: with respect
     * to the control points to gP (m x n; the path pulls it back to x) and
     * to the other variables to grad */
    poe_status (*cost)(void *self, const opt_view *v, double *f, poe_real *gP, double *grad);
    /* its part of the effort J (poe_nlp_effort) */
    poe_status (*effort)(void *self, const opt_view *v, double *J);
    /* rows: their number, times (path rows, any order), bounds,
     * columns, values and Jacobian values (all by the term's rows) */
    int (*rows)(const void *self);
    poe_real (*row_time)(const void *self, int r);
    void (*row_bounds)(const void *self, double *gl, double *gu);
    /* what row r constrains (poe_nlp_row_info): its joint (or a Cartesian
     * row's component) and entry (a Cartesian constraint); NULL: -1, -1 */
    void (*row_entry)(const void *self, int r, int *joint, int *entry);
    void (*row_columns)(const void *self, const opt_view *v, int r, opt_columns *c);
    poe_status (*constraints)(void *self, const opt_view *v, double *g);
    poe_status (*jacobian)(void *self, const opt_view *v, const opt_structure *s,
                           double *values);
    /* the Hessian: a cost's, scale times it, into values, and with second
     * not NULL its least-squares residual curvature into second (hessian.c
     * checks the sum); a row's, lambda times it, into values: called for
     * every row in the NLP's order, then rows_done once */
    int curvature;
    poe_status (*cost_hessian)(void *self, const opt_view *v, const opt_hessian *h,
                               double scale, double *values, double *second);
    poe_status (*row_hessian)(void *self, const opt_view *v, const opt_hessian *h, int r,
                              double lambda, double *values);
    poe_status (*rows_done)(void *self, const opt_view *v, const opt_hessian *h,
                            double *values);
    /* dense-grid checks (opt_dense): the number of entries (0: none now),
     * the check of each on the count times s (increasing, in [0, 1]) into
     * out[0 .. entries - 1] (their max, s and index set by the caller), and
     * (NULL: it does not refine, its rows hold everywhere or it only
     * reports) rows added at the maxima that the check found, after which
     * the NLP lays its rows out again */
    int (*dense_entries)(const void *self);
    poe_status (*dense)(void *self, const opt_view *v, const poe_real *s, int count,
                        opt_dense *out);
    poe_status (*refine)(void *self, const opt_view *v, const opt_dense *found);
} opt_term_ops;

/* A term of an NLP. */
typedef struct opt_term {
    const opt_term_ops *ops;
    void               *self;
    int                 rows, row_offset; /* its rows in the NLP's internal order */
    int                 nz_offset;        /* and its Jacobian values */
    opt_structure       jac;
} opt_term;

/* A path parameterization. */
typedef struct opt_path_ops {
    const char *name;
    poe_status (*check)(const poe_opt_problem *pb, const char **why); /* what it refuses */
    const opt_term_ops *const *terms; /* its NLP's terms, in order, NULL-terminated */
    poe_status (*create)(opt_build *b, void **self, const char **why); /* adds its variables */
    void (*destroy)(void *self);
    void (*bounds)(const void *self, double *xl, double *xu); /* its variables' */
    void (*initial)(const void *self, double *x);
    poe_status (*unpack)(void *self, const double *x, opt_view *v); /* the motion at x */
    void (*pullback)(void *self, const poe_real *gP, double *grad); /* adds to grad */
    const char *no_hessian;   /* NULL: hessian.c covers it; else why not */
    const char *initial_hint; /* the message when the cost fails at the initial guess, or
                                 NULL for the general one */
} opt_path_ops;

extern const opt_path_ops poei_opt_path_splines, poei_opt_path_integrated;
extern const opt_term_ops poei_opt_effort, poei_opt_terminal, poei_opt_payload,
    poei_opt_duration, poei_opt_joint_limits, poei_opt_velocity_rows, poei_opt_acceleration_rows,
    poei_opt_jerk_rows, poei_opt_hull_velocity, poei_opt_hull_acceleration, poei_opt_hull_jerk,
    poei_opt_torque_rows, poei_opt_passive_rows, poei_opt_cartesian_waypoints,
    poei_opt_cartesian_path, poei_opt_loop_rows, poei_opt_velocity_cost,
    poei_opt_acceleration_cost, poei_opt_jerk_cost, poei_opt_mimic_rows;

/* The path of problem pb. */
const opt_path_ops *poei_opt_path_of(const poe_opt_problem *pb);

/* A limit of poe_opt_limits that bounds (> 0 and finite); one of limit[0 ..
 * n - 1]; any velocity, acceleration, jerk or torque limit of pb
 * (problem.c). */
int poei_opt_limited(poe_real limit);
int poei_opt_any_limit(const poe_real *limit, int n);
int poei_opt_has_limits(const poe_opt_problem *pb);
/* The terms with a table per derivative order (term_hull_rows.c,
 * term_sampled_rows.c): from create(b, order, self, why), the create and
 * the applies (limits of that order bounded by method) of each order. */
#define OPT_PER_ORDER(create, method)                                                            \
    static poe_status create_velocity(opt_build *b, void **self, const char **why)             \
    {                                                                                            \
        return create(b, 1, self, why);                                                          \
    }                                                                                            \
    static poe_status create_acceleration(opt_build *b, void **self, const char **why)         \
    {                                                                                            \
        return create(b, 2, self, why);                                                          \
    }                                                                                            \
    static poe_status create_jerk(opt_build *b, void **self, const char **why)                 \
    {                                                                                            \
        return create(b, 3, self, why);                                                          \
    }                                                                                            \
    static int limits_velocity(const poe_opt_problem *pb)                                        \
    {                                                                                            \
        return poei_opt_derivative_limited(pb, 1, method);                                       \
    }                                                                                            \
    static int limits_acceleration(const poe_opt_problem *pb)                                    \
    {                                                                                            \
        return poei_opt_derivative_limited(pb, 2, method);                                       \
    }                                                                                            \
    static int limits_jerk(const poe_opt_problem *pb)                                            \
    {                                                                                            \
        return poei_opt_derivative_limited(pb, 3, method);                                       \
    }

/* The table of such a term named label: its file's functions destroy,
 * rows, row_time, row_bounds, row_entry, row_columns, constraints,
 * jacobian, row_hessian (exact), dense_entries and dense. */
#define OPT_ORDER_ROWS(label, applies_fn, create_fn)                                            \
    {                                                                                            \
        .name = label, .applies = applies_fn, .create = create_fn, .destroy = destroy,           \
        .rows = rows, .row_time = row_time, .row_bounds = row_bounds, .row_entry = row_entry,    \
        .row_columns = row_columns, .constraints = constraints, .jacobian = jacobian,            \
        .curvature = OPT_CURVATURE_EXACT, .row_hessian = row_hessian,                            \
        .dense_entries = dense_entries, .dense = dense                                           \
    }

/* Some limit of derivative order `order` of pb, bounded by method
 * (POE_LIMITS_HULL or _SAMPLED). */
int poei_opt_derivative_limited(const poe_opt_problem *pb, int order, int method);

/* The limits of derivative order 1, 2, 3: velocity, acceleration, jerk. */
const poe_real *poei_opt_derivative_limits(const poe_opt_problem *pb, int order);

/* The dense check of the derivative limits of order r (refine.c): |q_j^(r)|
 * against its limit on the count times s, each joint that is a B-spline
 * with a limit tracked (relative to the limit), into out (labelled
 * "velocity", "acceleration" or "jerk"; it does not refine). */
poe_status poei_opt_derivative_dense(const opt_view *v, int order, const poe_real *s, int count,
                                     opt_dense *out);

/* The checks of every joint's ends, weights and boundary velocities
 * (problem.c), for the paths whose joints have them. */
poe_status poei_opt_check_joints(const poe_opt_problem *pb, const char **why);

/* The NLP's parts (nlp.c): the view at x (unpacked) or without an iterate,
 * its terms, the term and local index of row r, and its path's state. */
poe_status poei_opt_nlp_view(poe_nlp *nlp, const double *x, opt_view *v);
void poei_opt_nlp_view_of(poe_nlp *nlp, opt_view *v);
/* The NLP of pb (*nlp, NULL when it cannot be made) at a solution x of
 * poe_opt_solve (*xd: x in double, allocated; NULL on failure); the caller
 * destroys both whatever the status. */
poe_status poei_opt_nlp_solution(const poe_opt_problem *pb, const poe_real *x, poe_nlp **nlp,
                                 double **xd, opt_view *v);
const opt_term *poei_opt_nlp_terms(const poe_nlp *nlp, int *count);
poe_status poei_opt_nlp_term_cost(poe_nlp *nlp, int t, const double *x, double *f,
                                  double *grad); /* term t's alone, as poe_nlp_cost */
const opt_term *poei_opt_nlp_row(const poe_nlp *nlp, int r, int *local);
void *poei_opt_nlp_path(const poe_nlp *nlp, const opt_path_ops *ops); /* NULL: not ops */
const char *poei_opt_nlp_initial_hint(const poe_nlp *nlp);
/* After terms added rows (refine): the rows and the Jacobian laid out again;
 * the variables, the Hessian's structure and each term's earlier rows (by
 * the term's numbering) stay. */
poe_status poei_opt_nlp_relayout(poe_nlp *nlp);
const char *poei_opt_nlp_no_hessian(const poe_nlp *nlp);

/* The dense checks of an NLP's terms at x (refine.c): every entry of every
 * term with dense_entries, on one grid. */
typedef struct opt_checks {
    int        count;  /* entries */
    opt_dense *entry;
    int       *term;   /* the term of each entry */
    poe_real  *s;      /* storage of the entries' maxima: max each */
    int       *index;
} opt_checks;

/* The grid of the refinement: uniform in s on each knot span, with at
 * least OPT_REFINE_POINTS points per span and OPT_REFINE_RATE per second of
 * the motion (at the view's duration), the rate of the result's dense
 * check: near an active limit a violation between rows is a narrow bump
 * of 1e-4 of the limit, which a coarser grid steps over. *s is allocated
 * (the caller frees it). */
#define OPT_REFINE_POINTS 20
#define OPT_REFINE_RATE 2000.0

poe_status poei_opt_refine_grid(const poe_nlp *nlp, poe_real **s, int *count);
/* The checks at x on the count times s, each entry keeping max maxima;
 * poei_opt_checks_free frees them (also after a failure). */
poe_status poei_opt_checks_run(poe_nlp *nlp, const double *x, const poe_real *s, int count,
                               int max, opt_checks *c);
void poei_opt_checks_free(opt_checks *c);
/* 1 when every entry of a term that refines is within its tolerance, with
 * no interpolated peak above it. */
int poei_opt_checks_hold(const poe_nlp *nlp, const opt_checks *c);
/* Rows at the maxima of the entries beyond their tolerance, for the terms
 * that refine, and the NLP laid out again (poei_opt_nlp_relayout); *added
 * receives the number of rows added. */
poe_status poei_opt_refine(poe_nlp *nlp, const opt_checks *c, int *added);
/* The NLP's row number of row `local` of term t. */
int poei_opt_nlp_row_number(const poe_nlp *nlp, int t, int local);

/* The joint B-splines (path_splines.c), which the integrated path shares. */
typedef struct opt_splines opt_splines;
poe_status poei_opt_splines_create(opt_build *b, opt_splines **s, const char **why);
void poei_opt_splines_destroy(void *s);
void poei_opt_splines_bounds(const void *s, double *xl, double *xu);
void poei_opt_splines_initial(const void *s, double *x);
poe_status poei_opt_splines_unpack(void *s, const double *x, opt_view *v);
void poei_opt_splines_fix(opt_splines *s, int j); /* joint j held at its start */

#endif
