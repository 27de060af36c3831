/*
 * The LCM side shared by the two flight nodes, gss-node (the flight software on this host) and
 * gss-pil-bridge (the flight software on an emulated board): opening the LCM URL with the
 * namespace and loopback checks, TCP_NODELAY on a tcpq connection, waiting for messages with
 * a bounded poll, and corking the replies. Host code; all LCM calls on the caller's thread.
 */
#ifndef GSS_NODE_LCM_H
#define GSS_NODE_LCM_H

#include <lcm/lcm.h>

#define NODE_CH_STATE "GSS_STATE"
#define NODE_CH_COMMAND "GSS_COMMAND"
#define NODE_CH_TELEMETRY "GSS_TELEMETRY"

/** Open url for prog: refuses UDP multicast outside a private network namespace unless
 *  allow_host_multicast, and a tcpq hub off the loopback (message on stderr, exit status in
 *  *status). *tcp_fd is the tcpq socket (for node_lcm_cork), -1 for other providers.
 *  @return the LCM instance, NULL on failure. */
lcm_t *node_lcm_open(const char *prog, const char *url, int allow_host_multicast, int *tcp_fd, int *status);

/** Polling before sleeping: for up to spin_us per wait, backing off when a poll ran out. */
typedef struct {
    unsigned int spin_us;
    int skip;
} node_spin_t;

/** Handle one message within 200 ms. @return > 0 handled, 0 none, < 0 LCM error. */
int node_lcm_handle(lcm_t *lcm, node_spin_t *spin);

/** SIGINT / SIGTERM set the stop flag (node_lcm_stop_requested) instead of ending the process:
 *  the node ends its loop cleanly; a signal also interrupts a wait. */
void node_lcm_catch_stop_signals(void);
int node_lcm_stop_requested(void);

/** TCP_CORK on (1) or off (0, which sends what is held) on a tcpq socket; nothing for fd < 0. */
void node_lcm_cork(int fd, int on);

#endif
