/*
 * Start-up for a Cortex-M7 with FPv5-D16 (mps2-an500): enable the FPU before any C code runs
 * (CPACR CP10/CP11 full access: with -mfloat-abi=hard the compiler may use the FPU registers
 * anywhere, even in a copy loop or gss_flight_config_default, and an access with the FPU off
 * is a UsageFault), copy .data, zero .bss, paint the stack, call main. Hand-written: no
 * vendor start-up code.
 */
    .syntax unified
    .thumb
    .cpu cortex-m7
    .fpu fpv5-d16

    .section .vectors, "a"
    .align 2
    .global gss_vectors
gss_vectors:
    .word __stack_top
    .word gss_reset_handler
    .word gss_fault_handler     /* NMI */
    .word gss_fault_handler     /* HardFault */
    .word gss_fault_handler     /* MemManage */
    .word gss_fault_handler     /* BusFault */
    .word gss_fault_handler     /* UsageFault */
    .word 0, 0, 0, 0
    .word gss_fault_handler     /* SVCall */
    .word gss_fault_handler     /* DebugMonitor */
    .word 0
    .word gss_fault_handler     /* PendSV */
    .word gss_fault_handler     /* SysTick */

    .text
    .thumb_func
    .global gss_reset_handler
gss_reset_handler:
    /* CPACR (0xE000ED88): CP10 and CP11 full access, then a barrier before any FP instruction */
    ldr r0, =0xE000ED88
    ldr r1, [r0]
    orr r1, r1, #(0xF << 20)
    str r1, [r0]
    dsb
    isb
    /* .data from its load address */
    ldr r0, =__data_start
    ldr r1, =__data_end
    ldr r2, =__data_load
1:  cmp r0, r1
    bhs 2f
    ldr r3, [r2], #4
    str r3, [r0], #4
    b 1b
    /* .bss to zero */
2:  ldr r0, =__bss_start
    ldr r1, =__bss_end
    movs r3, #0
3:  cmp r0, r1
    bhs 4f
    str r3, [r0], #4
    b 3b
    /* the stack below the current frame painted with 0xA5A5A5A5 (board_stack_used reads it) */
4:  ldr r0, =__stack_bottom
    mov r1, sp
    sub r1, r1, #64
    ldr r3, =0xA5A5A5A5
5:  cmp r0, r1
    bhs 6f
    str r3, [r0], #4
    b 5b
6:  bl main
    bl board_exit
7:  b 7b

    .thumb_func
    .weak gss_fault_handler
gss_fault_handler:
    movs r0, #255
    bl board_exit
8:  b 8b
