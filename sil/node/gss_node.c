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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gss_cli.h"
#include "node_core.h"
#include "node_lcm.h"

#define CH_STATE NODE_CH_STATE
#define CH_COMMAND NODE_CH_COMMAND
#define CH_TELEMETRY NODE_CH_TELEMETRY

typedef struct {
    lcm_t *lcm;
    gss_node_core_t core;
    int tcp_fd; /* the tcpq socket (corked around the replies), -1 for other providers */
} node_t;

static void on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    node_t *n = (node_t *)user;
    gss_command_t cmd;
    gss_telemetry_t tel;
    gss_node_action_t act;
    (void)channel;
    act = gss_node_handle_state(&n->core, (const uint8_t *)rbuf->data, (size_t)rbuf->data_size, &cmd, &tel);
    /* tcpq: the replies' ten small writes leave as one segment (one wake-up of the hub) */
    node_lcm_cork(n->tcp_fd, 1);
    if (act != GSS_NODE_IGNORED) {
        gss_command_t_publish(n->lcm, CH_COMMAND, &cmd);
    }
    if (act == GSS_NODE_STEPPED) {
        gss_telemetry_t_publish(n->lcm, CH_TELEMETRY, &tel);
    }
    node_lcm_cork(n->tcp_fd, 0);
}

/* --pipe: the same flight step over stdin/stdout text, one cycle per line, for replaying a
 * navigation log and for tests that drive the flight software from an independent plant.
 * Out, first: "gss-node-pipe 1" and the design (q_eff, q_lin, q_age, x_reach, v_reach, u_bound, r_station[3],
 * phi[36], k[18], box[9], box_tight[9]). In, per cycle: step t_s fix_t_s rx ry rz vx vy vz
 * valid thrust_inhibited (km, km/s, s). Out, per cycle: step status mode degraded bound_valid
 * saturated accel[3] center[9] half_width[9] tight_half_width[9] z_center[6] h[36] fix_level q_used
 * (the claimed set E(z_center, h), zero when not guaranteed; the self-check's level, -1: none;
 * the disturbance bound covered, km/s^2). */
static void print_numbers(const double *x, size_t n)
{
    size_t k;
    for (k = 0U; k < n; ++k) {
        printf(" %.17g", x[k]);
    }
}

/* One input line: an integer, eight numbers, two flags (strtoll / strtod, every field checked). */
static int parse_cycle(const char *line, gss_flight_input_t *in, int *valid, int *inhibited)
{
    double *const nums[8] = { &in->t_s,       &in->fix_t_s,     &in->r_km.v[0],   &in->r_km.v[1],
                              &in->r_km.v[2], &in->v_kmps.v[0], &in->v_kmps.v[1], &in->v_kmps.v[2] };
    const char *p = line;
    char *end = NULL;
    long long flag;
    size_t k;
    in->step = strtoll(p, &end, 10);
    if (end == p) {
        return 1;
    }
    for (k = 0U; k < 8U; ++k) {
        p = end;
        *nums[k] = strtod(p, &end);
        if (end == p) {
            return 1;
        }
    }
    p = end;
    flag = strtoll(p, &end, 10);
    if (end == p) {
        return 1;
    }
    *valid = (flag != 0) ? 1 : 0;
    p = end;
    flag = strtoll(p, &end, 10);
    if (end == p) {
        return 1;
    }
    *inhibited = (flag != 0) ? 1 : 0;
    while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n') {
        ++end;
    }
    return (*end == '\0') ? 0 : 1;
}

static int run_pipe(gss_node_core_t *core, int zero_thrust)
{
    gss_flight_t *f = &core->flight;
    char line[1024];
    unsigned long lineno = 0UL;
    printf("gss-node-pipe 1 %.17g %.17g %.17g %.17g %.17g %.17g", f->q_eff_kmps2, f->q_lin_kmps2, f->q_age_kmps2,
           f->x_reach_km, f->v_reach_kmps, f->u_bound_kmps2);
    print_numbers(f->ctrl.model.r_station_km.v, 3U);
    print_numbers(&f->ctrl.phi.m[0][0], 36U);
    print_numbers(&f->ctrl.k.m[0][0], 18U);
    print_numbers(core->box, GSS_BOUND_OUTPUTS);
    print_numbers(core->box_tight, GSS_BOUND_OUTPUTS);
    printf("\n");
    fflush(stdout);
    while (fgets(line, sizeof line, stdin) != NULL) {
        gss_flight_input_t in;
        gss_flight_output_t o;
        int valid = 0;
        memset(&in, 0, sizeof in);
        int inhibited = 0;
        ++lineno;
        if (parse_cycle(line, &in, &valid, &inhibited) != 0) {
            fprintf(stderr,
                    "gss-node: --pipe: line %lu: expected 11 fields "
                    "(step t_s fix_t_s rx ry rz vx vy vz valid thrust_inhibited)\n",
                    lineno);
            return GSS_EXIT_USAGE;
        }
        in.valid = valid ? 1 : 0;
        in.thrust_inhibited = (inhibited || zero_thrust) ? 1 : 0;
        (void)gss_flight_step(f, &in, &o);
        printf("%lld %d %d %u %d %d", in.step, (int)o.status, (int)o.mode, o.degraded, o.bound_valid, o.saturated);
        print_numbers(o.accel_cmd_kmps2.v, 3U);
        print_numbers(o.bounds.center, GSS_BOUND_OUTPUTS);
        print_numbers(o.bounds.half_width, GSS_BOUND_OUTPUTS);
        print_numbers(o.bounds.tight_half_width, GSS_BOUND_OUTPUTS);
        print_numbers(o.center_z.v, 6U);
        print_numbers(&o.shape.m[0][0], 36U);
        print_numbers(&o.fix_level, 1U);
        print_numbers(&o.q_used_kmps2, 1U);
        printf("\n");
        fflush(stdout);
    }
    return 0;
}

static void print_help(void)
{
    gss_flight_config_t f;
    gss_flight_config_default(&f);
    printf("Usage: gss-node [options]\n"
           "Run the flight software in the loop: subscribe to %s, run one flight step per\n"
           "step number, publish %s and %s. Stops on SIGINT/SIGTERM.\n\n"
           "Options (the same names as gss-design):\n",
           CH_STATE, CH_COMMAND, CH_TELEMETRY);
    gss_cli_print_common_help(stdout, &f);
    printf("  --lcm-url URL         LCM provider: udpm:// only inside a private network namespace,\n"
           "                        tcpq://127.x.x.x:PORT (a hub on the loopback, as sil.run runs\n"
           "                        it), or memq://                          [udpm://239.255.76.67:7667?ttl=0]\n"
           "  --allow-host-multicast  use a udpm:// URL outside a private network namespace (refused\n"
           "                        otherwise: multicast would reach this machine's networks)\n"
           "  --zero-thrust         thrusters inhibited: zero thrust, no guarantee (free drift)\n"
           "  --pipe                no LCM: read one cycle per line on stdin (step t_s fix_t_s\n"
           "                        rx ry rz vx vy vz valid thrust_inhibited), write the\n"
           "                        command and bounds per line on stdout (see gss_node.c)\n"
           "  --spin-us N           after each message, poll LCM for up to N microseconds before\n"
           "                        sleeping in it (the lockstep's next state usually comes within\n"
           "                        ~100 us: no wake-up then; sil.run --spin-us)          [0]\n"
           "  --design FILE         load the design gss-design --export-design wrote (made on the\n"
           "                        ground: no design at start); the flags must be gss-design's\n"
           "  --verbose             print a line per 1000 steps on stderr\n"
           "  --help                print this help and exit\n"
           "Exit status: 0 after a signal, 1 design or LCM failure, 2 bad command line.\n");
}

/* The flight software from a design blob (--design) or designed at start. @return -1 when ready,
 * else the exit status (printed). */
static int start_flight(node_t *node, const gss_flight_config_t *cfg, const char *design_path, int zero_thrust)
{
    static gss_matfun_work_t work;
    gss_status_t st;
    if (design_path != NULL) {
        static uint8_t blob[GSS_FLIGHT_DESIGN_BYTES];
        size_t len = 0U;
        int rc = gss_cli_read_design("gss-node", design_path, blob, sizeof blob, &len);
        if (rc != 0) {
            return rc;
        }
        st = gss_node_core_load(&node->core, blob, len, zero_thrust);
        if (st != GSS_OK) {
            return gss_cli_report_load("gss-node", st, &node->core.flight.cfg);
        }
        rc = gss_cli_check_design("gss-node", cfg, &node->core.flight.cfg);
        if (rc != 0) {
            return rc;
        }
    } else {
        st = gss_node_core_init(&node->core, cfg, &work, zero_thrust);
    }
    if (st != GSS_OK) {
        return gss_cli_report_init("gss-node", st, cfg, &node->core.flight);
    }
    return -1;
}

/* One step per state message until a stop signal (0) or an LCM failure (1). */
static int serve(node_t *node, const gss_flight_config_t *cfg, unsigned int spin_us, int verbose)
{
    node_spin_t spin = { spin_us, 0 };
    node_lcm_catch_stop_signals();
    lcm_subscribe(node->lcm, CH_STATE, on_state, node);
    fprintf(stderr, "gss-node: ready (T = %g s, q_eff = %.3e km/s^2 of which linearization %.3e, bound rule %s)\n",
            cfg->ctrl.period_s, node->core.flight.q_eff_kmps2, node->core.flight.q_lin_kmps2,
            gss_cli_rule_name(cfg->bound.rule));
    while (!node_lcm_stop_requested()) {
        const int r = node_lcm_handle(node->lcm, &spin);
        if (r < 0) {
            if (!node_lcm_stop_requested()) { /* a signal interrupts the wait: that is a clean stop */
                fprintf(stderr, "gss-node: LCM error\n");
            }
            break;
        }
        if (verbose && r > 0 && node->core.flight.steps % 1000UL == 0UL) {
            fprintf(stderr, "gss-node: %lu steps\n", node->core.flight.steps);
        }
    }
    fprintf(stderr, "gss-node: stopping after %lu steps (%d malformed, %d corrupt, %d duplicate, %d stale)\n",
            node->core.flight.steps, (int)node->core.malformed, (int)node->core.corrupt, (int)node->core.duplicates,
            (int)node->core.stale);
    lcm_destroy(node->lcm);
    return node_lcm_stop_requested() ? 0 : GSS_EXIT_REJECTED;
}

int main(int argc, char **argv)
{
    static node_t node;
    gss_flight_config_t cfg;
    const char *url = "udpm://239.255.76.67:7667?ttl=0";
    int verbose = 0;
    const char *spin_arg = "0";
    const char *design_path = NULL;
    unsigned int spin_us = 0U;
    int zero_thrust = 0;
    int pipe_mode = 0;
    int allow_host_multicast = 0;
    int help = 0;
    int rc;
    const gss_cli_option_t extra[] = {
        { "--lcm-url", 0, &url, NULL },        { "--verbose", 1, NULL, &verbose },
        { "--spin-us", 0, &spin_arg, NULL },   { "--zero-thrust", 1, NULL, &zero_thrust },
        { "--pipe", 1, NULL, &pipe_mode },     { "--allow-host-multicast", 1, NULL, &allow_host_multicast },
        { "--design", 0, &design_path, NULL },
    };
    gss_flight_config_default(&cfg);
    rc = gss_cli_parse("gss-node", argc, argv, &cfg, extra, sizeof extra / sizeof extra[0], &help);
    if (rc != 0) {
        return rc;
    }
    if (help) {
        print_help();
        return 0;
    }
    if (!gss_cli_count("gss-node", "--spin-us", spin_arg, &spin_us)) {
        return GSS_EXIT_USAGE;
    }
    if (spin_us > 1000000U) {
        fprintf(stderr, "gss-node: --spin-us: at most 1000000, got %u\n", spin_us);
        return GSS_EXIT_USAGE;
    }
    rc = start_flight(&node, &cfg, design_path, zero_thrust);
    if (rc >= 0) {
        return rc;
    }
    if (pipe_mode) {
        return run_pipe(&node.core, zero_thrust);
    }
    node.lcm = node_lcm_open("gss-node", url, allow_host_multicast, &node.tcp_fd, &rc);
    if (node.lcm == NULL) {
        return rc;
    }
    return serve(&node, &cfg, spin_us, verbose);
}
