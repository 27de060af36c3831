/*
 * The PIL flight node: gss-node's work on the board. It reads frames (node/pil_frame.h)
 * from UART0: first the node's command line, parsed by the same code as gss-node's
 * (cli/gss_cli.c), with --design the design blob before it (PIL_DESIGN frames: loaded instead of
 * designed on the board), then encoded state messages, each handled by the same node core as
 * gss-node's (node/node_core.c: decode, CRC, flight step, telemetry); the encoded command
 * and telemetry go back as frames, then a PIL_DONE frame with the instructions the handling
 * took (the board's timer under `qemu-system-arm -icount`). The host bridge
 * (sil/node/gss_pil_bridge.c) publishes them on LCM. Text the node writes to stdout / stderr
 * (newlib) travels as PIL_LOG frames to the node's log.
 */
#include <stdio.h>
#include <string.h>

#include "board.h"
#include "gss_cli.h"
#include "node_core.h"
#include "pil_frame.h"

#define MAX_ARGS 96

/* Caller-owned state of the flight software, static (no heap): gss_flight_t inside the node
 * core, and the init work area. */
static gss_node_core_t core;
static gss_matfun_work_t work;
static uint8_t frame_out[PIL_FRAME_MAX + PIL_FRAME_OVERHEAD];
static uint8_t message[PIL_FRAME_MAX];
static uint8_t design[GSS_FLIGHT_DESIGN_BYTES]; /* from PIL_DESIGN frames (gss-node --design) */

static void send_frame(uint8_t type, const uint8_t *payload, size_t n)
{
    const size_t len = pil_frame_encode(type, payload, n, frame_out);
    board_write(frame_out, len);
}

static void send_exit(int status)
{
    uint8_t p[4];
    (void)fflush(stdout);
    (void)fflush(stderr);
    pil_put_u32(p, (uint32_t)status);
    send_frame(PIL_EXIT, p, sizeof p);
}

/* The next valid frame from the host. */
static void receive(pil_rx_t *rx, uint8_t *type, const uint8_t **payload, size_t *n)
{
    for (;;) {
        if (pil_rx_byte(rx, board_getc(), type, payload, n)) {
            return;
        }
    }
}

/* newlib's output: text for the node's log, in PIL_LOG frames (called through _write). */
int pil_log_write(const char *text, int n);
int pil_log_write(const char *text, int n)
{
    int done = 0;
    while (done < n) {
        const size_t chunk = ((size_t)(n - done) < PIL_FRAME_MAX) ? (size_t)(n - done) : PIL_FRAME_MAX;
        send_frame(PIL_LOG, (const uint8_t *)text + done, chunk);
        done += (int)chunk;
    }
    return n;
}

/* The design blob's frames (if any), then the command line: argv points into args. @return argc;
 * *design_len the blob's length (a longer blob than a design is refused by its length). */
static int receive_command_line(pil_rx_t *rx, char args[PIL_FRAME_MAX + 1U], char *argv[MAX_ARGS + 1],
                                size_t *design_len)
{
    uint8_t type = 0U;
    const uint8_t *payload = NULL;
    size_t n = 0U;
    size_t i;
    int argc = 0;
    *design_len = 0U;
    do {
        receive(rx, &type, &payload, &n);
        if (type == (uint8_t)PIL_DESIGN) {
            if (*design_len + n <= sizeof design) {
                memcpy(design + *design_len, payload, n);
            }
            *design_len += n;
        }
    } while (type != (uint8_t)PIL_ARGS);
    memcpy(args, payload, n);
    args[n] = '\0';
    argv[argc++] = "gss-node";
    for (i = 0U; (i < n) && (argc < MAX_ARGS); ++i) {
        if ((i == 0U) || (args[i - 1U] == '\0')) {
            argv[argc++] = &args[i];
        }
    }
    argv[argc] = NULL;
    return argc;
}

/* gss-node's start on the board: its command line, then the design loaded (made on the ground)
 * or made here, its instructions and stack reported in the READY frame. @return -1 when ready,
 * else gss-node's exit status. */
static int start_node(int argc, char **argv, size_t design_len)
{
    const char *url = NULL;
    const char *spin = NULL;
    const char *design_path = NULL;
    int verbose = 0;
    int zero_thrust = 0;
    int pipe_mode = 0;
    int allow_host_multicast = 0;
    int help = 0;
    int rc;
    gss_flight_config_t cfg;
    gss_status_t st;
    uint32_t t0;
    uint8_t ready[PIL_READY_BYTES];
    uint64_t init_instructions;
    /* gss-node's own flags: accepted (the bridge acts on the LCM ones), so that the command
     * line is gss-node's exactly */
    const gss_cli_option_t extra[] = {
        { "--lcm-url", 0, &url, NULL },        { "--verbose", 1, NULL, &verbose },
        { "--spin-us", 0, &spin, NULL },       { "--zero-thrust", 1, NULL, &zero_thrust },
        { "--pipe", 1, NULL, &pipe_mode },     { "--allow-host-multicast", 1, NULL, &allow_host_multicast },
        { "--design", 0, &design_path, NULL },
    };
    gss_flight_config_default(&cfg);
    rc = gss_cli_parse("gss-node", argc, argv, &cfg, extra, sizeof extra / sizeof extra[0], &help);
    if (rc != 0) {
        return rc;
    }
    if (help || pipe_mode) {
        fprintf(stderr, "gss-node: --help and --pipe are the host node's (build/bin/gss-node)\n");
        return GSS_EXIT_USAGE;
    }
    t0 = board_ticks();
    if (design_path != NULL) {
        /* the design made on the ground: checked and loaded, not computed */
        st = gss_node_core_load(&core, design, (design_len <= sizeof design) ? design_len : 0U, zero_thrust);
    } else {
        st = gss_node_core_init(&core, &cfg, &work, zero_thrust);
    }
    init_instructions = board_ticks_to_instructions(board_ticks() - t0);
    if (st != GSS_OK) {
        return (design_path != NULL) ? gss_cli_report_load("gss-node", st, &core.flight.cfg)
                                     : gss_cli_report_init("gss-node", st, &cfg, &core.flight);
    }
    if (design_path != NULL) {
        rc = gss_cli_check_design("gss-node", &cfg, &core.flight.cfg);
        if (rc != 0) {
            return rc;
        }
    }
    pil_put_u32(ready, (uint32_t)(init_instructions & 0xFFFFFFFFULL));
    pil_put_u32(ready + 4, (uint32_t)(init_instructions >> 32));
    pil_put_u32(ready + 8, (uint32_t)board_stack_used());
    pil_put_u32(ready + 12, (uint32_t)sizeof(gss_flight_t));
    pil_put_u32(ready + 16, (uint32_t)sizeof(gss_matfun_work_t));
    (void)fflush(stderr);
    send_frame(PIL_READY, ready, sizeof ready);
    return -1;
}

/* One flight step per state frame: the command and telemetry back, then DONE with the step's
 * instructions and the stack's high-water mark. */
static void serve(pil_rx_t *rx)
{
    for (;;) {
        uint8_t type = 0U;
        const uint8_t *payload = NULL;
        size_t n = 0U;
        gss_command_t cmd;
        gss_telemetry_t tel;
        gss_node_action_t act;
        uint32_t t_start;
        uint32_t ticks;
        uint8_t done[PIL_DONE_BYTES];
        receive(rx, &type, &payload, &n);
        if (type != (uint8_t)PIL_STATE) {
            continue;
        }
        memcpy(message, payload, n); /* the receiver's buffer is reused by the next byte */
        t_start = board_ticks();
        act = gss_node_handle_state(&core, message, n, &cmd, &tel);
        ticks = board_ticks() - t_start;
        if (act != GSS_NODE_IGNORED) {
            const int len = gss_command_t_encode(message, 0, (int)sizeof message, &cmd);
            if (len > 0) {
                send_frame(PIL_COMMAND, message, (size_t)len);
            }
        }
        if (act == GSS_NODE_STEPPED) {
            const int len = gss_telemetry_t_encode(message, 0, (int)sizeof message, &tel);
            if (len > 0) {
                send_frame(PIL_TELEMETRY, message, (size_t)len);
            }
        }
        pil_put_u32(done, (uint32_t)act);
        pil_put_u32(done + 4, (uint32_t)board_ticks_to_instructions(ticks));
        pil_put_u32(done + 8, (uint32_t)board_stack_used());
        send_frame(PIL_DONE, done, sizeof done);
    }
}

static int run(pil_rx_t *rx)
{
    static char args[PIL_FRAME_MAX + 1U];
    char *argv[MAX_ARGS + 1];
    size_t design_len = 0U;
    const int argc = receive_command_line(rx, args, argv, &design_len);
    const int rc = start_node(argc, argv, design_len);
    if (rc >= 0) {
        return rc;
    }
    serve(rx);
    return 0; /* not reached: the board serves until QEMU stops */
}

int main(void);
int main(void)
{
    static pil_rx_t rx;
    int status;
    board_init();
    status = run(&rx);
    send_exit(status);
    board_exit(status);
}
