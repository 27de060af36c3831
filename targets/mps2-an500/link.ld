/*
 * Linker script for the PIL and example images on QEMU's mps2-an500 board (Cortex-M7,
 * FPv5-D16): code and constants in the 4 MiB ZBT SSRAM1 at 0x00000000 (the board's boot
 * memory: the vector table is read from its start), data, stack and the init work area in
 * SSRAM2/3 at 0x20000000 (ARM AN500, "Memory map"; QEMU hw/arm/mps2.c).
 */
ENTRY(gss_reset_handler)

MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}

STACK_SIZE = 16K;

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        . = ALIGN(8);
    } > CODE

    .ARM.exidx : { *(.ARM.exidx*) } > CODE

    .data : ALIGN(8)
    {
        __data_start = .;
        *(.data*)
        . = ALIGN(8);
        __data_end = .;
    } > RAM AT > CODE
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(8)
    {
        __bss_start = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end = .;
    } > RAM

    /* the stack, painted at start-up so that its high-water mark can be measured */
    .stack (NOLOAD) : ALIGN(8)
    {
        __stack_bottom = .;
        . += STACK_SIZE;
        __stack_top = .;
    } > RAM

    __heap_start = .;
    __heap_end = ORIGIN(RAM) + LENGTH(RAM);
}
