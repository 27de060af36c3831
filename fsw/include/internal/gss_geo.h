/**
 * @file gss_geo.h
 * @brief GEO point-mass model in the Greenwich frame and its linearization at a station
 *        point (seed 000, eqs. 1-7).
 *
 * Frame: Greenwich (Earth-fixed), origin at Earth's centre, +z along the rotation axis
 * (north), +x in the Greenwich meridian plane. Units: km, s, km/s, km/s^2.
 *
 * Nonlinear motion (eq. 5), omega = (0, 0, eps):
 *   r'' + 2 [omega x] r' + [omega x]^2 r = -mu r / |r|^3 + u
 * i.e.  x'' = 2 eps y' + eps^2 x - mu x/rho^3 + u_x
 *       y'' = -2 eps x' + eps^2 y - mu y/rho^3 + u_y
 *       z'' = -mu z/rho^3 + u_z
 *
 * Station point: r_S = r_S (cos lambda_S, sin lambda_S, 0) with r_S = (mu/eps^2)^(1/3), the
 * radius at which eq. (5) has an equilibrium (the paper rounds it to 42164 km; with the
 * constants below it is 42164.17 km). Using the exact equilibrium radius is what makes
 * eq. (7) the linearization of eq. (5) with no constant residual acceleration.
 *
 * Linearization (eq. 7), Z = (X, V) = (r - r_S, r'):
 *   Z' = A Z + B U,  A = [[0, I], [A~, A_]],  B = [0; I],
 *   A~ = 3 mu / r_S^5 (r_S r_S^T - (r_S^2 / 3) e_z e_z^T)   [1/s^2]
 *   A_ = 2 eps [[0, 1, 0], [-1, 0, 0], [0, 0, 0]]            [1/s]
 * (the centrifugal term eps^2 diag(1,1,0) and the gravity gradient combine into A~
 * because eps^2 = mu / r_S^3.)
 */
#ifndef GSS_GEO_H
#define GSS_GEO_H

#include "gss_linalg.h"

/** Earth's gravitational parameter GM, km^3/s^2 (EGM96; IERS Conventions 2010, Table 1.1).
 *  The paper prints 396600.4, a typo: it would not give eps at r_S = 42164 km. */
#define GSS_MU_EARTH_KM3PS2 398600.4418
/** Earth's nominal mean rotation rate, rad/s (IERS Conventions 2010, Table 1.1). */
#define GSS_EARTH_RATE_RADPS 7.292115e-5

/**
 * Build the model at longitude lambda_deg for the given constants (pass
 * GSS_MU_EARTH_KM3PS2 and GSS_EARTH_RATE_RADPS for Earth).
 * @return GSS_OK; GSS_EBADARG on NULL; GSS_ECFG_LAMBDA if lambda is not finite or
 *         |lambda| > 180; GSS_ENONFINITE if mu or rate is not finite or not > 0.
 *         The model is zeroed on failure.
 */
gss_status_t gss_geo_init(gss_geo_model_t *model, double lambda_deg, double mu_km3ps2, double rate_radps);

/**
 * Right-hand side of the nonlinear eq. (5): acceleration r'' in the Greenwich frame.
 * @param r_km Greenwich position, km (|r| > 0).  @param v_kmps Greenwich velocity, km/s.
 * @param u_kmps2 control acceleration, km/s^2 (NULL = zero).
 * @return GSS_OK; GSS_EBADARG (NULL, |r| = 0); GSS_ENONFINITE. accel zeroed on failure.
 */
gss_status_t gss_geo_accel(const gss_geo_model_t *model, const gss_vec3_t *r_km, const gss_vec3_t *v_kmps,
                           const gss_vec3_t *u_kmps2, gss_vec3_t *accel_kmps2);

/**
 * Deviation state Z = (r - r_S, v) of eq. (7) from a Greenwich position and velocity.
 * @return GSS_OK; GSS_EBADARG; GSS_ENONFINITE (z zeroed).
 */
gss_status_t gss_geo_deviation(const gss_geo_model_t *model, const gss_vec3_t *r_km, const gss_vec3_t *v_kmps,
                               gss_vec6_t *z);

#endif /* GSS_GEO_H */
