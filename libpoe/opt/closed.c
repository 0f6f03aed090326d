/* Closed chains: two planar 3R arms holding one object (the paper's rising
 * camel, section 3.2). docs/closed_chains.md states the model; in short:
 *
 * - Plane. Every joint turns about y, so the motion is in the x-z plane. A
 *   point of the plane is the complex number z + i x, and a rotation by the
 *   angle phi about +y multiplies it by e^{i phi} (it turns +z toward +x).
 * - Cut. The object is fixed to arm A's last link; the loop is cut where arm
 *   B holds it. The variables are the object's path X(t) = (x, z, theta), a
 *   rest-to-rest B-spline. The wrench w(t) = (fx, fz, m) arm B applies to
 *   the object at the cut is a B-spline on the same basis, solved for
 *   (internal_wrench: the torques are linear in it).
 * - Closure by construction. Each arm's last frame follows the object, and
 *   closed-form inverse kinematics gives its joints (closed_arm.c).
 * - Torques. RNEA of the tree (arm A with the object, arm B) plus the cut
 *   wrench through each arm's Jacobian transpose: tau_A -= J_A^T w,
 *   tau_B += J_B^T w (w pushes the object and pulls arm B's hand).
 * - Derivatives. The kinematic map (the object's state -> q, qd, qdd and the
 *   Jacobian-transpose torques) is evaluated in forward-mode dual numbers
 *   over the nine components of (X, dX/dt, d2X/dt2): exact derivatives, no
 *   finite differences. The RNEA part goes through the exact
 *   vector-Jacobian product of poe_rnea_linearization_vjp.
 * - Reach. Rows keep each elbow's cosine (poei_opt_arm_cosine) inside
 *   [-cos(margin), cos(margin)] at the quadrature nodes.
 *
 * As a path (POE_PATH_CLOSED_CHAIN, nlp.h) its variables are the object
 * path's, and its terms the effort and the reach rows, at the end of the
 * file. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "closed.h"
#include "dense.h"
#include "node.h"

#define N POE_MAX_JOINTS

typedef struct closed_chain {
    poe_opt_problem pb;
    poe_model model;
    poe_data d;
    poe_trajectory path;  /* the object: 3 curves (x, z, theta), rest to rest */
    arm a, b;
    ptf cut;              /* the cut point (arm B's grasp) in the object frame */
    int nx;               /* the path's variables */
    poe_real *P, *W, *GP, *xo; /* path and wrench control points, a gradient, scratch */
    /* the quadrature nodes: their count, basis (first row and 3 (p + 1)
     * values, derivatives in s) and weights (in t) */
    int nodes, *first;
    poe_real *B;
    double *wq;
    /* the wrench's least squares: per node the torques without it (n) and
     * their derivatives with respect to it (n x 3); the normal equations */
    double *tau0, *D, *H, *h;
    double *gx, *gr;      /* the effort's gradient and the reach rows' values: scratch */
} closed_chain;

/* The effort's quadrature nodes (Gauss-Legendre on every knot span), once;
 * 0 when out of memory. */
static int quadrature_nodes(closed_chain *c)
{
    const poe_bspline *b = &c->path.basis;
    const int p = b->degree, Q = c->pb.cost.quadrature_points, n = c->model.n;
    const poe_real L = b->knots[b->m] - b->knots[p];
    const poe_real *gx, *gw;
    int span, k, count = 0;
    for (span = p; span < b->m; ++span)
        count += Q * (b->knots[span + 1] > b->knots[span]);
    c->first = malloc(sizeof(int) * (size_t)count);
    c->B = malloc(sizeof(poe_real) * 3 * (size_t)(p + 1) * (size_t)count);
    c->wq = malloc(sizeof(double) * (size_t)count);
    c->tau0 = malloc(sizeof(double) * (size_t)n * (size_t)count);
    c->D = malloc(sizeof(double) * 3 * (size_t)n * (size_t)count);
    if (!c->first || !c->B || !c->wq || !c->tau0 || !c->D)
        return 0;
    poe_gauss_legendre(Q, &gx, &gw);
    c->nodes = 0;
    for (span = p; span < b->m; ++span) {
        const poe_real u0 = b->knots[span], u1 = b->knots[span + 1];
        if (!(u1 > u0))
            continue;
        for (k = 0; k < Q; ++k) {
            const poe_real u = (u0 + u1) / 2 + (u1 - u0) / 2 * gx[k];
            poe_bspline_basis(b, u, 2, &c->first[c->nodes],
                              c->B + (size_t)c->nodes * 3 * (size_t)(p + 1));
            c->wq[c->nodes] = (double)((u1 - u0) / 2 * gw[k] * c->pb.trajectory.duration / L);
            ++c->nodes;
        }
    }
    return 1;
}

/* The arms a, b and the cut of pb's closed chain, checked. */
static poe_status geometry(const poe_opt_problem *pb, arm *a, arm *b, ptf *cut, const char **why)
{
    const poe_closed_chain *cc = &pb->closed;
    ptf obj, grasp, end;
    poe_status st;
    int k;
    if ((st = poei_opt_arm_geometry(pb->model, cc->arm_a, cc->elbow_a, a, why)) != POE_OK ||
        (st = poei_opt_arm_geometry(pb->model, cc->arm_b, cc->elbow_b, b, why)) != POE_OK)
        return st;
    if (pb->model->n != 6)
        return poei_opt_refuse(why, "a closed chain's model has exactly the six joints of its "
                                    "two arms", POE_ERR_SIZE);
    if (!poei_opt_planar(&cc->object, &obj) || !poei_opt_planar(&cc->grasp_b, &grasp) ||
        !poei_opt_planar(&cc->end_b, &end))
        return poei_opt_refuse(why, "the object, grasp and hand frames of a closed chain must "
                                    "be planar (x-z)", POE_ERR_TRANSFORM);
    for (k = 0; k < 3; ++k)
        if (!isfinite(cc->start[k]) || !isfinite(cc->goal[k]))
            return poei_opt_refuse(why, "non-finite object pose", POE_ERR_NONFINITE);
    a->from_object = poei_opt_pinverse(obj);
    b->from_object = poei_opt_pcompose(grasp, poei_opt_pinverse(end));
    *cut = grasp;
    return POE_OK;
}

/* The path: the object's B-spline, its variables, the quadrature nodes. */
static poe_status create(opt_build *b, void **self, const char **why)
{
    const poe_opt_problem *pb = b->pb;
    closed_chain *c = calloc(1, sizeof *c);
    poe_status st;
    int m, k;
    *self = c;
    if (!c)
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    c->pb = *pb;
    c->model = *pb->model;
    if ((st = geometry(pb, &c->a, &c->b, &c->cut, why)) != POE_OK)
        return st;
    if ((st = poe_trajectory_init(&c->path, pb->trajectory.degree, pb->trajectory.control_points,
                                  3, 0, 0)) != POE_OK)
        return poei_opt_refuse(why, "bad degree or number of control points", st);
    m = pb->trajectory.control_points;
    c->nx = poe_trajectory_num_variables(&c->path);
    c->P = malloc(sizeof(poe_real) * 3 * (size_t)m);
    c->W = malloc(sizeof(poe_real) * 3 * (size_t)m);
    c->GP = malloc(sizeof(poe_real) * 3 * (size_t)m);
    c->xo = malloc(sizeof(poe_real) * (size_t)(c->nx + 1));
    c->H = malloc(sizeof(double) * 9 * (size_t)m * (size_t)m);
    c->h = malloc(sizeof(double) * 3 * (size_t)m);
    c->gx = malloc(sizeof(double) * (size_t)(c->nx + 1));
    if (!c->P || !c->W || !c->GP || !c->xo || !c->H || !c->h || !c->gx || !quadrature_nodes(c) ||
        !(c->gr = malloc(sizeof(double) * (size_t)(2 * c->nodes + 1))))
        return poei_opt_refuse(why, "out of memory", POE_ERR_SIZE);
    for (k = 0; k < c->nx; ++k)
        poei_opt_add_variable(b);
    b->v->tr = &c->path;
    b->v->nxt = c->nx;
    return POE_OK;
}

static void destroy(void *self)
{
    closed_chain *c = self;
    if (!c)
        return;
    free(c->P);
    free(c->W);
    free(c->GP);
    free(c->xo);
    free(c->H);
    free(c->h);
    free(c->gx);
    free(c->gr);
    free(c->first);
    free(c->B);
    free(c->wq);
    free(c->tau0);
    free(c->D);
    free(c);
}

/* The object's straight line from its start to its goal. */
static void initial(const void *self, double *x)
{
    const closed_chain *c = self;
    int k;
    poe_trajectory_straight_line(&c->path, c->pb.closed.start, c->pb.closed.goal, c->xo);
    for (k = 0; k < c->nx; ++k)
        x[k] = (double)c->xo[k];
}

/* The object's control points from the variables x. */
static poe_status unpack_path(closed_chain *c, const double *x)
{
    int k;
    for (k = 0; k < c->nx; ++k)
        if (!isfinite(x[k]))
            return POE_ERR_NONFINITE;
    for (k = 0; k < c->nx; ++k)
        c->xo[k] = (poe_real)x[k];
    return poe_trajectory_control_points(&c->path, c->xo, c->pb.closed.start,
                                         c->pb.closed.goal, c->P);
}

/* Everything at one time: the joint states (duals), the torques, and the
 * wrench at the cut. */
typedef struct node_state {
    dual q[N], qd[N], qdd[N];
    dual tau_ext[N];          /* the cut wrench's joint torques, as duals in the state */
    double dtau_dw[N][3];     /* and their derivatives with respect to the wrench */
    poe_real w[3];
} node_state;

/* The joints' q, qd, qdd of a node's state. */
static void joint_state(const node_state *ns, int n, poe_real *q, poe_real *qd, poe_real *qdd)
{
    int j;
    for (j = 0; j < n; ++j) {
        q[j] = (poe_real)ns->q[j].v;
        qd[j] = (poe_real)ns->qd[j].v;
        qdd[j] = (poe_real)ns->qdd[j].v;
    }
}

/* The path's state s = (x, z, theta and their derivatives in t, seeded as
 * the dual numbers' directions) and the wrench w at the basis B (first row
 * `first`, derivatives in s). */
static void path_state(const closed_chain *c, int first, const poe_real *B, poe_real T, dual *s,
                       poe_real *w3)
{
    const int p = c->path.basis.degree;
    poe_real X[3], V[3], A[3], dW[3], ddW[3];
    int k;
    poei_opt_node_state(c->P, 3, p, first, B, T, X, V, A);
    poei_opt_node_state(c->W, 3, p, first, B, T, w3, dW, ddW);
    for (k = 0; k < 3; ++k) {
        s[k] = dconst((double)X[k]);
        s[3 + k] = dconst((double)V[k]);
        s[6 + k] = dconst((double)A[k]);
        s[k].d[k] = s[3 + k].d[3 + k] = s[6 + k].d[6 + k] = 1;
    }
}

/* Everything at the basis B: joint states, cut-wrench torques, wrench. */
static poe_status evaluate(closed_chain *c, int first, const poe_real *B, poe_real T,
                           node_state *ns)
{
    const arm *arms[2];
    dual s[ND];
    cdual P, V, Acc, pc;
    dual th, om, al;
    int k, i;
    path_state(c, first, B, T, s, ns->w);
    /* complex z + i x: s = (x, z, theta, ...) */
    P = cmake(s[1], s[0]);
    V = cmake(s[4], s[3]);
    Acc = cmake(s[7], s[6]);
    th = s[2];
    om = s[5];
    al = s[8];
    for (i = 0; i < c->model.n; ++i)
        ns->tau_ext[i] = dconst(0);
    arms[0] = &c->a;
    arms[1] = &c->b;
    {
        const cdual r = cmul(cexpi(th), cconst(c->cut.tz, c->cut.tx));
        pc = cadd(P, r); /* the cut point */
    }
    for (i = 0; i < 2; ++i) {
        const arm *A = arms[i];
        const double side = i == 0 ? -1 : 1; /* tau_A -= J_A^T w, tau_B += J_B^T w */
        cdual p3, v3, a3;
        dual F3, W3, A3;
        arm_state as;
        poe_status st;
        poei_opt_arm_follow(A->from_object, P, th, V, om, Acc, al, &p3, &F3, &v3, &W3, &a3, &A3);
        if ((st = poei_opt_arm_ik(A, p3, F3, v3, W3, a3, A3, &as)) != POE_OK)
            return st;
        for (k = 0; k < 3; ++k) {
            const int j = A->joint[k];
            /* joint k turns the cut point about p_k: generalized force
             * sign_k ((i (pc - p_k)) . F + m), F = fz + i fx */
            const cdual lever = ctimes_i(csub(pc, as.p[k]));
            const cdual F = cconst((double)ns->w[1], (double)ns->w[0]);
            ns->q[j] = as.q[k];
            ns->qd[j] = as.qd[k];
            ns->qdd[j] = as.qdd[k];
            ns->tau_ext[j] = dscale(dadd(cdot(lever, F), dconst((double)ns->w[2])),
                                    side * A->sign[k]);
            ns->dtau_dw[j][0] = side * A->sign[k] * lever.im.v; /* d/dfx */
            ns->dtau_dw[j][1] = side * A->sign[k] * lever.re.v; /* d/dfz */
            ns->dtau_dw[j][2] = side * A->sign[k];
        }
    }
    return POE_OK;
}

/* The internal wrench: the torques are tau = tau0 + D w at every node, with
 * w = sum_r B_r W_r, so the effort is a quadratic in the wrench's control
 * points W, (1/2) W^T H W + h^T W + const, with
 *   H = sum_nodes wq (B (x) D)^T Wt (B (x) D),   h = sum_nodes wq (B (x) D)^T Wt tau0
 * (Wt the joint weights squared). H is positive definite while the arms are
 * not singular (D has full column rank, and a nonzero spline of degree p
 * cannot vanish at the Q > p nodes of a span), and W = -H^-1 h is the best
 * internal force for the path: exact variable projection. */
static poe_status internal_wrench(closed_chain *c)
{
    const int n = c->model.n, p = c->path.basis.degree, m = c->pb.trajectory.control_points, M = 3 * m;
    const int stride = 3 * (p + 1);
    poe_real q[N], qd[N], qdd[N], tau[N];
    node_state ns;
    poe_status st;
    int v, j, r, s, i, k;
    memset(c->W, 0, sizeof(poe_real) * (size_t)M);
    if (c->pb.closed.no_wrench)
        return POE_OK;
    memset(c->H, 0, sizeof(double) * (size_t)M * (size_t)M);
    memset(c->h, 0, sizeof(double) * (size_t)M);
    for (v = 0; v < c->nodes; ++v) {
        const poe_real *B = c->B + (size_t)v * stride;
        double *t0 = c->tau0 + (size_t)v * n, *D = c->D + (size_t)v * 3 * n, K[3][3], kt[3];
        if ((st = evaluate(c, c->first[v], B, c->pb.trajectory.duration, &ns)) != POE_OK)
            return st;
        joint_state(&ns, n, q, qd, qdd);
        if ((st = poe_rnea(&c->model, &c->d, q, qd, qdd, tau)) != POE_OK)
            return st;
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k)
                K[i][k] = 0;
            kt[i] = 0;
        }
        for (j = 0; j < n; ++j) {
            const double w2 = (double)c->pb.cost.weights[j] * (double)c->pb.cost.weights[j];
            t0[j] = (double)tau[j];
            for (i = 0; i < 3; ++i) {
                D[j * 3 + i] = ns.dtau_dw[j][i];
                kt[i] += w2 * ns.dtau_dw[j][i] * t0[j];
                for (k = 0; k < 3; ++k)
                    K[i][k] += w2 * ns.dtau_dw[j][i] * ns.dtau_dw[j][k];
            }
        }
        for (r = 0; r <= p; ++r) {
            const int a = (c->first[v] + r) * 3;
            const double br = c->wq[v] * (double)B[r];
            for (i = 0; i < 3; ++i)
                c->h[a + i] += br * kt[i];
            for (s = 0; s <= p; ++s) {
                const int b = (c->first[v] + s) * 3;
                for (i = 0; i < 3; ++i)
                    for (k = 0; k < 3; ++k)
                        c->H[(size_t)(a + i) * M + b + k] += br * (double)B[s] * K[i][k];
            }
        }
    }
    if ((st = poei_opt_cholesky(M, c->H, 0)) != POE_OK)
        return st;
    poei_opt_cholesky_solve(M, c->H, c->h);
    for (i = 0; i < M; ++i)
        c->W[i] = (poe_real)-c->h[i];
    return POE_OK;
}

/* The path from x, then its best internal wrench. */
static poe_status unpack(closed_chain *c, const double *x)
{
    poe_status st;
    if ((st = unpack_path(c, x)) != POE_OK)
        return st;
    return internal_wrench(c);
}

/* The effort at the path's best internal wrench; its gradient with respect to
 * the path at that fixed wrench is the reduced effort's gradient, since the
 * effort is stationary in the wrench there (the envelope theorem). */
static poe_status chain_effort(closed_chain *c, const double *x, double *J, double *grad)
{
    const int n = c->model.n, p = c->path.basis.degree, m = c->pb.trajectory.control_points;
    const poe_real T = c->pb.trajectory.duration;
    poe_real q[N], qd[N], qdd[N], tau[N], g[N], gq[N], gqd[N], gqdd[N];
    poe_status st;
    node_state ns;
    int v, i, j, r;
    if ((st = unpack(c, x)) != POE_OK)
        return st;
    if (grad)
        memset(c->GP, 0, sizeof(poe_real) * 3 * (size_t)m);
    *J = 0;
    for (v = 0; v < c->nodes; ++v) {
        const poe_real *B = c->B + (size_t)v * 3 * (p + 1);
        const int first = c->first[v];
        const double wq = c->wq[v];
        double e = 0, ds[ND];
        if ((st = evaluate(c, first, B, T, &ns)) != POE_OK)
            return st;
        joint_state(&ns, n, q, qd, qdd);
        st = grad ? poe_rnea_linearize(&c->model, &c->d, q, qd, qdd, NULL, tau)
                  : poe_rnea(&c->model, &c->d, q, qd, qdd, tau);
        if (st != POE_OK)
            return st;
        for (j = 0; j < n; ++j) {
            const double w = (double)c->pb.cost.weights[j];
            tau[j] += (poe_real)ns.tau_ext[j].v;
            g[j] = (poe_real)(w * w * (double)tau[j]);
            e += (double)(g[j] * tau[j]) / 2;
        }
        *J += wq * e;
        if (!grad)
            continue;
        if ((st = poe_rnea_linearization_vjp(&c->model, &c->d, g, gq, gqd, gqdd)) != POE_OK)
            return st;
        for (i = 0; i < ND; ++i) { /* d e / d (path state) */
            ds[i] = 0;
            for (j = 0; j < n; ++j)
                ds[i] += (double)gq[j] * ns.q[j].d[i] + (double)gqd[j] * ns.qd[j].d[i] +
                         (double)gqdd[j] * ns.qdd[j].d[i] + (double)g[j] * ns.tau_ext[j].d[i];
        }
        for (r = 0; r <= p; ++r)
            for (i = 0; i < 3; ++i)
                c->GP[(first + r) * 3 + i] +=
                    (poe_real)(wq * (ds[i] * (double)B[r] + ds[3 + i] * (double)B[p + 1 + r] / T +
                                     ds[6 + i] * (double)B[2 * (p + 1) + r] / ((double)T * T)));
    }
    if (!isfinite(*J))
        return POE_ERR_NONFINITE;
    if (!grad)
        return POE_OK;
    if ((st = poe_trajectory_gradient(&c->path, c->GP, c->xo)) != POE_OK)
        return st;
    for (i = 0; i < c->nx; ++i)
        grad[i] = (double)c->xo[i];
    return POE_OK;
}

/* ---- reach rows: each arm's elbow cosine C (arm_cosine) at every
 * quadrature node, within [-cos(margin), cos(margin)], so that the inverse
 * kinematics exists wherever the effort is evaluated and the elbow stays
 * away from its stretched and folded singularities. */

static int reach_rows(const void *self)
{
    return 2 * ((const closed_chain *)self)->nodes;
}

static void reach_bounds(const void *self, double *gl, double *gu)
{
    const closed_chain *c = self;
    const double margin = c->pb.closed.elbow_margin > 0 ? (double)c->pb.closed.elbow_margin : 0.1;
    int r;
    for (r = 0; r < reach_rows(c); ++r) {
        gl[r] = -cos(margin);
        gu[r] = cos(margin);
    }
}

/* The rows (g) and, when J is not NULL, their Jacobian (dense, row-major). */
static poe_status reach(closed_chain *c, const double *x, double *g, double *J)
{
    const int p = c->path.basis.degree, m = c->pb.trajectory.control_points, nv = c->nx;
    poe_real w3[3];
    poe_status st;
    int v, r, i, a, row;
    if ((st = unpack_path(c, x)) != POE_OK)
        return st;
    for (v = 0; v < c->nodes; ++v) {
        const poe_real *B = c->B + (size_t)v * 3 * (p + 1);
        dual s[ND];
        path_state(c, c->first[v], B, c->pb.trajectory.duration, s, w3);
        for (a = 0; a < 2; ++a) {
            const arm *A = a ? &c->b : &c->a;
            row = 2 * v + a;
            const cdual r0 = cmul(cexpi(s[2]), cconst(A->from_object.tz, A->from_object.tx));
            const dual C = poei_opt_arm_cosine(A, cadd(cmake(s[1], s[0]), r0));
            g[row] = C.v;
            if (!isfinite(g[row]))
                return POE_ERR_NONFINITE;
            if (!J)
                continue;
            memset(c->GP, 0, sizeof(poe_real) * 3 * (size_t)m);
            for (r = 0; r <= p; ++r)
                for (i = 0; i < 3; ++i) /* C depends on the position only */
                    c->GP[(c->first[v] + r) * 3 + i] = (poe_real)(C.d[i] * (double)B[r]);
            if ((st = poe_trajectory_gradient(&c->path, c->GP, c->xo)) != POE_OK)
                return st;
            for (i = 0; i < nv; ++i)
                J[(size_t)row * nv + i] = (double)c->xo[i];
        }
    }
    return POE_OK;
}

/* The motion at count times t (poe_opt_closed_samples). */
static poe_status samples(closed_chain *c, const double *x, int count, const poe_real *t,
                          poe_real *q, poe_real *qd, poe_real *qdd, poe_real *tau,
                          poe_real *wrench)
{
    const int n = c->model.n;
    const poe_real T = c->pb.trajectory.duration;
    poe_real B[3 * (POE_MAX_DEGREE + 1)];
    node_state ns;
    poe_status st;
    int r, j, first;
    if ((st = unpack(c, x)) != POE_OK)
        return st;
    for (r = 0; r < count; ++r) {
        poe_real *qr = q + (size_t)r * n, *vr = qd + (size_t)r * n, *ar = qdd + (size_t)r * n;
        if (!(t[r] >= 0 && t[r] <= T))
            return POE_ERR_ARGUMENT;
        if ((st = poe_bspline_basis(&c->path.basis, t[r] / T, 2, &first, B)) != POE_OK ||
            (st = evaluate(c, first, B, T, &ns)) != POE_OK)
            return st;
        joint_state(&ns, n, qr, vr, ar);
        if ((st = poe_rnea(&c->model, &c->d, qr, vr, ar, tau + (size_t)r * n)) != POE_OK)
            return st;
        for (j = 0; j < n; ++j)
            tau[(size_t)r * n + j] += (poe_real)ns.tau_ext[j].v;
        for (j = 0; j < 3; ++j)
            wrench[(size_t)r * 3 + j] = ns.w[j];
    }
    return POE_OK;
}

/* ---- the path and its terms ------------------------------------------- */

/* What the closed chain refuses, and its geometry. */
static poe_status check(const poe_opt_problem *pb, const char **why)
{
    const poe_opt_trajectory *t = &pb->trajectory;
    arm a, b;
    ptf cut;
    if (t->duration_min < t->duration_max || t->free_start || t->free_end ||
        pb->payload.link >= 0 || pb->drives.enabled || pb->limits.velocity || pb->limits.torque ||
        pb->ncartesian || !t->rest_start || !t->rest_end)
        return poei_opt_refuse(why, "a closed chain supports a fixed duration and the effort "
                                    "only (no free ends or duration, payload, drives, limits "
                                    "rows, Cartesian constraints)", POE_ERR_ARGUMENT);
    /* its joints follow the object: their start, end and limits do not apply */
    return geometry(pb, &a, &b, &cut, why);
}

static void bounds(const void *self, double *xl, double *xu)
{
    int k;
    for (k = 0; k < ((const closed_chain *)self)->nx; ++k) {
        xl[k] = -OPT_INF;
        xu[k] = OPT_INF;
    }
}

static poe_status path_unpack(void *self, const double *x, opt_view *v)
{
    closed_chain *c = self;
    v->P = c->P;
    return unpack_path(c, x);
}

static int applies(const poe_opt_problem *pb)
{
    (void)pb;
    return 1;
}

/* The terms share the path's state. */
static poe_status share(opt_build *b, void **self, const char **why)
{
    (void)why;
    *self = b->path;
    return POE_OK;
}

/* cost.effort J at the best internal wrench. */
static poe_status cost(void *self, const opt_view *v, double *f, poe_real *gP, double *grad)
{
    closed_chain *c = self;
    const double w = (double)v->pb->cost.effort;
    double J;
    poe_status st;
    int k;
    (void)gP;
    if ((st = chain_effort(c, v->x, &J, grad ? c->gx : NULL)) != POE_OK)
        return st;
    *f += J * w;
    for (k = 0; grad && k < c->nx; ++k)
        grad[k] += c->gx[k] * w;
    return POE_OK;
}

static poe_status effort(void *self, const opt_view *v, double *J)
{
    double Jc;
    const poe_status st = chain_effort(self, v->x, &Jc, NULL);
    if (st == POE_OK)
        *J += Jc;
    return st;
}

static const opt_term_ops chain_cost = {
    .name = "closed-chain effort",
    .applies = applies,
    .create = share,
    .cost = cost,
    .effort = effort,
    .curvature = OPT_CURVATURE_LEFT_OUT,
};

/* Every variable. */
static void reach_columns(const void *self, const opt_view *v, int r, opt_columns *c)
{
    int k;
    (void)self;
    (void)r;
    for (k = 0; k < v->nx; ++k)
        poei_opt_column(c, k);
}

static poe_status reach_values(void *self, const opt_view *v, double *g)
{
    return reach(self, v->x, g, NULL);
}

static poe_status reach_jacobian(void *self, const opt_view *v, const opt_structure *s,
                                 double *values)
{
    closed_chain *c = self;
    return reach(c, v->x, c->gr, values + s->start[0]);
}

static const opt_term_ops reach_rows_term = {
    .name = "closed-chain reach rows",
    .applies = applies,
    .create = share,
    .rows = reach_rows,
    .row_bounds = reach_bounds,
    .row_columns = reach_columns,
    .constraints = reach_values,
    .jacobian = reach_jacobian,
    .curvature = OPT_CURVATURE_LEFT_OUT,
};

static const opt_term_ops *const terms[] = {&chain_cost, &reach_rows_term, NULL};

const opt_path_ops poei_opt_path_closed_chain = {
    "closed chain", check, terms, create, destroy, bounds, initial, path_unpack, NULL,
    "the Hessian (hessian.c) does not cover closed chains",
    "the cost cannot be evaluated at the initial guess: the object's straight line leaves an "
    "arm's reach"};

poe_status poe_opt_closed_samples(const poe_opt_problem *pb, const poe_real *x, int count,
                                  const poe_real *t, poe_real *q, poe_real *qd, poe_real *qdd,
                                  poe_real *tau, poe_real *wrench)
{
    poe_status st;
    poe_nlp *nlp;
    opt_view v;
    double *xd;
    if (!pb || !x || !t || !q || !qd || !qdd || !tau || !wrench)
        return POE_ERR_NULL;
    if (pb->path != POE_PATH_CLOSED_CHAIN || count < 0)
        return POE_ERR_ARGUMENT;
    st = poei_opt_nlp_solution(pb, x, &nlp, &xd, &v);
    if (st == POE_OK)
        st = samples(poei_opt_nlp_path(nlp, &poei_opt_path_closed_chain), xd, count, t, q, qd, qdd,
                     tau, wrench);
    free(xd);
    poe_nlp_destroy(nlp);
    return st;
}
