/* io.h - what the servo loop firmware shares with its board: the encoder
 * and drive interface, and the SysTick timer of the Cortex-M core (ARMv7-M
 * Architecture Reference Manual, B3.3). */
#ifndef SERVO_IO_H_INCLUDED
#define SERVO_IO_H_INCLUDED

#include "poe/poe.h"

#define SERVO_N 6 /* joints */

/* A DMA (not shown) keeps q and qd up to date and sends tau to the drives;
 * status is the last tick's poe_status, ticks the ticks run. */
typedef struct servo_io_regs {
    poe_real q[SERVO_N], qd[SERVO_N], tau[SERVO_N];
    poe_status status;
    unsigned ticks;
} servo_io_regs;

extern volatile servo_io_regs servo_io;

/* What the core does between ticks (servo_loop.c: sleep until the next
 * interrupt). A board with work for thread mode defines its own; the
 * emulator test's simulated arm does (tests/firmware/servo_plant.c). */
void servo_idle(void);

/* SysTick: control and status, reload value, current value (it counts
 * down from the reload value to 0, then interrupts and reloads). */
#define SYST_CSR (*(volatile unsigned *)0xE000E010u)
#define SYST_RVR (*(volatile unsigned *)0xE000E014u)
#define SYST_CVR (*(volatile unsigned *)0xE000E018u)
#define SERVO_CORE_HZ 168000000u /* an STM32F4 at full speed */

#endif
