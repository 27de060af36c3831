/*
 * gss-node: the flight software in the loop. A single-threaded LCM adapter around the fsw/
 * flight step: it subscribes to the plant's state, runs one flight step per new step number
 * and publishes the command (and telemetry with the guaranteed bounds). The only program
 * that links liblcm; all LCM calls happen on this one thread.
 *
 * Robustness: every message is decoded by hand so that a malformed one is counted, not
 * fatal; a state with an already seen step re-publishes the cached command (the plant may
 * resend after a loss); an older step is counted as stale and ignored.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/lcm.h>

#include "gss_cli.h"
#include "gss_flight.h"
#include "gss/gss_command_t.h"
#include "gss/gss_state_t.h"
#include "gss/gss_telemetry_t.h"

#define CH_STATE "GSS_STATE"
#define CH_COMMAND "GSS_COMMAND"
#define CH_TELEMETRY "GSS_TELEMETRY"

static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

typedef struct {
    lcm_t *lcm;
    gss_flight_t flight;
    gss_command_t last_command;
    int have_command;
    long long last_step;
    int32_t malformed;
    int32_t duplicates;
    int32_t stale;
    double box[GSS_BOUND_OUTPUTS];
    double box_tight[GSS_BOUND_OUTPUTS];
    int verbose;
    int zero_thrust;
} node_t;

static void publish_telemetry(node_t *n, const gss_state_t *s, const gss_flight_output_t *o)
{
    gss_telemetry_t t;
    size_t k;
    memset(&t, 0, sizeof t);
    t.step = s->step;
    t.t_s = s->t_s;
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        t.center[k] = o->bound_valid ? o->bounds.center[k] : 0.0;
        t.half_width[k] = o->bound_valid ? o->bounds.half_width[k] : -1.0;
        t.tight_half_width[k] = o->bound_valid ? o->bounds.tight_half_width[k] : -1.0;
        t.box_half_width[k] = n->box[k];
        t.box_tight_half_width[k] = n->box_tight[k];
    }
    for (k = 0U; k < 36U; ++k) {
        t.shape[k] = o->bound_valid ? n->flight.bound.h.m[k / 6U][k % 6U] : 0.0;
    }
    for (k = 0U; k < 6U; ++k) {
        t.center_z[k] = o->bound_valid ? n->flight.bound.center.v[k] : 0.0;
    }
    t.lyapunov_value = o->lyapunov_value;
    t.q_effective_kmps2 = n->flight.q_eff_kmps2;
    t.status = (int32_t)o->status;
    t.steps = (int32_t)n->flight.steps;
    t.saturated_steps = (int32_t)n->flight.saturated_steps;
    t.malformed = n->malformed;
    t.duplicates = n->duplicates;
    t.stale = n->stale;
    t.gaps = (int32_t)n->flight.gaps;
    t.invalid_fixes = (int32_t)n->flight.invalid_fixes;
    gss_telemetry_t_publish(n->lcm, CH_TELEMETRY, &t);
}

static void on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node_t *n = (node_t *)user;
    gss_state_t s;
    gss_flight_output_t o;
    gss_vec3_t r;
    gss_vec3_t v;
    size_t k;
    (void)channel;
    if (rbuf->data_size > 100000U ||
        gss_state_t_decode(rbuf->data, 0, (int)rbuf->data_size, &s) != (int)rbuf->data_size) {
        ++n->malformed;
        return;
    }
    if (n->have_command && s.step == n->last_step) {
        ++n->duplicates; /* lost reply or duplicated state: answer again, do not re-run */
        gss_command_t_publish(n->lcm, CH_COMMAND, &n->last_command);
        return;
    }
    if (s.step < n->last_step || s.step < 0) {
        ++n->stale;
        return;
    }
    for (k = 0U; k < 3U; ++k) {
        r.v[k] = s.r_km[k];
        v.v[k] = s.v_kmps[k];
    }
    (void)gss_flight_step(&n->flight, (long long)s.step, s.t_s, &r, &v, s.valid ? 1 : 0, &o);
    n->last_step = s.step;
    memset(&n->last_command, 0, sizeof n->last_command);
    n->last_command.step = s.step;
    for (k = 0U; k < 3U; ++k) {
        n->last_command.accel_kmps2[k] = n->zero_thrust ? 0.0 : o.accel_cmd_kmps2.v[k];
    }
    n->last_command.mode = (int8_t)o.mode;
    n->last_command.saturated = o.saturated ? 1 : 0;
    n->last_command.status = (int32_t)o.status;
    n->have_command = 1;
    gss_command_t_publish(n->lcm, CH_COMMAND, &n->last_command);
    publish_telemetry(n, &s, &o);
}

static void print_help(void)
{
    gss_ctrl_config_t d;
    gss_bound_config_t b;
    gss_ctrl_config_default(&d);
    gss_bound_config_default(&b);
    printf("Usage: gss-node [options]\n"
           "Run the flight software in the loop: subscribe to %s, run one flight step per\n"
           "step number, publish %s and %s. Stops on SIGINT/SIGTERM.\n\n"
           "Options (the same names as gss-design):\n",
           CH_STATE, CH_COMMAND, CH_TELEMETRY);
    gss_cli_print_common_help(stdout, &d, &b);
    printf("  --nav-pos-err-km X    navigation position error bound, km, > 0 [0.001]\n"
           "  --nav-vel-err-kmps X  navigation velocity error bound, km/s, > 0 [1e-06]\n"
           "  --lcm-url URL         LCM provider (only inside a private network namespace,\n"
           "                        or memq://)                              [udpm://239.255.76.67:7667?ttl=0]\n"
           "  --zero-thrust         run the flight step but command zero thrust (free drift)\n"
           "  --verbose             print a line per 1000 steps on stderr\n"
           "  --help                print this help and exit\n"
           "Exit status: 0 after a signal, 1 design or LCM failure, 2 bad command line.\n");
}

int main(int argc, char **argv)
{
    static gss_matfun_work_t work;
    static node_t node;
    gss_flight_config_t cfg;
    const char *url = "udpm://239.255.76.67:7667?ttl=0";
    const char *pos_err = NULL;
    const char *vel_err = NULL;
    int verbose = 0;
    int zero_thrust = 0;
    int help = 0;
    int rc;
    gss_status_t st;
    struct sigaction sa;
    const gss_cli_option_t extra[] = {
        {"--lcm-url", 0, &url, NULL},
        {"--nav-pos-err-km", 0, &pos_err, NULL},
        {"--nav-vel-err-kmps", 0, &vel_err, NULL},
        {"--verbose", 1, NULL, &verbose},
        {"--zero-thrust", 1, NULL, &zero_thrust},
    };
    gss_flight_config_default(&cfg);
    rc = gss_cli_parse("gss-node", argc, argv, &cfg.ctrl, &cfg.bound, extra, 5U, &help);
    if (rc != 0) {
        return rc;
    }
    if (help) {
        print_help();
        return 0;
    }
    if ((pos_err != NULL && !gss_cli_number("gss-node", "--nav-pos-err-km", pos_err, &cfg.nav_pos_err_km)) ||
        (vel_err != NULL && !gss_cli_number("gss-node", "--nav-vel-err-kmps", vel_err, &cfg.nav_vel_err_kmps))) {
        return GSS_EXIT_USAGE;
    }
    if (!(cfg.nav_pos_err_km > 0.0) || !(cfg.nav_vel_err_kmps > 0.0)) {
        fprintf(stderr, "gss-node: --nav-pos-err-km and --nav-vel-err-kmps must be > 0\n");
        return GSS_EXIT_USAGE;
    }
    if (gss_cli_validate("gss-node", &cfg.ctrl) != 0) {
        return GSS_EXIT_USAGE;
    }
    st = gss_flight_init(&node.flight, &cfg, &work);
    if (st != GSS_OK) {
        fprintf(stderr, "gss-node: flight software design failed (status %s)\n", gss_status_name(st));
        return GSS_EXIT_REJECTED;
    }
    (void)gss_flight_box(&node.flight, node.box, node.box_tight);
    node.last_step = -1;
    node.verbose = verbose;
    node.zero_thrust = zero_thrust;
    node.lcm = lcm_create(url);
    if (node.lcm == NULL) {
        fprintf(stderr, "gss-node: cannot open LCM at %s\n", url);
        return GSS_EXIT_REJECTED;
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    lcm_subscribe(node.lcm, CH_STATE, on_state, &node);
    fprintf(stderr, "gss-node: ready (T = %g s, q_eff = %.3e km/s^2, bound rule %s)\n",
            cfg.ctrl.period_s, node.flight.q_eff_kmps2, gss_cli_rule_name(cfg.bound.rule));
    while (!stop_requested) {
        const int r = lcm_handle_timeout(node.lcm, 200);
        if (r < 0) {
            fprintf(stderr, "gss-node: LCM error\n");
            break;
        }
        if (verbose && r > 0 && node.flight.steps % 1000UL == 0UL) {
            fprintf(stderr, "gss-node: %lu steps\n", node.flight.steps);
        }
    }
    fprintf(stderr, "gss-node: stopping after %lu steps (%d malformed, %d duplicate, %d stale)\n",
            node.flight.steps, (int)node.malformed, (int)node.duplicates, (int)node.stale);
    lcm_destroy(node.lcm);
    return stop_requested ? 0 : GSS_EXIT_REJECTED;
}
