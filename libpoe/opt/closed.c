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
 * - Closure by construction. Each arm's last frame follows the object
 *   (arm A: X o object^-1; arm B: X o grasp_b o end_b^-1), and closed-form
 *   inverse kinematics gives its joints: the elbow from the law of cosines,
 *   the shoulder from the direction to the wrist, the wrist from the
 *   orientation. Velocities and accelerations follow from the planar
 *   Jacobian d p3 / d Phi_k = i (p3 - p_k).
 * - Torques. RNEA of the tree (arm A with the object, arm B) plus the cut
 *   wrench through each arm's Jacobian transpose: tau_A -= J_A^T w,
 *   tau_B += J_B^T w (w pushes the object and pulls arm B's hand).
 * - Derivatives. The kinematic map (the object's state -> q, qd, qdd and the
 *   Jacobian-transpose torques) is evaluated in forward-mode dual numbers
 *   over the nine components of (X, dX/dt, d2X/dt2): exact derivatives, no
 *   finite differences. The RNEA part goes through the exact
 *   vector-Jacobian product of poe_rnea_linearization_vjp.
 * - Reach. Rows keep each elbow's cosine (arm_cosine) inside
 *   [-cos(margin), cos(margin)] at the quadrature nodes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "closed.h"
#include "dense.h"
#include "node.h"

#define ND 9 /* x, z, theta and their first and second time derivatives */
#define N POE_MAX_JOINTS

typedef struct dual {
    double v, d[ND];
} dual;

typedef struct cdual { /* z + i x */
    dual re, im;
} cdual;

static dual dconst(double v)
{
    dual a;
    memset(&a, 0, sizeof a);
    a.v = v;
    return a;
}

static dual dadd(dual a, dual b)
{
    int k;
    a.v += b.v;
    for (k = 0; k < ND; ++k)
        a.d[k] += b.d[k];
    return a;
}

static dual dsub(dual a, dual b)
{
    int k;
    a.v -= b.v;
    for (k = 0; k < ND; ++k)
        a.d[k] -= b.d[k];
    return a;
}

static dual dmul(dual a, dual b)
{
    dual r;
    int k;
    r.v = a.v * b.v;
    for (k = 0; k < ND; ++k)
        r.d[k] = a.d[k] * b.v + a.v * b.d[k];
    return r;
}

static dual dscale(dual a, double s)
{
    int k;
    a.v *= s;
    for (k = 0; k < ND; ++k)
        a.d[k] *= s;
    return a;
}

static dual ddiv(dual a, dual b)
{
    dual r;
    int k;
    r.v = a.v / b.v;
    for (k = 0; k < ND; ++k)
        r.d[k] = (a.d[k] - r.v * b.d[k]) / b.v;
    return r;
}

/* f(a) with f' known */
static dual dapply(dual a, double f, double df)
{
    dual r;
    int k;
    r.v = f;
    for (k = 0; k < ND; ++k)
        r.d[k] = df * a.d[k];
    return r;
}

static dual dsin(dual a) { return dapply(a, sin(a.v), cos(a.v)); }
static dual dcos(dual a) { return dapply(a, cos(a.v), -sin(a.v)); }

static dual datan2(dual y, dual x)
{
    const double r2 = x.v * x.v + y.v * y.v;
    dual r;
    int k;
    r.v = atan2(y.v, x.v);
    for (k = 0; k < ND; ++k)
        r.d[k] = (x.v * y.d[k] - y.v * x.d[k]) / r2;
    return r;
}

static cdual cmake(dual re, dual im)
{
    cdual c;
    c.re = re, c.im = im;
    return c;
}

static cdual cconst(double re, double im) { return cmake(dconst(re), dconst(im)); }
static cdual cadd(cdual a, cdual b) { return cmake(dadd(a.re, b.re), dadd(a.im, b.im)); }
static cdual csub(cdual a, cdual b) { return cmake(dsub(a.re, b.re), dsub(a.im, b.im)); }
static cdual cscale(cdual a, dual s) { return cmake(dmul(a.re, s), dmul(a.im, s)); }
static cdual ctimes_i(cdual a) { return cmake(dscale(a.im, -1), a.re); }

static cdual cmul(cdual a, cdual b)
{
    return cmake(dsub(dmul(a.re, b.re), dmul(a.im, b.im)),
                 dadd(dmul(a.re, b.im), dmul(a.im, b.re)));
}

static cdual cexpi(dual phi) { return cmake(dcos(phi), dsin(phi)); }
static dual cangle(cdual a) { return datan2(a.im, a.re); }
static dual cabs2(cdual a) { return dadd(dmul(a.re, a.re), dmul(a.im, a.im)); }

/* a . b and a x b of complex numbers as 2-vectors (z, x) */
static dual cdot(cdual a, cdual b) { return dadd(dmul(a.re, b.re), dmul(a.im, b.im)); }
static dual ccross(cdual a, cdual b) { return dsub(dmul(a.re, b.im), dmul(a.im, b.re)); }

/* A planar rigid motion: translation t (complex) and angle. */
typedef struct ptf {
    double tz, tx, phi;
} ptf;

/* The planar motion of a transform that turns about y and stays in the
 * x-z plane; 0 if it does not. */
static int planar(const poe_transform *T, ptf *out)
{
    const double tol = 1e-9;
    const double c = T->R[0][0], s = T->R[0][2];
    if (fabs(T->p[1]) > tol || fabs(T->R[1][1] - 1) > tol || fabs(T->R[0][1]) > tol ||
        fabs(T->R[1][0]) > tol || fabs(T->R[1][2]) > tol || fabs(T->R[2][1]) > tol ||
        fabs(T->R[2][2] - c) > tol || fabs(T->R[2][0] + s) > tol)
        return 0;
    out->tz = T->p[2], out->tx = T->p[0];
    out->phi = atan2(s, c);
    return 1;
}

/* a o b, and a^-1, of constant planar motions */
static ptf pcompose(ptf a, ptf b)
{
    ptf r;
    r.tz = a.tz + cos(a.phi) * b.tz - sin(a.phi) * b.tx;
    r.tx = a.tx + sin(a.phi) * b.tz + cos(a.phi) * b.tx;
    r.phi = a.phi + b.phi;
    return r;
}

static ptf pinverse(ptf a)
{
    ptf r;
    r.tz = -(cos(a.phi) * a.tz + sin(a.phi) * a.tx);
    r.tx = -(-sin(a.phi) * a.tz + cos(a.phi) * a.tx);
    r.phi = -a.phi;
    return r;
}

/* One planar 3R arm: the joint frames M_1..3 (planar), the joints' signs
 * (axis +y or -y), the model indices, the elbow branch, and the constant
 * motion from the object's frame to the arm's last frame. */
typedef struct arm {
    ptf M[3];
    double sign[3];
    int joint[3], elbow;
    ptf from_object;
} arm;

struct poe_closed {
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
};

static poe_status arm_geometry(const poe_model *m, const int *joints, int elbow, arm *A,
                               const char **why)
{
    int k;
    for (k = 0; k < 3; ++k) {
        const int j = joints[k];
        const poe_real *S = m->S[j];
        if (j < 0 || j >= m->n)
            return *why = "a closed-chain arm names a joint the model does not have",
                   POE_ERR_SIZE;
        if (m->parent[j] != (k ? joints[k - 1] : -1))
            return *why = "a closed-chain arm must be a chain from the base: shoulder, elbow, "
                          "wrist",
                   POE_ERR_PARENT;
        if (S[0] != 0 || S[2] != 0 || fabs(fabs(S[1]) - 1) > 1e-12 || S[3] != 0 || S[4] != 0 ||
            S[5] != 0 || !planar(&m->M[j], &A->M[k]))
            return *why = "closed-chain arms must be planar: joints about y through their "
                          "origins, frames in the x-z plane",
                   POE_ERR_AXIS;
        A->sign[k] = S[1];
        A->joint[k] = j;
    }
    if (A->M[1].tz * A->M[1].tz + A->M[1].tx * A->M[1].tx == 0 ||
        A->M[2].tz * A->M[2].tz + A->M[2].tx * A->M[2].tx == 0)
        return *why = "a closed-chain arm's links must have a length (elbow and wrist away "
                      "from the joint before)",
               POE_ERR_TRANSFORM;
    if (elbow != 1 && elbow != -1)
        return *why = "elbow_a and elbow_b must be +1 or -1", POE_ERR_ARGUMENT;
    A->elbow = elbow;
    return POE_OK;
}

/* The arm's joints q, qd, qdd (duals) for its last frame's planar state:
 * position p3, angle F3 and their first and second derivatives. Also the
 * joint positions p1, p2, p3 (for the Jacobian transpose). */
typedef struct arm_state {
    dual q[3], qd[3], qdd[3];
    cdual p[3];
} arm_state;

/* The cosine of the angle between the arm's two links (1: stretched, -1:
 * folded) when its last frame is at p3. By the law of cosines, with W the
 * shoulder-to-wrist vector, |W|^2 = |t2|^2 + |t3|^2 + 2 |t2||t3| C. */
static dual arm_cosine(const arm *A, cdual p3)
{
    const double a2 = A->M[1].tz * A->M[1].tz + A->M[1].tx * A->M[1].tx;
    const double b2 = A->M[2].tz * A->M[2].tz + A->M[2].tx * A->M[2].tx;
    const cdual W = csub(p3, cconst(A->M[0].tz, A->M[0].tx));
    return dscale(dsub(cabs2(W), dconst(a2 + b2)), 0.5 / sqrt(a2 * b2));
}

static poe_status arm_ik(const arm *A, cdual p3, dual F3, cdual v3, dual W3, cdual a3, dual A3,
                         arm_state *s)
{
    const cdual t1 = cconst(A->M[0].tz, A->M[0].tx), t2 = cconst(A->M[1].tz, A->M[1].tx);
    const cdual t3 = cconst(A->M[2].tz, A->M[2].tx);
    /* conj(t2) t3 = |t2||t3| e^{i kappa} */
    const double kz = t2.re.v * t3.re.v + t2.im.v * t3.im.v, kx = t2.re.v * t3.im.v - t2.im.v * t3.re.v;
    const double kappa = atan2(kx, kz);
    const cdual W = csub(p3, t1);
    const dual C = arm_cosine(A, p3);
    cdual e1, link, Av, Bv, rhs, v2;
    dual psi, F1, F2, d1, dpsi, dd1, ddpsi, det;
    if (!(fabs(C.v) < 1))
        return POE_ERR_ARGUMENT; /* out of reach (or exactly stretched: singular) */
    psi = dapply(C, acos(C.v), -1 / sqrt(1 - C.v * C.v));
    psi = dsub(dscale(psi, A->elbow), dconst(kappa));
    link = cadd(t2, cmul(cexpi(psi), t3));
    F1 = dsub(cangle(W), cangle(link));
    F2 = dadd(F1, psi);
    e1 = cexpi(F1);
    s->p[0] = t1;
    s->p[1] = cadd(t1, cmul(e1, t2));
    s->p[2] = p3;
    s->q[0] = dscale(dsub(F1, dconst(A->M[0].phi)), A->sign[0]);
    s->q[1] = dscale(dsub(psi, dconst(A->M[1].phi)), A->sign[1]);
    s->q[2] = dscale(dsub(dsub(F3, F2), dconst(A->M[2].phi)), A->sign[2]);
    /* velocities: v3 = i (p3 - p1) F1' + i (p3 - p2) psi' */
    Av = ctimes_i(csub(p3, s->p[0]));
    Bv = ctimes_i(csub(p3, s->p[1]));
    det = ccross(Av, Bv);
    if (fabs(det.v) < 1e-12)
        return POE_ERR_SINGULAR;
    d1 = ddiv(ccross(v3, Bv), det);
    dpsi = ddiv(ccross(Av, v3), det);
    s->qd[0] = dscale(d1, A->sign[0]);
    s->qd[1] = dscale(dpsi, A->sign[1]);
    s->qd[2] = dscale(dsub(W3, dadd(d1, dpsi)), A->sign[2]);
    /* accelerations: a3 = Av F1'' + Bv psi'' + i v3 F1' + i (v3 - v2) psi',
     * v2 = i (p2 - p1) F1' */
    v2 = cscale(ctimes_i(csub(s->p[1], s->p[0])), d1);
    rhs = csub(csub(a3, cscale(ctimes_i(v3), d1)), cscale(ctimes_i(csub(v3, v2)), dpsi));
    dd1 = ddiv(ccross(rhs, Bv), det);
    ddpsi = ddiv(ccross(Av, rhs), det);
    s->qdd[0] = dscale(dd1, A->sign[0]);
    s->qdd[1] = dscale(ddpsi, A->sign[1]);
    s->qdd[2] = dscale(dsub(A3, dadd(dd1, ddpsi)), A->sign[2]);
    return POE_OK;
}

/* A frame fixed to the object at k: its position, angle and their
 * derivatives, from the object's pose P, th and derivatives. */
static void follow(ptf k, cdual P, dual th, cdual V, dual om, cdual Acc, dual al, cdual *p,
                   dual *F, cdual *v, dual *W, cdual *a, dual *A)
{
    const cdual r = cmul(cexpi(th), cconst(k.tz, k.tx)); /* e^{i th} k */
    *p = cadd(P, r);
    *F = dadd(th, dconst(k.phi));
    *v = cadd(V, cscale(ctimes_i(r), om));
    *W = om;
    /* (i al - om^2) r */
    *a = cadd(Acc, csub(cscale(ctimes_i(r), al), cscale(r, dmul(om, om))));
    *A = al;
}

/* The effort's quadrature nodes (Gauss-Legendre on every knot span), once;
 * 0 when out of memory. */
static int quadrature_nodes(poe_closed *c)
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
        for (k = 0; k < Q; ++k, ++c->nodes) {
            const poe_real u = (u0 + u1) / 2 + (u1 - u0) / 2 * gx[k];
            poe_bspline_basis(b, u, 2, &c->first[c->nodes],
                              c->B + (size_t)c->nodes * 3 * (size_t)(p + 1));
            c->wq[c->nodes] = (double)((u1 - u0) / 2 * gw[k] * c->pb.trajectory.duration / L);
        }
    }
    return 1;
}

poe_closed *poe_closed_create(const poe_opt_problem *pb, poe_status *st, const char **why)
{
    const poe_closed_chain *cc = &pb->closed;
    poe_closed *c = calloc(1, sizeof *c);
    ptf obj, grasp, end;
    int m, k;
    if (!c)
        return *why = "out of memory", *st = POE_ERR_SIZE, NULL;
    c->pb = *pb;
    c->model = *pb->model;
    if ((*st = arm_geometry(&c->model, cc->arm_a, cc->elbow_a, &c->a, why)) != POE_OK ||
        (*st = arm_geometry(&c->model, cc->arm_b, cc->elbow_b, &c->b, why)) != POE_OK)
        goto fail;
    if (c->model.n != 6) {
        *why = "a closed chain's model has exactly the six joints of its two arms";
        *st = POE_ERR_SIZE;
        goto fail;
    }
    if (!planar(&cc->object, &obj) || !planar(&cc->grasp_b, &grasp) ||
        !planar(&cc->end_b, &end)) {
        *why = "the object, grasp and hand frames of a closed chain must be planar (x-z)";
        *st = POE_ERR_TRANSFORM;
        goto fail;
    }
    for (k = 0; k < 3; ++k)
        if (!isfinite(cc->start[k]) || !isfinite(cc->goal[k])) {
            *why = "non-finite object pose";
            *st = POE_ERR_NONFINITE;
            goto fail;
        }
    c->a.from_object = pinverse(obj);
    c->b.from_object = pcompose(grasp, pinverse(end));
    c->cut = grasp;
    if ((*st = poe_trajectory_init(&c->path, pb->trajectory.degree, pb->trajectory.control_points, 3, 0, 0)) !=
        POE_OK) {
        *why = "bad degree or number of control points";
        goto fail;
    }
    m = pb->trajectory.control_points;
    c->nx = poe_trajectory_num_variables(&c->path);
    c->P = malloc(sizeof(poe_real) * 3 * (size_t)m);
    c->W = malloc(sizeof(poe_real) * 3 * (size_t)m);
    c->GP = malloc(sizeof(poe_real) * 3 * (size_t)m);
    c->xo = malloc(sizeof(poe_real) * (size_t)(c->nx + 1));
    c->H = malloc(sizeof(double) * 9 * (size_t)m * (size_t)m);
    c->h = malloc(sizeof(double) * 3 * (size_t)m);
    if (!c->P || !c->W || !c->GP || !c->xo || !c->H || !c->h || !quadrature_nodes(c)) {
        *why = "out of memory";
        *st = POE_ERR_SIZE;
        goto fail;
    }
    *st = POE_OK;
    return c;
fail:
    poe_closed_destroy(c);
    return NULL;
}

void poe_closed_destroy(poe_closed *c)
{
    if (!c)
        return;
    free(c->P), free(c->W), free(c->GP), free(c->xo), free(c->H), free(c->h);
    free(c->first), free(c->B), free(c->wq), free(c->tau0), free(c->D);
    free(c);
}

int poe_closed_num_variables(const poe_closed *c)
{
    return c ? c->nx : 0;
}

void poe_closed_initial(const poe_closed *c, double *x)
{
    int k;
    poe_trajectory_straight_line(&c->path, c->pb.closed.start, c->pb.closed.goal, c->xo);
    for (k = 0; k < c->nx; ++k)
        x[k] = (double)c->xo[k];
}

/* The object's control points from the variables x. */
static poe_status unpack_path(poe_closed *c, const double *x)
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

/* The path's state s = (x, z, theta and their derivatives in t, seeded as
 * the dual numbers' directions) and the wrench w at the basis B (first row
 * `first`, derivatives in s). */
static void path_state(const poe_closed *c, int first, const poe_real *B, poe_real T, dual *s,
                       poe_real *w3)
{
    const int p = c->path.basis.degree;
    poe_real X[3], V[3], A[3], dW[3], ddW[3];
    int k;
    poei_opt_node_state(c->P, 3, p, first, B, T, X, V, A);
    poei_opt_node_state(c->W, 3, p, first, B, T, w3, dW, ddW);
    for (k = 0; k < 3; ++k) {
        s[k] = dconst((double)X[k]), s[3 + k] = dconst((double)V[k]);
        s[6 + k] = dconst((double)A[k]);
        s[k].d[k] = s[3 + k].d[3 + k] = s[6 + k].d[6 + k] = 1;
    }
}

/* Everything at the basis B: joint states, cut-wrench torques, wrench. */
static poe_status evaluate(poe_closed *c, int first, const poe_real *B, poe_real T,
                           node_state *ns)
{
    const arm *arms[2];
    dual s[ND];
    cdual P, V, Acc, pc;
    dual th, om, al;
    int k, i;
    path_state(c, first, B, T, s, ns->w);
    /* complex z + i x: s = (x, z, theta, ...) */
    P = cmake(s[1], s[0]), th = s[2];
    V = cmake(s[4], s[3]), om = s[5];
    Acc = cmake(s[7], s[6]), al = s[8];
    for (i = 0; i < c->model.n; ++i)
        ns->tau_ext[i] = dconst(0);
    arms[0] = &c->a, arms[1] = &c->b;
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
        follow(A->from_object, P, th, V, om, Acc, al, &p3, &F3, &v3, &W3, &a3, &A3);
        if ((st = arm_ik(A, p3, F3, v3, W3, a3, A3, &as)) != POE_OK)
            return st;
        for (k = 0; k < 3; ++k) {
            const int j = A->joint[k];
            /* joint k turns the cut point about p_k: generalized force
             * sign_k ((i (pc - p_k)) . F + m), F = fz + i fx */
            const cdual lever = ctimes_i(csub(pc, as.p[k]));
            const cdual F = cconst((double)ns->w[1], (double)ns->w[0]);
            ns->q[j] = as.q[k], ns->qd[j] = as.qd[k], ns->qdd[j] = as.qdd[k];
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
static poe_status internal_wrench(poe_closed *c)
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
        for (j = 0; j < n; ++j)
            q[j] = (poe_real)ns.q[j].v, qd[j] = (poe_real)ns.qd[j].v,
            qdd[j] = (poe_real)ns.qdd[j].v;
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
static poe_status unpack(poe_closed *c, const double *x)
{
    poe_status st;
    if ((st = unpack_path(c, x)) != POE_OK)
        return st;
    return internal_wrench(c);
}

/* The effort at the path's best internal wrench; its gradient with respect to
 * the path at that fixed wrench is the reduced effort's gradient, since the
 * effort is stationary in the wrench there (the envelope theorem). */
poe_status poe_closed_effort(poe_closed *c, const double *x, double *J, double *grad)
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
        for (j = 0; j < n; ++j)
            q[j] = (poe_real)ns.q[j].v, qd[j] = (poe_real)ns.qd[j].v,
            qdd[j] = (poe_real)ns.qdd[j].v;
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

int poe_closed_num_constraints(const poe_closed *c)
{
    return 2 * c->nodes;
}

void poe_closed_bounds(const poe_closed *c, double *gl, double *gu)
{
    const double margin = c->pb.closed.elbow_margin > 0 ? (double)c->pb.closed.elbow_margin : 0.1;
    int r;
    for (r = 0; r < poe_closed_num_constraints(c); ++r)
        gl[r] = -cos(margin), gu[r] = cos(margin);
}

/* The rows (g) and, when J is not NULL, their Jacobian (dense, row-major). */
static poe_status reach(poe_closed *c, const double *x, double *g, double *J)
{
    const int p = c->path.basis.degree, m = c->pb.trajectory.control_points, nv = c->nx;
    poe_real w3[3];
    poe_status st;
    int v, r, i, a, row = 0;
    if ((st = unpack_path(c, x)) != POE_OK)
        return st;
    for (v = 0; v < c->nodes; ++v) {
        const poe_real *B = c->B + (size_t)v * 3 * (p + 1);
        dual s[ND];
        path_state(c, c->first[v], B, c->pb.trajectory.duration, s, w3);
        for (a = 0; a < 2; ++a, ++row) {
            const arm *A = a ? &c->b : &c->a;
            const cdual r0 = cmul(cexpi(s[2]), cconst(A->from_object.tz, A->from_object.tx));
            const dual C = arm_cosine(A, cadd(cmake(s[1], s[0]), r0));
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

poe_status poe_closed_constraints(poe_closed *c, const double *x, double *g)
{
    return reach(c, x, g, NULL);
}

poe_status poe_closed_jacobian(poe_closed *c, const double *x, double *g, double *J)
{
    return reach(c, x, g, J);
}

poe_status poe_closed_samples(poe_closed *c, const double *x, int count, const poe_real *t,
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
        for (j = 0; j < n; ++j)
            qr[j] = (poe_real)ns.q[j].v, vr[j] = (poe_real)ns.qd[j].v,
            ar[j] = (poe_real)ns.qdd[j].v;
        if ((st = poe_rnea(&c->model, &c->d, qr, vr, ar, tau + (size_t)r * n)) != POE_OK)
            return st;
        for (j = 0; j < n; ++j)
            tau[(size_t)r * n + j] += (poe_real)ns.tau_ext[j].v;
        for (j = 0; j < 3; ++j)
            wrench[(size_t)r * 3 + j] = ns.w[j];
    }
    return POE_OK;
}
