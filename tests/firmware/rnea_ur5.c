/* rnea_ur5.c - the UR5's RNEA alone on the emulated Cortex-M4F (make
 * firmware-test): FW_CALLS calls at random states (q, qd, qdd uniform in
 * [-1.5, 1.5]), each logged as "rnea_ur5 COUNTS STACK STATUS q qd qdd tau"
 * (SysTick counts and stack bytes of the call). The host checks tau against
 * its double build and turns the counts into instructions
 * (tests/firmware/check.c). The model is servo/ur5.h, from poe export-c. */
#include "harness.h"
#include "servo/ur5.h"

#define FW_CALLS 64

int main(void)
{
    static poe_data d;
    poe_real x[4][6]; /* q, qd, qdd, tau */
    unsigned seed = 20261212u, a, b;
    int k, j;
    poe_status st;
    fw_start();
    fw_counter_start();
    fw_calibrate();
    if (poe_model_validate(&ur5) != POE_OK)
        fw_exit(1);
    for (k = 0; k < FW_CALLS; ++k) {
        for (j = 0; j < 18; ++j)
            x[j / 6][j % 6] = fw_uniform(&seed, (poe_real)1.5);
        fw_stack_paint(2048);
        a = fw_counter();
        st = poe_rnea(&ur5, &d, x[0], x[1], x[2], x[3]);
        b = fw_counter();
        fw_key("rnea_ur5");
        fw_uint(fw_elapsed(a, b));
        fw_uint(fw_stack_depth());
        fw_uint((unsigned)st);
        fw_reals(x[0], 24);
        fw_end();
    }
    fw_exit(0);
    return 0;
}
