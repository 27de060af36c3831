/*
 * Benchmark driver for `make bench`: runs N iterations of one flight-path operation after a
 * one-time design, so that callgrind's instruction count for N2 minus that for N1, divided
 * by N2 - N1, is the exact cost of one iteration (setup cancels out).
 *
 * Usage: bench_step OP N    OP: control | predict-paper | predict-scaled |
 *                               predict-normalized | outputs | step | flight-step |
 *                               flight-step-aged | flight-step-box
 *   step = control command + normalized predict + outputs (one flight cycle's bound work);
 *   flight-step = gss_flight_step, the whole cycle (validation, modes, command, bound, outputs);
 *   flight-step-aged = the same with every fix half a period old (propagated to the cycle);
 *   flight-step-box = the box law's cycle (station_keeping_1y's configuration at 45 deg E from
 *   2026-03-20): the reference's RK4 step in the onboard model, the plan, the tracking law and the
 *   bound, the fix being the reference where it will be at the cycle (NOMINAL).
 * The fixes are consistent with the set the flight claims (its predicted centre), so that every
 * cycle flies the NOMINAL path with the self-check (the gauge search costs the same wherever the
 * fix is); a cycle off that path is counted on stderr.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gss_flight.h"
#include "gss_control.h"
#include "gss_ellipsoid.h"
#include "gss_budget.h"
#include "gss_sk.h"

static gss_matfun_work_t work;

/* The box law's configuration of station_keeping_1y (the epoch 2026-03-20, TT). */
static void box_config(gss_flight_config_t *fcfg)
{
    fcfg->sk.law = GSS_LAW_BOX;
    fcfg->sk.model.jd0_tt = 2461119.5 + (69.184 / 86400.0);
    fcfg->sk.model.theta0_rad = 3.1; /* any Greenwich angle: the cost does not depend on it */
    fcfg->ctrl.umax_kmps2 = 1e-7;
    fcfg->q_kmps2 = 1.6e-10;
    fcfg->max_fix_age_s = 0.0;
    fcfg->max_dev_pos_km = 1.0;
    fcfg->max_dev_vel_kmps = 1e-3;
}

/* The fix of cycle t_s: the bound's predicted centre Phi c as a position and velocity (the paper's
 * law), or the reference brought to t_s (the box law); before the bound starts, 1 km off. */
static void consistent_fix(const gss_flight_t *f, int box, double t_s, gss_flight_input_t *in)
{
    size_t i;
    size_t j;
    if (box && (f->sk.ready == 1)) {
        gss_sk_t ahead = f->sk;
        gss_sk_advance(&ahead, &f->cfg.sk, t_s, 1UL);
        for (i = 0U; i < 3U; ++i) {
            in->r_km.v[i] = ahead.ref.v[i];
            in->v_kmps.v[i] = ahead.ref.v[i + 3U];
        }
    } else if (!box && (f->bound.ready == 1)) {
        for (i = 0U; i < 6U; ++i) {
            double z = 0.0;
            for (j = 0U; j < 6U; ++j) {
                z += f->design.phi.m[i][j] * f->bound.center.v[j];
            }
            if (i < 3U) {
                in->r_km.v[i] = f->ctrl.model.r_station_km.v[i] + z;
            } else {
                in->v_kmps.v[i - 3U] = z;
            }
        }
    } else {
        /* the first fixes: 1 km off the station, at rest */
    }
}

/* The aged fix of a cycle: the last cycle's centre c flown half a period on its command K c (the
 * state when the fix was taken), which the flight brings forward to Phi c. */
static void aged_fix(const gss_flight_t *f, const gss_vec6_t *c, const gss_vec3_t *u, gss_flight_input_t *in)
{
    gss_vec6_t z = *c;
    size_t i;
    gss_budget_propagate_fix(f, 0.5 * f->cfg.ctrl.period_s, u, &z);
    for (i = 0U; i < 3U; ++i) {
        in->r_km.v[i] = f->ctrl.model.r_station_km.v[i] + z.v[i];
        in->v_kmps.v[i] = z.v[i + 3U];
    }
}

/* n flight cycles of op (flight-step, flight-step-aged, flight-step-box): fixes consistent with
 * the claimed set (NOMINAL), half a period old for -aged. */
/* The most flight cycles one run may time: the fixes are made for this many in the set-up, whatever
 * n is, so that the set-up cancels in the difference of two runs. */
#define BENCH_MAX_CYCLES 4000L

/* The inputs of BENCH_MAX_CYCLES cycles of op, flown once to make them (a fix consistent with the
 * claimed set each cycle: making it costs as much as a box-law cycle, which the timed loop must not
 * carry). */
static int make_inputs(const char *op, const gss_flight_config_t *fcfg, gss_flight_input_t *inputs)
{
    static gss_flight_t shadow;
    gss_flight_input_t in;
    gss_flight_output_t fout;
    const int box = (strcmp(op, "flight-step-box") == 0);
    const int aged = (strcmp(op, "flight-step-aged") == 0);
    long k;
    if (gss_flight_init(&shadow, fcfg, &work) != GSS_OK) {
        return 1;
    }
    memset(&in, 0, sizeof in);
    memset(&fout, 0, sizeof fout);
    in.r_km = shadow.ctrl.model.r_station_km;
    in.r_km.v[0] += 1.0; /* 1 km off the station until the bound starts */
    in.valid = 1;
    for (k = 0; k < BENCH_MAX_CYCLES; ++k) {
        in.step = k;
        in.t_s = (double)k * fcfg->ctrl.period_s;
        in.fix_t_s = in.t_s - (aged ? 0.5 * fcfg->ctrl.period_s : 0.0);
        if (!aged) {
            consistent_fix(&shadow, box, in.t_s, &in);
        } else if (shadow.bound.ready == 1) {
            aged_fix(&shadow, &shadow.bound.center, &fout.accel_cmd_kmps2, &in);
        } else {
            /* 1 km off until the bound starts */
        }
        inputs[k] = in;
        (void)gss_flight_step(&shadow, &in, &fout);
    }
    return 0;
}

static int flight_cycles(const char *op, long n, double *checksum)
{
    static gss_flight_t flight;
    static gss_flight_input_t inputs[BENCH_MAX_CYCLES];
    gss_flight_config_t fcfg;
    gss_flight_output_t fout;
    long k;
    long off_path = 0L;
    gss_flight_config_default(&fcfg);
    if (strcmp(op, "flight-step-box") == 0) {
        box_config(&fcfg);
    }
    if ((n > BENCH_MAX_CYCLES) || (make_inputs(op, &fcfg, inputs) != 0) ||
        (gss_flight_init(&flight, &fcfg, &work) != GSS_OK)) {
        fprintf(stderr, "bench_step: flight design failed (or N above %ld)\n", BENCH_MAX_CYCLES);
        return 1;
    }
    for (k = 0; k < n; ++k) {
        (void)gss_flight_step(&flight, &inputs[k], &fout);
        *checksum += fout.accel_cmd_kmps2.v[0];
        off_path += (k >= 3L) && (fout.mode != GSS_MODE_NOMINAL);
    }
    if (off_path > 0L) {
        fprintf(stderr, "bench_step: %s: %ld cycles off the NOMINAL path\n", op, off_path);
    }
    return 0;
}

/* n calls of the law and the bound's parts (control, outputs, step, predict-*). */
static int part_cycles(const char *op, long n, double *checksum)
{
    static gss_ctrl_t ctrl;
    static gss_bound_design_t design;
    gss_ctrl_config_t cfg;
    gss_bound_config_t bcfg;
    gss_ellipsoid_t e;
    gss_bound_outputs_t out;
    gss_vec6_t z = { { 100.0, 200.0, 300.0, 0.0, 0.0, 0.0 } };
    gss_vec3_t u;
    long k;
    int sat;
    gss_ctrl_config_default(&cfg);
    gss_bound_config_default(&bcfg);
    if (strcmp(op, "predict-paper") == 0) {
        bcfg.rule = GSS_BOUND_PAPER;
    } else if (strcmp(op, "predict-scaled") == 0) {
        bcfg.rule = GSS_BOUND_SCALED_TRACE;
    }
    if (gss_ctrl_init(&ctrl, &cfg, &work) != GSS_OK ||
        gss_bound_design(&design, &ctrl, &bcfg, GSS_DEFAULT_Q_KMPS2, &work) != GSS_OK ||
        gss_ellipsoid_init_nav(&e, &design, &z, 1.0, 1e-4) != GSS_OK) {
        fprintf(stderr, "bench_step: design failed\n");
        return 1;
    }
    for (k = 0; k < n; ++k) {
        if (strcmp(op, "control") == 0) {
            (void)gss_ctrl_command(&ctrl, &z, &u, &sat);
            *checksum += u.v[0];
            z.v[0] += 1e-3;
        } else if (strcmp(op, "outputs") == 0) {
            (void)gss_ellipsoid_outputs(&e, &design, &out);
            *checksum += out.half_width[0];
        } else if (strcmp(op, "step") == 0) {
            (void)gss_ctrl_command(&ctrl, &z, &u, &sat);
            (void)gss_ellipsoid_predict(&e, &design);
            (void)gss_ellipsoid_outputs(&e, &design, &out);
            *checksum += u.v[0] + out.half_width[0];
        } else if (gss_ellipsoid_predict(&e, &design) != GSS_OK) {
            fprintf(stderr, "bench_step: predict failed\n");
            return 1;
        } else {
            *checksum += e.h.m[0][0];
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    double checksum = 0.0;
    long n;
    const char *op;
    int rc;
    if (argc != 3) {
        fprintf(stderr, "usage: bench_step OP N\n");
        return 2;
    }
    op = argv[1];
    n = strtol(argv[2], NULL, 10);
    rc = (strncmp(op, "flight-step", 11U) == 0) ? flight_cycles(op, n, &checksum) : part_cycles(op, n, &checksum);
    if (rc != 0) {
        return rc;
    }
    printf("%s %ld checksum %.6e\n", op, n, checksum);
    return 0;
}
