/* spline.c - the B-spline evaluation alone on the emulated Cortex-M4F
 * (make firmware-test): the servo loop's desired motion (servo/path.h,
 * poe_trajectory_eval: q, qd, qdd) at FW_CALLS times spread over it, each
 * logged as "spline COUNTS STACK STATUS t q qd qdd" (SysTick counts and
 * stack bytes of the call). The host checks the values against its double
 * build and turns the counts into instructions (tests/firmware/check.c). */
#include <stddef.h>
#include "harness.h"
#include "servo/path.h"

#define FW_CALLS 64

int main(void)
{
    static poe_trajectory tr;
    poe_real t, x[3 * SERVO_PATH_N]; /* q, qd, qdd */
    unsigned a, b;
    int k;
    poe_status st;
    fw_start();
    fw_counter_start();
    fw_calibrate();
    if (poe_trajectory_init(&tr, SERVO_PATH_DEGREE, SERVO_PATH_M, SERVO_PATH_N, 0, 0) !=
        POE_OK)
        fw_exit(1);
    for (k = 0; k < FW_CALLS; ++k) {
        t = SERVO_PATH_T * (poe_real)k / (poe_real)(FW_CALLS - 1);
        fw_stack_paint(2048);
        a = fw_counter();
        st = poe_trajectory_eval(&tr, SERVO_PATH_P, SERVO_PATH_T, t, x, x + SERVO_PATH_N,
                                 x + 2 * SERVO_PATH_N, NULL);
        b = fw_counter();
        fw_key("spline");
        fw_uint(fw_elapsed(a, b));
        fw_uint(fw_stack_depth());
        fw_uint((unsigned)st);
        fw_reals(&t, 1);
        fw_reals(x, 3 * SERVO_PATH_N);
        fw_end();
    }
    fw_exit(0);
    return 0;
}
