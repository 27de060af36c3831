/**
 * @file gss_types.h
 * @brief Fixed-size vector and matrix types and the status codes shared by every
 *        fsw/ module of the GEO station-keeping (GSS) flight software.
 *
 * Memory model: every type here is a plain struct of fixed-size arrays. The caller
 * owns all storage (stack, static or a larger caller-owned struct); no fsw/ function
 * allocates. Wrapping arrays in structs lets `const` pointers be passed without the
 * C99 array-qualifier pitfalls and lets results be copied by assignment.
 *
 * Units used throughout fsw/: kilometres, seconds, km/s, km/s^2, radians unless a
 * name says `_deg`. Frame: Greenwich (Earth-fixed, rotating about +z), unless stated.
 */
#ifndef GSS_TYPES_H
#define GSS_TYPES_H

#include <stddef.h>

/** 3-vector. */
typedef struct {
    double v[3];
} gss_vec3_t;

/** 6-vector, the state layout Z = (X, V): 3 positions then 3 velocities. */
typedef struct {
    double v[6];
} gss_vec6_t;

/** 3x3 matrix, row-major: m[row][col]. */
typedef struct {
    double m[3][3];
} gss_mat3_t;

/** 6x6 matrix, row-major: m[row][col]. */
typedef struct {
    double m[6][6];
} gss_mat6_t;

/** 3x6 matrix (feedback gain K, U = K Z), row-major. */
typedef struct {
    double m[3][6];
} gss_mat36_t;

/**
 * Status codes. Every fsw/ function that can fail returns one of these; a function
 * returning void cannot fail by contract. Outputs are left unchanged or zeroed on
 * failure (each function documents which), and never hold NaN on GSS_OK.
 */
typedef enum {
    GSS_OK = 0,            /**< success */
    GSS_EBADARG = 1,       /**< NULL pointer, size out of range, or uninitialized state */
    GSS_ENONFINITE = 2,    /**< an input (or an intermediate result) is NaN or infinite */
    GSS_ESINGULAR = 3,     /**< a linear system is singular to working precision */
    GSS_ENOTPD = 4,        /**< a matrix that must be symmetric positive definite is not */
    GSS_ENOCONV = 5,       /**< an iteration hit its fixed bound without converging */
    GSS_EUNSTABLE = 6,     /**< closed loop not stable (continuous Hurwitz or sampled rho < 1) */
    GSS_ETIME = 7,         /**< a cycle's step or time does not advance consistently */
    GSS_ESTALE = 8,        /**< a navigation fix older than allowed, or from the future */
    GSS_ERANGE = 9,        /**< a deviation outside the validity region of the linear model */
    GSS_ECFG_LAMBDA = 10,  /**< station longitude not finite or |lambda| > 180 deg */
    GSS_ECFG_S = 11,       /**< a kinematic gain s_ii not finite or <= 0 */
    GSS_ECFG_TAU = 12,     /**< dynamic time constant tau not finite or <= 0 */
    GSS_ECFG_ALPHA = 13,   /**< alpha not finite or outside [GSS_ALPHA_MIN, GSS_ALPHA_MAX] */
    GSS_ECFG_PERIOD = 14,  /**< control period T not finite or <= 0 */
    GSS_ECFG_Q = 15,       /**< disturbance bound q not finite or <= 0 */
    GSS_ECFG_UMAX = 16,    /**< thrust acceleration limit not finite or <= 0 */
    GSS_ECFG_NAV = 17,     /**< a navigation error bound not finite or <= 0 */
    GSS_ECFG_REGION = 18,  /**< validity region not finite, <= 0, or its one-period reach
                                not below r_S / 2 */
    GSS_ECFG_FIX_AGE = 19, /**< oldest usable fix age not finite, < 0 or above one period */
    GSS_ECFG_CYCLES = 20,  /**< a cycle count (propagated cycles, SAFE exit) out of range */
    GSS_ECFG_BOX = 21,     /**< a box-keeping or onboard-model field out of range (gss_sk.h) */
    GSS_EDESIGN = 22,      /**< a design blob that is not one this library wrote: size, magic,
                                version, CRC or a value out of range (gss_flight_design_load) */
    GSS_EINCONSISTENT = 23 /**< a navigation fix outside the set the flight claimed, grown by the
                                fix's own error set: an assumption of the bound is false */
} gss_status_t;

/** One more than the largest status value (size of per-status counters). */
#define GSS_STATUS_COUNT 24U

/**
 * Short, stable, lower-case name of a status code ("ok", "bad_argument", ...).
 * Returns "unknown" for a value outside the enum. Never NULL.
 */
const char *gss_status_name(gss_status_t status);

#endif /* GSS_TYPES_H */
