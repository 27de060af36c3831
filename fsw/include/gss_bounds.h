/**
 * @file gss_bounds.h
 * @brief Guaranteed bounds on the station-keeping error: a discrete-time ellipsoid updater
 *        for the sampled-data loop, its steady-state (limit) ellipsoids, the direction-tight
 *        family, the Lyapunov limit-set estimate of seed 000 (eqs. 29-41), and projections
 *        to intervals and to longitude / latitude / radius errors.
 *
 * Model (docs/design.md 2.1). The loop runs at period T with a zero-order hold; the unmodelled
 * disturbance is an acceleration f(t), |f| <= q, entering through B:
 *   Z_{k+1} = Phi Z_k + w_k,  w_k = int_0^T e^{A(T-s)} B f(s) ds.
 * By Cauchy-Schwarz every w_k lies in the ellipsoid E(0, Q_d), Q_d = q^2 T G_T,
 * G_T = int_0^T e^{As} B B^T e^{A^T s} ds (exact as T -> 0). So the state set after k steps
 * from E(Z^_0, H_0) is contained in  Phi^k E(Z^_0, H_0)  (+)  S_k,  S_k = sum_{j<k} Phi^j W,
 * and S_k grows to the limit set S_inf (the steady-state error set, "the guaranteed box").
 *
 * Minkowski sums of ellipsoids are outer-bounded with a parameter p > 0 (any p is sound):
 *   E(H1) (+) E(H2)  subset  E((1 + p) H1 + (1 + 1/p) H2),
 * and for a sequence, sum_j E(D_j) subset E((sum_j s_j)(sum_j D_j / s_j)) for any s_j > 0,
 * exact along l when s_j = sqrt(l^T D_j l) (Kurzhanski & Valyi, Ellipsoidal Calculus, 1997).
 *
 * Rules (gss_bound_rule_t):
 *  - GSS_BOUND_PAPER: forward predict H+ = (1+p) Phi H Phi^T + (1+1/p) Q_d with the plain
 *    trace rule p = sqrt(tr Q_d / tr Phi H Phi^T): the discrete analogue of eq. (28). Kept for
 *    comparison: km and km/s in one trace make it 12-41x the exact worst case at the paper's
 *    point (T = 60 s) and 1.3-1800x over the grid of `make report-bounds-grid`.
 *  - GSS_BOUND_SCALED_TRACE: the same forward predict with a weighted trace, W = diag(1, 1, 1,
 *    w^-2, w^-2, w^-2) (velocities in km per characteristic time 1/w); default
 *    w = max_i sqrt(s_ii / (2 tau)), the fastest per-axis natural frequency of the loop.
 *    Any forward rule converges to a constant p, so its limit is the best of a one-parameter
 *    family; 1.08-1.10x on positions at the paper's point, 1.05-1.64x over the grid.
 *  - GSS_BOUND_NORMALIZED (default): the accumulation form. The limit S_inf is built once at
 *    init as (sum_j s_j)(sum_j D_j / s_j), D_j = Phi^j Q_d Phi^jT, with
 *    s_j = sqrt(sum_i w_i (D_j)_ii) and w_i = 1 / h_i^2 for positions, beta / h_i^2 for
 *    velocities, h_i being the exact-along-e_i (direction-tight) bound of coordinate i: every
 *    coordinate counts in its own units. Per step only the transient M = Phi^k H_0 Phi^kT is
 *    propagated and H = (1+p) M + (1+1/p) S_inf with the same weighted-trace p. Sound because
 *    S_k is contained in S_inf for every k (0 is in W). At the paper's point 1.04-1.08x on
 *    positions, 1.02-1.07x on the geographic outputs, 1.2-1.5x on velocities (beta = 0.1); over
 *    the grid 1.03-1.21x on positions and geography, 1.01-1.53x on velocities.
 *  - Direction-tight family (always available): for each output direction l of
 *    GSS_BOUND_OUTPUTS, the ellipsoid M (+) S_l with S_l's s_j = sqrt(l^T D_j l) and p chosen
 *    tight along l; its support along l is sqrt(l^T M l) + sqrt(l^T S_l l): 1.3e-4 above the
 *    exact worst case at the paper's point, at most 1e-3 over the grid's T <= 60 s, up to 14 %
 *    at T = 1200 s (the Cauchy-Schwarz gap of one period). The bound is the intersection of
 *    these ellipsoids.
 *
 * Tightness figures: "the grid" is `make report-bounds-grid` (docs/bounds-grid.md: 67 designs,
 * lambda -120/45/179 deg, alpha 0.8/1.2, s x0.3/x3, tau 1000/5000 s, T 5/60/1200 s), bound over
 * the exact worst case of the sampled loop with linearized geography.
 *
 * Limits and their tail: a sum stopped after N terms bounds S_N, not S_inf. With
 * eps^2 = lambda_max(H^-1/2 Phi^N H Phi^NT H^-1/2), Phi^N E(H) is inside eps E(H), so
 * S_inf is inside E(H) / (1 - eps): the stored limit is H / (1 - eps)^2 (eps ~ 1e-16 here).
 * Convergence test: the newest term's weight s_j (forward rules: the relative change of H)
 * below 1e-17 of the total for 64 consecutive steps; bound GSS_BOUND_MAX_STEPS steps.
 *
 * Rounding: Q_d is inflated by 1e-12 relative at init, and each predicted shape by 1e-14,
 * so the floating-point error of the updater itself cannot make a bound unsound.
 *
 * Outputs (GSS_BOUND_OUTPUTS, in this order): x, y, z (km), vx, vy, vz (km/s), longitude
 * (deg), latitude (deg), radius (km), the geographic ones linearized at the station
 * (docs/design.md 2): dlon = (-sin L dx + cos L dy) / r_S, dlat = dz / r_S, dr = cos L dx + sin L dy.
 *
 * Memory: all caller-owned. gss_bound_design_t ~4.5 KiB (init-time), gss_ellipsoid_t
 * ~0.6 KiB (per-step state). gss_ellipsoid_predict touches no workspace.
 */
#ifndef GSS_BOUNDS_H
#define GSS_BOUNDS_H

#include "gss_control.h"

/** Output directions of the bounds, in this order (unsigned: they index arrays). */
#define GSS_OUT_X 0U
#define GSS_OUT_Y 1U
#define GSS_OUT_Z 2U
#define GSS_OUT_VX 3U
#define GSS_OUT_VY 4U
#define GSS_OUT_VZ 5U
#define GSS_OUT_LON 6U
#define GSS_OUT_LAT 7U
#define GSS_OUT_RADIUS 8U
#define GSS_BOUND_OUTPUTS 9U

/** Rule that defines the single onboard ellipsoid. */
typedef enum {
    GSS_BOUND_PAPER = 0,
    GSS_BOUND_SCALED_TRACE = 1,
    GSS_BOUND_NORMALIZED = 2,
    GSS_BOUND_RULES = 3
} gss_bound_rule_t;

/** Bound on the steps of any limit iteration (T = 1 s needs ~3e5 for these loops). */
#define GSS_BOUND_MAX_STEPS 2000000UL
/** Default beta: weight of velocities relative to positions in GSS_BOUND_NORMALIZED. */
#define GSS_BOUND_DEFAULT_VEL_WEIGHT 0.1

/** Bound configuration. */
typedef struct {
    gss_bound_rule_t rule;    /**< rule of the single onboard ellipsoid (default NORMALIZED) */
    double rate_weight_radps; /**< w of SCALED_TRACE, rad/s; <= 0 selects the default */
    double vel_weight;        /**< beta of NORMALIZED, > 0 (default 0.1) */
} gss_bound_config_t;

/** Fill the defaults above. */
void gss_bound_config_default(gss_bound_config_t *cfg);

/** Everything computed at init from the designed controller (read-only afterwards). */
typedef struct {
    gss_bound_config_t cfg;
    double q_kmps2;                          /**< disturbance bound q, km/s^2 */
    double period_s;                         /**< T, s */
    gss_mat6_t phi;                          /**< sampled closed loop */
    gss_mat6_t q_d;                          /**< one-step disturbance shape q^2 T G_T (inflated) */
    gss_vec6_t out_dir[GSS_BOUND_OUTPUTS];   /**< output directions (per km, per km/s) */
    double weight[GSS_BOUND_RULES][6];       /**< diagonal trace weights of each rule */
    double qd_trace[GSS_BOUND_RULES];        /**< tr_w Q_d per rule (constant, used each step) */
    double limit_trace[GSS_BOUND_RULES];     /**< tr_w of each rule's limit (idem) */
    gss_mat6_t limit[GSS_BOUND_RULES];       /**< sound steady-state shape of each rule */
    gss_mat6_t tight_limit[GSS_BOUND_OUTPUTS];   /**< direction-tight limit S_l per output */
    double tight_support[GSS_BOUND_OUTPUTS];     /**< sqrt(l^T S_l l): its bound along l */
    unsigned long limit_steps[GSS_BOUND_RULES];  /**< steps each limit took */
    unsigned long tight_steps;                   /**< steps of the direction-tight pass */
    double tail_eps_max;                     /**< largest tail factor eps applied */
    double r_s_km;                           /**< station radius (geographic outputs), km */
    int ready;                               /**< 1 after a successful design */
} gss_bound_design_t;

/**
 * Design the bounds for a ready controller (uses its Phi, A, T, q and gains).
 * @return GSS_OK; GSS_EBADARG (NULL, ctrl not ready, rule out of range); GSS_ECFG_Q (q <= 0:
 *         a zero bound has no ellipsoid); GSS_ENONFINITE (bad vel_weight/rate weight);
 *         GSS_ENOCONV (a limit did not converge within GSS_BOUND_MAX_STEPS, or its tail
 *         factor eps >= 0.5); GSS_ENOTPD (a limit lost definiteness); matfun statuses.
 */
gss_status_t gss_bound_design(gss_bound_design_t *d, const gss_ctrl_t *ctrl,
                              const gss_bound_config_t *cfg, gss_matfun_work_t *work);

/**
 * Switch the rule of the single ellipsoid (the design holds the limits of every rule).
 * Ellipsoids already running keep their state; re-init them for a clean start.
 * @return GSS_OK; GSS_EBADARG (NULL, not ready, rule out of range).
 */
gss_status_t gss_bound_select_rule(gss_bound_design_t *d, gss_bound_rule_t rule);

/** Per-step state of the onboard bound: Z is in E(center, h) and in every E(center, H_l). */
typedef struct {
    gss_vec6_t center;       /**< Z^, km and km/s */
    gss_mat6_t h;            /**< shape of the single ellipsoid of d->cfg.rule */
    gss_mat6_t transient;    /**< M = Phi^k H_0 Phi^kT (accumulation-form rules, tight family) */
    unsigned long steps;     /**< predict steps since init */
    int ready;               /**< 1 while the bound is valid */
} gss_ellipsoid_t;

/**
 * Start from a known set: Z in E(center, shape), shape symmetric positive definite; shape may
 * be e->h (not e->transient).
 * @return GSS_OK; GSS_EBADARG; GSS_ENONFINITE; GSS_ENOTPD (shape fails Cholesky).
 */
gss_status_t gss_ellipsoid_init(gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                const gss_vec6_t *center, const gss_mat6_t *shape);

/**
 * Start from a measured state with a bounded navigation error |dr| <= pos_err_km,
 * |dv| <= vel_err_kmps (both > 0): shape diag(2 pos^2 I, 2 vel^2 I), the p = 1 outer
 * ellipsoid of the product of the two balls.
 * @return as gss_ellipsoid_init; GSS_EBADARG for errors not > 0.
 */
gss_status_t gss_ellipsoid_init_nav(gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                    const gss_vec6_t *z_meas, double pos_err_km,
                                    double vel_err_kmps);

/**
 * Start from a sum of two known sets: Z in center + E(0, shape_a) (+) E(0, scale_b shape_b),
 * outer-bounded as in the accumulation form (weighted-trace p of GSS_BOUND_NORMALIZED; any p is
 * sound). shape_a symmetric positive definite (it may be e->h), shape_b symmetric positive
 * semidefinite, scale_b >= 0. @return as gss_ellipsoid_init; GSS_EBADARG for a bad scale_b.
 */
gss_status_t gss_ellipsoid_init_sum(gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *center,
                                    const gss_mat6_t *shape_a, const gss_mat6_t *shape_b, double scale_b);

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
gss_status_t gss_ellipsoid_predict_extra(gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                         double extra_kmps2);

/** Bounds of every output, centre +- half-width. */
typedef struct {
    double center[GSS_BOUND_OUTPUTS];        /**< l^T Z^ */
    double half_width[GSS_BOUND_OUTPUTS];    /**< single ellipsoid: sqrt(l^T h l) */
    double tight_half_width[GSS_BOUND_OUTPUTS]; /**< tight family: sqrt(l^T M l) + sqrt(l^T S_l l) */
} gss_bound_outputs_t;

/**
 * Fill every output (units: km, km/s, deg, deg, km). The coordinate outputs are the exact
 * projections of the ellipsoids. The geographic ones hold for the true longitude, latitude and
 * radius, not only for their linearizations: each interval is the linear projection widened by
 * a sound bound of the nonlinear remainder over the set (gss_bound_geo_remainder), evaluated
 * with the tighter of the two families' extents (the true state is in both).
 * @return GSS_OK; GSS_EBADARG; GSS_ERANGE (the set reaches r_S / 2 from the station: no
 *         geographic bound; the geographic half-widths are then DBL_MAX).
 */
gss_status_t gss_ellipsoid_outputs(const gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                   gss_bound_outputs_t *out);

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
gss_status_t gss_bound_geo_remainder(const gss_bound_design_t *d, double radial_km, double along_km,
                                     double normal_km, double rem[3]);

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
gss_status_t gss_ellipsoid_support(const gss_ellipsoid_t *e, const gss_vec6_t *l,
                                   double *center_proj, double *half_width);

/**
 * Materialize the direction-tight ellipsoid of output k: H_l = (1+p) M + (1+1/p) S_l with
 * p tight along l. @return GSS_OK; GSS_EBADARG.
 */
gss_status_t gss_ellipsoid_tight_shape(const gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                       size_t k, gss_mat6_t *shape);

/**
 * Containment: level = (z - c)^T H^-1 (z - c), inside iff level <= 1. shape NULL tests the
 * single ellipsoid; otherwise the given shape (e.g. from gss_ellipsoid_tight_shape).
 * @return GSS_OK; GSS_EBADARG; GSS_ENONFINITE; GSS_ENOTPD.
 */
gss_status_t gss_ellipsoid_level(const gss_ellipsoid_t *e, const gss_mat6_t *shape,
                                 const gss_vec6_t *z, double *level);

/**
 * Lyapunov limit-set estimate of seed 000, eqs. (29)-(41), continuous time:
 * A_C^T P + P A_C = -C; rho = 2 q ||P G|| / lambda_min(C) with G = I (the paper's 6-D
 * disturbance, input_b = 0) or G = B (acceleration only, input_b = 1); mu* = rho^2 lambda_max(P)
 * (the smallest level set containing the ball |Z| <= rho, whatever the criterion (40)/(41));
 * h_m = mu* P^-1.
 * @return GSS_OK; GSS_EBADARG; GSS_ECFG_Q (q <= 0); GSS_ENOTPD (C or P not PD: A_C not
 *         Hurwitz); GSS_ENOCONV; matfun statuses.
 */
gss_status_t gss_lyap_limit(const gss_mat6_t *a_c, const gss_mat6_t *c, double q_kmps2,
                            int input_b, gss_mat6_t *h_m, double *rho, double *mu,
                            gss_matfun_work_t *work);

/**
 * Improved Lyapunov estimate: the paper's construction in scaled coordinates Z~ = S Z,
 * S = diag(1, 1, 1, 1/w, 1/w, 1/w) (equivalently C = S^2 and the norm of Z~ in the original
 * coordinates), with the disturbance entering through B, and w chosen on a geometric grid of
 * 8 points per decade over [1e-7, 1e-1] rad/s, refined to 1/64 decade around the best,
 * minimizing the trace of the position block of h_m (65 evaluations).
 * @param rate_weight_out the chosen w (may be NULL).
 * @return as gss_lyap_limit.
 */
gss_status_t gss_lyap_limit_improved(const gss_mat6_t *a_c, double q_kmps2, gss_mat6_t *h_m,
                                     double *rate_weight_out, gss_matfun_work_t *work);

#endif /* GSS_BOUNDS_H */
