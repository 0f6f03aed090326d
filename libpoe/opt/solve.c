/* poe_opt_solve: the NLP of nlp.c handed to Ipopt through its C interface
 * (IpStdCInterface.h; Ipopt 3.11 as in Debian 12). The Hessian is that of
 * hessian.c (Newton's) where it has the whole curvature of the constraints,
 * else quasi-Newton (limited-memory BFGS), as in the paper. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "IpStdCInterface.h"
#include "nlp.h"

/* Ipopt 3.14 renamed these types (ipnumber, ipindex, bool); this is the one
 * place that would change. */
typedef Number ip_number;
typedef Index ip_index;
typedef Bool ip_bool;

typedef struct session {
    poe_nlp *nlp;
    poe_nlp_hessian *hess; /* NULL: limited memory */
    const poe_opt_options *o;
    int nx, ng, iterations;
    double *xl, *xu, *gl, *gu; /* the bounds */
    double *x, *g;             /* the iterate and its rows */
    double *xs, *gp, *gm;      /* finite differences: a shifted point and its rows */
    double *lambda, *zl, *zu;  /* the multipliers of the rows and the bounds */
    int warm;                  /* 1: start from x and the multipliers (a refinement pass) */
} session;

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double fd_step(double x)
{
    return 1e-6 * (1 + fabs(x));
}

static ip_bool eval_f(ip_index n, ip_number *x, ip_bool new_x, ip_number *f, UserDataPtr u)
{
    (void)n;
    (void)new_x;
    return poe_nlp_cost(((session *)u)->nlp, x, f, NULL) == POE_OK;
}

/* The cost gradient, exact or by central differences. */
static ip_bool eval_grad_f(ip_index n, ip_number *x, ip_bool new_x, ip_number *grad,
                           UserDataPtr u)
{
    session *s = u;
    double f, fp, fm;
    ip_index k;
    (void)new_x;
    if (!s->o->finite_differences)
        return poe_nlp_cost(s->nlp, x, &f, grad) == POE_OK;
    memcpy(s->xs, x, sizeof(double) * (size_t)n);
    for (k = 0; k < n; ++k) {
        const double h = fd_step(x[k]);
        s->xs[k] = x[k] + h;
        if (poe_nlp_cost(s->nlp, s->xs, &fp, NULL) != POE_OK)
            return 0;
        s->xs[k] = x[k] - h;
        if (poe_nlp_cost(s->nlp, s->xs, &fm, NULL) != POE_OK)
            return 0;
        s->xs[k] = x[k];
        grad[k] = (fp - fm) / (2 * h);
    }
    return 1;
}

static ip_bool eval_g(ip_index n, ip_number *x, ip_bool new_x, ip_index m, ip_number *g,
                      UserDataPtr u)
{
    (void)n;
    (void)new_x;
    (void)m;
    return poe_nlp_constraints(((session *)u)->nlp, x, g) == POE_OK;
}

static ip_bool eval_jac_g(ip_index n, ip_number *x, ip_bool new_x, ip_index m, ip_index nele,
                          ip_index *irow, ip_index *jcol, ip_number *values, UserDataPtr u)
{
    session *s = u;
    ip_index k, z;
    (void)new_x;
    (void)m;
    if (!values) { /* the structure */
        int *r = malloc(sizeof(int) * (size_t)(nele ? nele : 1));
        int *c = malloc(sizeof(int) * (size_t)(nele ? nele : 1));
        ip_bool ok = r && c && poe_nlp_jacobian_structure(s->nlp, r, c) == POE_OK;
        for (z = 0; ok && z < nele; ++z) {
            irow[z] = r[z];
            jcol[z] = c[z];
        }
        free(r);
        free(c);
        return ok;
    }
    if (!s->o->finite_differences)
        return poe_nlp_jacobian(s->nlp, x, values) == POE_OK;
    { /* column by column: one pair of constraint evaluations per variable */
        int *r = malloc(sizeof(int) * (size_t)(nele ? nele : 1));
        int *c = malloc(sizeof(int) * (size_t)(nele ? nele : 1));
        ip_bool ok = r && c && poe_nlp_jacobian_structure(s->nlp, r, c) == POE_OK;
        memcpy(s->xs, x, sizeof(double) * (size_t)n);
        for (k = 0; ok && k < n; ++k) {
            const double h = fd_step(x[k]);
            s->xs[k] = x[k] + h;
            ok = poe_nlp_constraints(s->nlp, s->xs, s->gp) == POE_OK;
            s->xs[k] = x[k] - h;
            ok = ok && poe_nlp_constraints(s->nlp, s->xs, s->gm) == POE_OK;
            s->xs[k] = x[k];
            for (z = 0; ok && z < nele; ++z)
                if (c[z] == k)
                    values[z] = (s->gp[r[z]] - s->gm[r[z]]) / (2 * h);
        }
        free(r);
        free(c);
        return ok;
    }
}

/* The Hessian of hessian.c (never called with the limited-memory one;
 * Ipopt 3.11 wants the callback all the same). */
static ip_bool eval_h(ip_index n, ip_number *x, ip_bool new_x, ip_number obj_factor,
                      ip_index m, ip_number *lambda, ip_bool new_lambda, ip_index nele_hess,
                      ip_index *irow, ip_index *jcol, ip_number *values, UserDataPtr u)
{
    session *s = u;
    ip_index z;
    (void)n;
    (void)new_x;
    (void)m;
    (void)new_lambda;
    if (!s->hess)
        return 0;
    if (!values) {
        int *r = malloc(sizeof(int) * (size_t)(nele_hess ? nele_hess : 1));
        int *c = malloc(sizeof(int) * (size_t)(nele_hess ? nele_hess : 1));
        ip_bool ok = r && c && poe_nlp_hessian_structure(s->hess, r, c) == POE_OK;
        for (z = 0; ok && z < nele_hess; ++z) {
            irow[z] = r[z];
            jcol[z] = c[z];
        }
        free(r);
        free(c);
        return ok;
    }
    return poe_nlp_hessian_values(s->hess, x, obj_factor, lambda, values) == POE_OK;
}

static ip_bool intermediate(ip_index alg_mod, ip_index iter, ip_number obj, ip_number inf_pr,
                            ip_number inf_du, ip_number mu, ip_number d_norm,
                            ip_number regularization, ip_number alpha_du, ip_number alpha_pr,
                            ip_index ls_trials, UserDataPtr u)
{
    session *s = u;
    (void)alg_mod;
    (void)inf_du;
    (void)mu;
    (void)d_norm;
    (void)regularization;
    (void)alpha_du;
    (void)alpha_pr;
    (void)ls_trials;
    s->iterations = iter;
    return s->o->progress ? s->o->progress(s->o->user, iter, obj, inf_pr) != 0 : 1;
}

static const char *status_name(int status)
{
    switch (status) {
    case 0: return "Solve_Succeeded";
    case 1: return "Solved_To_Acceptable_Level";
    case 2: return "Infeasible_Problem_Detected";
    case 3: return "Search_Direction_Becomes_Too_Small";
    case 4: return "Diverging_Iterates";
    case 5: return "User_Requested_Stop";
    case 6: return "Feasible_Point_Found";
    case -1: return "Maximum_Iterations_Exceeded";
    case -2: return "Restoration_Failed";
    case -3: return "Error_In_Step_Computation";
    case -4: return "Maximum_CpuTime_Exceeded";
    case -10: return "Not_Enough_Degrees_Of_Freedom";
    case -11: return "Invalid_Problem_Definition";
    case -12: return "Invalid_Option";
    case -13: return "Invalid_Number_Detected";
    case -100: return "Unrecoverable_Exception";
    case -101: return "NonIpopt_Exception_Thrown";
    case -102: return "Insufficient_Memory";
    case -199: return "Internal_Error";
    default: return "Unknown_Status";
    }
}

/* max violation of the bounds and constraints at x */
static double violation(poe_nlp *nlp, const double *x, const double *xl, const double *xu,
                        const double *gl, const double *gu, double *g)
{
    const int nx = poe_nlp_num_variables(nlp), ng = poe_nlp_num_constraints(nlp);
    double v = 0;
    int k;
    if (poe_nlp_constraints(nlp, x, g) != POE_OK)
        return INFINITY;
    for (k = 0; k < nx; ++k)
        v = fmax(v, fmax(xl[k] - x[k], x[k] - xu[k]));
    for (k = 0; k < ng; ++k)
        v = fmax(v, fmax(gl[k] - g[k], g[k] - gu[k]));
    return v;
}

/* One "name value" option: an integer, a number or a string. */
static int add_option(IpoptProblem ip, char *name, char *value)
{
    char *end;
    long i = strtol(value, &end, 10);
    double d;
    if (*value && !*end)
        return AddIpoptIntOption(ip, name, (ip_index)i);
    d = strtod(value, &end);
    if (*value && !*end)
        return AddIpoptNumOption(ip, name, d);
    return AddIpoptStrOption(ip, name, value);
}

/* The lines "name value" of o->ipopt (blank lines are skipped). */
static int add_extra_options(IpoptProblem ip, const char *text)
{
    char line[256];
    while (text && *text) {
        const char *nl = strchr(text, '\n');
        const size_t len = nl ? (size_t)(nl - text) : strlen(text);
        char *name = line, *value;
        if (len >= sizeof line)
            return 0;
        memcpy(line, text, len);
        line[len] = 0;
        text += len + (nl != NULL);
        while (*name == ' ' || *name == '\t')
            ++name;
        if (!*name)
            continue;
        for (value = name; *value && *value != ' ' && *value != '\t'; ++value)
            ;
        if (!*value)
            return 0; /* a name without a value */
        *value++ = 0;
        while (*value == ' ' || *value == '\t')
            ++value;
        if (!*value || !add_option(ip, name, value))
            return 0;
    }
    return 1;
}

/* The quasi-Newton memory: as given, or twice the variables within [50, 200]. */
static int history(const poe_opt_options *o, int nx)
{
    if (o->lbfgs_history > 0)
        return o->lbfgs_history;
    return 2 * nx < 50 ? 50 : (2 * nx > 200 ? 200 : 2 * nx);
}

/* Which Hessian: as asked, or (automatic) Newton's where hessian.c has
 * the whole curvature of the Lagrangian (poe_nlp_hessian_complete) and the
 * gradients are exact, else limited memory. Gauss-Newton
 * alone is not a default: on these large-residual problems it converges
 * linearly, or stalls (tests/opt/test_nlp.c, the throw). */
static int which_hessian(const poe_opt_options *o, const poe_nlp *nlp)
{
    if (o->hessian != POE_HESSIAN_AUTO)
        return o->hessian;
    return !o->finite_differences && poe_nlp_hessian_complete(nlp) ? POE_HESSIAN_NEWTON
                                                                    : POE_HESSIAN_LIMITED_MEMORY;
}

/* poe_nlp_hessian_create's second_order for a Hessian: Newton's is
 * safeguarded by Gauss-Newton's (positive definiteness) on bounds alone;
 * with constraint rows a solution's cost Hessian need not be positive
 * definite (only on the rows' null space), so it is left to Ipopt's inertia
 * correction there: the safeguard would reject Newton's matrix at every
 * iterate (bench/README.md). */
static int second_order(int hessian, int ng)
{
    return hessian == POE_HESSIAN_GAUSS_NEWTON ? 0 : (ng == 0 ? 2 : 1);
}

static int set_options(IpoptProblem ip, const poe_opt_options *o, int nx, int exact)
{
    char sb[] = "sb", yes[] = "yes", tol[] = "tol", iter[] = "max_iter", cpu[] = "max_cpu_time";
    char pl[] = "print_level", hess[] = "hessian_approximation", lm[] = "limited-memory";
    char hist[] = "limited_memory_max_history", aug[] = "limited_memory_aug_solver";
    char ext[] = "extended", dt[] = "derivative_test", first[] = "first-order";
    char mu[] = "mu_strategy", adaptive[] = "adaptive";
    int ok = AddIpoptStrOption(ip, sb, yes) && AddIpoptNumOption(ip, tol, o->tol) &&
             AddIpoptIntOption(ip, iter, o->max_iter) &&
             AddIpoptNumOption(ip, cpu, o->max_cpu_time) &&
             AddIpoptIntOption(ip, pl, o->print_level);
    if (ok && !exact)
        ok = AddIpoptStrOption(ip, hess, lm) && AddIpoptIntOption(ip, hist, history(o, nx)) &&
             AddIpoptStrOption(ip, aug, ext);
    /* with hessian.c's: the adaptive barrier parameter, Ipopt's choice for the
     * limited-memory Hessian, not its monotone default for exact ones (fewer
     * iterations, bench/README.md); an [solver] ipopt mu_strategy still
     * overrides it */
    if (ok && exact)
        ok = AddIpoptStrOption(ip, mu, adaptive);
    if (ok && o->derivative_test)
        ok = AddIpoptStrOption(ip, dt, first);
    return ok && add_extra_options(ip, o->ipopt);
}

poe_status poe_opt_options_defaults(poe_opt_options *o)
{
    if (!o)
        return POE_ERR_NULL;
    memset(o, 0, sizeof *o);
    o->tol = 1e-8;
    o->max_iter = 3000;
    o->max_cpu_time = 600;
    o->hessian = POE_HESSIAN_LIMITED_MEMORY; /* the paper's quasi-Newton method */
    return POE_OK;
}

static void session_close(session *s)
{
    free(s->xl);
    free(s->xu);
    free(s->gl);
    free(s->gu);
    free(s->x);
    free(s->g);
    free(s->xs);
    free(s->gp);
    free(s->gm);
    free(s->lambda);
    free(s->zl);
    free(s->zu);
    poe_nlp_hessian_destroy(s->hess);
    poe_nlp_destroy(s->nlp);
}

/* The buffers of the rows (again after a refinement added rows): their
 * multipliers carried over by row, the new ones 0. */
static int rows_alloc(session *s)
{
    const size_t ng = (size_t)s->ng + 1;
    free(s->gl);
    free(s->gu);
    free(s->g);
    free(s->gp);
    free(s->gm);
    s->gl = malloc(sizeof(double) * ng);
    s->gu = malloc(sizeof(double) * ng);
    s->g = malloc(sizeof(double) * ng);
    s->gp = malloc(sizeof(double) * ng);
    s->gm = malloc(sizeof(double) * ng);
    return s->gl && s->gu && s->g && s->gp && s->gm;
}

/* The NLP, its Hessian and the buffers of a solve. */
static poe_status session_open(session *s, const poe_opt_problem *pb, const poe_opt_options *o,
                               poe_opt_result *res, const char **why)
{
    poe_status st;
    size_t nx;
    memset(s, 0, sizeof *s);
    s->o = o;
    if (!(s->nlp = poe_nlp_create(pb, &st, why)))
        return st;
    s->nx = poe_nlp_num_variables(s->nlp);
    s->ng = poe_nlp_num_constraints(s->nlp);
    if (o->hessian < POE_HESSIAN_AUTO || o->hessian > POE_HESSIAN_NEWTON)
        return poei_opt_refuse(why, "options.hessian is not a POE_HESSIAN_ value",
                               POE_ERR_ARGUMENT);
    res->hessian = which_hessian(o, s->nlp);
    if (res->hessian != POE_HESSIAN_LIMITED_MEMORY &&
        !(s->hess = poe_nlp_hessian_create(s->nlp, second_order(res->hessian, s->ng), &st, why)))
        return st;
    nx = (size_t)s->nx;
    s->xl = malloc(sizeof(double) * nx);
    s->xu = malloc(sizeof(double) * nx);
    s->x = malloc(sizeof(double) * nx);
    s->xs = malloc(sizeof(double) * nx);
    s->zl = calloc(nx, sizeof(double));
    s->zu = calloc(nx, sizeof(double));
    s->lambda = calloc((size_t)s->ng + 1, sizeof(double));
    if (!s->lambda || !s->xl || !s->xu || !s->x || !s->xs || !s->zl || !s->zu || !rows_alloc(s))
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    return POE_OK;
}

/* The bounds and the initial guess, inside them, and its cost and effort. */
static poe_status start(session *s, poe_opt_result *res, const char **why)
{
    const char *hint = poei_opt_nlp_initial_hint(s->nlp);
    double f;
    int k;
    poe_nlp_bounds(s->nlp, s->xl, s->xu, s->gl, s->gu);
    poe_nlp_initial(s->nlp, s->x);
    for (k = 0; k < s->nx; ++k)
        if (s->x[k] < s->xl[k] - 1e-12 || s->x[k] > s->xu[k] + 1e-12)
            return poei_opt_refuse(why, "the initial guess is outside the bounds (joint limits, "
                                        "duration or payload)", POE_ERR_LIMITS);
    if (poe_nlp_cost(s->nlp, s->x, &f, NULL) != POE_OK ||
        poe_nlp_effort(s->nlp, s->x, &res->initial_effort) != POE_OK) {
        *why = hint ? hint : "the cost cannot be evaluated at the initial guess";
        return POE_ERR_NONFINITE;
    }
    res->initial_cost = f;
    return POE_OK;
}

/* A solve from the last one's solution and multipliers. */
static int warm_start(IpoptProblem ip)
{
    char warm[] = "warm_start_init_point", yes[] = "yes";
    char push[] = "warm_start_bound_push", mpush[] = "warm_start_mult_bound_push";
    char mu[] = "mu_init";
    return AddIpoptStrOption(ip, warm, yes) && AddIpoptNumOption(ip, push, 1e-9) &&
           AddIpoptNumOption(ip, mpush, 1e-9) && AddIpoptNumOption(ip, mu, 1e-6);
}

/* Ipopt from the initial guess, and what it ends on. */
static poe_status run(session *s, poe_opt_result *res, const char **why)
{
    IpoptProblem ip;
    opt_view v;
    double t0, f;
    int status;
    ip = CreateIpoptProblem(s->nx, s->xl, s->xu, s->ng, s->gl, s->gu,
                            poe_nlp_jacobian_nonzeros(s->nlp),
                            s->hess ? poe_nlp_hessian_nonzeros(s->hess) : 0, 0, eval_f, eval_g,
                            eval_grad_f, eval_jac_g, eval_h);
    if (!ip || !set_options(ip, s->o, s->nx, s->hess != NULL)) {
        if (ip)
            FreeIpoptProblem(ip);
        return poei_opt_refuse(why, "Ipopt rejected the problem or an option (an unknown name "
                                    "or a bad value: Ipopt printed which)", POE_ERR_ARGUMENT);
    }
    SetIntermediateCallback(ip, intermediate);
    if (s->warm && !warm_start(ip)) {
        FreeIpoptProblem(ip);
        return poei_opt_refuse(why, "Ipopt rejected its warm start options", POE_ERR_ARGUMENT);
    }
    t0 = now();
    s->iterations = 0;
    status = IpoptSolve(ip, s->x, s->ng ? s->g : NULL, &f, s->ng ? s->lambda : NULL, s->zl,
                        s->zu, s);
    res->solve_time += now() - t0;
    FreeIpoptProblem(ip);
    res->status = status;
    res->status_name = status_name(status);
    res->iterations += s->iterations;
    res->rows = s->ng;
    if (poe_nlp_cost(s->nlp, s->x, &res->cost, NULL) != POE_OK)
        res->cost = f;
    poe_nlp_effort(s->nlp, s->x, &res->effort);
    res->violation = violation(s->nlp, s->x, s->xl, s->xu, s->gl, s->gu, s->g);
    if (poei_opt_nlp_view(s->nlp, s->x, &v) == POE_OK) {
        res->duration = v.T;
        res->payload = v.mass;
    }
    return POE_OK;
}

/* Most rows a refining entry adds in one pass. */
#define REFINE_ROWS_PER_PASS 256

/* The multipliers of the rows after a refinement: each earlier row's
 * (before[] by the terms' rows in their own order, from offset[t]), the
 * new rows' 0. */
static void carry_multipliers(session *s, const double *before, const int *offset,
                              const int *rows)
{
    int nterms, t, local;
    poei_opt_nlp_terms(s->nlp, &nterms);
    memset(s->lambda, 0, sizeof(double) * (size_t)(s->ng + 1));
    for (t = 0; t < nterms; ++t)
        for (local = 0; local < rows[t]; ++local)
            s->lambda[poei_opt_nlp_row_number(s->nlp, t, local)] = before[offset[t] + local];
}

/* The rows of each term beyond the rows[t] it had before a refinement
 * into the caller's o->added, and their count into res->added_rows. */
static void record_added(session *s, const int *rows, poe_opt_result *res)
{
    int nterms, t, local;
    const opt_term *term = poei_opt_nlp_terms(s->nlp, &nterms);
    for (t = 0; t < nterms; ++t)
        for (local = rows[t]; local < term[t].rows; ++local) {
            const int k = res->added_rows++;
            poe_opt_added_row *a;
            if (!s->o->added || k >= s->o->added_max)
                continue;
            a = &s->o->added[k];
            poe_nlp_row_info(s->nlp, poei_opt_nlp_row_number(s->nlp, t, local), &a->term,
                             &a->joint, &a->entry, &a->s);
        }
}

/* Rows at the dense checks' violations (opt_checks) and the session's
 * rows, bounds and multipliers for the next solve; *added: how many. */
static poe_status add_rows(session *s, const opt_checks *c, poe_opt_result *res, int *added)
{
    int nterms, t, r, local;
    const opt_term *term = poei_opt_nlp_terms(s->nlp, &nterms);
    double *before = malloc(sizeof(double) * (size_t)(s->ng + 1));
    int *offset = malloc(sizeof(int) * (size_t)(nterms + 1));
    int *rows = malloc(sizeof(int) * (size_t)(nterms + 1));
    poe_status st = POE_ERR_SIZE;
    if (before && offset && rows) {
        for (r = 0; r < s->ng; ++r) {
            const opt_term *tm = poei_opt_nlp_row(s->nlp, r, &local);
            before[tm->row_offset + local] = s->lambda[r];
        }
        for (t = 0; t < nterms; ++t) {
            offset[t] = term[t].row_offset;
            rows[t] = term[t].rows;
        }
        st = poei_opt_refine(s->nlp, c, added);
    }
    if (st == POE_OK) {
        s->ng = poe_nlp_num_constraints(s->nlp);
        free(s->lambda);
        s->lambda = malloc(sizeof(double) * (size_t)(s->ng + 1));
        st = s->lambda && rows_alloc(s) ? POE_OK : POE_ERR_SIZE;
    }
    if (st == POE_OK) {
        carry_multipliers(s, before, offset, rows);
        poe_nlp_bounds(s->nlp, s->xl, s->xu, s->gl, s->gu);
        record_added(s, rows, res);
    }
    free(before);
    free(offset);
    free(rows);
    return st;
}

/* The dense checks at the solution on the refinement grid: res->refined
 * when they hold; else, while passes remain, rows at the violations
 * (*again: solve again). */
static poe_status refine(session *s, int passes, poe_opt_result *res, int *again)
{
    poe_real *grid = NULL;
    opt_checks c;
    poe_status st;
    int count, added = 0;
    *again = 0;
    memset(&c, 0, sizeof c);
    st = poei_opt_refine_grid(s->nlp, &grid, &count);
    if (st == POE_OK)
        st = poei_opt_checks_run(s->nlp, s->x, grid, count, REFINE_ROWS_PER_PASS, &c);
    free(grid);
    if (st == POE_OK) {
        res->refined = poei_opt_checks_hold(s->nlp, &c);
        if (!res->refined && res->refine_passes < passes && res->status >= 0 &&
            res->status <= 1 && (st = add_rows(s, &c, res, &added)) == POE_OK)
            *again = added > 0;
    }
    poei_opt_checks_free(&c);
    return st;
}

poe_status poe_opt_solve(const poe_opt_problem *pb, const poe_opt_options *o, poe_real *x,
                         poe_opt_result *res, const char **why)
{
    const char *dummy;
    poe_status st;
    session s;
    int k, again;
    if (!why)
        why = &dummy;
    *why = "";
    if (!o || !x || !res)
        return poei_opt_refuse(why, "options, x or result missing", POE_ERR_NULL);
    memset(res, 0, sizeof *res);
    res->status_name = "Not_Started";
    st = session_open(&s, pb, o, res, why);
    if (st == POE_OK)
        st = start(&s, res, why);
    if (st == POE_OK)
        st = run(&s, res, why);
    while (st == POE_OK && (st = refine(&s, pb->limits.refine, res, &again)) == POE_OK && again) {
        ++res->refine_passes;
        s.warm = 1;
        st = run(&s, res, why);
    }
    if (st != POE_OK && !*why)
        *why = "out of memory in the dense-grid refinement";
    for (k = 0; st == POE_OK && k < s.nx; ++k)
        x[k] = (poe_real)s.x[k];
    session_close(&s);
    return st;
}
