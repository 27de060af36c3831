/*
 * The flight loop of examples/flight_loop.c on a bare-metal Cortex-M7 (QEMU's mps2-an500, the
 * start-up code and board support of targets/mps2-an500): what an integrator writes around
 * libgssfsw.a on an onboard computer (docs/pil.md, "On a bare-metal microcontroller"). No heap, no stdio, no libm, no
 * libgcc: the library needs memcpy and memset only, taken here from newlib's libc.
 *
 * The same toy plant and 2,880 cycles as the host example. Every cycle's command and bounds go
 * into a CRC-32, printed at the end with the instructions of init and of the longest cycle (the
 * board's timer under -icount) and the stack's high-water mark. Built for the host too
 * (-DGSS_EXAMPLE_HOST, stdio), it prints the same CRC: the board computes bit for bit what the
 * host does (make test checks it).
 *
 *   make pil-build && qemu-system-arm -M mps2-an500 -cpu cortex-m7 -nodefaults -net none \
 *       -display none -monitor none -serial stdio -icount shift=5 \
 *       -semihosting-config enable=on,target=native -kernel build/pil/flight_loop_m7.elf
 */
#include <stdint.h>
#include <string.h>

#include "gss_flight.h"
#include "../toy_plant.h"

#ifdef GSS_EXAMPLE_HOST
#include <stdio.h>
static void out_text(const char *s) { fputs(s, stdout); }
static void out_u32(uint32_t v) { printf("%lu", (unsigned long)v); }
static void out_hex32(uint32_t v) { printf("%08lx", (unsigned long)v); }
#else
#include "board.h"
#define out_text board_puts
#define out_u32 board_put_u32
#define out_hex32 board_put_hex32
#endif

#define CYCLES 2880L /* two days at the default T = 60 s */

/* CRC-32 (IEEE 802.3, reflected) over the bytes of the doubles: their exact bit patterns. */
static uint32_t crc32_update(uint32_t crc, const void *data, size_t len)
{
    const uint8_t *p = (const uint8_t *)data;
    size_t i;
    for (i = 0U; i < len; ++i) {
        int bit;
        crc ^= (uint32_t)p[i];
        for (bit = 0; bit < 8; ++bit) {
            crc = (crc >> 1) ^ (0xEDB88320U & (uint32_t)(-(int32_t)(crc & 1U)));
        }
    }
    return crc;
}

int main(void);
int main(void)
{
    static gss_matfun_work_t work; /* init-time scratch: static, not on the stack */
    static gss_flight_t flight;    /* the whole flight state, caller-owned */
    gss_flight_config_t cfg;
    gss_flight_input_t in;
    gss_flight_output_t out;
    double box[GSS_BOUND_OUTPUTS];
    double box_tight[GSS_BOUND_OUTPUTS];
    gss_vec6_t z;
    gss_status_t st;
    uint32_t crc = 0xFFFFFFFFU;
#ifndef GSS_EXAMPLE_HOST
    uint32_t t0;
    uint32_t init_instructions;
    uint32_t max_cycle = 0U;
#endif
    long k;

#ifndef GSS_EXAMPLE_HOST
    board_init(); /* the start-up code has enabled the FPU before main: see startup.S */
#endif
    gss_flight_config_default(&cfg);
    cfg.max_fix_age_s = 0.0; /* fixes are current here: no fix-age term in q_eff */
#ifndef GSS_EXAMPLE_HOST
    t0 = board_ticks();
#endif
    st = gss_flight_init(&flight, &cfg, &work);
#ifndef GSS_EXAMPLE_HOST
    init_instructions = (uint32_t)board_ticks_to_instructions(board_ticks() - t0);
#endif
    if (st != GSS_OK) {
        out_text("flight_loop_m7: gss_flight_init failed: ");
        out_text(gss_status_name(st));
        out_text("\n");
        return 1;
    }
    (void)gss_flight_box(&flight, box, box_tight);
    toy_start(&flight, &z);
    memset(&in, 0, sizeof in);
    for (k = 0; k < CYCLES; ++k) {
        toy_fix(&flight, k, &z, &in);
#ifndef GSS_EXAMPLE_HOST
        t0 = board_ticks();
#endif
        st = gss_flight_step(&flight, &in, &out);
#ifndef GSS_EXAMPLE_HOST
        {
            const uint32_t used = (uint32_t)board_ticks_to_instructions(board_ticks() - t0);
            max_cycle = (used > max_cycle) ? used : max_cycle;
        }
#endif
        if ((st != GSS_OK) && (st != GSS_ERANGE)) {
            out_text("flight_loop_m7: a cycle failed: ");
            out_text(gss_status_name(st));
            out_text("\n");
            return 1;
        }
        crc = crc32_update(crc, out.accel_cmd_kmps2.v, sizeof out.accel_cmd_kmps2.v);
        crc = crc32_update(crc, out.bounds.center, sizeof out.bounds.center);
        crc = crc32_update(crc, out.bounds.half_width, sizeof out.bounds.half_width);
        toy_plant_period(&flight.ctrl.model, cfg.ctrl.period_s, &out.accel_cmd_kmps2, &z);
    }
    out_text("flight_loop_m7: ");
    out_u32((uint32_t)CYCLES);
    out_text(" cycles, outputs crc32 ");
    out_hex32(crc ^ 0xFFFFFFFFU);
    out_text(out.bound_valid ? ", bound guaranteed\n" : ", bound not guaranteed\n");
#ifndef GSS_EXAMPLE_HOST
    out_text("flight_loop_m7: init ");
    out_u32(init_instructions);
    out_text(" instructions, longest cycle ");
    out_u32(max_cycle);
    out_text(" instructions, stack ");
    out_u32((uint32_t)board_stack_used());
    out_text(" B\n");
#endif
    return (toy_done(&out, box) != 0) ? 0 : 1;
}
