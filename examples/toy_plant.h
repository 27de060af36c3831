/*
 * The examples' toy plant: the linearized motion of eq. (7), Z' = A Z + B u with the model the
 * flight software designed, one semi-implicit Euler step per second over a control period, no
 * disturbance. Shared by examples/flight_loop.c and examples/baremetal/flight_loop_m7.c (which
 * compare their outputs bit for bit); not flight code.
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

#endif
