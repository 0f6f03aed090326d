/* plant.h - the arm that the servo loop's tests close the loop around, in
 * the build's precision: d/dt (q, qd) = (qd, ABA(q, qd, tau)), the torques
 * tau held over the step dt [s], integrated by RK4 in `sub` steps. The host
 * test (servo_loop.c) and the emulated firmware's
 * (tests/firmware/servo_plant.c) both integrate with it. */
#ifndef SERVO_PLANT_H_INCLUDED
#define SERVO_PLANT_H_INCLUDED

#include "poe/poe.h"

#define SERVO_PLANT_MAX 6 /* joints */

static poe_status servo_plant_step(const poe_model *m, poe_data *d, poe_real *q, poe_real *qd,
                                   const poe_real *tau, poe_real dt, int sub)
{
    poe_real k[4][2][SERVO_PLANT_MAX], qs[SERVO_PLANT_MAX], qds[SERVO_PLANT_MAX];
    const poe_real h = dt / (poe_real)sub;
    const int n = m->n;
    poe_status st;
    int s, stage, i;
    if (n > SERVO_PLANT_MAX)
        return POE_ERR_SIZE;
    for (s = 0; s < sub; ++s) {
        for (stage = 0; stage < 4; ++stage) {
            const poe_real c = stage == 0 ? 0 : (stage == 3 ? h : h / 2);
            for (i = 0; i < n; ++i) {
                qs[i] = q[i] + c * (stage ? k[stage - 1][0][i] : 0);
                qds[i] = qd[i] + c * (stage ? k[stage - 1][1][i] : 0);
                k[stage][0][i] = qds[i];
            }
            if ((st = poe_aba(m, d, qs, qds, tau, k[stage][1])) != POE_OK)
                return st;
        }
        for (i = 0; i < n; ++i) {
            q[i] += h / 6 * (k[0][0][i] + 2 * k[1][0][i] + 2 * k[2][0][i] + k[3][0][i]);
            qd[i] += h / 6 * (k[0][1][i] + 2 * k[1][1][i] + 2 * k[2][1][i] + k[3][1][i]);
        }
    }
    return POE_OK;
}

#endif
