/*
 * The SIL plant's compiled core: the true, perturbed motion of the satellite in the Greenwich
 * frame and its integration over one control period. Not flight software: it uses libm and
 * SUNDIALS (ARKODE's explicit Runge-Kutta stepper) and allocates its own state.
 *
 *   r'' = g(r) - 2 w x r' - w x (w x r) + a_sun + a_moon + a_srp + u,   w = (0, 0, eps)
 *
 * Every force is evaluated at every integrator stage (docs/sil.md, "The plant"):
 *   g       Earth gravity to degree and order <= 4 (unnormalized C, S; Cunningham's V/W
 *           recursion, Montenbruck & Gill, Satellite Orbits, 2000, sec. 3.2.4-3.2.5)
 *   a_sun, a_moon   third bodies, mu ((r_b - r)/|r_b - r|^3 - r_b/|r_b|^3), the bodies from
 *           either the analytic series (M&G sec. 3.3.2; mean equator and equinox of date) or
 *           JPL Chebyshev segments (DE421 through skyfield's file; ICRF, rotated by a fixed
 *           matrix into the mean equator of the epoch), then rotated by theta(t) = theta0 + eps t
 *   a_srp   cannonball, -k nu (r_sun - r)/|r_sun - r|^3 with k = P C_R (A/m) AU^2 and the
 *           conical shadow function nu in [0, 1] (M&G sec. 3.4.2)
 * Units: km, s, km/s, km/s^2; t in seconds since the scenario's epoch.
 */
#ifndef GSS_PLANT_H
#define GSS_PLANT_H

#include <stdint.h>

typedef struct gss_plant gss_plant_t;

/* Return codes. */
enum { GSS_PLANT_OK = 0, GSS_PLANT_EARG = 1, GSS_PLANT_ESOLVER = 2, GSS_PLANT_ERANGE = 3 };

/* Ephemeris segments (JPL SPK type 2 Chebyshev, positions only). */
enum {
    GSS_PLANT_SEG_SUN_SSB = 0,   /* Sun w.r.t. the solar-system barycentre */
    GSS_PLANT_SEG_EMB_SSB = 1,   /* Earth-Moon barycentre w.r.t. the SSB */
    GSS_PLANT_SEG_EARTH_EMB = 2, /* Earth w.r.t. the EMB */
    GSS_PLANT_SEG_MOON_EMB = 3,  /* Moon w.r.t. the EMB */
    GSS_PLANT_SEG_COUNT = 4
};

gss_plant_t *gss_plant_new(void);
void gss_plant_free(gss_plant_t *p);

/* Gravity: gm km^3/s^2, reference radius km, degree n_max <= 4, and the unnormalized
 * coefficients c[n][m], s[n][m] as row-major 5x5 arrays (c[0][0] = 1 for the central term). */
int gss_plant_set_gravity(gss_plant_t *p, double gm_km3ps2, double radius_km, int n_max, const double *c25,
                          const double *s25);

/* The frame: rotation rate eps rad/s, Greenwich angle theta0 rad at t = 0. */
int gss_plant_set_frame(gss_plant_t *p, double eps_radps, double theta0_rad);

/* Third bodies and SRP: which are on, their GM, the SRP constant k = 1e-3 P C_R (A/m) AU^2
 * (km^3/s^2 for P in N/m^2, A/m in m^2/kg, AU in km: the pressure at 1 AU scaled by (AU/d)^2),
 * and the Sun's and the Earth's radii for the conical shadow. */
int gss_plant_set_bodies(gss_plant_t *p, int sun, int moon, int srp, double gm_sun_km3ps2, double gm_moon_km3ps2,
                         double srp_k_km3ps2, double r_sun_km, double r_earth_km);

/* The analytic series at t: JD(TT) = jd0_tt + t / 86400. */
int gss_plant_use_analytic(gss_plant_t *p, double jd0_tt);

/* Chebyshev segments: for segment `which`, n_int intervals of len_days each from init_jd
 * (TDB), each with 3 x n_coef coefficients (T_0 first), km, row-major [n_int][3][n_coef]; the
 * array stays caller-owned and must outlive the plant. JD(TDB) = jd0_tdb + t / 86400, and
 * m_icrf_to_mod (row-major 3x3) takes ICRF to the mean equator of the epoch. */
int gss_plant_use_chebyshev(gss_plant_t *p, double jd0_tdb, const double *m_icrf_to_mod);
int gss_plant_set_segment(gss_plant_t *p, int which, int n_int, int n_coef, double init_jd, double len_days,
                          const double *coef);

/* The linear model the flight software assumes (for the disturbance f): station r_s, A~, A_
 * (row-major 3x3). */
int gss_plant_set_linear(gss_plant_t *p, const double *r_station_km, const double *a_tilde, const double *a_under);

/* Relative tolerance and the six absolute ones of the integrator's error control. */
int gss_plant_set_tolerances(gss_plant_t *p, double rtol, const double *atol6);

/* Integrate y = (r, v) from t0_s over dt_s with the acceleration u held (zero-order hold). */
int gss_plant_step(gss_plant_t *p, double t0_s, double dt_s, double *y6, const double *u3);

/* At (t, y) with command u: the total acceleration a and the disturbance the linear model does
 * not know, f = a - (A~ (r - r_s) + A_ v + u). Either output may be NULL. */
int gss_plant_accel(gss_plant_t *p, double t_s, const double *y6, const double *u3, double *a3, double *f3);

/* The Sun and the Moon in the Greenwich frame at t (km) and the shadow function there. */
int gss_plant_bodies(gss_plant_t *p, double t_s, const double *r3, double *sun3, double *moon3, double *nu);

/* Right-hand-side evaluations so far. */
int64_t gss_plant_evaluations(const gss_plant_t *p);

#endif
