/**
 * @file gss_orbit.h
 * @brief The onboard orbit model: the accelerations the flight software predicts, and the
 *        fixed-step integration of a reference satellite in them (box keeping, gss_sk.h).
 *
 * Motion in the Greenwich frame (the plant's equation, sil/plant/gss_plant.h, with the onboard
 * models), w = (0, 0, eps):
 *   r'' = g(r) - 2 w x r' - w x (w x r) + a_sun + a_moon + a_srp + u
 *   g       Earth's field to degree = order <= 4 with unnormalized C_nm, S_nm (Cunningham's V/W
 *           recursion, Montenbruck & Gill, Satellite Orbits, 2000, sec. 3.2.4-3.2.5, eq. 3.33);
 *   a_sun, a_moon   third bodies mu_b ((r_b - r)/|r_b - r|^3 - r_b/|r_b|^3) with the low-precision
 *           analytic series of M&G sec. 3.3.2 (Sun ~0.1 deg, Moon a few arcmin; mean equator and
 *           equinox of date, general precession 1.3972 deg per century), rotated into the
 *           Greenwich frame by theta(t) = theta0 + eps t;
 *   a_srp   cannonball -k nu (r_sun - r)/|r_sun - r|^3, k = 1e-3 P C_R (A/m) AU^2, with the
 *           conical shadow function nu in [0, 1] (M&G sec. 3.4.2, eqs. 3.85-3.87).
 * The model's error against the plant (DE421, the same field) is measured by
 * tools/onboard_model.py and bounds the residual q_res (docs/economy.md).
 *
 * Freestanding: the trigonometry is gss_sincos_deg and gss_atan2 (gss_linalg.h); no libm.
 * Units: km, s, km/s, km/s^2; t in seconds since the epoch jd0_tt.
 */
#ifndef GSS_ORBIT_H
#define GSS_ORBIT_H

#include "gss_linalg.h"

/** EGM96 GM and reference radius (Lemoine et al., NASA/TP-1998-206861). */
#define GSS_EGM96_GM_KM3PS2 398600.4415
#define GSS_EGM96_RADIUS_KM 6378.1363
/** Sun and Moon GM (DE405), km^3/s^2. */
#define GSS_GM_SUN_KM3PS2 1.32712440018e11
#define GSS_GM_MOON_KM3PS2 4902.800066
/** Astronomical unit (IAU 2012), km; the Sun's radius for the shadow (M&G 3.4.2), km;
 *  the solar radiation pressure at 1 AU (M&G 3.4), N/m^2. */
#define GSS_AU_KM 149597870.7
#define GSS_R_SUN_KM 696000.0
#define GSS_P_SUN_NPM2 4.56e-6

/**
 * Defaults: EGM96 to degree and order 4, Sun, Moon, and SRP for C_R = 1.3, A/m = 0.02 m^2/kg;
 * eps = GSS_EARTH_RATE_RADPS; the epoch's Julian date (TT) and Greenwich angle from the caller.
 */
void gss_orbit_model_default(gss_orbit_model_t *m, double jd0_tt, double theta0_rad);

/** SRP constant k of the header for C_R and A/m (m^2/kg), km^3/s^2. */
double gss_orbit_srp_k(double cr, double area_to_mass_m2pkg);

/**
 * Check a model: finite, GM and radius > 0, degree <= 4, C_00 = 1, rate > 0, k >= 0,
 * jd0_tt within 1900-2100 (the series' range).
 * @return GSS_OK; GSS_ECFG_BOX; GSS_EBADARG on NULL.
 */
gss_status_t gss_orbit_model_validate(const gss_orbit_model_t *m);

/** Sun and Moon, geocentric, Greenwich frame, km, at t (s since the epoch). */
void gss_orbit_bodies(const gss_orbit_model_t *m, double t_s, double sun_km[3], double moon_km[3]);

/** The same in the series' frame (mean equator and equinox of date, ~inertial), km. */
void gss_orbit_bodies_inertial(const gss_orbit_model_t *m, double t_s, double sun_km[3], double moon_km[3]);

/** The conical shadow function nu (1 sunlit, 0 umbra) at r for the Sun at sun_km. */
double gss_orbit_shadow(const double r_km[3], const double sun_km[3]);

/**
 * Total acceleration r'' of the header at (t, y = (r, v)) with the command u (NULL = 0);
 * pert_kmps2 (may be NULL) receives the part without the central term and the frame terms.
 */
void gss_orbit_accel(const gss_orbit_model_t *m, double t_s, const gss_vec6_t *y, const gss_vec3_t *u_kmps2,
                     gss_vec3_t *accel_kmps2, gss_vec3_t *pert_kmps2);

/**
 * One classical Runge-Kutta (RK4) step of length dt_s from (t_s, y) with u held; the Sun and
 * the Moon are evaluated at t, t + dt/2 and t + dt. Its local error at GEO with dt = 60 s is
 * ~4e-12 km (tests/python/test_onboard.py measures it against an adaptive integration).
 */
void gss_orbit_rk4(const gss_orbit_model_t *m, double t_s, double dt_s, gss_vec6_t *y, const gss_vec3_t *u_kmps2);

/**
 * The radius at longitude lambda_deg (latitude 0) where the field's radial acceleration and
 * the centrifugal one balance: the station radius of this field (central + J2 alone: ~0.52 km
 * above (mu/eps^2)^(1/3)). Newton's iteration from (gm/eps^2)^(1/3), at most 50 steps.
 * @return GSS_OK; GSS_ENOCONV; GSS_EBADARG on NULL; GSS_ECFG_LAMBDA.
 */
gss_status_t gss_orbit_station_radius(const gss_orbit_model_t *m, double lambda_deg, double *r_km);

#endif /* GSS_ORBIT_H */
