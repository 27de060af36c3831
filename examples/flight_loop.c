/*
 * The flight step in a bare loop: what an integrator writes around libgssfsw.a, with the public
 * headers only (gss_flight.h). A satellite starts 2 km east of its station and 1 km north; a toy
 * plant (the linearized motion of eq. 7, a semi-implicit Euler step per second, no disturbance)
 * flies each period's command; every period the flight software gets a fix and returns the
 * command and the guaranteed bounds. Ends with the steady-state box and exits 0 when the loop has
 * come back inside it with the bound guaranteed.
 *
 * Build and run: make example (or: cc -std=c99 -Ifsw/include examples/flight_loop.c
 * build/lib/libgssfsw.a). Host code (stdio), not flight code.
 */
#include <stdio.h>
#include <string.h>

#include "gss_flight.h"
#include "toy_plant.h"

#define CYCLES 2880L /* two days at the default T = 60 s */

int main(void)
{
    static gss_matfun_work_t work; /* init-time scratch (14,840 B): static, not on the stack */
    static gss_flight_t flight;    /* the whole flight state (9,504 B on x86-64), caller-owned */
    gss_flight_config_t cfg;
    gss_flight_input_t in;
    gss_flight_output_t out;
    double box[GSS_BOUND_OUTPUTS];
    double box_tight[GSS_BOUND_OUTPUTS];
    gss_vec6_t z;
    gss_status_t st;
    long k;

    printf("flight_loop: flight software %s (header %s)\n", gss_version(), GSS_VERSION_STRING);
    gss_flight_config_default(&cfg);
    cfg.max_fix_age_s = 0.0; /* fixes are current here: no fix-age term in q_eff */
    st = gss_flight_init(&flight, &cfg, &work);
    if (st != GSS_OK) {
        fprintf(stderr, "flight_loop: gss_flight_init failed: %s\n", gss_status_name(st));
        return 1;
    }
    (void)gss_flight_box(&flight, box, box_tight);
    toy_start(&flight, &z);
    memset(&in, 0, sizeof in);
    for (k = 0; k < CYCLES; ++k) {
        toy_fix(&flight, k, &z, &in);
        st = gss_flight_step(&flight, &in, &out);
        if ((st != GSS_OK) && (st != GSS_ERANGE)) {
            fprintf(stderr, "flight_loop: cycle %ld: %s\n", k, gss_status_name(st));
            return 1;
        }
        if ((k % 480L) == 0L) {
            printf("  t = %5.1f h  mode %d  longitude error %+.3e deg, guaranteed +- %.3e%s\n", in.t_s / 3600.0,
                   (int)out.mode, out.bounds.center[GSS_OUT_LON], out.bounds.half_width[GSS_OUT_LON],
                   out.bound_valid ? "" : " (not guaranteed)");
        }
        toy_plant_period(&flight.ctrl.model, cfg.ctrl.period_s, &out.accel_cmd_kmps2, &z);
    }
    printf("flight_loop: q_eff %.4g km/s^2; steady-state box: longitude +- %.3e deg, latitude +- %.3e deg, "
           "radius +- %.3e km\n",
           flight.q_eff_kmps2, box[GSS_OUT_LON], box[GSS_OUT_LAT], box[GSS_OUT_RADIUS]);
    printf("flight_loop: after %ld cycles: mode %d, bound %s, |longitude error| %.3e deg\n", CYCLES, (int)out.mode,
           out.bound_valid ? "guaranteed" : "not guaranteed", out.bounds.center[GSS_OUT_LON]);
    return (toy_done(&out, box) != 0) ? 0 : 1;
}
