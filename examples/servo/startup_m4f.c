/* startup_m4f.c - the least a Cortex-M4F needs to run servo_loop.c: the
 * vector table, and a reset handler that copies .data, zeroes .bss, turns
 * the FPU on and calls main(). No C library start-up code (-nostartfiles),
 * no heap: the linker script m4f.ld defines no heap, so anything that
 * would call malloc (through _sbrk) fails to link. */
extern unsigned _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);
void Reset_Handler(void);
void Default_Handler(void);
void SysTick_Handler(void);

void Reset_Handler(void)
{
    unsigned *src = &_sidata, *dst;
    for (dst = &_sdata; dst < &_edata;)
        *dst++ = *src++;
    for (dst = &_sbss; dst < &_ebss;)
        *dst++ = 0;
    /* CPACR: full access to the coprocessors CP10 and CP11 (the FPU) */
    *(volatile unsigned *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb");
    main();
    for (;;)
        ;
}

void Default_Handler(void)
{
    for (;;)
        ;
}

/* Cortex-M exceptions 0..15: the initial stack pointer, then the handlers
 * (reset, NMI, hard fault, memory management, bus and usage faults,
 * 4 reserved, SVCall, debug monitor, reserved, PendSV, SysTick). */
typedef void (*vector)(void);
__attribute__((section(".isr_vector"), used)) static const vector vectors[16] = {
    (vector)&_estack, Reset_Handler,   Default_Handler, Default_Handler,
    Default_Handler,  Default_Handler, Default_Handler, 0,
    0,                0,               0,               Default_Handler,
    Default_Handler,  0,               Default_Handler, SysTick_Handler,
};
