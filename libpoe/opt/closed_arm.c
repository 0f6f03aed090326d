/* The closed chain's planar kinematics (closed.h): planar rigid motions,
 * each arm's geometry from the model, and the closed-form inverse
 * kinematics. Each arm's last frame follows the object (arm A: X o
 * object^-1; arm B: X o grasp_b o end_b^-1); the elbow comes from the law
 * of cosines, the shoulder from the direction to the wrist, the wrist from
 * the orientation. Velocities and accelerations follow from the planar
 * Jacobian d p3 / d Phi_k = i (p3 - p_k). */
#include "closed.h"

/* The planar motion of a transform that turns about y and stays in the
 * x-z plane; 0 if it does not. */
int poei_opt_planar(const poe_transform *T, ptf *out)
{
    const double tol = 1e-9;
    const double c = T->R[0][0], s = T->R[0][2];
    if (fabs(T->p[1]) > tol || fabs(T->R[1][1] - 1) > tol || fabs(T->R[0][1]) > tol ||
        fabs(T->R[1][0]) > tol || fabs(T->R[1][2]) > tol || fabs(T->R[2][1]) > tol ||
        fabs(T->R[2][2] - c) > tol || fabs(T->R[2][0] + s) > tol)
        return 0;
    out->tz = T->p[2];
    out->tx = T->p[0];
    out->phi = atan2(s, c);
    return 1;
}

/* a o b, and a^-1, of constant planar motions */
ptf poei_opt_pcompose(ptf a, ptf b)
{
    ptf r;
    r.tz = a.tz + cos(a.phi) * b.tz - sin(a.phi) * b.tx;
    r.tx = a.tx + sin(a.phi) * b.tz + cos(a.phi) * b.tx;
    r.phi = a.phi + b.phi;
    return r;
}

ptf poei_opt_pinverse(ptf a)
{
    ptf r;
    r.tz = -(cos(a.phi) * a.tz + sin(a.phi) * a.tx);
    r.tx = -(-sin(a.phi) * a.tz + cos(a.phi) * a.tx);
    r.phi = -a.phi;
    return r;
}


poe_status poei_opt_arm_geometry(const poe_model *m, const int *joints, int elbow, arm *A,
                                 const char **why)
{
    int k;
    for (k = 0; k < 3; ++k) {
        const int j = joints[k];
        const poe_real *S;
        if (j < 0 || j >= m->n)
            return poei_opt_refuse(why, "a closed-chain arm names a joint the model does not "
                                        "have", POE_ERR_SIZE);
        S = m->S[j];
        if (m->parent[j] != (k ? joints[k - 1] : -1))
            return poei_opt_refuse(why, "a closed-chain arm must be a chain from the base: "
                                        "shoulder, elbow, wrist", POE_ERR_PARENT);
        if (S[0] != 0 || S[2] != 0 || fabs(fabs(S[1]) - 1) > 1e-12 || S[3] != 0 || S[4] != 0 ||
            S[5] != 0 || !poei_opt_planar(&m->M[j], &A->M[k]))
            return poei_opt_refuse(why, "closed-chain arms must be planar: joints about y "
                                        "through their origins, frames in the x-z plane",
                                   POE_ERR_AXIS);
        A->sign[k] = S[1];
        A->joint[k] = j;
    }
    if (A->M[1].tz * A->M[1].tz + A->M[1].tx * A->M[1].tx == 0 ||
        A->M[2].tz * A->M[2].tz + A->M[2].tx * A->M[2].tx == 0)
        return poei_opt_refuse(why, "a closed-chain arm's links must have a length (elbow and "
                                    "wrist away from the joint before)", POE_ERR_TRANSFORM);
    if (elbow != 1 && elbow != -1)
        return poei_opt_refuse(why, "elbow_a and elbow_b must be +1 or -1", POE_ERR_ARGUMENT);
    A->elbow = elbow;
    return POE_OK;
}

/* The cosine of the angle between the arm's two links (1: stretched, -1:
 * folded) when its last frame is at p3. By the law of cosines, with W the
 * shoulder-to-wrist vector, |W|^2 = |t2|^2 + |t3|^2 + 2 |t2||t3| C. */
dual poei_opt_arm_cosine(const arm *A, cdual p3)
{
    const double a2 = A->M[1].tz * A->M[1].tz + A->M[1].tx * A->M[1].tx;
    const double b2 = A->M[2].tz * A->M[2].tz + A->M[2].tx * A->M[2].tx;
    const cdual W = csub(p3, cconst(A->M[0].tz, A->M[0].tx));
    return dscale(dsub(cabs2(W), dconst(a2 + b2)), 0.5 / sqrt(a2 * b2));
}

poe_status poei_opt_arm_ik(const arm *A, cdual p3, dual F3, cdual v3, dual W3, cdual a3, dual A3,
                           arm_state *s)
{
    const cdual t1 = cconst(A->M[0].tz, A->M[0].tx), t2 = cconst(A->M[1].tz, A->M[1].tx);
    const cdual t3 = cconst(A->M[2].tz, A->M[2].tx);
    /* conj(t2) t3 = |t2||t3| e^{i kappa} */
    const double kz = t2.re.v * t3.re.v + t2.im.v * t3.im.v, kx = t2.re.v * t3.im.v - t2.im.v * t3.re.v;
    const double kappa = atan2(kx, kz);
    const cdual W = csub(p3, t1);
    const dual C = poei_opt_arm_cosine(A, p3);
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
void poei_opt_arm_follow(ptf k, cdual P, dual th, cdual V, dual om, cdual Acc, dual al, cdual *p,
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
