/**
 * @file gss_budget.h
 * @brief The disturbance budget: what the bound is designed for beyond the physical bound q,
 *        q_eff = q + q_nav + q_lin + q_age (gss_flight.h, "Bound"), and the fix-age propagation
 *        whose cost q_age is.
 *
 *  - q_nav = ||K_x||_F e_pos + ||K_v||_F e_vel: the command K (Z + e) differs from K Z by K e.
 *  - q_lin: the linearization error over what one period can reach from inside the validity
 *    region (x_reach_km, v_reach_kmps, by a first-exit fixed point), about r_S or about the law's
 *    reference (gss_law_ref_reach_km, gss_law_model_gradient_ps2).
 *  - q_age: what a fix up to max_fix_age_s old adds to the command error (age_bound in the
 *    source: the navigation error moved by e^{Aa} and the disturbance over the age).
 * Each term is computed once, at init (or again at a design's load, for the cheap ones), and
 * read by the cycle. Adding a term: compute it here, add it in gss_budget_derive_q, say it in
 * gss_flight.h and docs/guarantee.md.
 *
 * Units: km, s, km/s, km/s^2.
 */
#ifndef GSS_BUDGET_H
#define GSS_BUDGET_H

#include "gss_flight.h"

/** Frobenius norm of the 3x3 block of k starting at column col0 (0: K_x, 3: K_v). */
double gss_budget_block_frobenius(const gss_mat36_t *k, size_t col0);

/** sqrt(tr K H K^T) >= max |K (Z - Z^)| over the ellipsoid E(Z^, H): the command error of flying
 *  K Z^ instead of K Z (Frobenius, so an upper bound of the spectral norm). */
double gss_budget_gain_spread(const gss_mat36_t *k, const gss_mat6_t *h);

/** What init derives cheaply from the configuration and the controller (init, and a design's
 *  load: a blob does not carry it): the validity region below r_S / 2, the law's reference reach
 *  (f->ref_reach_km), the command bound, the one-period reach and q_lin, the fix-age series'
 *  terms. @return GSS_OK, GSS_ECFG_REGION, GSS_ECFG_FIX_AGE. */
gss_status_t gss_budget_derive_reach(gss_flight_t *f);

/** q_age for fixes up to cfg.max_fix_age_s old (0 when ages are not allowed), into
 *  f->q_age_kmps2 (needs the Gramian: init only; a blob carries it).
 *  @return GSS_OK, GSS_ECFG_FIX_AGE (the age too long for the bound), a Gramian status. */
gss_status_t gss_budget_age_bound(gss_flight_t *f, gss_matfun_work_t *work);

/** q_nav and q_eff = q + q_nav's two terms + q_lin + q_age, from the terms above. */
void gss_budget_derive_q(gss_flight_t *f);

/** The state a fix z (taken `age` ago, age <= max_fix_age_s) has reached now under the held
 *  command u, without the disturbance: e^{A a} z + int_0^a e^{As} ds B u (Taylor series of
 *  phi1 with f->age_terms terms). */
void gss_budget_propagate_fix(const gss_flight_t *f, double age, const gss_vec3_t *u, gss_vec6_t *z);

/** h <- e^{Aa} h e^{Aa}^T for a diagonal h (the navigation error set of an aged fix). */
void gss_budget_move_diagonal_shape(const gss_flight_t *f, double age, gss_mat6_t *h);

#endif /* GSS_BUDGET_H */
