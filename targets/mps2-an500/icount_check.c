/*
 * Checks the board's instruction count (board_ticks under -icount): a loop of exactly two
 * instructions per iteration (subs, bne), timed for two iteration counts. The difference of the
 * two counts must be 2 x the difference of the iterations, to the timer's resolution of 1.25
 * instructions per reading (tests/python/test_pil.py). Prints "icount N1 C1 N2 C2" on UART0.
 */
#include <stdint.h>

#include "board.h"

static uint32_t loop_instructions(uint32_t n)
{
    const uint32_t t0 = board_ticks();
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
    return (uint32_t)board_ticks_to_instructions(board_ticks() - t0);
}

int main(void);
int main(void)
{
    const uint32_t n1 = 1000U, n2 = 1000000U;
    uint32_t c1, c2;
    board_init();
    c1 = loop_instructions(n1);
    c2 = loop_instructions(n2);
    board_puts("icount ");
    board_put_u32(n1);
    board_puts(" ");
    board_put_u32(c1);
    board_puts(" ");
    board_put_u32(n2);
    board_puts(" ");
    board_put_u32(c2);
    board_puts("\n");
    return 0;
}
