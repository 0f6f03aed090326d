/* Fuzz target: the model builder and validation, then every algorithm on
 * the model, valid or not (see fuzz.h for the invariants).
 *
 * The input is a program: a gravity, a sequence of builder operations
 * (add a body by a revolute, prismatic, fixed or unknown joint from any
 * body index, valid or not; limits; passive flags; frame queries), each
 * with transforms, axes and inertias either well-formed (rotations from
 * exp, unit axes, inertias from principal moments) or raw numbers; then,
 * optionally, direct corruption of model fields (as a static initializer
 * could have them); then the states at which the algorithms run. */
#include "fuzz.h"

static poe_model m;
static poe_builder b;
static poe_data d;
static poe_real M1[POE_MAX_JOINTS * POE_MAX_JOINTS], M2[POE_MAX_JOINTS * POE_MAX_JOINTS],
    M3[POE_MAX_JOINTS * POE_MAX_JOINTS];

/* A transform: a rotation exp([w]) and a translation, or 12 raw numbers. */
static void read_transform(fz *f, poe_transform *T)
{
    int i, j;
    if (fz_u8(f) & 1) {
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j)
                T->R[i][j] = fz_real(f, 1);
            T->p[i] = fz_real(f, 0.5);
        }
    } else {
        poe_real w[3], R[9];
        fz_fill(f, w, 3, 2);
        if (poe_so3_exp(w, R) != POE_OK) {
            R[0] = R[4] = R[8] = 1;
            R[1] = R[2] = R[3] = R[5] = R[6] = R[7] = 0;
        }
        for (i = 0; i < 9; ++i)
            T->R[i / 3][i % 3] = R[i];
        fz_fill(f, T->p, 3, 0.5);
    }
}

/* An axis: a unit vector (a coordinate axis or a normalized one), or three
 * raw numbers. */
static void read_axis(fz *f, poe_real a[3])
{
    const unsigned form = fz_u8(f) % 4;
    int k;
    if (form < 2) {
        for (k = 0; k < 3; ++k)
            a[k] = 0;
        a[fz_u8(f) % 3] = form ? 1 : -1;
    } else if (form == 2) {
        double x[3], n;
        for (k = 0; k < 3; ++k)
            x[k] = (double)fz_real(f, 1);
        n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        for (k = 0; k < 3; ++k)
            a[k] = n > 0 && isfinite(n) ? fz_real_of(x[k] / n) : (poe_real)(k == 0);
    } else {
        fz_fill(f, a, 3, 1);
    }
}

/* An inertia: from a mass, a centre-of-mass frame and moments about it
 * (poe_inertia_from_com, which is fuzzed with it), or ten raw numbers.
 * Returns 0 for "massless" (NULL to the builder). */
static int read_inertia(fz *f, poe_inertia *G)
{
    const unsigned form = fz_u8(f) % 4;
    if (form == 0)
        return 0;
    if (form < 3) {
        poe_transform C;
        poe_real Ic[6], mass;
        poe_status st;
        mass = fz_real(f, 4);
        read_transform(f, &C);
        fz_fill(f, Ic, 6, 0.1);
        if (form == 1) /* principal moments: diagonal */
            Ic[1] = Ic[2] = Ic[4] = 0;
        st = poe_inertia_from_com(mass, fz_u8(f) & 1 ? NULL : &C, Ic, G);
        FUZZ_STATUS(st, "poe_inertia_from_com");
        FUZZ_CHECK(st != POE_OK || poe_inertia_check(G) == POE_OK,
                   "poe_inertia_from_com OK but poe_inertia_check refuses the result");
        if (st != POE_OK) { /* pass it on anyway: the builder must refuse it too */
            G->m = mass;
            G->h[0] = G->h[1] = G->h[2] = 0;
            memcpy(G->I, Ic, sizeof Ic);
        }
        return 1;
    }
    G->m = fz_real(f, 4);
    fz_fill(f, G->h, 3, 1);
    fz_fill(f, G->I, 6, 0.1);
    return 1;
}

/* A body index for the builder: usually an existing one, sometimes not. */
static int read_body(fz *f, int nbodies)
{
    const unsigned k = fz_u8(f);
    if (k < 240)
        return (int)(k % (unsigned)nbodies);
    return nbodies + (int)(k - 240) - 8; /* -8 .. nbodies + 7 */
}

/* The ten parameters of G, k = 0..9: m, h, I. */
static poe_real *inertia_param(poe_inertia *G, unsigned k)
{
    return k == 0 ? &G->m : (k < 4 ? &G->h[k - 1] : &G->I[k - 4]);
}

static int inertia_finite(poe_inertia *G)
{
    unsigned k;
    for (k = 0; k < 10; ++k)
        if (!isfinite(*inertia_param(G, k)))
            return 0;
    return 1;
}

static void check_inertia_helpers(poe_inertia *G, const poe_transform *T)
{
    poe_real c[3], Ic[6], A[36];
    poe_inertia out;
    poe_status st;
    st = poe_inertia_check(G);
    FUZZ_STATUS(st, "poe_inertia_check");
    fz_poison(c, 3);
    fz_poison(Ic, 6);
    st = poe_inertia_com(G, c, Ic);
    FUZZ_OK_FINITE(st, c, 3, "poe_inertia_com c");
    FUZZ_OK_FINITE(st, Ic, 6, "poe_inertia_com Ic");
    fz_poison(A, 36);
    st = poe_inertia_matrix(G, A);
    FUZZ_OK_FINITE(st, A, 36, "poe_inertia_matrix");
    st = poe_inertia_transform(T, G, &out);
    FUZZ_STATUS(st, "poe_inertia_transform");
    FUZZ_CHECK(st != POE_OK || inertia_finite(&out), "poe_inertia_transform: not finite");
    st = poe_inertia_add(G, G, &out);
    FUZZ_STATUS(st, "poe_inertia_add");
    FUZZ_CHECK(st != POE_OK || inertia_finite(&out), "poe_inertia_add: not finite");
}

static void build(fz *f)
{
    poe_real g[3];
    poe_status st;
    int ops, k;
    if (fz_u8(f) & 1) {
        fz_fill(f, g, 3, 4);
        st = poe_builder_init(&b, &m, g);
    } else {
        st = poe_builder_init(&b, &m, NULL);
    }
    FUZZ_STATUS(st, "poe_builder_init");
    if (st != POE_OK) /* a non-finite gravity */
        st = poe_builder_init(&b, &m, NULL);
    FUZZ_CHECK(st == POE_OK && m.n == 0 && b.nbodies == 1, "poe_builder_init");
    ops = (int)(fz_u8(f) | (fz_u8(f) & 1) << 8) % 200;
    for (k = 0; k < ops && f->n; ++k) {
        const unsigned op = fz_u8(f) % 8;
        if (op < 5) {
            static const poe_joint_type types[8] = {
                POE_JOINT_REVOLUTE, POE_JOINT_REVOLUTE, POE_JOINT_REVOLUTE, POE_JOINT_PRISMATIC,
                POE_JOINT_PRISMATIC, POE_JOINT_FIXED, POE_JOINT_FIXED, (poe_joint_type)7};
            const int parent = read_body(f, b.nbodies), nb = b.nbodies, n = m.n;
            const poe_joint_type type = types[fz_u8(f) % 8];
            const unsigned nulls = fz_u8(f);
            poe_transform M;
            poe_real axis[3];
            poe_inertia G;
            int has_G, body = -99;
            read_transform(f, &M);
            read_axis(f, axis);
            has_G = read_inertia(f, &G);
            if (has_G && nulls % 5 == 0)
                check_inertia_helpers(&G, &M);
            st = poe_builder_add(&b, parent, type, nulls == 255 ? NULL : &M,
                                 nulls == 254 ? NULL : axis, has_G ? &G : NULL, &body);
            FUZZ_STATUS(st, "poe_builder_add");
            if (st == POE_OK) {
                FUZZ_CHECK(b.nbodies == nb + 1 && body == nb, "poe_builder_add: body index");
                FUZZ_CHECK(m.n == n + (type != POE_JOINT_FIXED), "poe_builder_add: joint count");
                FUZZ_CHECK(m.n <= POE_MAX_JOINTS && b.nbodies <= POE_MAX_BODIES,
                           "poe_builder_add: over the limits");
            } else {
                FUZZ_CHECK(b.nbodies == nb && m.n == n && body == -99,
                           "poe_builder_add failed but changed the builder");
            }
        } else if (op == 5) {
            poe_real lim[4];
            const int body = read_body(f, b.nbodies);
            fz_fill(f, lim, 4, 3);
            st = poe_builder_set_limits(&b, body, lim[0], lim[1], lim[2], lim[3]);
            FUZZ_STATUS(st, "poe_builder_set_limits");
        } else if (op == 6) {
            const int body = read_body(f, b.nbodies);
            st = poe_builder_set_passive(&b, body, (int)(fz_u8(f) % 3));
            FUZZ_STATUS(st, "poe_builder_set_passive");
        } else {
            poe_transform T;
            int link = -99;
            st = poe_builder_frame(&b, read_body(f, b.nbodies), &link, &T);
            FUZZ_STATUS(st, "poe_builder_frame");
            FUZZ_CHECK(st != POE_OK || (link >= -1 && link < m.n && fz_finite(T.R[0], 3) &&
                                         fz_finite(T.R[1], 3) && fz_finite(T.R[2], 3) &&
                                         fz_finite(T.p, 3)),
                       "poe_builder_frame: link or pose");
        }
    }
    st = poe_builder_finish(&b);
    FUZZ_STATUS(st, "poe_builder_finish");
    FUZZ_CHECK(st == poe_model_validate(&m), "poe_builder_finish is not poe_model_validate");
}

/* Overwrites model fields with read values, as a hand-written static
 * initializer might have them. */
static void corrupt(fz *f)
{
    const int count = (int)(fz_u8(f) % 4);
    int k;
    for (k = 0; k < count; ++k) {
        const unsigned field = fz_u8(f) % 12, i = fz_u8(f) % POE_MAX_JOINTS, e = fz_u8(f);
        const poe_real x = fz_real(f, 1);
        switch (field) {
        case 0: m.n = (int)(e % 70) - 2; break;
        case 1: m.parent[i] = (int)(e % 70) - 3; break;
        case 2: m.M[i].R[e % 3][(e / 3) % 3] = x; break;
        case 3: m.M[i].p[e % 3] = x; break;
        case 4: m.S[i][e % 6] = x; break;
        case 5: *inertia_param(&m.G[i], e % 10) = x; break;
        case 6: m.lower[i] = x; break;
        case 7: m.upper[i] = x; break;
        case 8: m.velocity[i] = x; break;
        case 9: m.effort[i] = x; break;
        case 10: m.passive[i] = (int)(e % 4) - 1; break;
        default: m.gravity[e % 3] = x; break;
        }
    }
}

static void run_algorithms(fz *f)
{
    static poe_real q[POE_MAX_JOINTS], qd[POE_MAX_JOINTS], qdd[POE_MAX_JOINTS],
        tau[POE_MAX_JOINTS], out[POE_MAX_JOINTS], fext[6 * POE_MAX_JOINTS],
        J[6 * POE_MAX_JOINTS], gw[POE_MAX_JOINTS], g1[POE_MAX_JOINTS], g2[POE_MAX_JOINTS],
        g3[POE_MAX_JOINTS];
    const int n = m.n >= 1 && m.n <= POE_MAX_JOINTS ? m.n : 1;
    const poe_real *fe = NULL;
    poe_real point[3];
    poe_status st;
    int i;
    fz_fill(f, q, n, 3);
    fz_fill(f, qd, n, 4);
    fz_fill(f, qdd, n, 8);
    fz_fill(f, tau, n, 40);
    if (fz_u8(f) & 1) {
        fz_fill(f, fext, 6 * n, 20);
        fe = fext;
    }

    st = poe_forward_kinematics(&m, &d, q);
    FUZZ_STATUS(st, "poe_forward_kinematics");
    if (st == POE_OK)
        for (i = 0; i < n; ++i) {
            FUZZ_CHECK(fz_finite(d.X[i].R[0], 3) && fz_finite(d.X[i].R[1], 3) &&
                           fz_finite(d.X[i].R[2], 3) && fz_finite(d.X[i].p, 3),
                       "forward kinematics: X not finite");
            FUZZ_CHECK(fz_finite(d.s[i], 6), "forward kinematics: s not finite");
        }
    fz_fill(f, point, 3, 1);
    fz_poison(J, 6 * n);
    st = poe_jacobian(&m, &d, q, (int)(fz_u8(f) % (unsigned)(n + 2)) - 1,
                      fz_u8(f) & 1 ? point : NULL, (poe_frame)(fz_u8(f) % 4), J);
    FUZZ_OK_FINITE(st, J, 6 * n, "poe_jacobian");

    fz_poison(out, n);
    st = poe_rnea_fext(&m, &d, q, qd, qdd, fe, out);
    FUZZ_OK_FINITE(st, out, n, "poe_rnea_fext");
    fz_poison(out, n);
    st = poe_gravity_torque(&m, &d, q, out);
    FUZZ_OK_FINITE(st, out, n, "poe_gravity_torque");

    fz_poison(out, n);
    fz_poison(M1, n * n);
    fz_poison(M2, n * n);
    fz_poison(M3, n * n);
    st = poe_rnea_derivatives_fext(&m, &d, q, qd, qdd, fe, out, M1, M2, M3);
    FUZZ_OK_FINITE(st, out, n, "poe_rnea_derivatives_fext tau");
    FUZZ_OK_FINITE(st, M1, n * n, "poe_rnea_derivatives_fext dtau/dq");
    FUZZ_OK_FINITE(st, M2, n * n, "poe_rnea_derivatives_fext dtau/dqd");
    FUZZ_OK_FINITE(st, M3, n * n, "poe_rnea_derivatives_fext dtau/dqdd");

    st = poe_rnea_linearize(&m, &d, q, qd, qdd, fe, NULL);
    FUZZ_STATUS(st, "poe_rnea_linearize");
    fz_fill(f, gw, n, 2);
    fz_poison(g1, n);
    fz_poison(g2, n);
    fz_poison(g3, n);
    st = poe_rnea_linearization_vjp(&m, &d, gw, g1, g2, g3);
    FUZZ_OK_FINITE(st, g1, n, "poe_rnea_linearization_vjp gq");
    FUZZ_OK_FINITE(st, g2, n, "poe_rnea_linearization_vjp gqd");
    FUZZ_OK_FINITE(st, g3, n, "poe_rnea_linearization_vjp gqdd");

    fz_poison(M1, n * n);
    st = poe_crba(&m, &d, q, M1);
    FUZZ_OK_FINITE(st, M1, n * n, "poe_crba");
    if (st == POE_OK) {
        st = poe_cholesky(n, M1);
        FUZZ_STATUS(st, "poe_cholesky");
        if (st == POE_OK) {
            for (i = 0; i < n; ++i)
                out[i] = tau[i];
            st = poe_cholesky_solve(n, M1, out);
            FUZZ_OK_FINITE(st, out, n, "poe_cholesky_solve");
        }
    }

    fz_poison(out, n);
    st = poe_aba_fext(&m, &d, q, qd, tau, fe, out);
    FUZZ_OK_FINITE(st, out, n, "poe_aba_fext");
    fz_poison(out, n);
    st = poe_forward_dynamics_crba(&m, &d, q, qd, tau, fe, out);
    FUZZ_OK_FINITE(st, out, n, "poe_forward_dynamics_crba");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz f;
    poe_status st;
    int where;
    f.p = data;
    f.n = size;
    memset(&m, 0, sizeof m); /* no state from the previous input */
    memset(&b, 0, sizeof b);
    build(&f);
    if (fz_u8(&f) & 1)
        corrupt(&f);
    st = poe_model_validate(&m);
    where = poe_model_first_invalid_joint(&m);
    FUZZ_STATUS(st, "poe_model_validate");
    FUZZ_CHECK(st != POE_OK || where == -1, "valid model with an invalid joint");
    FUZZ_CHECK(where == -1 || (st != POE_OK && where >= 0 && where < m.n),
               "invalid joint out of range");
    run_algorithms(&f);
    return 0;
}
