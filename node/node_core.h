/*
 * The flight node's message handling without LCM I/O: decode a state message, check its
 * CRC, run the flight step and fill the command and telemetry to publish. gss_node.c wires it
 * to LCM; the fuzz harness (tests/fuzz) calls it directly with arbitrary bytes.
 *
 * Integrity: state_t ends with crc, the CRC-32 (IEEE 802.3 polynomial, reflected, as zlib's
 * crc32) of every encoded byte before it (fingerprint included). LCM encodes the int32 last,
 * big-endian, so those are the message's final four bytes. A message that fails to decode is
 * counted as malformed, one whose CRC does not match as corrupt; neither reaches the flight
 * step. A state with the step of the last one is a duplicate: the cached command is sent again
 * (the plant may resend after a loss); an older step is stale and ignored.
 */
#ifndef GSS_NODE_CORE_H
#define GSS_NODE_CORE_H

#include <stddef.h>
#include <stdint.h>

#include "gss_flight.h"
#include "gss/gss_command_t.h"
#include "gss/gss_state_t.h"
#include "gss/gss_telemetry_t.h"

/** Largest state message accepted (the encoded state_t is 93 bytes). */
#define GSS_NODE_MAX_MESSAGE 1024U

typedef struct {
    gss_flight_t flight;
    gss_command_t last_command;
    int have_command;
    long long last_step;
    int32_t malformed;
    int32_t corrupt;
    int32_t duplicates;
    int32_t stale;
    double box[GSS_BOUND_OUTPUTS];
    double box_tight[GSS_BOUND_OUTPUTS];
    int zero_thrust;
} gss_node_core_t;

/** What to do with a message. */
typedef enum {
    GSS_NODE_IGNORED = 0, /**< malformed, corrupt or stale: counted, nothing to send */
    GSS_NODE_STEPPED = 1, /**< a new step ran: send *cmd and *tel */
    GSS_NODE_REPEAT = 2   /**< duplicate: send *cmd (the cached command) again */
} gss_node_action_t;

/* CRC-32: gss_crc32 of the flight software (gss_flight.h), which checks design blobs with it. */

/** Design the flight software into n. @return the gss_flight_init status, else gss_flight_check_fit's
 *  (a design whose steady set leaves its validity region is not flown). */
gss_status_t gss_node_core_init(gss_node_core_t *n, const gss_flight_config_t *cfg, gss_matfun_work_t *work,
                                int zero_thrust);

/** Load a design made on the ground (gss-design --export-design) into n instead.
 *  @return the gss_flight_design_load status, else gss_flight_check_fit's. */
gss_status_t gss_node_core_load(gss_node_core_t *n, const uint8_t *blob, size_t len, int zero_thrust);

/** Handle one received state message (data, len); fills cmd and tel as the action says. */
gss_node_action_t gss_node_handle_state(gss_node_core_t *n, const uint8_t *data, size_t len, gss_command_t *cmd,
                                        gss_telemetry_t *tel);

#endif
