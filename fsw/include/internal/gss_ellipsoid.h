/**
 * @file gss_ellipsoid.h
 * @brief The per-cycle onboard bound: the ellipsoid that contains the station-keeping error,
 *        its one-period prediction, and its projections to intervals and to longitude,
 *        latitude and radius errors. The mathematics, the rules and the limits it uses are in
 *        gss_bound_design.h (built once at init).
 *
 * Rounding: each predicted shape is inflated by 1e-14 relative, so the floating-point error of
 * the updater itself cannot make a bound unsound.
 *
 * Memory: gss_ellipsoid_t ~0.6 KiB, caller-owned; no workspace.
 */
#ifndef GSS_ELLIPSOID_H
#define GSS_ELLIPSOID_H

#include "gss_bound_design.h"

/**
 * Start from a known set: Z in E(center, shape), shape symmetric positive definite; shape may
 * be e->h (not e->transient).
 * @return GSS_OK; GSS_EBADARG; GSS_ENONFINITE; GSS_ENOTPD (shape fails Cholesky).
 */
gss_status_t gss_ellipsoid_init(gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *center,
                                const gss_mat6_t *shape);

/**
 * Start from a measured state with a bounded navigation error |dr| <= pos_err_km,
 * |dv| <= vel_err_kmps (both > 0): shape diag(2 pos^2 I, 2 vel^2 I), the p = 1 outer
 * ellipsoid of the product of the two balls.
 * @return as gss_ellipsoid_init; GSS_EBADARG for errors not > 0.
 */
gss_status_t gss_ellipsoid_init_nav(gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *z_meas,
                                    double pos_err_km, double vel_err_kmps);

/**
 * One control period: center <- Phi center; shapes per the rule (see the file comment);
 * then a Cholesky check of h. Cost: two 6x6 congruences for the forward rules, one for
 * NORMALIZED (measured by `make bench`).
 * @return GSS_OK; GSS_EBADARG (not ready); GSS_ENONFINITE; GSS_ENOTPD (e->ready = 0).
 */
gss_status_t gss_ellipsoid_predict(gss_ellipsoid_t *e, const gss_bound_design_t *d);

/**
 * One period ahead when, during that period, an extra acceleration of norm <= extra_kmps2
 * acts on top of the |f| <= q the design covers (a command that differs from K Z by a known
 * bound: a held or propagated command, a saturation deficit). The one-step set of the extra
 * part is (extra / q)^2 Q_d (the Cauchy-Schwarz set scales with the square of the bound).
 * Every rule: it joins the transient, M+ = Phi M Phi^T (+) (extra/q)^2 Q_d (trace-weighted
 * Minkowski sum), which then decays with Phi; the limits are unchanged. The direction-tight
 * family reads that transient whatever the single rule is, so it stays sound under every rule.
 * NORMALIZED builds its single ellipsoid from the same transient; the forward rules grow theirs
 * with (1 + extra/q)^2 Q_d for this step. extra_kmps2 = 0 is gss_ellipsoid_predict.
 * @return as gss_ellipsoid_predict; GSS_EBADARG for extra not finite or < 0.
 */
gss_status_t gss_ellipsoid_predict_extra(gss_ellipsoid_t *e, const gss_bound_design_t *d, double extra_kmps2);

/**
 * Fill every output (units: km, km/s, deg, deg, km). The coordinate outputs are the exact
 * projections of the ellipsoids. The geographic ones hold for the true longitude, latitude and
 * radius, not only for their linearizations: each interval is the linear projection widened by
 * a sound bound of the nonlinear remainder over the set (gss_bound_geo_remainder), evaluated
 * with the tighter of the two families' extents (the true state is in both).
 * @return GSS_OK; GSS_EBADARG; GSS_ERANGE (the set reaches r_S / 2 from the station: no
 *         geographic bound; the geographic half-widths are then DBL_MAX).
 */
gss_status_t gss_ellipsoid_outputs(const gss_ellipsoid_t *e, const gss_bound_design_t *d, gss_bound_outputs_t *out);

/** The same for the ellipsoid's shapes about another centre (the box law's reference plus the
 *  bound's centre): E(center, h) and the tight family about it. */
gss_status_t gss_ellipsoid_outputs_at(const gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *center,
                                      gss_bound_outputs_t *out);

/** The same, each linear half-width of both families widened by sqrt(l^T band l): the exact
 *  supports of the sets (+) E(band) (band NULL: gss_ellipsoid_outputs_at). The flight's claim on a
 *  cycle whose fix passed the self-check is the bound (+) twice the fix's error set (gss_flight.h). */
gss_status_t gss_ellipsoid_outputs_band(const gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *center,
                                        const gss_mat6_t *band, gss_bound_outputs_t *out);

/** The linear projections alone (band NULL or not): every output's centre l^T c and half-widths
 *  before the geographic widening (the self-check tests a fix's linear projection against them:
 *  the remainder belongs to the truth's nonlinear outputs, not to the fix's test). */
gss_status_t gss_ellipsoid_outputs_linear(const gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                          const gss_vec6_t *center, const gss_mat6_t *band, gss_bound_outputs_t *out);

/**
 * Outer ellipsoid of E(a) (+) E(scale_b b), weighted-trace p (the design's normalized weights):
 * a bound restarted from an aged fix starts from it (its nav set moved, and the disturbance over
 * the age). out may alias a. scale_b = 0 (or b of zero
 * weighted trace) copies a. @return GSS_OK; GSS_EBADARG; GSS_ENOTPD (a lost definiteness).
 */
gss_status_t gss_ellipsoid_shape_sum(const gss_bound_design_t *d, const gss_mat6_t *a, const gss_mat6_t *b,
                                     double scale_b, gss_mat6_t *out);

/**
 * The bound's set becomes E(center, shape): transient and single shape both (the centre and the
 * step count kept; the next prediction grows it as it grows any transient). shape symmetric
 * positive definite (it may be e->h). @return GSS_OK; GSS_EBADARG; GSS_ENOTPD (e->ready = 0).
 */
gss_status_t gss_ellipsoid_set_shape(gss_ellipsoid_t *e, const gss_mat6_t *shape);

/**
 * Gauge of d in the Minkowski sum E(h) (+) E(n) (h, n symmetric positive definite): the
 * smallest g with d in g (E(h) (+) E(n)); d is in the sum iff g <= 1. E(h) (+) E(n) is the
 * intersection over beta > 0 of E((1 + beta) h + (1 + 1/beta) n), so each beta gives a certified
 * lower bound l^T d / (sqrt(l^T h l) + sqrt(l^T n l)) at l = S^-1 d and, from the split of d along
 * the two sets, a certified upper bound; both meet at the best beta. First beta = sqrt(tr_w n /
 * tr_w h): an upper bound <= 0.9 there is returned as it is (a fix well inside; one solve). Else
 * the search: 10 values of beta e^4 apart about it, then 10 halvings (in ln beta) about the best;
 * measured against an independent maximization (tests/python/test_self_check.py) the bounds then
 * meet to within 1e-3 relative. Both carry a 1e-10 rounding margin. Cost: 1 or ~30 6x6 solves.
 * @return GSS_OK (*upper >= g >= *lower >= 0); GSS_EBADARG; GSS_ENONFINITE (d); GSS_ENOTPD.
 */
gss_status_t gss_ellipsoid_sum_gauge(const gss_mat6_t *h, const gss_mat6_t *n, const gss_vec6_t *d, const double w[6],
                                     double *upper, double *lower);

/**
 * Nonlinear remainder of the geographic outputs. In the station frame a deviation X has the
 * radial, tangential and normal components (a, b, z) with |a| <= radial_km, |b| <= along_km,
 * |z| <= normal_km (all >= 0, and |X| <= sqrt of their squares < r_S / 2). The true values are
 *   dlon = atan2(b, r_S + a),  dlat = asin(z / |r|),  dr = |r| - r_S,  |r| = |r_S e_r + X|,
 * and their linearizations b / r_S, z / r_S and a. With A, Bt, Zm the three extents,
 * Xm = sqrt(A^2 + Bt^2 + Zm^2), U = Bt / (r_S - A) and S0 = Zm / (r_S - Xm):
 *   |dlon - b/r_S| <= Bt A / (r_S (r_S - A)) + U^3 / 3                 (|atan u - u| <= |u|^3/3)
 *   |dlat - z/r_S| <= Zm Xm / (r_S (r_S - Xm)) + S0^3 / (6 (1 - S0^2))  (asin series, |s| < 1)
 *   0 <= dr - a <= (Bt^2 + Zm^2) / (2 (r_S - A))       ((b^2 + z^2) / (|r| + r_S + a))
 * rem[0], rem[1] in deg (two-sided), rem[2] in km (one-sided: the radius interval is
 * [c - h, c + h + rem[2]]). @return GSS_OK; GSS_EBADARG (NULL, not ready, negative or
 * non-finite extents); GSS_ERANGE (Xm >= r_S / 2).
 */
gss_status_t gss_bound_geo_remainder(const gss_bound_design_t *d, double radial_km, double along_km, double normal_km,
                                     double rem[3]);

/**
 * Widen the geographic outputs of `out` (linear projections, both families) by that remainder,
 * evaluated at the extents |c| + min(h, h_tight): longitude and latitude half-widths + rem, the
 * radius interval [c - h, c + h + rem] as centre + rem/2, half-width + rem/2.
 * gss_ellipsoid_outputs calls it. @return as gss_bound_geo_remainder (on GSS_ERANGE the
 * geographic half-widths are DBL_MAX).
 */
gss_status_t gss_bound_widen_geography(const gss_bound_design_t *d, gss_bound_outputs_t *out);

/**
 * Half-width of the single ellipsoid along any direction l: sqrt(l^T h l); the interval is
 * l^T center +- that. @return GSS_OK; GSS_EBADARG; GSS_ENONFINITE.
 */
gss_status_t gss_ellipsoid_support(const gss_ellipsoid_t *e, const gss_vec6_t *l, double *center_proj,
                                   double *half_width);

/**
 * Materialize the direction-tight ellipsoid of output k: H_l = (1+p) M + (1+1/p) S_l with
 * p tight along l. @return GSS_OK; GSS_EBADARG.
 */
gss_status_t gss_ellipsoid_tight_shape(const gss_ellipsoid_t *e, const gss_bound_design_t *d, size_t k,
                                       gss_mat6_t *shape);

/**
 * Containment: level = (z - c)^T H^-1 (z - c), inside iff level <= 1. shape NULL tests the
 * single ellipsoid; otherwise the given shape (e.g. from gss_ellipsoid_tight_shape).
 * @return GSS_OK; GSS_EBADARG; GSS_ENONFINITE; GSS_ENOTPD.
 */
gss_status_t gss_ellipsoid_level(const gss_ellipsoid_t *e, const gss_mat6_t *shape, const gss_vec6_t *z, double *level);

#endif /* GSS_ELLIPSOID_H */
