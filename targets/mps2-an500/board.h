/*
 * Board support for QEMU's mps2-an500 (Cortex-M7, FPv5-D16), enough for the PIL node and the
 * bare-metal example: UART0 (CMSDK APB UART, polled), a free-running 32-bit timer (CMSDK APB
 * timer 0) for instruction counts under `qemu-system-arm -icount`, the painted stack's
 * high-water mark, and exit through semihosting. Written from the register descriptions in
 * ARM DDI 0479 (Cortex-M System Design Kit) and AN500; no vendor code.
 */
#ifndef GSS_BOARD_H
#define GSS_BOARD_H

#include <stddef.h>
#include <stdint.h>

/** QEMU is run with `-icount shift=BOARD_ICOUNT_SHIFT`: each instruction advances virtual time
 *  by 2^shift ns; the timer counts the board's 25 MHz clock (40 ns). With shift 5 (32 ns per
 *  instruction) one tick is 1.25 instructions, so a count is exact to +-1.25 instructions. */
#define BOARD_ICOUNT_SHIFT 5
#define BOARD_TIMER_HZ 25000000UL

/** UART0 on, the timer running. Call first (after the start-up code). */
void board_init(void);

/** Send n bytes on UART0 (blocks while the transmitter is full). */
void board_write(const void *data, size_t n);

/** Send a NUL-terminated string / an unsigned number in decimal / in 8 hex digits on UART0 (no
 *  printf: the example links nothing but memcpy and memset from the C library). */
void board_puts(const char *s);
void board_put_u32(uint32_t v);
void board_put_hex32(uint32_t v);

/** The next byte received on UART0 (blocks). */
uint8_t board_getc(void);

/** The timer's ticks since board_init (wraps after 2^32 ticks: 172 s of virtual time). */
uint32_t board_ticks(void);

/** Instructions executed in `ticks` timer ticks under -icount shift=BOARD_ICOUNT_SHIFT. */
uint64_t board_ticks_to_instructions(uint32_t ticks);

/** Bytes of the stack ever used (the deepest word no longer holding the start-up's paint). */
size_t board_stack_used(void);

/** Stop QEMU with this exit status (semihosting SYS_EXIT_EXTENDED; needs -semihosting). */
void board_exit(int status) __attribute__((noreturn));

#endif
