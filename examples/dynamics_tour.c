/* A tour of the poe C core on a 3R arm declared as firmware would declare it:
 * validate the model, compute gravity torques, the mass matrix, inverse
 * dynamics and its derivatives, then let the arm fall freely for a second
 * (ABA + RK4) and watch the energy. Build and run: make demo */
#include <stdio.h>
#include <string.h>
#include "poe/poe.h"

#define DOF 3
#define I3 {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}

/* Base yaw about z, then shoulder and elbow about y; links of 0.5 and 0.4 m
 * along x; inertias (m, m c, I about the joint frame) of slender rods. */
static const poe_model arm = {
    DOF,
    {-1, 0, 1},
    {{I3, {0, 0, 0.3}}, {I3, {0, 0, 0.1}}, {I3, {0.5, 0, 0}}},
    {{0, 0, 1, 0, 0, 0}, {0, 1, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0}},
    {{2.0, {0, 0, 0.1}, {0.02, 0, 0, 0.02, 0, 0.01}},
     {3.0, {0.75, 0, 0}, {0.002, 0, 0, 0.25, 0, 0.25}},
     {1.5, {0.3, 0, 0}, {0.001, 0, 0, 0.08, 0, 0.08}}},
    {-3.1, -2.0, -2.5},
    {3.1, 2.0, 2.5},
    {2.0, 2.0, 3.0},
    {40.0, 60.0, 30.0},
    {0, 0, 0},
    {0, 0, -9.81},
};

static poe_data data; /* scratch: 1 per thread */

static double energy(const poe_real *q, const poe_real *qd)
{
    poe_real M[DOF * DOF];
    double e = 0;
    int i, j;
    poe_crba(&arm, &data, q, M);
    for (i = 0; i < DOF; ++i) {
        const poe_transform *X = &data.X[i];
        const poe_inertia *G = &arm.G[i];
        for (j = 0; j < DOF; ++j)
            e += 0.5 * qd[i] * M[i * DOF + j] * qd[j];
        e += 9.81 * (X->R[2][0] * G->h[0] + X->R[2][1] * G->h[1] + X->R[2][2] * G->h[2] +
                     G->m * X->p[2]);
    }
    return e;
}

int main(void)
{
    poe_real q[DOF] = {0.3, -0.6, 1.2}, qd[DOF] = {0.5, 0.0, -0.4}, qdd[DOF] = {0, 1, 0};
    poe_real tau[DOF], M[DOF * DOF], dq[DOF * DOF], dqd[DOF * DOF];
    const poe_real zero[DOF] = {0, 0, 0};
    double e0, worst = 0;
    int i, step;

    if (POE_CONFIG_CHECK() != POE_OK || poe_model_validate(&arm) != POE_OK) {
        printf("invalid model: %s\n", poe_status_string(poe_model_validate(&arm)));
        return 1;
    }
    poe_gravity_torque(&arm, &data, q, tau);
    printf("gravity torque   [N m]: % .4f % .4f % .4f\n", tau[0], tau[1], tau[2]);
    poe_crba(&arm, &data, q, M);
    printf("mass matrix   [kg m^2]: % .4f % .4f % .4f\n", M[0], M[1], M[2]);
    printf("                        % .4f % .4f % .4f\n", M[3], M[4], M[5]);
    printf("                        % .4f % .4f % .4f\n", M[6], M[7], M[8]);
    poe_rnea(&arm, &data, q, qd, qdd, tau);
    printf("RNEA torque      [N m]: % .4f % .4f % .4f\n", tau[0], tau[1], tau[2]);
    poe_rnea_derivatives(&arm, &data, q, qd, qdd, dq, dqd, M);
    printf("dtau/dq row 1 [N m/rad]: % .4f % .4f % .4f\n", dq[3], dq[4], dq[5]);

    /* free fall: RK4 on qdd = ABA(q, qd, 0), 1 ms steps */
    e0 = energy(q, qd);
    for (step = 0; step < 1000; ++step) {
        poe_real k1[2][DOF], k2[2][DOF], k3[2][DOF], k4[2][DOF], qs[DOF], vs[DOF];
        const poe_real h = 1e-3;
        poe_aba(&arm, &data, q, qd, zero, k1[1]);
        memcpy(k1[0], qd, sizeof qd);
        for (i = 0; i < DOF; ++i) qs[i] = q[i] + h / 2 * k1[0][i], vs[i] = qd[i] + h / 2 * k1[1][i];
        poe_aba(&arm, &data, qs, vs, zero, k2[1]);
        memcpy(k2[0], vs, sizeof vs);
        for (i = 0; i < DOF; ++i) qs[i] = q[i] + h / 2 * k2[0][i], vs[i] = qd[i] + h / 2 * k2[1][i];
        poe_aba(&arm, &data, qs, vs, zero, k3[1]);
        memcpy(k3[0], vs, sizeof vs);
        for (i = 0; i < DOF; ++i) qs[i] = q[i] + h * k3[0][i], vs[i] = qd[i] + h * k3[1][i];
        poe_aba(&arm, &data, qs, vs, zero, k4[1]);
        memcpy(k4[0], vs, sizeof vs);
        for (i = 0; i < DOF; ++i) {
            q[i] += h / 6 * (k1[0][i] + 2 * k2[0][i] + 2 * k3[0][i] + k4[0][i]);
            qd[i] += h / 6 * (k1[1][i] + 2 * k2[1][i] + 2 * k3[1][i] + k4[1][i]);
        }
        if (step % 100 == 99) {
            const double de = energy(q, qd) - e0;
            worst = de > worst ? de : (-de > worst ? -de : worst);
        }
    }
    printf("after 1 s of free fall: q = % .4f % .4f % .4f rad, energy %.6f J (drift %.2g J)\n",
           q[0], q[1], q[2], energy(q, qd), worst);
    return 0;
}
