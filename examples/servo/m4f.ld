/* m4f.ld - memory map of a Cortex-M4F with 512 KiB of flash and 128 KiB of
 * RAM (an STM32F4), for servo_loop.c. There is no heap: no heap section,
 * and no `end` symbol, so newlib's _sbrk, which malloc needs, cannot link.
 * The stack is the top _Min_Stack bytes of RAM (checked to fit). */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 512K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_estack = ORIGIN(RAM) + LENGTH(RAM);
_Min_Stack = 8K;

SECTIONS
{
    .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
    .text : { *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : { _sdata = .; *(.data*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
    .bss (NOLOAD) : { _sbss = .; *(.bss*) *(COMMON) . = ALIGN(4); _ebss = .; } > RAM
    .stack (NOLOAD) : { . = ALIGN(8); . = . + _Min_Stack; } > RAM
}
