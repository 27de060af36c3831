/*
 * libFuzzer harness for the flag parser shared by gss-design and gss-node
 * (cli/gss_cli.h): the input, split at NUL bytes, is the argument vector. The parser must
 * never crash, and a configuration it accepts and validates must design a stable loop or be
 * rejected with a status, never produce non-finite values.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gss_cli.h"
#include "gss_control.h"

#define MAX_ARGS 32
#define MAX_TEXT 512

/* The flight software's validation, with the message the host programs print on failure. */
static int accepted(const gss_flight_config_t *cfg)
{
    const gss_status_t st = gss_flight_config_validate(cfg);
    if (st != GSS_OK) {
        (void)gss_cli_report_init("fuzz", st, cfg, NULL);
    }
    return st == GSS_OK;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static gss_matfun_work_t work;
    char text[MAX_TEXT + 1];
    char *argv[MAX_ARGS + 1];
    int argc = 1;
    size_t i;
    size_t n = (size < MAX_TEXT) ? size : MAX_TEXT;
    gss_flight_config_t cfg;
    const char *extra_value = NULL;
    int extra_switch = 0;
    int help = 0;
    const gss_cli_option_t extra[] = {
        { "--lcm-url", 0, &extra_value, NULL },
        { "--verbose", 1, NULL, &extra_switch },
    };
    memcpy(text, data, n);
    text[n] = '\0';
    argv[0] = (char *)"fuzz";
    argv[argc++] = text;
    for (i = 0; i < n && argc < MAX_ARGS; ++i) {
        if (text[i] == '\0') {
            argv[argc++] = &text[i + 1];
        }
    }
    argv[argc] = NULL;
    gss_flight_config_default(&cfg);
    if (gss_cli_parse("fuzz", argc, argv, &cfg, extra, 2U, &help) == 0 && accepted(&cfg)) {
        gss_ctrl_t ctrl;
        if (!isfinite(cfg.ctrl.period_s) || !isfinite(cfg.q_kmps2) || !isfinite(cfg.ctrl.alpha) ||
            !(cfg.max_fix_age_s <= cfg.ctrl.period_s)) {
            abort(); /* validation must have rejected these */
        }
        if (gss_ctrl_init(&ctrl, &cfg.ctrl, &work) == GSS_OK && !(ctrl.spectral_radius < 1.0)) {
            abort(); /* a designed loop is stable by contract */
        }
    }
    return 0;
}
