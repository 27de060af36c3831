/* Board support for mps2-an500; see board.h. */
#include "board.h"

/* CMSDK APB UART0 (AN500 memory map) */
#define UART0_BASE 0x40004000UL
#define UART_DATA (*(volatile uint32_t *)(UART0_BASE + 0x00UL))
#define UART_STATE (*(volatile uint32_t *)(UART0_BASE + 0x04UL))
#define UART_CTRL (*(volatile uint32_t *)(UART0_BASE + 0x08UL))
#define UART_INTCLEAR (*(volatile uint32_t *)(UART0_BASE + 0x0CUL))
#define UART_BAUDDIV (*(volatile uint32_t *)(UART0_BASE + 0x10UL))
#define UART_STATE_TXFULL 0x1UL
#define UART_STATE_RXFULL 0x2UL
#define UART_CTRL_TXEN 0x1UL
#define UART_CTRL_RXEN 0x2UL
#define UART_CTRL_RXINTEN 0x8UL
#define UART_INT_RX 0x2UL

/* NVIC: UART0's receive interrupt is IRQ 0 on AN500 */
#define NVIC_ISER0 (*(volatile uint32_t *)0xE000E100UL)
#define NVIC_ICPR0 (*(volatile uint32_t *)0xE000E280UL)
#define UART0_RX_IRQ_BIT 0x1UL

/* CMSDK APB timer 0: a down counter reloaded from RELOAD */
#define TIMER0_BASE 0x40000000UL
#define TIMER_CTRL (*(volatile uint32_t *)(TIMER0_BASE + 0x00UL))
#define TIMER_VALUE (*(volatile uint32_t *)(TIMER0_BASE + 0x04UL))
#define TIMER_RELOAD (*(volatile uint32_t *)(TIMER0_BASE + 0x08UL))
#define TIMER_CTRL_ENABLE 0x1UL

#define STACK_PAINT 0xA5A5A5A5UL

extern uint32_t __stack_bottom[];
extern uint32_t __stack_top[];

void board_init(void)
{
    UART_BAUDDIV = 16UL; /* the smallest divider the UART accepts (the emulation ignores the rate) */
    /* the receive interrupt enabled but masked (PRIMASK): it only wakes the core from WFI, so
     * that waiting for a byte sleeps instead of spinning, which lets the emulator deliver it */
    __asm__ volatile("cpsid i" : : : "memory");
    UART_CTRL = UART_CTRL_TXEN | UART_CTRL_RXEN | UART_CTRL_RXINTEN;
    NVIC_ISER0 = UART0_RX_IRQ_BIT;
    TIMER_CTRL = 0UL;
    TIMER_RELOAD = 0xFFFFFFFFUL;
    TIMER_VALUE = 0xFFFFFFFFUL;
    TIMER_CTRL = TIMER_CTRL_ENABLE;
}

void board_write(const void *data, size_t n)
{
    const uint8_t *p = (const uint8_t *)data;
    size_t i;
    for (i = 0U; i < n; ++i) {
        while ((UART_STATE & UART_STATE_TXFULL) != 0UL) {
        }
        UART_DATA = (uint32_t)p[i];
    }
}

void board_puts(const char *s)
{
    size_t n = 0U;
    while (s[n] != '\0') {
        ++n;
    }
    board_write(s, n);
}

void board_put_u32(uint32_t v)
{
    char digits[10];
    size_t k = 0U;
    do {
        digits[k++] = (char)('0' + (int)(v % 10U));
        v /= 10U;
    } while ((v != 0U) && (k < sizeof digits));
    while (k > 0U) {
        board_write(&digits[--k], 1U);
    }
}

void board_put_hex32(uint32_t v)
{
    static const char hex[] = "0123456789abcdef";
    char digits[8];
    size_t k;
    for (k = 0U; k < 8U; ++k) {
        digits[k] = hex[(v >> (28U - 4U * (uint32_t)k)) & 0xFU];
    }
    board_write(digits, sizeof digits);
}

uint8_t board_getc(void)
{
    for (;;) {
        /* clear the pending wake-up first: a byte arriving after the check below sets it
         * again, and WFI then returns at once */
        UART_INTCLEAR = UART_INT_RX;
        NVIC_ICPR0 = UART0_RX_IRQ_BIT;
        if ((UART_STATE & UART_STATE_RXFULL) != 0UL) {
            return (uint8_t)(UART_DATA & 0xFFUL);
        }
        __asm__ volatile("dsb\n\twfi" : : : "memory");
    }
}

uint32_t board_ticks(void) { return 0xFFFFFFFFUL - TIMER_VALUE; }

/* 40 ns per tick, 32 ns per instruction: 5/4 instructions per tick (shifts only: no libgcc) */
typedef char board_icount_shift_is_5[(BOARD_ICOUNT_SHIFT == 5) ? 1 : -1];

uint64_t board_ticks_to_instructions(uint32_t ticks) { return ((uint64_t)ticks * 5ULL + 2ULL) >> 2; }

size_t board_stack_used(void)
{
    /* linker symbols are addresses, not objects: compared as integers */
    const uintptr_t top = (uintptr_t)__stack_top;
    uintptr_t a = (uintptr_t)__stack_bottom;
    while ((a < top) && (*(const volatile uint32_t *)a == STACK_PAINT)) {
        a += sizeof(uint32_t);
    }
    return (size_t)(top - a);
}

void board_exit(int status)
{
    /* SYS_EXIT_EXTENDED (0x20): ADP_Stopped_ApplicationExit (0x20026) and the status */
    volatile uint32_t block[2];
    block[0] = 0x20026UL;
    block[1] = (uint32_t)status;
    __asm__ volatile("mov r0, #0x20\n\tmov r1, %0\n\tbkpt 0xAB" : : "r"(block) : "r0", "r1", "memory");
    for (;;) {
    }
}
