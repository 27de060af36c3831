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
 *   inconsistent     a fix 5 km off the claimed set (the self-check's search, the restart)
 * and, before the cycles, the start-up: gss_flight_init (the design on board), the export of that
 * design (gss_flight_design_export) and its load (gss_flight_design_load, what a board that
 * takes its design from the ground runs instead of init), then "blob_crc BYTES CRC" (decimal),
 * the CRC the exported blob carries (the host's gss-design must write the same blob), and
 * "crc32 BYTES N" the instructions of that CRC alone (the load's largest part).
 * Then the same for the box law (measure_box, "box_*" cases).
 * Prints one line per case: "wcet CASE PARAM INSTRUCTIONS MODE" and "wcet done".
 */
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "gss_flight.h"
#include "gss_sk.h"

static gss_matfun_work_t work;
static gss_flight_t flight;
static gss_flight_input_t in;
static gss_flight_output_t out;
static long long step_no;
static uint8_t blob[GSS_FLIGHT_DESIGN_BYTES];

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
    if ((flight.cfg.sk.law == GSS_LAW_BOX) && (flight.sk.ready == 1)) {
        /* the box law: the satellite flies its reference (brought to this cycle on a copy, not
         * timed): a fix consistent with the claimed set, the ordinary cycle */
        static gss_sk_t ahead;
        ahead = flight.sk;
        gss_sk_advance(&ahead, &flight.cfg.sk, in.t_s, (unsigned long)(skip + 1LL));
        for (i = 0U; i < 3U; ++i) {
            in.r_km.v[i] = ahead.ref.v[i];
            in.v_kmps.v[i] = ahead.ref.v[i + 3U];
        }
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

/* A cycle in SAFE (after the outage that put it there), then the cycles that leave SAFE. */
static void safe_and_recover(const char *safe_name, const char *recover_name)
{
    uint32_t worst = 0U;
    uint32_t k;
    report(safe_name, 1U, cycle(0, 0, 0.0, 0.0));
    for (k = 0U; (k < 100U) && (out.mode == GSS_MODE_SAFE || k == 0U); ++k) {
        const uint32_t n = cycle(0, 1, 0.0, 0.0);
        worst = (n > worst) ? n : worst;
    }
    report(recover_name, k, worst);
}

/* The box law (its defaults, q 1.6e-10, umax 1e-7, current fixes, the default gap limit of 10):
 * every cycle also flies the reference one RK4 step in the onboard model and runs the plan,
 * whose daily averaging and arc decisions vary the work; the steady cycles are measured over
 * two days (2,880 cycles), then each gap up to the limit, the cycles without a fix and SAFE. */
static int measure_box(void)
{
    gss_flight_config_t cfg;
    uint32_t worst = 0U;
    uint32_t k;
    unsigned int g;
    gss_flight_config_default(&cfg);
    cfg.sk.law = GSS_LAW_BOX;
    cfg.q_kmps2 = 1.6e-10;
    cfg.ctrl.umax_kmps2 = 1e-7;
    cfg.max_fix_age_s = 0.0;
    if (gss_flight_init(&flight, &cfg, &work) != GSS_OK) {
        return 1;
    }
    step_no = -1LL;
    settle(10);
    for (k = 0U; k < 2880U; ++k) {
        const uint32_t n = cycle(0, 1, 0.0, 0.0);
        worst = (n > worst) ? n : worst;
    }
    report("box_nominal", 2880U, worst); /* the longest: the day's averaging and decisions */
    report("box_steady", 1U, cycle(0, 1, 0.0, 0.0));
    for (g = 1U; g <= cfg.max_propagated_cycles; ++g) {
        settle(20);
        report("box_gap", g, cycle((long long)g, 1, 0.0, 0.0));
    }
    settle(20);
    worst = 0U;
    for (k = 1U; k <= cfg.max_propagated_cycles; ++k) {
        const uint32_t n = cycle(0, 0, 0.0, 0.0);
        worst = (n > worst) ? n : worst;
    }
    report("box_no_fix_max", cfg.max_propagated_cycles, worst);
    safe_and_recover("box_safe", "box_recover");
    settle(20);
    report("box_inconsistent", 1U, cycle(0, 1, 0.2, 0.0)); /* 200 m off the set: falsified, restarted */
    return 0;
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
    {
        size_t len = 0U;
        uint32_t t0 = board_ticks();
        gss_status_t st = gss_flight_init(&flight, &cfg, &work);
        const uint32_t init_n = (uint32_t)board_ticks_to_instructions(board_ticks() - t0);
        uint32_t export_n;
        uint32_t load_n;
        if (st != GSS_OK) {
            board_puts("wcet init failed\n");
            return 1;
        }
        t0 = board_ticks();
        st = gss_flight_design_export(&flight, blob, sizeof blob, &len);
        export_n = (uint32_t)board_ticks_to_instructions(board_ticks() - t0);
        t0 = board_ticks();
        if (st == GSS_OK) {
            st = gss_flight_design_load(&flight, blob, len); /* the cycles below fly the loaded design */
        }
        load_n = (uint32_t)board_ticks_to_instructions(board_ticks() - t0);
        if (st != GSS_OK) {
            board_puts("wcet design load failed\n");
            return 1;
        }
        out.mode = flight.mode;
        report("init", 0U, init_n);
        report("design_export", (uint32_t)len, export_n);
        report("design_load", (uint32_t)len, load_n);
        report("blob_crc", (uint32_t)len, gss_crc32(blob, len - 4U));
        t0 = board_ticks();
        (void)gss_crc32(blob, len - 4U);
        report("crc32", (uint32_t)len - 4U, (uint32_t)board_ticks_to_instructions(board_ticks() - t0));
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
    safe_and_recover("safe", "recover");
    settle(200);
    report("outside", 100U, cycle(0, 1, 100.0, 0.0));
    settle(200);
    report("nonfinite", 1U, cycle(0, 1, 0.0, __builtin_nan("")));
    settle(200);                                       /* last: it raises q (the cases above fly the nominal q) */
    report("inconsistent", 1U, cycle(0, 1, 5.0, 0.0)); /* 5 km off the set: falsified, restarted */
    if (measure_box() != 0) {
        board_puts("wcet box init failed\n");
        return 1;
    }
    board_puts("wcet done\n");
    return 0;
}
