/**
 * @file gss_version.h
 * @brief Version of the flight software library and of its public API.
 *
 * Semantic versioning (https://semver.org): MAJOR changes when the public API (gss_flight.h,
 * gss_types.h, gss_design_types.h, this header) changes incompatibly, MINOR when it grows
 * compatibly, PATCH for fixes that keep it. The history is CHANGELOG.md. The internal headers
 * (fsw/include/internal/) carry no compatibility promise.
 */
#ifndef GSS_VERSION_H
#define GSS_VERSION_H

/* cppcheck-suppress misra-c2012-2.5 ; D3 public API for the integrator */
#define GSS_VERSION_MAJOR 1
/* cppcheck-suppress misra-c2012-2.5 ; D3 public API for the integrator */
#define GSS_VERSION_MINOR 0
/* cppcheck-suppress misra-c2012-2.5 ; D3 public API for the integrator */
#define GSS_VERSION_PATCH 0
/** The version as text, "MAJOR.MINOR.PATCH". */
#define GSS_VERSION_STRING "1.0.0"
/** One integer that orders versions: MAJOR * 10000 + MINOR * 100 + PATCH. */
/* cppcheck-suppress misra-c2012-2.5 ; D3 public API for the integrator */
#define GSS_VERSION_NUMBER ((GSS_VERSION_MAJOR * 10000) + (GSS_VERSION_MINOR * 100) + GSS_VERSION_PATCH)

/**
 * Version of the library linked in, as GSS_VERSION_STRING was when it was built (compare with
 * the header's to catch a mismatched build). Never NULL.
 */
const char *gss_version(void);

#endif /* GSS_VERSION_H */
