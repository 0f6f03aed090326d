/* Spatial inertias as ten parameters (m, h, I about the frame origin). */
#include "poe/inertia.h"
#include "internal.h"
#include "lie.h"

static int inertia_finite(const poe_inertia *G)
{
    return isfinite(G->m) && poei_all_finite(G->h, 3) && poei_all_finite(G->I, 6);
}

poe_status poe_inertia_from_com(poe_real m, const poe_transform *com, const poe_real Ic[6],
                                poe_inertia *G)
{
    poe_inertia C;
    int k;
    if (!Ic || !G)
        return POE_ERR_NULL;
    C.m = m;
    C.h[0] = C.h[1] = C.h[2] = 0;
    for (k = 0; k < 6; ++k)
        C.I[k] = Ic[k];
    if (!inertia_finite(&C) || (com && !poei_transform_finite(com)))
        return POE_ERR_NONFINITE;
    /* The body in its centre-of-mass frame has h = 0; moving it to the link
     * frame is a change of frame (which is the parallel axis theorem). */
    if (com)
        inertia_transform(com, &C, G);
    else
        *G = C;
    return poe_inertia_check(G);
}

poe_status poe_inertia_transform(const poe_transform *T, const poe_inertia *G,
                                 poe_inertia *out)
{
    poe_inertia r;
    if (!T || !G || !out)
        return POE_ERR_NULL;
    if (!poei_transform_finite(T) || !inertia_finite(G))
        return POE_ERR_NONFINITE;
    inertia_transform(T, G, &r);
    *out = r;
    return inertia_finite(&r) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_inertia_add(const poe_inertia *A, const poe_inertia *B, poe_inertia *out)
{
    poe_inertia r;
    if (!A || !B || !out)
        return POE_ERR_NULL;
    r = *A;
    inertia_add_to(B, &r);
    *out = r;
    return inertia_finite(&r) ? POE_OK : POE_ERR_NONFINITE;
}

poe_status poe_inertia_com(const poe_inertia *G, poe_real c[3], poe_real Ic[6])
{
    int k;
    if (!G || !c || !Ic)
        return POE_ERR_NULL;
    if (!inertia_finite(G))
        return POE_ERR_NONFINITE;
    if (!(G->m > 0)) {
        c[0] = c[1] = c[2] = 0;
        for (k = 0; k < 6; ++k)
            Ic[k] = 0;
        return POE_OK;
    }
    for (k = 0; k < 3; ++k)
        c[k] = G->h[k] / G->m;
    for (k = 0; k < 6; ++k)
        Ic[k] = G->I[k];
    sym_cross_cross(c, c, -G->m / 2, Ic); /* I_c = I_o + m [c][c] */
    /* h / m overflows for a speck of mass far from the origin */
    return poei_all_finite(c, 3) && poei_all_finite(Ic, 6) ? POE_OK : POE_ERR_NONFINITE;
}

/* Positive semidefiniteness of a packed symmetric 3x3 A, to a tolerance
 * relative to the scale s of its entries: all principal minors >= -tol
 * (for semidefiniteness Sylvester's criterion needs all of them, not only
 * the leading ones). */
static int psd3(const poe_real A[6], poe_real s)
{
    const poe_real tol = 64 * POEI_EPS;
    const poe_real xx = A[0], xy = A[1], xz = A[2], yy = A[3], yz = A[4], zz = A[5];
    const poe_real det = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) +
                         xz * (xy * yz - yy * xz);
    if (xx < -tol * s || yy < -tol * s || zz < -tol * s)
        return 0;
    if (xx * yy - xy * xy < -tol * s * s || xx * zz - xz * xz < -tol * s * s ||
        yy * zz - yz * yz < -tol * s * s)
        return 0;
    return det >= -tol * s * s * s;
}

poe_status poe_inertia_check(const poe_inertia *G)
{
    poe_real c[3], Ic[6], Sg[6], scale = 0, tr;
    int k;
    if (!G)
        return POE_ERR_NULL;
    if (!inertia_finite(G))
        return POE_ERR_NONFINITE;
    if (G->m < 0)
        return POE_ERR_INERTIA;
    if (G->m == 0) { /* massless: nothing may be left */
        for (k = 0; k < 6; ++k)
            if (G->I[k] != 0)
                return POE_ERR_INERTIA;
        return G->h[0] == 0 && G->h[1] == 0 && G->h[2] == 0 ? POE_OK : POE_ERR_INERTIA;
    }
    if (poe_inertia_com(G, c, Ic) != POE_OK)
        return POE_ERR_INERTIA;
    /* Ic comes from I_o by a subtraction that loses digits when the centre
     * of mass is far from the origin: the scale includes m |c|^2. */
    for (k = 0; k < 6; ++k)
        scale = FMAX(scale, FABS(G->I[k]));
    scale = FMAX(scale, G->m * v3_dot(c, c));
    if (!psd3(Ic, scale))
        return POE_ERR_INERTIA;
    tr = Ic[0] + Ic[3] + Ic[5];
    for (k = 0; k < 6; ++k)
        Sg[k] = -Ic[k];
    Sg[0] += tr / 2;
    Sg[3] += tr / 2;
    Sg[5] += tr / 2;
    return psd3(Sg, scale) ? POE_OK : POE_ERR_TRIANGLE;
}

/* G = [I [h]; [h]^T m 1] */
poe_status poe_inertia_matrix(const poe_inertia *G, poe_real out[36])
{
    int i, j;
    if (!G || !out)
        return POE_ERR_NULL;
    for (i = 0; i < 36; ++i)
        out[i] = 0;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j)
            out[6 * i + j] = G->I[SYM[i][j]];
        out[6 * (i + 3) + i + 3] = G->m;
    }
    out[6 * 0 + 4] = -G->h[2];
    out[6 * 0 + 5] = G->h[1];
    out[6 * 1 + 3] = G->h[2];
    out[6 * 1 + 5] = -G->h[0];
    out[6 * 2 + 3] = -G->h[1];
    out[6 * 2 + 4] = G->h[0];
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            out[6 * (j + 3) + i] = out[6 * i + j + 3];
    return inertia_finite(G) ? POE_OK : POE_ERR_NONFINITE; /* out is written either way */
}
