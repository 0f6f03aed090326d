/* poe/opt.h - optimal motions: the B-spline trajectory problem of
 * Bobrow et al. (2001), section 2.3, solved with Ipopt (libpoe_opt).
 *
 * Variables x: the trajectory variables of poe/trajectory.h (free start,
 * interior control points, free end), then the duration T if it is free,
 * then the payload mass if there is a payload. Cost:
 *
 *   cost.effort J(P, T) + cost.passive Jp(P, T) + Phi(q(T)) - cost.payload m_payload
 *     + Jv + Ja + Jj + cost.duration T
 *
 * with J the effort of poe/effort.h (drive terms included when enabled),
 * Phi = 1/2 sum_j terminal_weight_j (q_j(T) - terminal_target_j)^2 and
 * Jv, Ja, Jj = sum_j w_j integral_0^T 1/2 (d^r q_j/dt^r)^2 dt for r = 1, 2, 3
 * with the weights w_j of cost.velocity, cost.acceleration, cost.jerk.
 * Constraints, each optional: joint position limits as bounds on control
 * points (convex hull); velocity, acceleration and jerk limits on the
 * control points of the derivative's B-spline (convex hull, every instant)
 * or at check_points times t_k = k T / (K - 1), k = 0..K-1 (sampled rows);
 * torque limits at the check times, refined on a dense grid; zero torque
 * on passive joints at the check times;
 * Cartesian entries on a point of a link: waypoints (its position and
 * optionally its link's orientation at an instant) and path constraints
 * (bounds on its position and on a link axis' tilt over an interval,
 * refined on the dense grid). All derivatives are exact: spline basis,
 * RNEA derivatives, forward kinematics, and dtau/dm = RNEA of the payload's
 * unit inertia.
 *
 * Payload model: a rigid body of fixed shape whose inertia scales with its
 * mass, m * payload.unit (the inertia of 1 kg of it in the link's frame),
 * added to link payload.link; since RNEA is linear in the inertia,
 * tau = tau_0 + m tau_unit, and the mass is one more variable.
 *
 * This library allocates (Ipopt does); the core (libpoe) stays free of it. */
#ifndef POE_OPT_H
#define POE_OPT_H

#include "poe/poe.h"

/* When a Cartesian entry applies (poe_cartesian.when): at an instant (a
 * waypoint: the point at a target) or over an interval (a path constraint:
 * bounds on the point and on a tilt). */
#define POE_CARTESIAN_START    0 /* t = 0 */
#define POE_CARTESIAN_END      1 /* t = T */
#define POE_CARTESIAN_TIME     2 /* t = time[0] [s], in [0, T] (a fixed duration) */
#define POE_CARTESIAN_FRACTION 3 /* t = time[0] T, time[0] in [0, 1] */
#define POE_CARTESIAN_DURING   4 /* time[0] <= t <= time[1] [s] (a fixed duration) */
#define POE_CARTESIAN_DURING_FRACTION 5 /* time[0] T <= t <= time[1] T, in [0, 1] */

/* A point of a link and, at an instant, where it must be (its components
 * position_axes) with the link's orientation (the components
 * rotation_axes of log(target.R^T R)); or, over an interval, bounds on its
 * position (base frame) and on the angle between a link axis and `up`. At
 * an end that is fixed (not free_start, free_end) an instant holds there
 * already or the problem is refused; elsewhere its rows are equalities at
 * that instant. An interval's rows are at the check times inside it and
 * its ends, and more where the solve finds the bounds violated between
 * them (libpoe/opt/term_cartesian_path.c). */
typedef struct poe_cartesian {
    int           link;         /* the link carrying the point */
    poe_real      point[3];     /* the point in the link frame [m] */
    int           when;         /* POE_CARTESIAN_START .. _DURING_FRACTION */
    poe_real      time[2];      /* the instant (time[0]) or the interval, as `when` says */
    /* an instant */
    poe_transform target;       /* target.p: where the point must be (base frame) [m];
                                   target.R: the link's axes */
    int           position_axes;/* bits 0, 1, 2: constrain x, y, z of the point (7: all) */
    int           rotation_axes;/* bits 0, 1, 2: components of log(target.R^T R) (0: none,
                                   7: the whole orientation); a planar problem names only
                                   the axes that can move, so that no row is identically 0 */
    /* an interval */
    int           lower_axes, upper_axes; /* bits 0, 1, 2: x, y, z of the point bounded */
    poe_real      lower[3], upper[3];     /* lower[a] <= point_a <= upper[a] (base frame) [m] */
    poe_real      tilt;         /* 0: none; in (0, pi): the angle between R axis (the link's
                                   axis in the base frame) and up stays <= tilt [rad], as
                                   up . R axis >= cos(tilt) */
    poe_real      axis[3];      /* a direction in the link frame (normalized here) */
    poe_real      up[3];        /* a direction in the base frame (normalized here) */
} poe_cartesian;

/* The paths: the variables' B-splines, their ends and the duration. */
typedef struct poe_opt_trajectory {
    int            degree;          /* 3 or 5 */
    int            control_points;  /* per joint, the repeated ends included */
    int            free_start, free_end;
    poe_real       q_start[POE_MAX_JOINTS], q_end[POE_MAX_JOINTS]; /* fixed ends, or the
                                   initial guess of free ones */
    const poe_real *initial;    /* NULL: the straight line from q_start to q_end; else the
                                   initial trajectory variables */
    int            locked[POE_MAX_JOINTS]; /* 1: the joint stays at q_start (its variables are
                                   fixed by their bounds; q_end must equal q_start) */
    int            rest_start, rest_end; /* 1 (the default): at rest at that end; 0: the
                                   velocity there is free, or set where *_velocity_set */
    int            start_velocity_set[POE_MAX_JOINTS], end_velocity_set[POE_MAX_JOINTS];
    poe_real       start_velocity[POE_MAX_JOINTS], end_velocity[POE_MAX_JOINTS]; /* [rad/s
                                   or m/s]: equality constraints on qd_j(0), qd_j(T) */
    poe_real       duration;    /* T [s], the initial guess when free */
    poe_real       duration_min, duration_max; /* T free within them when min < max */
} poe_opt_trajectory;

/* The weights of the cost (see the top of the file). */
typedef struct poe_opt_cost {
    poe_real effort;                          /* on J */
    poe_real weights[POE_MAX_JOINTS];         /* w_j inside J */
    int      quadrature_points;               /* Gauss-Legendre points per knot span */
    poe_real terminal_weight[POE_MAX_JOINTS], terminal_target[POE_MAX_JOINTS]; /* Phi */
    poe_real passive;  /* on Jp = integral 1/2 |tau_passive|^2 dt: with the zero-torque rows
                          at the check times, it keeps the passive torques small between them */
    poe_real payload;  /* on the payload mass, subtracted [1/kg] */
    poe_real velocity[POE_MAX_JOINTS];     /* w_j of Jv = sum_j w_j integral 1/2 qd_j^2 dt */
    poe_real acceleration[POE_MAX_JOINTS]; /* of Ja, the same of qdd_j */
    poe_real jerk[POE_MAX_JOINTS];         /* of Jj, the same of the third derivative */
    poe_real duration; /* on T [1/s], with a free duration: effort traded for time (and the
                          minimum time with no other cost) */
} poe_opt_cost;

/* The constraints on the joints. Position limits come from the model;
 * the others are given per joint (poe_opt_model_limits copies the model's
 * velocity and effort limits), 0 or an infinity for none (a negative or
 * NaN limit is refused). */
#define POE_LIMITS_HULL    0 /* derivative limits by the convex hull of the derivative's
                                control points: linear rows that bound every instant */
#define POE_LIMITS_SAMPLED 1 /* derivative limits at the check times only */
typedef struct poe_opt_limits {
    int      position;                     /* 1: the model's position limits */
    poe_real velocity[POE_MAX_JOINTS];     /* |qd_j| [rad/s or m/s] */
    poe_real acceleration[POE_MAX_JOINTS]; /* |qdd_j| [rad/s^2 or m/s^2] */
    poe_real jerk[POE_MAX_JOINTS];         /* |d3q_j/dt3| [rad/s^3 or m/s^3] */
    poe_real torque[POE_MAX_JOINTS];       /* |tau_j| [N m or N], actuated joints */
    int      method;                       /* POE_LIMITS_HULL (the default) or _SAMPLED: how
                                              velocity, acceleration and jerk are bounded */
    int      check_points;                 /* K >= 2 check times t_k = k T / (K - 1) of the
                                              sampled rows and the torque rows' first */
    int      refine;                       /* passes of dense-grid refinement at most (0:
                                              none): after a solve, the torques are checked
                                              on a grid of at least 20 points per knot span
                                              and 2000 per second, rows are added at the
                                              violated local maxima and the problem is solved
                                              again from the solution, until the torques hold
                                              there to 1e-4 of their limits */
} poe_opt_limits;

/* A payload of fixed shape and free mass on one link. */
typedef struct poe_opt_payload {
    int         link;             /* -1: none */
    poe_inertia unit;             /* the inertia of 1 kg of it in the link's frame */
    poe_real    mass, min, max;   /* [kg]: the initial mass and its bounds */
} poe_opt_payload;

/* Armature and friction (poe/actuator.h) in the torques and the effort. */
typedef struct poe_opt_drives {
    int      enabled;
    poe_real armature[POE_MAX_JOINTS], viscous[POE_MAX_JOINTS], coulomb[POE_MAX_JOINTS];
    poe_real coulomb_speed;      /* the tanh smoothing speed [rad/s or m/s] */
} poe_opt_drives;

/* How the variables become the motion (poe_opt_problem.path). */
#define POE_PATH_SPLINES          0 /* every joint a B-spline (the default) */
#define POE_PATH_INTEGRATED       1 /* the passive joints integrated (RK4) from their start
                                       and start_velocity under zero torque, the hybrid
                                       dynamics (libpoe/opt/flight.c), the actuated ones
                                       B-splines; J is integrated with them. Needs a fixed
                                       duration and start, no payload, drives, velocity or
                                       torque limits or Cartesian constraints */

/* The settings of POE_PATH_INTEGRATED. */
typedef struct poe_opt_integrated {
    int steps;                   /* RK4 steps over [0, T]; 0: T / 5 ms */
} poe_opt_integrated;

/* Loop closures (poe/loops.h) on a path of joint B-splines
 * (docs/closed_chains.md): rows hold each loop's closure error within half
 * its tolerance at the effort's quadrature nodes, the check times and the
 * extra times; the torques are the tree's plus the cut wrenches of least
 * effort (w-weighted, over the actuated joints) that hold the passive
 * joints' torques at zero, tau = RNEA + drives + J_c^T w, at every instant. */
typedef struct poe_opt_loops {
    int             count;                     /* 0: none */
    poe_loop        loop[POE_MAX_LOOPS];
    poe_real        tolerance[POE_MAX_LOOPS];  /* [m or rad] > 0 */
    int             nextra;                    /* more times for the rows: fractions s = t / T */
    const poe_real *extra;                     /* in (0, 1), increasing */
} poe_opt_loops;

/* Mimic joints (a URDF's <mimic>): joint[k] of the model follows master[k],
 * q_joint = multiplier q_master + offset, at every instant (a master that
 * is itself a mimic is refused; master -1: it follows a fixed joint and
 * stays at its offset, locked). With them the torques of every term are
 * those of the independent joints, tau' = C^T tau (tau of the whole tree,
 * C = dq_tree/dq the coupling): the mimic's torque lands on its master
 * times the multiplier and is 0 on the mimic itself (libpoe/opt/mimic.c);
 * linear rows on the control points hold each mimic's the affine image
 * of its master's, which holds the tree's motion to the relation since
 * the basis is a partition of unity (term_mimic_rows.c). A mimic's torque
 * weight and limit act on its torque, 0, and its derivative limits on its
 * own curve: give the masters the limits (the Python front end gives the
 * mimics none). Its fixed ends and given velocities must follow the
 * masters'. With POE_PATH_SPLINES and no loops. */
typedef struct poe_opt_mimic {
    int      count;                     /* 0: none */
    int      joint[POE_MAX_JOINTS], master[POE_MAX_JOINTS];
    poe_real multiplier[POE_MAX_JOINTS], offset[POE_MAX_JOINTS];
} poe_opt_mimic;

/* The problem: what every parameterization shares, then the
 * parameterization and its own settings. */
typedef struct poe_opt_problem {
    const poe_model   *model;      /* validated; gravity, limits and passive flags come
                                      from it */
    poe_opt_trajectory trajectory;
    poe_opt_cost       cost;
    poe_opt_limits     limits;
    int                ncartesian; /* Cartesian entries (waypoints, path constraints) */
    const poe_cartesian *cartesian;/* ncartesian of them (caller-owned, read while an NLP of
                                      the problem lives) */
    poe_opt_payload    payload;
    poe_opt_drives     drives;
    poe_opt_loops      loops;      /* with POE_PATH_SPLINES */
    poe_opt_mimic      mimic;      /* with POE_PATH_SPLINES, without loops */
    int                path;       /* POE_PATH_SPLINES or POE_PATH_INTEGRATED */
    poe_opt_integrated integrated; /* path == POE_PATH_INTEGRATED */
} poe_opt_problem;

/* A row the refinement added (poe_opt_options.added), as poe_nlp_row_info
 * names it: its term's name ("torque rows"), joint (-1: none), entry (-1:
 * none) and time s = t / T. */
typedef struct poe_opt_added_row {
    const char *term;
    int         joint, entry;
    poe_real    s;
} poe_opt_added_row;

typedef struct poe_opt_options {
    double tol;               /* Ipopt tol */
    int    max_iter;
    double max_cpu_time;      /* [s] */
    int    print_level;       /* Ipopt's, 0 = silent */
    int    finite_differences;/* 1: gradients and Jacobians by central differences instead
                                 of the exact ones (for comparison) */
    int    derivative_test;   /* 1: Ipopt's first-order derivative test */
    int    lbfgs_history;     /* pairs kept by the limited-memory quasi-Newton Hessian (the
                                 paper's method); 0 (the default): twice the number of
                                 variables, at least 50 and at most 200 (bench/README.md
                                 has the measurements behind it) */
    const char *ipopt;        /* NULL, or more Ipopt options: lines "name value" (an integer,
                                 a number or a string, tried in that order) */
    /* called at each iteration; return 0 to stop (status User_Requested_Stop) */
    int  (*progress)(void *user, int iter, double cost, double violation);
    void  *user;
    struct poe_opt_added_row *added; /* NULL, or room for added_max: receives the rows the
                                 dense-grid refinement added (poe_opt_result.added_rows of
                                 them, the first added_max stored), for another solver to
                                 build the NLP poe ended with */
    int    added_max;
    int    hessian;           /* POE_HESSIAN_LIMITED_MEMORY by default (the paper's
                                 method). AUTO: NEWTON where poe_nlp_hessian_complete
                                 (every joint a B-spline) and the gradients exact; else
                                 LIMITED_MEMORY */
} poe_opt_options;

#define POE_HESSIAN_AUTO           0
#define POE_HESSIAN_LIMITED_MEMORY 1 /* quasi-Newton (L-BFGS), the paper's method */
#define POE_HESSIAN_GAUSS_NEWTON   2 /* the effort's J_R^T J_R */
#define POE_HESSIAN_NEWTON         3 /* the effort's whole Hessian */

typedef struct poe_opt_result {
    int         status;        /* Ipopt's ApplicationReturnStatus */
    const char *status_name;   /* its name, "Solve_Succeeded", ... */
    double      cost, initial_cost;
    double      effort, initial_effort;  /* J alone */
    double      violation;     /* max constraint violation at the solution */
    int         iterations;
    double      solve_time;    /* wall clock [s] */
    double      duration, payload;
    int         hessian;       /* the Hessian used: a POE_HESSIAN_ value other than AUTO */
    int         rows;          /* constraint rows of the last NLP solved */
    int         refine_passes; /* solves after the first, each with rows added (limits.refine) */
    int         added_rows;    /* rows those passes added */
    int         refined;       /* 1: every refined limit holds on the refinement's grid to its
                                  tolerance (or none is refined); 0: the pass limit came
                                  first, or a pass added no row */
} poe_opt_result;

/* Fills a problem with defaults for model m: cubic, 8 control points, fixed
 * ends at 0, T = 1 s fixed, effort weight 1, w = 1, 8 quadrature points, no
 * terminal cost, position limits on, other limits none (by the hull when
 * given), 50 check points, 10 refinement passes, no
 * payload (link -1), no drives, no Cartesian constraints, every joint a
 * B-spline (POE_PATH_SPLINES). */
poe_status poe_opt_problem_defaults(poe_opt_problem *pb, const poe_model *m);

/* Copies model m's velocity limits (velocity) and effort limits (torque)
 * into pb->limits, an infinite one as none. */
poe_status poe_opt_model_limits(poe_opt_problem *pb, const poe_model *m, int velocity,
                                int torque);

/* Options: tol 1e-8, 3000 iterations, 600 s, silent, exact derivatives,
 * the limited-memory Hessian with the automatic history. The low-rank
 * quasi-Newton update is folded into the factored KKT system (Ipopt's
 * limited_memory_aug_solver = extended): one solve per step instead of two
 * per stored pair. */
poe_status poe_opt_options_defaults(poe_opt_options *o);

/* The number of variables of the problem, -1 if it is invalid. */
int poe_opt_num_variables(const poe_opt_problem *pb);

/* Checks the problem; on failure *why (may be NULL) receives a static
 * message naming the problem. */
poe_status poe_opt_check(const poe_opt_problem *pb, const char **why);

/* How far Cartesian entry c is from holding where the motion cannot move
 * it, at a fixed start or end (m or rad: the largest of its components'
 * distances from their targets, or outside their bounds): *gap, and *end
 * the end where it is above POE_CARTESIAN_FIXED_GAP, 0 (the start) or 1
 * (the end), which poe_opt_check refuses, or -1 (it holds). */
#define POE_CARTESIAN_FIXED_GAP 1e-6
poe_status poe_opt_cartesian_gap(const poe_opt_problem *pb, int c, double *gap, int *end);

/* Solves; x (poe_opt_num_variables values) receives the iterate Ipopt ends
 * on, whatever its status. Returns a poe_status for a problem that cannot be
 * set up (then *why says why); the solver's own outcome is in res. */
poe_status poe_opt_solve(const poe_opt_problem *pb, const poe_opt_options *o, poe_real *x,
                         poe_opt_result *res, const char **why);

/* Refinement (poe_opt_solve_refined): solve, split every knot span of the
 * solution's B-splines at its midpoint (Boehm's knot insertion,
 * poe_bspline_subdivide: m control points become 2 (m - p) + p, the basis
 * stays clamped uniform and the motion is the same, so the finer problem
 * starts at the coarser optimum's cost), solve again from there, and so on
 * until the cost changes by less than tol (relative) from one level to the
 * next, or the next level would have more than max_points control points. */
typedef struct poe_opt_refinement {
    double tol;         /* >= 0: |cost_k - cost_(k-1)| <= tol |cost_(k-1)| ends it */
    int    max_points;  /* the most control points per joint, at least the problem's and
                           at most POE_MAX_CONTROL_POINTS */
} poe_opt_refinement;

#define POE_OPT_MAX_LEVELS 8

/* One level of a refined solve. */
typedef struct poe_opt_level {
    int    control_points;
    int    status;              /* Ipopt's ApplicationReturnStatus */
    double cost, initial_cost;  /* at the solution, and at the start (the coarser level's
                                   solution on this level's basis) */
    double effort, violation;
    int    iterations;
    double solve_time;          /* [s] */
} poe_opt_level;

typedef struct poe_opt_levels {
    int           count;
    int           converged;    /* 1: the last change was within tol */
    poe_opt_level level[POE_OPT_MAX_LEVELS];
} poe_opt_levels;

/* The control points of the coarsest level that poe_opt_solve_refined
 * starts from when the problem leaves the count to it (the problem file's
 * control_points = "auto"): max_points - p knot spans halved while at least
 * 15 remain (cubic, 256: 18, then 33, 63, 123 and 243; 64: 18, 33, 63; 40: 21, then 39);
 * -1 for a degree that is not 3 or 5 or a max_points below degree + 1
 * (quintic: degree + 2) or above POE_MAX_CONTROL_POINTS. About 15 spans:
 * cheap to solve and to screen starts on (a multi-start), yet fine enough
 * that its optima lie in the finer levels' basins (docs/problems.md,
 * Refinement). */
int poe_opt_refine_start(int degree, int max_points);

/* The control points of the level after one of m: each of the m - p spans
 * of the clamped uniform basis split in two, 2 (m - p) + p. */
int poe_opt_refine_next(int degree, int m);

/* Whether the next level may start from a level that ended with this
 * Ipopt status and constraint violation: solved (Solve_Succeeded,
 * Solved_To_Acceptable_Level), or out of iterations
 * (Maximum_Iterations_Exceeded) at a point within its rows to 1e-6, from
 * which the finer level solves on. */
int poe_opt_refinable(int status, double violation);

/* One step of it: fine = pb with 2 (m - p) + p control points, starting
 * from the solution x of pb (clamped into its bounds) moved exactly onto
 * the finer basis: its trajectory variables written to xi ((2 (m - p) + p)
 * n values suffice), to which fine->trajectory.initial points, its
 * duration and payload mass; its check times at least one at each knot
 * (limits.check_points raised to the spans + 1). fine may be pb.
 * POE_ERR_SIZE when the finer basis would exceed POE_MAX_CONTROL_POINTS. */
poe_status poe_opt_refine_problem(const poe_opt_problem *pb, const poe_real *x,
                                  poe_opt_problem *fine, poe_real *xi, const char **why);

/* poe_opt_solve at pb's control points, then refined as above: each level
 * warm-started from the last (the duration and the payload mass too, and
 * the iterate clamped into its bounds first), until converged, or
 * max_points, or a level whose status is not Solve_Succeeded or
 * Solved_To_Acceptable_Level (nor Maximum_Iterations_Exceeded with its rows
 * held to 1e-6: the next level starts from that point; poe_opt_refinable).
 * x receives the last level's iterate: it holds
 * poe_opt_num_variables of pb with r->max_points control points; res is the
 * last level's result, with the initial cost and effort of the first level
 * and the iterations and time of all; levels records each after the
 * levels->count it holds on entry: 0, or the coarser levels solved before
 * pb (poe_opt_refine_problem made pb from the last), so that the first
 * change tested is that from the last of them. Every path whose variables
 * start from trajectory.initial; not a problem with loops. */
poe_status poe_opt_solve_refined(const poe_opt_problem *pb, const poe_opt_options *o,
                                 const poe_opt_refinement *r, poe_real *x, poe_opt_result *res,
                                 poe_opt_levels *levels, const char **why);

/* The largest violation of one kind of limit along a motion
 * (poe_opt_dense_violation). */
typedef struct poe_opt_dense {
    const char *label;     /* "velocity", "acceleration", "jerk", "torque", ... */
    int         item;      /* which of that kind (a Cartesian entry), or -1 */
    double      violation; /* the largest on the grid, relative to the limit (0: within it),
                              or in m or rad for a Cartesian bound */
    double      tolerance; /* what the solve holds it to (the refined kinds') */
} poe_opt_dense;

/* The dense check of a solution x of pb: for each limit kind of the
 * problem, the largest violation over the grid t_k = k T / (N - 1), N =
 * ceil(T rate) + 1 (rate in Hz, e.g. 2000). Returns the number of kinds
 * (the first max go to out), 0 with *status set on failure. */
int poe_opt_dense_violation(const poe_opt_problem *pb, const poe_real *x, double rate,
                            poe_opt_dense *out, int max, poe_status *status);

/* The trajectory of a solution x: control points P (m x n), the duration
 * and the payload mass (each may be NULL). */
poe_status poe_opt_decode(const poe_opt_problem *pb, const poe_real *x, poe_real *P,
                          poe_real *duration, poe_real *payload);

/* With POE_PATH_INTEGRATED: the motion of a solution x at the integration
 * grid, t_k = k T / steps for k = 0..steps: t (steps + 1 values), q, qd,
 * qdd, tau ((steps + 1) x n each; tau is 0 on the passive joints up to
 * rounding). *count receives steps + 1; the arrays must hold max rows. */
poe_status poe_opt_flight_samples(const poe_opt_problem *pb, const poe_real *x, int max,
                                  int *count, poe_real *t, poe_real *q, poe_real *qd,
                                  poe_real *qdd, poe_real *tau);

/* The torque model of the problem at N states (q, qd, qdd: N x n each) with
 * the payload mass of a solution x: tau (N x n) and, with loops, the cut
 * wrenches (N x loops x 6, (n, f) per loop as in poe/loops.h; NULL: not
 * wanted). For the joint B-splines' path. */
poe_status poe_opt_torques(const poe_opt_problem *pb, const poe_real *x, int N, const poe_real *q,
                           const poe_real *qd, const poe_real *qdd, poe_real *tau,
                           poe_real *wrench);

/* The NLP behind poe_opt_solve, for tests and other solvers: an evaluator
 * that owns its scratch (allocated). */
typedef struct poe_nlp poe_nlp;
poe_nlp *poe_nlp_create(const poe_opt_problem *pb, poe_status *st, const char **why);
void     poe_nlp_destroy(poe_nlp *nlp);
int      poe_nlp_num_variables(const poe_nlp *nlp);
int      poe_nlp_num_constraints(const poe_nlp *nlp);
int      poe_nlp_jacobian_nonzeros(const poe_nlp *nlp);
poe_status poe_nlp_bounds(const poe_nlp *nlp, double *xl, double *xu, double *gl, double *gu);
poe_status poe_nlp_initial(const poe_nlp *nlp, double *x);
/* cost and (grad not NULL) its gradient */
poe_status poe_nlp_cost(poe_nlp *nlp, const double *x, double *f, double *grad);
poe_status poe_nlp_constraints(poe_nlp *nlp, const double *x, double *g);
poe_status poe_nlp_jacobian_structure(const poe_nlp *nlp, int *row, int *col);
poe_status poe_nlp_jacobian(poe_nlp *nlp, const double *x, double *values);
/* the effort J alone at x */
poe_status poe_nlp_effort(poe_nlp *nlp, const double *x, double *J);

/* What row r constrains, for naming a violated one: *term the name of its
 * term ("velocity rows", "torque rows", "passive rows", "Cartesian rows",
 * ...), *joint its joint (a Cartesian row's component: 0..2 the position's
 * x, y, z, 3..5 the rotation's; -1: none), *entry the Cartesian constraint
 * it belongs to (-1: none) and *s its time as a fraction t / T of the
 * duration (-1: a row at an end, or at no one time). POE_ERR_SIZE when r
 * is not a row. */
poe_status poe_nlp_row_info(const poe_nlp *nlp, int r, const char **term, int *joint,
                            int *entry, poe_real *s);

/* A Hessian of the Lagrangian L = obj_factor f + sum_r lambda_r g_r for
 * Ipopt (libpoe/opt/hessian.c): the effort terms J and Jp are nonlinear
 * least squares, integral 1/2 |R(t)|^2 with R = (weights) tau, and enter by
 * their Gauss-Newton matrix integral (dR/dx)^T (dR/dx) dt (second_order 0),
 * plus the residual curvature integral R . d2R/dx2 dt (second_order 1:
 * Newton's; by forward differences of the exact RNEA vector-Jacobian
 * product at each quadrature node, so to about 1e-8 relative; 2: the same,
 * but Gauss-Newton's at an x where the whole matrix is not positive
 * definite, as poe_opt_solve uses it); the terminal cost Phi exactly;
 * the derivative costs exactly (quadratic forms, a Gauss-Newton part and
 * the curvature of T's powers); the sampled and hull derivative rows
 * exactly (they are linear in the control points; with the duration free,
 * in T as 1/T^r or T^r); the torque and passive rows as the effort's
 * curvature, by forward differences of the exact vector-Jacobian product
 * weighted by their multipliers; the Cartesian rows' position and tilt
 * exactly, their orientation residual by forward differences of the exact
 * lambda^T J (about 1e-8 relative). Not for integrated passive joints
 * (POE_ERR_ARGUMENT). The lower triangle, as sparse (row, col) pairs with
 * row >= col; the band of the B-spline basis: control points less than
 * degree + 1 apart, and T and the payload mass with everything. */
typedef struct poe_nlp_hessian poe_nlp_hessian;
poe_nlp_hessian *poe_nlp_hessian_create(poe_nlp *nlp, int second_order, poe_status *st,
                                        const char **why);
void       poe_nlp_hessian_destroy(poe_nlp_hessian *h);
int        poe_nlp_hessian_nonzeros(const poe_nlp_hessian *h);
poe_status poe_nlp_hessian_structure(const poe_nlp_hessian *h, int *row, int *col);
/* lambda (one per constraint row) may be NULL when there are none or
 * obj_factor alone is wanted */
poe_status poe_nlp_hessian_values(poe_nlp_hessian *h, const double *x, double obj_factor,
                                  const double *lambda, double *values);
/* 1 when the matrix above has the whole curvature of the constraints and
 * the effort's is all it approximates (every joint a B-spline). */
int        poe_nlp_hessian_complete(const poe_nlp *nlp);
/* With second_order 2: how many evaluations gave Newton's matrix and how
 * many Gauss-Newton's. */
void       poe_nlp_hessian_counts(const poe_nlp_hessian *h, int *newton, int *gauss_newton);

#endif
