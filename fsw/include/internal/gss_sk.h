/**
 * @file gss_sk.h
 * @brief Box keeping: a reference satellite flown onboard in the onboard model (gss_orbit.h)
 *        by a fuel-economic plan, which the real satellite tracks with the law of eq. (22).
 *
 * The reference starts at a fix and is integrated every period (RK4, gss_orbit_rk4) under the
 * plan's command held over the period. The plan spends propellant on the secular drift only;
 * the periodic motion the perturbations cause is left alone as long as it stays in the box:
 *
 *  - Synchronous elements of the reference from its state about the station point r_S (the
 *    field's radial equilibrium, gss_orbit_station_radius), in cylindrical coordinates
 *    (radius rho, longitude lambda, height z) and Hill's linear theory (Clohessy-Wiltshire,
 *    n = eps), with u = theta(t) + lambda the right ascension:
 *      drift       D   = -3 (lambda' + 2 eps (rho - r_S) / r_S)                 rad/s
 *      mean lon.   L   = lambda - lambda_S - 2 rho' / (eps r_S)                 rad
 *      ecc. vector e   = R(u) (-(rho - r_S - xbar) / r_S, -rho' / (eps r_S)),
 *                  xbar = 2 (r_S lambda' + 2 eps (rho - r_S)) / eps
 *      inc. vector i   = (sin u z'/(eps r) - cos u z/r, -(cos u z'/(eps r) + sin u z/r))
 *    Gauss's equations for a near-circular, near-equatorial orbit of speed V = eps r_S then give
 *    what an acceleration a held for dt does: tangential (east) dD = -3 a dt / r_S and
 *    de = (2 a dt / V)(cos u, sin u); normal (north) di = (a dt / V)(sin u, -cos u).
 *  - North-south: once per half day, an arc of normal thrust centred on the node where di is
 *    opposite to i, as long as it takes to null i (impulsive efficiency sin(th)/th of the
 *    arc's half-angle th: 0.9996 for the ~24 min a day needs at 1e-7 km/s^2).
 *  - East-west: the mean longitude is kept in +-lon_window by the classical parabolic drift
 *    cycle under the longitude acceleration A: when L would leave the window within a day, an
 *    arc of tangential thrust sets the drift to the one whose parabola turns at the other edge;
 *    the arc is centred where its de points at the eccentricity target (free eccentricity
 *    control). The target is the sun-pointing perigee circle e* = ecc_radius (cos a_sun,
 *    sin a_sun); when |e - e*| > ecc_tolerance, a pair of opposite tangential arcs half a day
 *    apart moves e without changing the drift.
 *  - Arcs are committed (latched) when planned and fly on the periods they overlap, as the
 *    overlap fraction of the thrust (the ZOH command of that period); the sum is limited to
 *    plan_umax = plan_fraction * umax, which leaves the rest of umax to the tracking law.
 * The plan is a function of the reference's state and time only (never of a fix), so the error
 * between the true state and the reference obeys the linear closed loop of eq. (22) driven by
 * the model's residual: the guarantee of the paper's law carries over (gss_flight.h).
 *
 * Units: km, s, km/s, km/s^2, rad unless _deg. State: gss_sk_t, caller-owned (in gss_flight_t);
 * its configuration is not copied into it: every call that needs it takes it (cfg, the one
 * gss_sk_init validated: gss_flight_t's cfg.sk).
 */
#ifndef GSS_SK_H
#define GSS_SK_H

#include "gss_orbit.h"

/** Synchronous elements of a state (see the file comment). */
typedef struct {
    double drift_radps;  /**< D, rad/s */
    double mean_lon_rad; /**< L, rad, relative to the station */
    double ecc[2];       /**< eccentricity vector */
    double inc[2];       /**< inclination vector, rad */
    double lon_rad;      /**< osculating longitude relative to the station, rad */
    double u_rad;        /**< right ascension, rad, in [-pi, pi] */
} gss_sk_elements_t;

/** Defaults: GSS_LAW_PAPER, the default onboard model at the epoch, box +-0.05 deg,
 *  plan_fraction 0.9, ecc_radius 2.6e-4, ecc_tolerance 3e-5, lon_window 0.006 deg,
 *  no inclination deadband, the field's longitude acceleration. */
void gss_sk_config_default(gss_sk_config_t *cfg, double jd0_tt, double theta0_rad);

/** Check a box-keeping configuration: every field's range, and the plan's footprint inside the
 *  box (2 ecc_radius in degrees + lon_window + 0.006 <= box_lon; incl_max <= box_lat: the
 *  defaults need a box of at least 0.042 x 0.045 deg). @return GSS_OK, GSS_ECFG_BOX, GSS_EBADARG. */
gss_status_t gss_sk_config_validate(const gss_sk_config_t *cfg);

/**
 * Validate cfg and ctrl (the law's station lambda_deg and thrust limit umax_kmps2: gss_ctrl_config_validate);
 * the station radius of the onboard field at lambda_deg; the longitude
 * acceleration (from the field's east acceleration at the station, -3 a_E / r_S, unless
 * given); plan_umax. The reference is not flying until gss_sk_start.
 * @return GSS_OK; GSS_ECFG_BOX; gss_ctrl_config_validate's codes (GSS_ECFG_LAMBDA, GSS_ECFG_S,
 *         GSS_ECFG_TAU, GSS_ECFG_ALPHA, GSS_ECFG_PERIOD, GSS_ECFG_UMAX); GSS_ENOCONV; GSS_EBADARG.
 */
gss_status_t gss_sk_init(gss_sk_t *sk, const gss_sk_config_t *cfg, const gss_ctrl_config_t *ctrl);

/** Stop the reference and clear its plan and arcs (what gss_sk_init leaves: not flying). */
void gss_sk_reset(gss_sk_t *sk);

/** Start the reference at (r, v) (Greenwich, km, km/s) at t_s; no arcs, no plan. */
void gss_sk_start(gss_sk_t *sk, const gss_sk_config_t *cfg, double t_s, const gss_vec3_t *r_km,
                  const gss_vec3_t *v_kmps);

/** The plan's command over [ref_t_s, ref_t_s + period_s] (sets sk->plan_kmps2, Greenwich). */
void gss_sk_plan(gss_sk_t *sk, const gss_sk_config_t *cfg, double period_s);

/** Fly the reference to t_s under the held plan in n equal RK4 steps (n >= 1). */
void gss_sk_advance(gss_sk_t *sk, const gss_sk_config_t *cfg, double t_s, unsigned long n);

/** Synchronous elements of a Greenwich state at t_s about the plan's station. */
void gss_sk_elements(const gss_sk_t *sk, const gss_sk_config_t *cfg, double t_s, const gss_vec6_t *y,
                     gss_sk_elements_t *el);

#endif /* GSS_SK_H */
