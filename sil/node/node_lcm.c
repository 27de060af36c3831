/* The LCM side shared by gss-node and gss-pil-bridge; see node_lcm.h. */
#include "node_lcm.h"

#include <net/if.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>

#include "gss_cli.h"

static volatile sig_atomic_t stop_flag = 0;

static void on_stop_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

void node_lcm_catch_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    (void)sigaction(SIGINT, &sa, NULL);
    (void)sigaction(SIGTERM, &sa, NULL);
}

int node_lcm_stop_requested(void) { return (stop_flag != 0) ? 1 : 0; }

static double monotonic_us(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

/* 1 when this process's network namespace has no interface but lo (a namespace made by
 * unshare -n, where multicast cannot leave the machine), else 0. */
static int only_loopback(void)
{
    struct if_nameindex *ifs = if_nameindex();
    int only_lo = (ifs != NULL) ? 1 : 0;
    size_t k;
    for (k = 0U; (ifs != NULL) && (ifs[k].if_index != 0U); ++k) {
        if (strcmp(ifs[k].if_name, "lo") != 0) {
            only_lo = 0;
        }
    }
    if (ifs != NULL) {
        if_freenameindex(ifs);
    }
    return only_lo;
}

lcm_t *node_lcm_open(const char *prog, const char *url, int allow_host_multicast, int *tcp_fd, int *status)
{
    lcm_t *lcm;
    *tcp_fd = -1;
    *status = 0;
    if (((strncmp(url, "udpm://", 7U) == 0) || (strncmp(url, "mpudpm://", 9U) == 0)) && !only_loopback() &&
        !allow_host_multicast) {
        fprintf(stderr,
                "%s: --lcm-url %s: refusing UDP multicast outside a private network namespace "
                "(run it through python -m sil.run, use memq://, or pass --allow-host-multicast)\n",
                prog, url);
        *status = GSS_EXIT_USAGE;
        return NULL;
    }
    if ((strncmp(url, "tcpq://", 7U) == 0) && (strncmp(url + 7, "127.", 4U) != 0)) {
        fprintf(stderr, "%s: --lcm-url %s: a tcpq:// hub must be on the loopback (127.x.x.x)\n", prog, url);
        *status = GSS_EXIT_USAGE;
        return NULL;
    }
    lcm = lcm_create(url);
    if (lcm == NULL) {
        fprintf(stderr, "%s: cannot open LCM at %s\n", prog, url);
        *status = GSS_EXIT_REJECTED;
        return NULL;
    }
    if (strncmp(url, "tcpq://", 7U) == 0) {
        /* tcpq writes each message in five small sends: without TCP_NODELAY, Nagle's algorithm
         * holds them for the hub's delayed acknowledgement and the lockstep waits for it. */
        const int fd = lcm_get_fileno(lcm);
        const int one = 1;
        if (fd < 0 || setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one) != 0) {
            fprintf(stderr, "%s: cannot connect to the tcpq hub at %s\n", prog, url);
            lcm_destroy(lcm);
            *status = GSS_EXIT_REJECTED;
            return NULL;
        }
        *tcp_fd = fd;
    }
    return lcm;
}

/* After a poll ran out (the runner did not get a CPU meanwhile: polling would only delay it),
 * no polling for the next SPIN_BACKOFF waits. */
#define SPIN_BACKOFF 64

int node_lcm_handle(lcm_t *lcm, node_spin_t *spin)
{
    if (spin->spin_us > 0U && spin->skip == 0) {
        const double until = monotonic_us() + (double)spin->spin_us;
        do {
            const int r = lcm_handle_timeout(lcm, 0);
            if (r != 0) {
                return r;
            }
        } while (monotonic_us() < until);
        spin->skip = SPIN_BACKOFF;
    } else if (spin->skip > 0) {
        spin->skip--;
    }
    return lcm_handle_timeout(lcm, 200);
}

void node_lcm_cork(int fd, int on)
{
    if (fd >= 0) {
        (void)setsockopt(fd, IPPROTO_TCP, TCP_CORK, &on, sizeof on);
    }
}
