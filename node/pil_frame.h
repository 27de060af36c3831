/*
 * The PIL link's framing: the bytes between the host bridge (gss-pil-bridge) and the flight
 * node on the board (targets/mps2-an500/pil_node.c) over the board's UART.
 *
 *   'G' 'S' | type (1 byte) | length (2 bytes, little-endian) | payload | CRC-32 (4 bytes, LE)
 *
 * The CRC (gss_crc32, IEEE 802.3) covers type, length and payload. A UART byte stream has no
 * message boundaries: the receiver resynchronises on the 'G' 'S' pair and drops a frame whose
 * CRC fails. Payloads are at most PIL_FRAME_MAX bytes.
 *
 * Host to board: PIL_DESIGN (with gss-node --design FILE: the blob in order, in frames of at most
 *   PIL_FRAME_MAX bytes, before the command line), PIL_ARGS (the node's command line,
 *   NUL-separated), PIL_STATE (an encoded state_t, as received from LCM).
 * Board to host: PIL_LOG (text for the node's log), PIL_READY (init done: PIL_READY_BYTES),
 *   PIL_EXIT (int32 status: the node stopped), PIL_COMMAND / PIL_TELEMETRY (encoded LCM
 *   messages to publish), PIL_DONE (after each state message: PIL_DONE_BYTES).
 */
#ifndef GSS_PIL_FRAME_H
#define GSS_PIL_FRAME_H

#include <stddef.h>
#include <stdint.h>

#define PIL_FRAME_MAX 2048U
#define PIL_FRAME_OVERHEAD 9U /* sync 2, type 1, length 2, CRC 4 */

enum {
    PIL_ARGS = 'A',
    PIL_DESIGN = 'B',
    PIL_STATE = 'S',
    PIL_LOG = 'L',
    PIL_READY = 'R',
    PIL_EXIT = 'X',
    PIL_COMMAND = 'C',
    PIL_TELEMETRY = 'T',
    PIL_DONE = 'D'
};

/** PIL_READY: u64 init instructions, u32 stack bytes used so far, u32 sizeof(gss_flight_t),
 *  u32 sizeof(gss_matfun_work_t) (little-endian). */
#define PIL_READY_BYTES 20U
/** PIL_DONE: u32 action (gss_node_action_t), u32 instructions of the message's handling
 *  (decode, CRC, flight step, telemetry), u32 stack bytes used so far. */
#define PIL_DONE_BYTES 12U

/** Write the frame of `type` with n payload bytes into out (n + PIL_FRAME_OVERHEAD bytes).
 *  @return the frame's length, 0 when n > PIL_FRAME_MAX. */
size_t pil_frame_encode(uint8_t type, const uint8_t *payload, size_t n, uint8_t *out);

/** A receiver's state: feed it bytes one at a time. */
typedef struct {
    uint8_t buf[PIL_FRAME_MAX + PIL_FRAME_OVERHEAD];
    size_t have;
    uint32_t dropped; /**< frames dropped (bad CRC, too long) */
} pil_rx_t;

/** Feed one byte. @return 1 when a whole valid frame ends with it: its type in *type, its
 *  payload at *payload (inside rx, valid until the next call) and its length in *n. */
int pil_rx_byte(pil_rx_t *rx, uint8_t byte, uint8_t *type, const uint8_t **payload, size_t *n);

/** Little-endian helpers. */
void pil_put_u32(uint8_t *p, uint32_t v);
uint32_t pil_get_u32(const uint8_t *p);

#endif
