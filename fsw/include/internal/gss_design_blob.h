/**
 * @file gss_design_blob.h
 * @brief The design blob's bytes (gss_flight.h, "Design on the ground"): the header, one walk over
 *        the design's fields that both writes and reads them, the CRC, and the design's own
 *        invariants checked at load.
 *
 * gss_flight_design_export and gss_flight_design_load (gss_flight.c) are the orchestration: this
 * module never designs, derives or starts anything. Adding a field to the design: one line in
 * the walk (codec_design in the source), GSS_FLIGHT_DESIGN_BYTES and GSS_FLIGHT_DESIGN_FORMAT in
 * gss_flight.h, and the blob test's layout (tests/unit/test_design_blob.c).
 */
#ifndef GSS_DESIGN_BLOB_H
#define GSS_DESIGN_BLOB_H

#include "gss_flight.h"

/** Write f's design into blob[0 .. GSS_FLIGHT_DESIGN_BYTES): header, payload, CRC. f is only
 *  read. @return GSS_OK; GSS_EBADARG when the walk and GSS_FLIGHT_DESIGN_BYTES disagree or a
 *  count is not one init leaves (internal: a unit test checks). */
gss_status_t gss_blob_write(const gss_flight_t *f, uint8_t *blob);

/** Check blob's size, magic, format and library versions and CRC, then read its payload into f
 *  (every number finite, every count, flag and enum in range; the copies init keeps of the
 *  configuration set from it). Nothing derived, nothing started. @return GSS_OK, GSS_EDESIGN. */
gss_status_t gss_blob_read(gss_flight_t *f, const uint8_t *blob, size_t len);

/** The design's own invariants, beyond its configuration's ranges, once the cheap terms are
 *  derived again: ready flags, rho(Phi) < 1, the bound design made for this configuration and
 *  for the q_eff derived from it, the fix-age term present exactly when ages are allowed.
 *  @return 1 when they hold. */
int gss_blob_consistent(const gss_flight_t *f);

#endif /* GSS_DESIGN_BLOB_H */
