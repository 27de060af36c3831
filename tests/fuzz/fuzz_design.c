/*
 * libFuzzer harness for gss_flight_design_load: the input edits a valid design blob (the
 * paper's, exported once) and the edited blob is loaded. Input: byte 0 bit 0 set means the CRC
 * is recomputed after the edit (the editor who knows the format: every value check behind the
 * CRC is reached); bytes 1-2 the offset of the edit (little-endian, modulo the blob's size); the
 * rest is XOR-ed into the blob from there (wrapping), and byte 0 bit 1 set truncates the blob
 * by byte 3. Invariants: never a crash or a sanitizer report; an unsealed edit of at most four
 * bytes (a burst CRC-32 always detects) that changed the blob is refused; a refused blob leaves the state not ready and its step refused; a loaded one
 * flies a cycle with a finite command.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gss_flight.h"

static void reseal(uint8_t *b, size_t len)
{
    const uint32_t crc = gss_crc32(b, len - 4U);
    size_t i;
    for (i = 0U; i < 4U; ++i) {
        b[len - 4U + i] = (uint8_t)((crc >> (8U * i)) & 0xFFU);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static gss_matfun_work_t work;
    static gss_flight_t flight;
    static uint8_t pristine[GSS_FLIGHT_DESIGN_BYTES];
    static int have_pristine = 0;
    static uint8_t blob[GSS_FLIGHT_DESIGN_BYTES];
    size_t len = GSS_FLIGHT_DESIGN_BYTES;
    size_t offset;
    size_t i;
    gss_status_t st;
    if (!have_pristine) {
        gss_flight_config_t cfg;
        size_t n = 0U;
        gss_flight_config_default(&cfg);
        if (gss_flight_init(&flight, &cfg, &work) != GSS_OK ||
            gss_flight_design_export(&flight, pristine, sizeof pristine, &n) != GSS_OK || n != sizeof pristine) {
            abort();
        }
        have_pristine = 1;
    }
    if (size < 3U) {
        return 0;
    }
    memcpy(blob, pristine, sizeof blob);
    offset = ((size_t)data[1] | ((size_t)data[2] << 8)) % sizeof blob;
    for (i = 3U; i < size; ++i) {
        blob[(offset + i - 3U) % sizeof blob] ^= data[i];
    }
    if ((data[0] & 2U) && size > 3U) {
        len -= (size_t)data[3] % 64U;
    }
    if ((data[0] & 1U) && len == sizeof blob) {
        reseal(blob, len);
    }
    memset(&flight, 0xA5, sizeof flight);
    st = gss_flight_design_load(&flight, blob, len);
    if (!(data[0] & 1U) && size <= 7U && (len != sizeof blob || memcmp(blob, pristine, sizeof blob) != 0) &&
        st == GSS_OK) {
        abort(); /* an edit without a new CRC got through */
    }
    {
        /* five cycles at 1 km from the station: a loaded design leaves SAFE after its good
         * fixes and commands; every command must be finite */
        int k;
        for (k = 0; k < 5; ++k) {
            gss_flight_input_t in;
            gss_flight_output_t out;
            gss_status_t step;
            memset(&in, 0, sizeof in);
            in.step = k;
            if (st == GSS_OK) {
                in.t_s = (double)k * flight.cfg.ctrl.period_s;
                in.fix_t_s = in.t_s;
                in.r_km = flight.ctrl.model.r_station_km;
                in.r_km.v[0] += 1.0;
            }
            in.valid = 1;
            step = gss_flight_step(&flight, &in, &out);
            if (st != GSS_OK && (flight.ready != 0 || step != GSS_EBADARG)) {
                abort(); /* a refused blob must leave nothing to fly */
            }
            for (i = 0U; i < 3U; ++i) {
                if (!isfinite(out.accel_cmd_kmps2.v[i])) {
                    abort();
                }
            }
        }
    }
    return 0;
}
