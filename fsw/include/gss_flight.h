/**
 * @file gss_flight.h
 * @brief The flight step: one control cycle of the station-keeping software — validate the
 *        navigation fix, compute the command (gss_control.h), update the guaranteed bound
 *        (gss_bounds.h) and report both.
 *
 * Time and steps: the caller passes the step counter and the time of each fix (this module
 * never reads a clock). A fix for step k after one for step j < k - 1 means k - j - 1
 * periods were missed: the bound is propagated over all of them (never reset), since the
 * state kept evolving. A fix with a step not after the last one is rejected
 * (GSS_EBADARG) and nothing changes.
 *
 * Bound: at the first valid fix the ellipsoid starts from the navigation-error set around the
 * measured deviation (gss_ellipsoid_init_nav); afterwards it is predicted once per period and
 * is a guaranteed bound on the true state while |f| <= q held. With a navigation error the
 * command K (Z + e) differs from K Z by K e, an acceleration held over the period: it is
 * added to the disturbance bound, q_eff = q + ||K_x||_F e_pos + ||K_v||_F e_vel.
 *
 * Units: km, s, km/s, km/s^2; Greenwich frame. Memory: gss_flight_t is caller-owned
 * (~8 KiB); init needs a gss_matfun_work_t; gss_flight_step needs nothing else.
 */
#ifndef GSS_FLIGHT_H
#define GSS_FLIGHT_H

#include "gss_bounds.h"

/** Flight modes (issue-level extensions add DEGRADED and SAFE). */
typedef enum {
    GSS_MODE_NOMINAL = 0
} gss_mode_t;

/** Configuration of the flight software. */
typedef struct {
    gss_ctrl_config_t ctrl;       /**< control law and disturbance bound */
    gss_bound_config_t bound;     /**< onboard bound rule */
    double nav_pos_err_km;        /**< bound on the navigation position error, km, > 0 */
    double nav_vel_err_kmps;      /**< bound on the navigation velocity error, km/s, > 0 */
} gss_flight_config_t;

/** Paper's scenario (gss_ctrl_config_default), default bound rule, 1 m / 1 mm/s navigation. */
void gss_flight_config_default(gss_flight_config_t *cfg);

/** Flight state (caller-owned). */
typedef struct {
    gss_flight_config_t cfg;
    gss_ctrl_t ctrl;              /**< the designed law (q replaced by q_eff) */
    gss_bound_design_t design;
    gss_ellipsoid_t bound;
    gss_mat6_t lyap_p;            /**< P of A_C^T P + P A_C = -I, for the Lyapunov value */
    double q_eff_kmps2;
    long long last_step;          /**< step of the last accepted fix, -1 before the first */
    unsigned long steps;          /**< fixes processed */
    unsigned long saturated_steps;
    unsigned long gaps;           /**< missed periods propagated over */
    unsigned long invalid_fixes;  /**< fixes flagged invalid or not finite */
    int ready;
} gss_flight_t;

/** Longest gap propagated step by step; a longer one restarts the bound from the fix. */
#define GSS_FLIGHT_MAX_GAP 100000LL

/** Everything one step reports. */
typedef struct {
    gss_vec3_t accel_cmd_kmps2;   /**< command for the coming period (zero on failure) */
    int saturated;                /**< thrust limit applied */
    gss_mode_t mode;
    gss_status_t status;          /**< status of this step */
    gss_bound_outputs_t bounds;   /**< current guaranteed bounds (valid when bound_valid) */
    int bound_valid;
    double lyapunov_value;        /**< Z^T P Z of the measured deviation */
} gss_flight_output_t;

/**
 * Design everything (controller, bound limits, Lyapunov P).
 * @return GSS_OK; configuration and design statuses of gss_ctrl_init / gss_bound_design;
 *         GSS_EBADARG for navigation errors not > 0.
 */
gss_status_t gss_flight_init(gss_flight_t *f, const gss_flight_config_t *cfg, gss_matfun_work_t *work);

/** Steady-state guaranteed box of the single ellipsoid and of the tight family (half-widths). */
gss_status_t gss_flight_box(const gss_flight_t *f, double box[GSS_BOUND_OUTPUTS],
                            double box_tight[GSS_BOUND_OUTPUTS]);

/**
 * One control cycle for the fix (step, r, v) at time t_s.
 * valid = 0 or a non-finite fix: zero command, GSS_ENONFINITE (counted), bound untouched.
 * @return the step's status (also in out->status); the command is always finite.
 */
gss_status_t gss_flight_step(gss_flight_t *f, long long step, double t_s, const gss_vec3_t *r_km,
                             const gss_vec3_t *v_kmps, int valid, gss_flight_output_t *out);

#endif /* GSS_FLIGHT_H */
