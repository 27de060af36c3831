/*
 * Instructions per flight cycle on the board, for every path a cycle can take (docs/pil.md,
 * "Time per cycle"): gss_flight_step of the paper's configuration with max_propagated_cycles at
 * its upper limit (GSS_FLIGHT_MAX_PROPAGATED), timed by the board's instruction count under
 * -icount. The satellite is held at its station (fixes at r_S, at rest) so that the bound is in
 * its steady state; each case is measured from that state:
 *   nominal          a fresh fix                           (the steady cycle)
 *   gap G            the fix of the cycle after G missed ones (the bound flown over G periods)
 *   no_fix K         the K-th consecutive cycle without a fix (DEGRADED, propagated command)
 *   safe             a cycle in SAFE (after more than the limit of cycles without a fix)
 *   recover          the cycles that leave SAFE (the bound restarted from a fix)
 *   outside          a fix outside the validity region (DEGRADED, OUTSIDE)
 *   nonfinite        a fix with a NaN (refused)
 * Prints one line per case: "wcet CASE PARAM INSTRUCTIONS MODE" and "wcet done".
 */
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "gss_flight.h"

static gss_matfun_work_t work;
static gss_flight_t flight;
static gss_flight_input_t in;
static gss_flight_output_t out;
static long long step_no;

/* One cycle `skip` periods after the last (0: the next period), timed. */
static uint32_t cycle(long long skip, int valid, double offset_km, double nan_x)
{
    uint32_t t0;
    size_t i;
    step_no += 1LL + skip;
    in.step = step_no;
    in.t_s = (double)(int32_t)step_no * flight.cfg.ctrl.period_s; /* (int32: no libgcc conversion) */
    in.fix_t_s = in.t_s;
    for (i = 0U; i < 3U; ++i) {
        in.r_km.v[i] = flight.ctrl.model.r_station_km.v[i];
        in.v_kmps.v[i] = 0.0;
    }
    in.r_km.v[0] += offset_km + nan_x;
    in.valid = valid;
    in.thrust_inhibited = 0;
    t0 = board_ticks();
    (void)gss_flight_step(&flight, &in, &out);
    return (uint32_t)board_ticks_to_instructions(board_ticks() - t0);
}

static void report(const char *name, uint32_t param, uint32_t instructions)
{
    board_puts("wcet ");
    board_puts(name);
    board_puts(" ");
    board_put_u32(param);
    board_puts(" ");
    board_put_u32(instructions);
    board_puts(" ");
    board_put_u32((uint32_t)out.mode);
    board_puts("\n");
}

/* Fresh fixes until NOMINAL with a guaranteed bound, then `extra` more. */
static void settle(int extra)
{
    int k;
    for (k = 0; (k < 5000) && !((out.mode == GSS_MODE_NOMINAL) && (out.degraded == 0U) && out.bound_valid); ++k) {
        (void)cycle(0, 1, 0.0, 0.0);
    }
    for (k = 0; k < extra; ++k) {
        (void)cycle(0, 1, 0.0, 0.0);
    }
}

int main(void);
int main(void)
{
    static const uint32_t gaps[] = { 1U, 2U, 5U, 10U, 20U, 50U, 100U, 200U, 500U, 1000U };
    gss_flight_config_t cfg;
    uint32_t worst = 0U;
    uint32_t k;
    size_t g;
    board_init();
    gss_flight_config_default(&cfg);
    cfg.max_fix_age_s = 0.0;
    cfg.max_propagated_cycles = GSS_FLIGHT_MAX_PROPAGATED;
    if (gss_flight_init(&flight, &cfg, &work) != GSS_OK) {
        board_puts("wcet init failed\n");
        return 1;
    }
    step_no = -1LL;
    settle(200);
    for (k = 0U; k < 100U; ++k) {
        const uint32_t n = cycle(0, 1, 0.0, 0.0);
        worst = (n > worst) ? n : worst;
    }
    report("nominal", 100U, worst);
    for (g = 0U; g < sizeof gaps / sizeof gaps[0]; ++g) {
        settle(200);
        report("gap", gaps[g], cycle((long long)gaps[g], 1, 0.0, 0.0));
    }
    settle(200);
    worst = 0U;
    for (k = 1U; k <= GSS_FLIGHT_MAX_PROPAGATED; ++k) {
        const uint32_t n = cycle(0, 0, 0.0, 0.0);
        worst = (n > worst) ? n : worst;
        if ((k == 1U) || (k == 10U) || (k == 100U) || (k == GSS_FLIGHT_MAX_PROPAGATED)) {
            report("no_fix", k, n);
        }
    }
    report("no_fix_max", GSS_FLIGHT_MAX_PROPAGATED, worst);
    report("safe", 1U, cycle(0, 0, 0.0, 0.0));
    worst = 0U;
    for (k = 0U; (k < 100U) && (out.mode == GSS_MODE_SAFE || k == 0U); ++k) {
        const uint32_t n = cycle(0, 1, 0.0, 0.0);
        worst = (n > worst) ? n : worst;
    }
    report("recover", k, worst);
    settle(200);
    report("outside", 100U, cycle(0, 1, 100.0, 0.0));
    settle(200);
    report("nonfinite", 1U, cycle(0, 1, 0.0, __builtin_nan("")));
    board_puts("wcet done\n");
    return 0;
}
