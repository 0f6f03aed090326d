/* harness.h - what the firmware programs of the emulator test (make
 * firmware-test, tests/firmware/run.sh) share: a log written over
 * semihosting, the exit status, instruction counts from SysTick and the
 * depth of the stack.
 *
 * The log is lines of words: a key, then unsigned numbers in decimal and
 * float values in C99's hexadecimal notation (printf's %a: exact, and
 * strtod reads it). Counting: QEMU's -icount makes its virtual clock advance a fixed
 * time per instruction, and SysTick counts that clock, so SysTick counts
 * are instructions times a constant; fw_calibrate logs what the constant
 * is, from a loop of known length ("calib INSTRUCTIONS COUNTS EMPTY":
 * EMPTY are the counts of measuring nothing, fw_counter twice). */
#ifndef FW_HARNESS_H
#define FW_HARNESS_H

#include "poe/poe.h"

void fw_start(void);                      /* the semihosting console */
void fw_key(const char *key);             /* starts a line */
void fw_uint(unsigned long u);
void fw_reals(const poe_real *x, int n);
void fw_end(void);                        /* ends the line and writes it */
void fw_exit(int status);                 /* ends the emulation */

void fw_counter_start(void);              /* SysTick free-running, no interrupt */
unsigned fw_counter(void);                /* SysTick's current value */
unsigned fw_elapsed(unsigned from, unsigned to); /* counts from `from` to `to` */
void fw_calibrate(void);

/* Pseudo-random numbers uniform in [-a, a) (xorshift32; *s != 0). */
poe_real fw_uniform(unsigned *s, poe_real a);

/* fw_stack_paint fills `bytes` of stack below the caller's frame with a
 * pattern; fw_stack_depth says how far below that frame what ran since
 * overwrote it (the stack the calls in between needed). */
void fw_stack_paint(unsigned bytes);
unsigned fw_stack_depth(void);

#endif
