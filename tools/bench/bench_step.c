/*
 * Benchmark driver for `make bench`: runs N iterations of one flight-path operation after a
 * one-time design, so that callgrind's instruction count for N2 minus that for N1, divided
 * by N2 - N1, is the exact cost of one iteration (setup cancels out).
 *
 * Usage: bench_step OP N    OP: control | predict-paper | predict-scaled |
 *                               predict-normalized | outputs | step
 *   step = control command + normalized predict + outputs (one flight cycle's bound work).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gss_bounds.h"

int main(int argc, char **argv)
{
    static gss_matfun_work_t work;
    static gss_ctrl_t ctrl;
    static gss_bound_design_t design;
    gss_ctrl_config_t cfg;
    gss_bound_config_t bcfg;
    gss_ellipsoid_t e;
    gss_bound_outputs_t out;
    gss_vec6_t z = {{100.0, 200.0, 300.0, 0.0, 0.0, 0.0}};
    gss_vec3_t u;
    double checksum = 0.0;
    long n;
    long k;
    int sat;
    const char *op;
    if (argc != 3) {
        fprintf(stderr, "usage: bench_step OP N\n");
        return 2;
    }
    op = argv[1];
    n = strtol(argv[2], NULL, 10);
    gss_ctrl_config_default(&cfg);
    gss_bound_config_default(&bcfg);
    if (strcmp(op, "predict-paper") == 0) {
        bcfg.rule = GSS_BOUND_PAPER;
    } else if (strcmp(op, "predict-scaled") == 0) {
        bcfg.rule = GSS_BOUND_SCALED_TRACE;
    }
    if (gss_ctrl_init(&ctrl, &cfg, &work) != GSS_OK ||
        gss_bound_design(&design, &ctrl, &bcfg, &work) != GSS_OK ||
        gss_ellipsoid_init_nav(&e, &design, &z, 1.0, 1e-4) != GSS_OK) {
        fprintf(stderr, "bench_step: design failed\n");
        return 1;
    }
    for (k = 0; k < n; ++k) {
        if (strcmp(op, "control") == 0) {
            (void)gss_ctrl_command(&ctrl, &z, &u, &sat);
            checksum += u.v[0];
            z.v[0] += 1e-3;
        } else if (strcmp(op, "outputs") == 0) {
            (void)gss_ellipsoid_outputs(&e, &design, &out);
            checksum += out.half_width[0];
        } else if (strcmp(op, "step") == 0) {
            (void)gss_ctrl_command(&ctrl, &z, &u, &sat);
            (void)gss_ellipsoid_predict(&e, &design);
            (void)gss_ellipsoid_outputs(&e, &design, &out);
            checksum += u.v[0] + out.half_width[0];
        } else {
            if (gss_ellipsoid_predict(&e, &design) != GSS_OK) {
                fprintf(stderr, "bench_step: predict failed\n");
                return 1;
            }
            checksum += e.h.m[0][0];
        }
    }
    printf("%s %ld checksum %.6e\n", op, n, checksum);
    return 0;
}
