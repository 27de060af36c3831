/**
 * @file gss_check.h
 * @brief The guarantee's self-check: every usable fix tested against the set the flight claimed
 *        for it, the claim that follows, and the disturbance bound adapted to what the fixes
 *        show (gss_flight.h, "Self-check"; docs/guarantee.md, "The claim and its monitoring").
 *
 * The fix z (the deviation the law acts on, brought to the cycle) has its own error set: the
 * truth is in z (+) E(N), N the navigation set of gss_ellipsoid_init_nav moved over the fix's age
 * with the disturbance over the age (what a bound restarted from the fix starts from). If the
 * bound's assumptions held, the truth is in E(c, H), so z is in E(c, H) (+) E(N): a fix outside it
 * proves an assumption false. A fix inside proves, with the navigation assumption alone, that the
 * truth is in E(c, H) (+) E(4 N) (twice the error set): that is what the cycle claims.
 */
#ifndef GSS_CHECK_H
#define GSS_CHECK_H

#include "gss_flight.h"

/** A fix level at or below this, over a whole window, lets a raised q be halved. */
#define GSS_CHECK_LOWER_LEVEL 0.5

/** Every self-check state to its start (init, load): q_scale 1, no band, no window. */
void gss_check_reset(gss_flight_t *f);

/** The extra acceleration the bound absorbs each period for the raised q:
 *  (q_scale - 1) (q + q_age) (the fix-age term's disturbance part grows with q, at most q_age). */
double gss_check_adapt_extra(const gss_flight_t *f);

/** The same at the ceiling, (q_adapt_max - 1) (q + q_age): what a period ending on a cycle
 *  without a usable fix absorbs (no fix will check it, so its claim holds for any disturbance up
 *  to the ceiling the flight admits). */
double gss_check_ceiling_extra(const gss_flight_t *f);

/** The fix's own error set at the cycle instant, for a fix of age age_s (0 or more): the
 *  navigation shape diag(2 e_pos^2 I, 2 e_vel^2 I) (e_pos with the deviation's rounding), moved
 *  by e^{A a} and summed with (a/T) (q_ceiling/q_eff)^2 Q_d (the disturbance over the age, which
 *  no fix can check, at the ceiling q_eff + gss_check_ceiling_extra). @return GSS_OK; a shape-sum
 *  status. */
gss_status_t gss_check_nav_shape(const gss_flight_t *f, double age_s, gss_mat6_t *n);

/**
 * Test the usable fix z (age age_s) against the bound brought to this cycle; *level is the
 * gauge's upper bound (gss_ellipsoid_sum_gauge). Consistent (level <= 1): the band is set (this
 * cycle's claim is widened) and the adaptation window advances (q halved after
 * adapt_window_cycles consistent fixes at levels <= GSS_CHECK_LOWER_LEVEL). Inconsistent: counted,
 * q_scale doubled up to q_adapt_max, or at the ceiling the ceiling hold set. *consistent 1 or 0.
 * @return GSS_OK; the gauge's status (a numerical fault).
 */
gss_status_t gss_check_fix(gss_flight_t *f, const gss_vec6_t *z, double age_s, double *level, int *consistent);

/** Before the first period towards a cycle without a usable fix, after a checked one: the
 *  checked claim E(H) (+) E(4 N) becomes the bound's whole set (gss_ellipsoid_set_shape), so the
 *  propagated claim starts from what the fix proved. @return GSS_OK; a shape status. */
gss_status_t gss_check_absorb_band(gss_flight_t *f);

/** 1 when the bound's set (with_band: and this cycle's checked claim, the set (+) its band) lies
 *  in the validity region by the per-cycle test: |c| + sqrt(tr H) per block (the band adds
 *  2 sqrt(tr N)). The one-period reach starts where the set places the truth. */
int gss_check_in_region(const gss_flight_t *f, int with_band);

/** The disturbance bound the bound covers now: q_eff + gss_check_adapt_extra. */
double gss_check_q_used(const gss_flight_t *f);

/** The claimed set's outputs about center: the bound's, widened by the band when this cycle's
 *  fix passed (out->bounds, out->shape). @return as gss_ellipsoid_outputs_band. */
gss_status_t gss_check_claim(const gss_flight_t *f, const gss_vec6_t *center, gss_flight_output_t *out);

/** 1 when the steady set at disturbance bound q_eff + (factor - 1)(q + q_age) (the limit of the
 *  bound's rule scaled) lies in the validity region by the per-cycle test (sqrt(tr H) per block). */
int gss_check_steady_fits(const gss_flight_t *f, double factor);

/** The steady set's position extent sqrt(tr H_XX) at that disturbance bound, km. */
double gss_check_steady_extent(const gss_flight_t *f, double factor);

#endif /* GSS_CHECK_H */
