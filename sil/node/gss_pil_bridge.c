/*
 * gss-pil-bridge: the flight node of a processor-in-the-loop run. It takes gss-node's command
 * line, starts the PIL image (targets/mps2-an500) on QEMU's emulated Cortex-M7 board, hands it
 * the command line over the board's UART (a TCP socket on 127.0.0.1 that QEMU connects to) and
 * then relays, in the lockstep: each state message from LCM to the board, the board's command
 * and telemetry back to LCM, byte for byte (node/pil_frame.h). The flight software runs
 * only on the board; this program decodes nothing but the step numbers and modes it logs.
 *
 * Its own flags (the rest are gss-node's and go to the board):
 *   --pil-image FILE   the board's ELF image (build/pil/gss-pil.elf)
 *   --pil-qemu PATH    qemu-system-arm [qemu-system-arm]
 *   --pil-cycles FILE  one CSV line per state message: the instructions the board took
 *                      (appended to; "start" is this bridge's process id, one per node start)
 * The board runs under -icount (BOARD_ICOUNT_SHIFT): every instruction advances its virtual
 * clock by the same time, so the counts are exact and do not depend on this host's load.
 */
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "gss/gss_command_t.h"
#include "gss/gss_state_t.h"
#include "gss_cli.h"
#include "node_lcm.h"
#include "pil_frame.h"

#define PROG "gss-pil-bridge"
#define MAX_ARGV 128
#define BOARD_START_TIMEOUT_MS 30000
#define BOARD_REPLY_TIMEOUT_MS 60000 /* init of a long gap limit takes seconds of emulation */
#define ICOUNT_SHIFT "5"             /* targets/mps2-an500/board.h: BOARD_ICOUNT_SHIFT */

typedef struct {
    lcm_t *lcm;
    int tcp_fd;   /* the tcpq socket (corked around the replies) */
    int board_fd; /* the board's UART */
    pid_t qemu;
    pil_rx_t rx;
    FILE *cycles;
    unsigned long messages;
    unsigned long max_instructions;
    unsigned long max_stack;
    int failed; /* the board stopped or went silent */
} bridge_t;

static int write_all(int fd, const uint8_t *p, size_t n)
{
    while (n > 0U) {
        const ssize_t w = write(fd, p, n);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            return -1;
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

static int send_frame(bridge_t *b, uint8_t type, const void *payload, size_t n)
{
    static uint8_t frame[PIL_FRAME_MAX + PIL_FRAME_OVERHEAD];
    const size_t len = pil_frame_encode(type, (const uint8_t *)payload, n, frame);
    return (len == 0U) ? -1 : write_all(b->board_fd, frame, len);
}

/* The board's next frame within timeout_ms; its log frames go to stderr on the way.
 * @return 1 with the frame, 0 on timeout or a closed link. */
static int next_frame(bridge_t *b, int timeout_ms, uint8_t *type, const uint8_t **payload, size_t *n)
{
    static uint8_t buf[4096];
    static size_t have = 0U;
    static size_t used = 0U;
    for (;;) {
        while (used < have) {
            if (pil_rx_byte(&b->rx, buf[used++], type, payload, n)) {
                if (*type == (uint8_t)PIL_LOG) {
                    (void)fwrite(*payload, 1U, *n, stderr);
                    continue;
                }
                return 1;
            }
        }
        {
            struct pollfd p = { b->board_fd, POLLIN, 0 };
            ssize_t r;
            const int ready = poll(&p, 1, timeout_ms);
            if (ready < 0 && errno == EINTR) {
                if (node_lcm_stop_requested()) {
                    return 0;
                }
                continue;
            }
            if (ready <= 0) {
                return 0;
            }
            r = read(b->board_fd, buf, sizeof buf);
            if (r <= 0) {
                return 0;
            }
            have = (size_t)r;
            used = 0U;
        }
    }
}

/* The board's DONE frame for one state message: its action, instructions and stack, counted and
 * logged (--pil-cycles). */
static void board_done(bridge_t *b, const uint8_t *p, long long step, int mode)
{
    const unsigned long action = pil_get_u32(p);
    const unsigned long instr = pil_get_u32(p + 4);
    const unsigned long stack = pil_get_u32(p + 8);
    ++b->messages;
    b->max_instructions = (instr > b->max_instructions) ? instr : b->max_instructions;
    b->max_stack = (stack > b->max_stack) ? stack : b->max_stack;
    if (b->cycles != NULL) {
        fprintf(b->cycles, "%d,%lu,%lld,%lu,%d,%lu,%lu\n", (int)getpid(), b->messages, step, action, mode, instr,
                stack);
    }
}

/* The board's frames for one state message, relayed to LCM until its DONE (or its EXIT). */
static void board_replies(bridge_t *b, long long step)
{
    int mode = -1;
    for (;;) {
        uint8_t type = 0U;
        const uint8_t *p = NULL;
        size_t n = 0U;
        if (!next_frame(b, BOARD_REPLY_TIMEOUT_MS, &type, &p, &n)) {
            if (!node_lcm_stop_requested()) {
                fprintf(stderr, PROG ": no reply from the board within %d s\n", BOARD_REPLY_TIMEOUT_MS / 1000);
                b->failed = 1;
            }
            break;
        }
        if (type == (uint8_t)PIL_COMMAND) {
            gss_command_t c;
            if (gss_command_t_decode(p, 0, (int)n, &c) == (int)n) {
                mode = (int)c.mode;
            }
            (void)lcm_publish(b->lcm, NODE_CH_COMMAND, p, (unsigned int)n);
        } else if (type == (uint8_t)PIL_TELEMETRY) {
            (void)lcm_publish(b->lcm, NODE_CH_TELEMETRY, p, (unsigned int)n);
        } else if (type == (uint8_t)PIL_DONE && n == PIL_DONE_BYTES) {
            board_done(b, p, step, mode);
            break;
        } else if (type == (uint8_t)PIL_EXIT) {
            fprintf(stderr, PROG ": the board's node stopped (status %u)\n", (unsigned)pil_get_u32(p));
            b->failed = 1;
            break;
        }
    }
}

static void on_state(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    bridge_t *b = (bridge_t *)user;
    gss_state_t s;
    long long step = -1;
    (void)channel;
    if (b->failed || rbuf->data_size > PIL_FRAME_MAX) {
        return;
    }
    if (gss_state_t_decode(rbuf->data, 0, (int)rbuf->data_size, &s) == (int)rbuf->data_size) {
        step = (long long)s.step; /* for the cycle log only: the board checks everything */
    }
    if (send_frame(b, PIL_STATE, rbuf->data, rbuf->data_size) != 0) {
        fprintf(stderr, PROG ": the board's UART link closed\n");
        b->failed = 1;
        return;
    }
    node_lcm_cork(b->tcp_fd, 1);
    board_replies(b, step);
    node_lcm_cork(b->tcp_fd, 0);
}

/* Listen on 127.0.0.1 (an ephemeral port) for QEMU's UART connection. */
static int listen_loopback(int *port)
{
    struct sockaddr_in a;
    socklen_t len = sizeof a;
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || fcntl(fd, F_SETFD, FD_CLOEXEC) != 0 || bind(fd, (struct sockaddr *)&a, sizeof a) != 0 ||
        listen(fd, 1) != 0 || getsockname(fd, (struct sockaddr *)&a, &len) != 0) {
        if (fd >= 0) {
            (void)close(fd);
        }
        return -1;
    }
    *port = (int)ntohs(a.sin_port);
    return fd;
}

static pid_t start_qemu(const char *qemu, const char *image, int port)
{
    char chardev[96];
    const pid_t pid = fork();
    if (pid != 0) {
        return pid;
    }
    (void)prctl(PR_SET_PDEATHSIG, SIGKILL); /* the board goes with its bridge, however it ends */
    (void)snprintf(chardev, sizeof chardev, "socket,id=uart0,host=127.0.0.1,port=%d,nodelay=on", port);
    execlp(qemu, qemu, "-M", "mps2-an500", "-cpu", "cortex-m7", "-kernel", image, "-nodefaults", "-net", "none",
           "-display", "none", "-monitor", "none", "-icount", "shift=" ICOUNT_SHIFT ",sleep=off", "-semihosting-config",
           "enable=on,target=native", "-chardev", chardev, "-serial", "chardev:uart0", (char *)NULL);
    fprintf(stderr, PROG ": cannot run %s: %s\n", qemu, strerror(errno));
    _exit(127);
}

/* Accept QEMU's connection, unless QEMU exits first. @return the socket, -1 on failure. */
static int accept_board(int srv, pid_t qemu)
{
    int waited = 0;
    while (waited < BOARD_START_TIMEOUT_MS) {
        struct pollfd p = { srv, POLLIN, 0 };
        int status;
        if (poll(&p, 1, 100) > 0) {
            const int fd = accept(srv, NULL, NULL);
            if (fd >= 0) {
                const int one = 1;
                (void)fcntl(fd, F_SETFD, FD_CLOEXEC); /* not inherited by a later QEMU */
                /* each frame leaves at once (QEMU's side: nodelay=on): Nagle's algorithm against
                 * the peer's delayed acknowledgement cost ~25 ms per lockstep step */
                (void)setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            }
            return fd;
        }
        if (waitpid(qemu, &status, WNOHANG) == qemu) {
            fprintf(stderr, PROG ": QEMU exited at start (status %d)\n", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
            return -1;
        }
        waited += 100;
    }
    fprintf(stderr, PROG ": QEMU did not connect to the UART within %d s\n", BOARD_START_TIMEOUT_MS / 1000);
    return -1;
}

static int is_empty(const char *path)
{
    struct stat st;
    return (stat(path, &st) == 0 && st.st_size == 0) ? 1 : 0;
}

static void stop_qemu(pid_t qemu)
{
    int status;
    if (qemu > 0) {
        (void)kill(qemu, SIGTERM);
        (void)waitpid(qemu, &status, 0);
    }
}

/* gss-node --design: the blob in PIL_DESIGN frames, before the command line (the board has no
 * files). @return 0, or -1 when a frame could not be sent. */
static int send_design(bridge_t *b, const uint8_t *design, size_t len)
{
    size_t sent;
    for (sent = 0U; sent < len; sent += PIL_FRAME_MAX) {
        const size_t chunk = (len - sent < PIL_FRAME_MAX) ? len - sent : PIL_FRAME_MAX;
        if (send_frame(b, PIL_DESIGN, design + sent, chunk) != 0) {
            return -1;
        }
    }
    return 0;
}

/* The bridge's own options, and gss-node's command line as the board takes it (NUL-separated). */
typedef struct {
    const char *design_path;
    const char *image;
    const char *qemu;
    const char *cycles;
    const char *url;
    unsigned int spin_us;
    int allow_host_multicast;
    char args[PIL_FRAME_MAX];
    size_t args_len;
} bridge_opts_t;

/* One of the bridge's own options (--pil-*): its value. @return 1 when argv[*i] was one, 0 when
 * not, -1 when its value is missing. */
static int own_option(int argc, char **argv, int *i, bridge_opts_t *o)
{
    const char *a = argv[*i];
    const char **own = NULL;
    if (strcmp(a, "--pil-image") == 0) {
        own = &o->image;
    } else if (strcmp(a, "--pil-qemu") == 0) {
        own = &o->qemu;
    } else if (strcmp(a, "--pil-cycles") == 0) {
        own = &o->cycles;
    }
    if (own == NULL) {
        return 0;
    }
    if (*i + 1 >= argc) {
        fprintf(stderr, PROG ": %s: a value is needed\n", a);
        return -1;
    }
    *own = argv[++*i];
    return 1;
}

/* gss-node's options the bridge reads as well (it opens LCM for the board and sends the blob). */
static int node_option(int argc, char **argv, int i, bridge_opts_t *o)
{
    const char *a = argv[i];
    if (strcmp(a, "--lcm-url") == 0 && i + 1 < argc) {
        o->url = argv[i + 1];
    } else if (strcmp(a, "--spin-us") == 0 && i + 1 < argc &&
               !gss_cli_count(PROG, "--spin-us", argv[i + 1], &o->spin_us)) {
        return GSS_EXIT_USAGE;
    } else if (strcmp(a, "--allow-host-multicast") == 0) {
        o->allow_host_multicast = 1;
    } else {
        /* the board's own */
    }
    if (strcmp(a, "--design") == 0 && i + 1 < argc) {
        o->design_path = argv[i + 1]; /* as gss_cli_parse: the last one given counts */
    } else if (strncmp(a, "--design=", 9U) == 0) {
        o->design_path = a + 9;
    } else {
        /* not the design */
    }
    return 0;
}

/* The command line. @return -1 to go on, else the exit status (0 after --help). */
static int parse_args(int argc, char **argv, bridge_opts_t *o)
{
    int i;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const int own = own_option(argc, argv, &i, o);
        if (own != 0) {
            if (own < 0) {
                return GSS_EXIT_USAGE;
            }
            continue;
        }
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            printf("Usage: " PROG " --pil-image FILE [--pil-qemu PATH] [--pil-cycles FILE] [gss-node's options]\n"
                   "The flight node on QEMU's emulated Cortex-M7 (mps2-an500): gss-node's options go to the\n"
                   "board; state, command and telemetry are relayed between LCM and the board's UART.\n"
                   "Exit status: 0 after a signal, 1 board or LCM failure, 2 bad command line.\n");
            return 0;
        }
        if (node_option(argc, argv, i, o) != 0) {
            return GSS_EXIT_USAGE;
        }
        if (o->args_len + strlen(a) + 1U > sizeof o->args || argc > MAX_ARGV) {
            fprintf(stderr, PROG ": the command line is longer than the board takes (%u bytes)\n", PIL_FRAME_MAX);
            return GSS_EXIT_USAGE;
        }
        memcpy(o->args + o->args_len, a, strlen(a) + 1U);
        o->args_len += strlen(a) + 1U;
    }
    return -1;
}

/* --pil-cycles: appended to (a restarted node, a new board, continues the file); the header
 * once (the position of a file opened for appending is its end once something was written). */
static int open_cycles(bridge_t *b, const char *cycles)
{
    if (cycles != NULL && (b->cycles = fopen(cycles, "a")) == NULL) {
        fprintf(stderr, PROG ": --pil-cycles %s: %s\n", cycles, strerror(errno));
        return GSS_EXIT_USAGE;
    }
    if (b->cycles != NULL) {
        (void)setvbuf(b->cycles, NULL, _IOLBF, 0U); /* a line per message: a killed node loses none */
    }
    if (b->cycles != NULL && is_empty(cycles)) {
        fprintf(b->cycles, "start,message,step,action,mode,instructions,stack_bytes\n");
    }
    return 0;
}

/* Boot the board on QEMU and give it the design blob, if any, then the command line; the board
 * answers READY after its init (or its load), or EXIT with gss-node's status. @return -1 when
 * the board is ready, else the exit status (QEMU stopped). */
static int boot_board(bridge_t *b, const bridge_opts_t *o, const uint8_t *design, size_t design_len)
{
    uint8_t type = 0U;
    const uint8_t *p = NULL;
    size_t n = 0U;
    int port = 0;
    const int srv = listen_loopback(&port);
    if (srv < 0) {
        fprintf(stderr, PROG ": cannot listen on 127.0.0.1: %s\n", strerror(errno));
        return GSS_EXIT_REJECTED;
    }
    b->qemu = start_qemu(o->qemu, o->image, port);
    b->board_fd = (b->qemu > 0) ? accept_board(srv, b->qemu) : -1;
    (void)close(srv);
    if (b->board_fd < 0) {
        stop_qemu(b->qemu);
        return GSS_EXIT_REJECTED;
    }
    if (send_design(b, design, design_len) != 0) {
        fprintf(stderr, PROG ": sending the design to the board failed\n");
        stop_qemu(b->qemu);
        return GSS_EXIT_REJECTED;
    }
    if (send_frame(b, PIL_ARGS, o->args, o->args_len) != 0 || !next_frame(b, BOARD_REPLY_TIMEOUT_MS, &type, &p, &n) ||
        (type != (uint8_t)PIL_READY && type != (uint8_t)PIL_EXIT)) {
        fprintf(stderr, PROG ": the board did not answer its command line\n");
        stop_qemu(b->qemu);
        return GSS_EXIT_REJECTED;
    }
    if (type == (uint8_t)PIL_EXIT) {
        stop_qemu(b->qemu);
        return (int)pil_get_u32(p);
    }
    if (n == PIL_READY_BYTES) {
        const unsigned long long init =
            (unsigned long long)pil_get_u32(p) | ((unsigned long long)pil_get_u32(p + 4) << 32);
        fprintf(stderr, PROG ": board %s %llu instructions, stack %u B, gss_flight_t %u B, work area %u B\n",
                design_len > 0U ? "design load" : "init", init, (unsigned)pil_get_u32(p + 8),
                (unsigned)pil_get_u32(p + 12), (unsigned)pil_get_u32(p + 16));
    }
    return -1;
}

/* Relay LCM and the board until a stop signal or a failure. */
static void relay(bridge_t *b, unsigned int spin_us)
{
    node_spin_t spin = { spin_us, 0 };
    lcm_subscribe(b->lcm, NODE_CH_STATE, on_state, b);
    fprintf(stderr, PROG ": ready (the flight software on the emulated Cortex-M7)\n");
    while (!node_lcm_stop_requested() && !b->failed) {
        if (node_lcm_handle(b->lcm, &spin) < 0) {
            if (!node_lcm_stop_requested()) {
                fprintf(stderr, PROG ": LCM error\n");
                b->failed = 1;
            }
            break;
        }
    }
}

int main(int argc, char **argv)
{
    static bridge_t b;
    static bridge_opts_t o;
    static uint8_t design[GSS_FLIGHT_DESIGN_BYTES];
    size_t design_len = 0U;
    int rc;
    o.qemu = "qemu-system-arm";
    o.url = "udpm://239.255.76.67:7667?ttl=0";
    rc = parse_args(argc, argv, &o);
    if (rc >= 0) {
        return rc;
    }
    /* the board has no files: the blob travels as PIL_DESIGN frames */
    if (o.design_path != NULL) {
        rc = gss_cli_read_design("gss-node", o.design_path, design, sizeof design, &design_len);
        if (rc != 0) {
            return rc;
        }
    }
    if (o.image == NULL || access(o.image, R_OK) != 0) {
        fprintf(stderr, PROG ": --pil-image: %s\n",
                o.image == NULL ? "required (build/pil/gss-pil.elf)" : strerror(errno));
        return GSS_EXIT_USAGE;
    }
    rc = open_cycles(&b, o.cycles);
    if (rc != 0) {
        return rc;
    }
    node_lcm_catch_stop_signals();
    b.tcp_fd = -1;
    rc = boot_board(&b, &o, design, design_len);
    if (rc >= 0) {
        return rc;
    }
    b.lcm = node_lcm_open(PROG, o.url, o.allow_host_multicast, &b.tcp_fd, &rc);
    if (b.lcm == NULL) {
        stop_qemu(b.qemu);
        return rc;
    }
    relay(&b, o.spin_us);
    fprintf(stderr, PROG ": stopping after %lu messages (max %lu instructions per message, stack %lu B)\n", b.messages,
            b.max_instructions, b.max_stack);
    lcm_destroy(b.lcm);
    stop_qemu(b.qemu);
    if (b.cycles != NULL) {
        (void)fclose(b.cycles);
    }
    return (node_lcm_stop_requested() && !b.failed) ? 0 : GSS_EXIT_REJECTED;
}
