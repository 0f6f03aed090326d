/* poe/data.h - the scratch space of the algorithms, owned by the caller.
 *
 * One poe_data per thread (or per concurrent computation): every algorithm
 * writes into it and reads the model only, so sharing one model between
 * threads is safe. Fields marked "out" are documented results that later
 * calls overwrite; the rest is scratch. Size: about
 * (188 + POE_MAX_JOINTS) * POE_MAX_JOINTS * sizeof(poe_real) bytes. */
#ifndef POE_DATA_H
#define POE_DATA_H

#include "poe/model.h"

#define POE_N POE_MAX_JOINTS

typedef struct poe_data {
    /* Kinematics (out: every algorithm that takes q writes T; forward
     * kinematics, Jacobians, CRBA and the RNEA derivatives write X and s). */
    poe_transform T[POE_N];     /* T_{parent,i}(q) = M_i exp([S_i] q_i) */
    poe_transform X[POE_N];     /* T_{0,i}(q): pose of link i in the base frame */
    poe_real s[POE_N][6];       /* Ad_{X_i} S_i: joint screws in the base frame */

    /* RNEA in link frames (paper, Figure 1; out for poe_rnea: V, Vd, W). */
    poe_real V[POE_N][6];       /* link twist in its own frame */
    poe_real Vd[POE_N][6];      /* its time derivative (gravity included as base acceleration) */
    poe_real W[POE_N][6];       /* wrench joint i transmits to link i, in frame i */

    /* ABA (Featherstone, "Rigid Body Dynamics Algorithms", table 7.1) in
     * frames at each link's origin with the base's axes (see aba.c); it
     * also writes T, X, s, and v, a and Ic in those frames. */
    poe_real IA[POE_N][21];     /* articulated inertia: a symmetric 6x6 (aba.c) */
    poe_real pA[POE_N][6];      /* articulated bias force */
    poe_real U[POE_N][6];       /* IA_i s_i */
    poe_real c[POE_N][6];       /* velocity-product acceleration (v_i x s_i) qd_i */
    poe_real Dinv[POE_N];       /* 1 / (s_i^T IA_i s_i) */
    poe_real u[POE_N];          /* tau_i - s_i^T pA_i */

    /* Base-frame recursions (CRBA, RNEA derivatives) */
    poe_real v[POE_N][6];       /* twist of link i in the base frame */
    poe_real a[POE_N][6];       /* its time derivative, gravity included */
    poe_inertia Il[POE_N];      /* inertia of link i alone, base frame */
    poe_real hl[POE_N][6];      /* its momentum Il_i v_i */
    poe_real h[POE_N][6];       /* momentum of the subtree of i */
    poe_real f[POE_N][6];       /* wrench on the subtree of i, base frame */
    poe_inertia Ic[POE_N];      /* composite inertia of the subtree of i, base frame (ABA: see above) */
    poe_real Bw[POE_N][6];      /* d/dt Ic: its angular block, packed symmetric (see rnea_derivatives.c) */
    poe_real dv[POE_N][6];      /* c_i = v_{parent} x s_i */
    poe_real da[POE_N][6];      /* g_i = v_{parent} x c_i + a_{parent} x s_i */

    /* The vector-Jacobian product of RNEA (see rnea_derivatives.c) */
    poe_real sigma[POE_N][6];   /* sum of g_j s_j over the path from the base to i */
    poe_real Y[POE_N][6], Z[POE_N][3]; /* subtree sums of the adjoint wrenches (Z: moment) */
    int      linearized;        /* marks v..da, s as the last linearization */

    /* Mass matrix and its Cholesky factor (forward dynamics by CRBA) */
    poe_real Mq[POE_N * POE_N];
    poe_real b[POE_N];
} poe_data;

#undef POE_N
#endif
