/* servo_plant.c - the emulator test of the servo loop firmware (make
 * firmware-test): linked into examples/servo_loop.c's firmware build in
 * place of its idle loop, it plays the arm and the encoder interface. The
 * firmware ticks as it would on the board, on SysTick at 1 kHz; between two
 * ticks this servo_idle logs the tick ("tick K COUNTS STATUS q qd tau": the
 * state the tick read, the torques it wrote, and the SysTick counts from
 * its interrupt to the return to thread mode), integrates the arm (the
 * Puma 762 by ABA and RK4, in float, servo/plant.h) over the 1 ms under
 * those torques, and leaves the new state in servo_io for the next tick.
 * After FW_TICKS ticks it logs the deepest stack a tick used and exits 0;
 * a tick that comes before the arm has moved exits 1. The host compares
 * the log with its double build (servo_loop --firmware). */
#include "harness.h"
#include "servo/io.h"
#include "servo/plant.h"
#include "servo/puma762.h"
#include "servo/path.h"

#define FW_TICKS 400
#define FW_OFFSET ((poe_real)0.05) /* start error [rad], alternating in sign */
#define FW_STACK 4096u             /* bytes painted below this frame for the tick */

static poe_real q[SERVO_N], qd[SERVO_N];

static void put_state(void)
{
    int j;
    for (j = 0; j < SERVO_N; ++j) {
        servo_io.q[j] = q[j];
        servo_io.qd[j] = qd[j];
    }
}

static void start(void)
{
    int j;
    fw_start();
    fw_calibrate();
    for (j = 0; j < SERVO_N; ++j) {
        q[j] = SERVO_PATH_P[j] + FW_OFFSET * (j % 2 ? -1 : 1);
        qd[j] = 0;
    }
    put_state();
    fw_key("run");
    fw_uint(FW_TICKS);
    fw_reals(&(poe_real){FW_OFFSET}, 1);
    fw_end();
}

void servo_idle(void)
{
    static poe_data d;
    static unsigned seen, stack;
    static int started;
    unsigned now, k;
    poe_real tau[SERVO_N];
    int j;
    if (!started) {
        start();
        started = 1;
    }
    fw_stack_paint(FW_STACK);
    __asm__ volatile("wfi");
    now = fw_counter();
    k = servo_io.ticks;
    if (k == seen)
        return; /* woken by something else */
    if (fw_stack_depth() > stack)
        stack = fw_stack_depth();
    for (j = 0; j < SERVO_N; ++j)
        tau[j] = servo_io.tau[j];
    fw_key("tick");
    fw_uint(seen);
    fw_uint(SYST_RVR - now);
    fw_uint((unsigned)servo_io.status);
    fw_reals(q, SERVO_N);
    fw_reals(qd, SERVO_N);
    fw_reals(tau, SERVO_N);
    fw_end();
    if (servo_plant_step(&puma762, &d, q, qd, tau, (poe_real)1e-3, 4) != POE_OK) {
        fw_key("plant-failed");
        fw_end();
        fw_exit(1);
    }
    put_state();
    seen = k;
    if (servo_io.ticks != k) {
        fw_key("overrun"); /* the next tick came before the arm had moved */
        fw_uint(k);
        fw_end();
        fw_exit(1);
    }
    if (k == FW_TICKS) {
        fw_key("stack");
        fw_uint(stack);
        fw_end();
        fw_exit(0);
    }
}
