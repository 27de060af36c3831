/*
 * gss-node: the flight software in the loop. A single-threaded LCM adapter around the fsw/
 * flight step: it subscribes to the plant's state, runs one flight step per new step number
 * and publishes the command (and telemetry with the guaranteed bounds). The only program
 * that links liblcm; all LCM calls happen on this one thread.
 *
 * Robustness (node_core.h): every message is decoded by hand and its CRC checked, so that a
 * malformed or corrupted one is counted, not fatal; a state with an already seen step
 * re-publishes the cached command; an older step is counted as stale and ignored.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/lcm.h>

#include "gss_cli.h"
#include "node_core.h"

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
    gss_node_core_t core;
} node_t;

static void on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node_t *n = (node_t *)user;
    gss_command_t cmd;
    gss_telemetry_t tel;
    gss_node_action_t act;
    (void)channel;
    act = gss_node_handle_state(&n->core, (const uint8_t *)rbuf->data, (size_t)rbuf->data_size, &cmd, &tel);
    if (act != GSS_NODE_IGNORED) {
        gss_command_t_publish(n->lcm, CH_COMMAND, &cmd);
    }
    if (act == GSS_NODE_STEPPED) {
        gss_telemetry_t_publish(n->lcm, CH_TELEMETRY, &tel);
    }
}

static void print_help(void)
{
    gss_ctrl_config_t d;
    gss_bound_config_t b;
    gss_flight_config_t f;
    gss_ctrl_config_default(&d);
    gss_bound_config_default(&b);
    gss_flight_config_default(&f);
    printf("Usage: gss-node [options]\n"
           "Run the flight software in the loop: subscribe to %s, run one flight step per\n"
           "step number, publish %s and %s. Stops on SIGINT/SIGTERM.\n\n"
           "Options (the same names as gss-design):\n",
           CH_STATE, CH_COMMAND, CH_TELEMETRY);
    gss_cli_print_common_help(stdout, &d, &b);
    printf("  --nav-pos-err-km X    navigation position error bound, km, > 0 [%g]\n"
           "  --nav-vel-err-kmps X  navigation velocity error bound, km/s, > 0 [%g]\n"
           "  --max-dev-pos-km X    validity region of the linear model: |X| <= X, km,\n"
           "                        0 < X < r_S / 2 (its linearization error joins q) [%g]\n"
           "  --max-dev-vel-kmps X  validity region: |V| <= X, km/s, > 0    [%g]\n"
           "  --max-fix-age-s X     oldest usable navigation fix, s, >= 0   [one period]\n"
           "  --max-propagated-cycles N  cycles without a usable fix before SAFE, 1..%u [%u]\n"
           "  --safe-exit-cycles N  consecutive usable fixes to leave SAFE, >= 1 [%u]\n"
           "  --lcm-url URL         LCM provider (only inside a private network namespace,\n"
           "                        or memq://)                              [udpm://239.255.76.67:7667?ttl=0]\n"
           "  --zero-thrust         run the flight step but command zero thrust (free drift)\n"
           "  --verbose             print a line per 1000 steps on stderr\n"
           "  --help                print this help and exit\n"
           "Exit status: 0 after a signal, 1 design or LCM failure, 2 bad command line.\n",
           f.nav_pos_err_km, f.nav_vel_err_kmps, f.max_dev_pos_km, f.max_dev_vel_kmps,
           GSS_FLIGHT_MAX_PROPAGATED, f.max_propagated_cycles, f.safe_exit_good_cycles);
}

/* A count flag: an integer in [lo, hi]. */
static int parse_count(const char *flag, const char *text, unsigned int lo, unsigned int hi, unsigned int *out)
{
    double x;
    if (!gss_cli_number("gss-node", flag, text, &x)) {
        return 0;
    }
    if (x != (double)(long)x || x < (double)lo || x > (double)hi) {
        fprintf(stderr, "gss-node: %s: must be an integer in %u..%u, got %s\n", flag, lo, hi, text);
        return 0;
    }
    *out = (unsigned int)x;
    return 1;
}

/* A positive (or, with allow_zero, non-negative) number flag. */
static int parse_positive(const char *flag, const char *text, int allow_zero, double *out)
{
    if (!gss_cli_number("gss-node", flag, text, out)) {
        return 0;
    }
    if (!(*out > 0.0) && !(allow_zero && *out == 0.0)) {
        fprintf(stderr, "gss-node: %s: must be %s, got %s\n", flag, allow_zero ? ">= 0" : "> 0", text);
        return 0;
    }
    return 1;
}

int main(int argc, char **argv)
{
    static gss_matfun_work_t work;
    static node_t node;
    gss_flight_config_t cfg;
    const char *url = "udpm://239.255.76.67:7667?ttl=0";
    const char *pos_err = NULL;
    const char *vel_err = NULL;
    const char *dev_pos = NULL;
    const char *dev_vel = NULL;
    const char *fix_age = NULL;
    const char *max_prop = NULL;
    const char *safe_exit = NULL;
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
        {"--max-dev-pos-km", 0, &dev_pos, NULL},
        {"--max-dev-vel-kmps", 0, &dev_vel, NULL},
        {"--max-fix-age-s", 0, &fix_age, NULL},
        {"--max-propagated-cycles", 0, &max_prop, NULL},
        {"--safe-exit-cycles", 0, &safe_exit, NULL},
        {"--verbose", 1, NULL, &verbose},
        {"--zero-thrust", 1, NULL, &zero_thrust},
    };
    gss_flight_config_default(&cfg);
    rc = gss_cli_parse("gss-node", argc, argv, &cfg.ctrl, &cfg.bound, extra,
                       sizeof extra / sizeof extra[0], &help);
    if (rc != 0) {
        return rc;
    }
    if (help) {
        print_help();
        return 0;
    }
    cfg.max_fix_age_s = cfg.ctrl.period_s; /* default: one period of the configured T */
    if ((pos_err != NULL && !parse_positive("--nav-pos-err-km", pos_err, 0, &cfg.nav_pos_err_km)) ||
        (vel_err != NULL && !parse_positive("--nav-vel-err-kmps", vel_err, 0, &cfg.nav_vel_err_kmps)) ||
        (dev_pos != NULL && !parse_positive("--max-dev-pos-km", dev_pos, 0, &cfg.max_dev_pos_km)) ||
        (dev_vel != NULL && !parse_positive("--max-dev-vel-kmps", dev_vel, 0, &cfg.max_dev_vel_kmps)) ||
        (fix_age != NULL && !parse_positive("--max-fix-age-s", fix_age, 1, &cfg.max_fix_age_s)) ||
        (max_prop != NULL && !parse_count("--max-propagated-cycles", max_prop, 1U, GSS_FLIGHT_MAX_PROPAGATED,
                                          &cfg.max_propagated_cycles)) ||
        (safe_exit != NULL && !parse_count("--safe-exit-cycles", safe_exit, 1U, 1000000U,
                                           &cfg.safe_exit_good_cycles))) {
        return GSS_EXIT_USAGE;
    }
    if (gss_cli_validate("gss-node", &cfg.ctrl) != 0) {
        return GSS_EXIT_USAGE;
    }
    st = gss_node_core_init(&node.core, &cfg, &work, zero_thrust);
    if (st != GSS_OK) {
        fprintf(stderr, "gss-node: flight software design failed (status %s)%s\n", gss_status_name(st),
                (st == GSS_EBADARG) ? ": --max-dev-pos-km must be below r_S / 2" : "");
        return (st == GSS_EBADARG) ? GSS_EXIT_USAGE : GSS_EXIT_REJECTED;
    }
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
    fprintf(stderr, "gss-node: ready (T = %g s, q_eff = %.3e km/s^2 of which linearization %.3e, bound rule %s)\n",
            cfg.ctrl.period_s, node.core.flight.q_eff_kmps2, node.core.flight.q_lin_kmps2,
            gss_cli_rule_name(cfg.bound.rule));
    while (!stop_requested) {
        const int r = lcm_handle_timeout(node.lcm, 200);
        if (r < 0) {
            fprintf(stderr, "gss-node: LCM error\n");
            break;
        }
        if (verbose && r > 0 && node.core.flight.steps % 1000UL == 0UL) {
            fprintf(stderr, "gss-node: %lu steps\n", node.core.flight.steps);
        }
    }
    fprintf(stderr, "gss-node: stopping after %lu steps (%d malformed, %d corrupt, %d duplicate, %d stale)\n",
            node.core.flight.steps, (int)node.core.malformed, (int)node.core.corrupt,
            (int)node.core.duplicates, (int)node.core.stale);
    lcm_destroy(node.lcm);
    return stop_requested ? 0 : GSS_EXIT_REJECTED;
}
