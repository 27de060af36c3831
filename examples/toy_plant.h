/*
 * The examples' toy plant and scenario: the linearized motion of eq. (7), Z' = A Z + B u with the
 * model the flight software designed, one semi-implicit Euler step per second over a control
 * period, no disturbance; the start 2 km east of the station and 1 km north, a current fix every
 * period, and the end check. Shared by examples/flight_loop.c and
 * examples/baremetal/flight_loop_m7.c (which compare their outputs bit for bit); not flight code.
 */
#ifndef GSS_TOY_PLANT_H
#define GSS_TOY_PLANT_H

#include "gss_flight.h"

#define TOY_PLANT_SUBSTEPS_PER_S 1L

static void toy_plant_period(const gss_geo_model_t *m, double period_s, const gss_vec3_t *u, gss_vec6_t *z)
{
    const long n = (long)(period_s * (double)TOY_PLANT_SUBSTEPS_PER_S);
    const double h = period_s / (double)n;
    long s;
    size_t i;
    size_t j;
    for (s = 0; s < n; ++s) {
        double acc[3];
        for (i = 0U; i < 3U; ++i) {
            acc[i] = u->v[i];
            for (j = 0U; j < 6U; ++j) {
                acc[i] += m->a.m[3U + i][j] * z->v[j];
            }
        }
        for (i = 0U; i < 3U; ++i) {
            z->v[3U + i] += h * acc[i];
            z->v[i] += h * z->v[3U + i];
        }
    }
}

/* The start: 2 km along the east direction (-sin L, cos L, 0) and 1 km north, at rest. */
static void toy_start(const gss_flight_t *f, gss_vec6_t *z)
{
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        z->v[i] = 0.0;
    }
    z->v[0] = -2.0 * f->ctrl.model.r_station_km.v[1] / f->ctrl.model.r_s_km;
    z->v[1] = 2.0 * f->ctrl.model.r_station_km.v[0] / f->ctrl.model.r_s_km;
    z->v[2] = 1.0;
}

/* Cycle k's input: an exact, current fix of the deviation z. */
static void toy_fix(const gss_flight_t *f, long k, const gss_vec6_t *z, gss_flight_input_t *in)
{
    size_t i;
    in->step = k;
    in->t_s = (double)k * f->cfg.ctrl.period_s;
    in->fix_t_s = in->t_s;
    for (i = 0U; i < 3U; ++i) {
        in->r_km.v[i] = f->ctrl.model.r_station_km.v[i] + z->v[i];
        in->v_kmps.v[i] = z->v[3U + i];
    }
    in->valid = 1;
    in->thrust_inhibited = 0;
}

/* The end check: back inside the steady-state longitude box, NOMINAL, the bound guaranteed. */
static int toy_done(const gss_flight_output_t *out, const double box[GSS_BOUND_OUTPUTS])
{
    return (out->bound_valid && (out->mode == GSS_MODE_NOMINAL) &&
            (out->bounds.center[GSS_OUT_LON] < box[GSS_OUT_LON]) &&
            (-out->bounds.center[GSS_OUT_LON] < box[GSS_OUT_LON]))
               ? 1
               : 0;
}

#endif
