/* The PIL link's framing; see pil_frame.h. */
#include "pil_frame.h"

#include <string.h>

#include "node_core.h"

void pil_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFU);
    p[1] = (uint8_t)((v >> 8) & 0xFFU);
    p[2] = (uint8_t)((v >> 16) & 0xFFU);
    p[3] = (uint8_t)((v >> 24) & 0xFFU);
}

uint32_t pil_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

size_t pil_frame_encode(uint8_t type, const uint8_t *payload, size_t n, uint8_t *out)
{
    if (n > PIL_FRAME_MAX) {
        return 0U;
    }
    out[0] = (uint8_t)'G';
    out[1] = (uint8_t)'S';
    out[2] = type;
    out[3] = (uint8_t)(n & 0xFFU);
    out[4] = (uint8_t)((n >> 8) & 0xFFU);
    if (n > 0U) {
        memcpy(out + 5, payload, n);
    }
    pil_put_u32(out + 5 + n, gss_crc32(out + 2, n + 3U));
    return n + PIL_FRAME_OVERHEAD;
}

int pil_rx_byte(pil_rx_t *rx, uint8_t byte, uint8_t *type, const uint8_t **payload, size_t *n)
{
    size_t len;
    if ((rx->have == 0U && byte != (uint8_t)'G') || (rx->have == 1U && byte != (uint8_t)'S')) {
        rx->have = (byte == (uint8_t)'G') ? 1U : 0U; /* resynchronise on the next 'G' 'S' */
        return 0;
    }
    rx->buf[rx->have++] = byte;
    if (rx->have < 5U) {
        return 0;
    }
    len = (size_t)rx->buf[3] | ((size_t)rx->buf[4] << 8);
    if (len > PIL_FRAME_MAX) {
        ++rx->dropped;
        rx->have = 0U;
        return 0;
    }
    if (rx->have < len + PIL_FRAME_OVERHEAD) {
        return 0;
    }
    rx->have = 0U;
    if (pil_get_u32(rx->buf + 5 + len) != gss_crc32(rx->buf + 2, len + 3U)) {
        ++rx->dropped;
        return 0;
    }
    *type = rx->buf[2];
    *payload = rx->buf + 5;
    *n = len;
    return 1;
}
