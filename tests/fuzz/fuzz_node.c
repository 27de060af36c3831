/*
 * libFuzzer harness for the flight node's decode-and-step path (node/node_core.h).
 *
 * An input is a sequence of messages fed to one freshly designed node, each as
 *   [kind byte][length byte][length bytes]
 * kind even: the bytes go to the node as received (decoder, CRC check);
 * kind odd: they fill the fields of a state_t (step, times, r, v, valid), which is encoded
 * with a correct CRC, so the flight step itself sees arbitrary, CRC-valid states (NaN,
 * infinities, huge values, steps and times out of order).
 * Every command the node produces must be finite and within the thrust limit.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "node_core.h"

static gss_node_core_t pristine;
static gss_node_core_t node;
static gss_matfun_work_t work;
static int designed = 0;

static void take(const uint8_t **p, size_t *left, void *out, size_t n)
{
    memset(out, 0, n);
    if (*left < n) {
        n = *left;
    }
    memcpy(out, *p, n);
    *p += n;
    *left -= n;
}

static size_t encode_valid(const uint8_t *bytes, size_t len, uint8_t *buf, size_t cap)
{
    gss_state_t s;
    const uint8_t *p = bytes;
    size_t left = len;
    uint8_t valid = 0;
    int n;
    uint32_t crc;
    memset(&s, 0, sizeof s);
    take(&p, &left, &s.step, sizeof s.step);
    take(&p, &left, &s.t_s, sizeof s.t_s);
    take(&p, &left, &s.fix_t_s, sizeof s.fix_t_s);
    take(&p, &left, s.r_km, sizeof s.r_km);
    take(&p, &left, s.v_kmps, sizeof s.v_kmps);
    take(&p, &left, &valid, 1);
    s.valid = (int8_t)(valid & 1U);
    s.crc = 0;
    n = gss_state_t_encode(buf, 0, (int)cap, &s);
    if (n < 4) {
        return 0;
    }
    crc = gss_crc32(buf, (size_t)n - 4U);
    s.crc = (int32_t)crc;
    return (size_t)gss_state_t_encode(buf, 0, (int)cap, &s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    size_t pos = 0;
    if (!designed) {
        gss_flight_config_t cfg;
        gss_flight_config_default(&cfg);
        if (gss_node_core_init(&pristine, &cfg, &work, 0) != GSS_OK) {
            abort();
        }
        designed = 1;
    }
    node = pristine;
    while (pos + 2U <= size) {
        const uint8_t kind = data[pos];
        size_t len = data[pos + 1U];
        uint8_t buf[GSS_NODE_MAX_MESSAGE];
        gss_command_t cmd;
        gss_telemetry_t tel;
        gss_node_action_t act;
        pos += 2U;
        if (len > size - pos) {
            len = size - pos;
        }
        if ((kind & 1U) != 0U) {
            const size_t n = encode_valid(data + pos, len, buf, sizeof buf);
            act = gss_node_handle_state(&node, buf, n, &cmd, &tel);
        } else {
            act = gss_node_handle_state(&node, data + pos, len, &cmd, &tel);
        }
        pos += len;
        if (act != GSS_NODE_IGNORED) {
            int k;
            double norm2 = 0.0;
            for (k = 0; k < 3; ++k) {
                if (!isfinite(cmd.accel_kmps2[k])) {
                    abort(); /* a non-finite command must never leave the node */
                }
                norm2 += cmd.accel_kmps2[k] * cmd.accel_kmps2[k];
            }
            if (sqrt(norm2) > node.flight.cfg.ctrl.umax_kmps2 * (1.0 + 1e-12)) {
                abort(); /* nor one above the thrust limit */
            }
        }
    }
    return 0;
}
