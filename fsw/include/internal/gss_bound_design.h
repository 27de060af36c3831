/**
 * @file gss_bound_design.h
 * @brief Init-time design of the guaranteed bounds on the station-keeping error: the
 *        steady-state (limit) ellipsoids of every rule and the direction-tight family, for
 *        the discrete-time ellipsoid updater of gss_ellipsoid.h. (The continuous Lyapunov
 *        estimate of seed 000, eqs. 29-41, is a ground tool: tools/gss_design/reference_bounds.h.)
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
 *    comparison: km and km/s in one trace make it 32-41x the exact worst case (positions, geography) at the paper's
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
#ifndef GSS_BOUND_DESIGN_H
#define GSS_BOUND_DESIGN_H

#include "gss_control.h"

/** Fill the defaults: GSS_BOUND_NORMALIZED, the default w, beta = GSS_BOUND_DEFAULT_VEL_WEIGHT. */
void gss_bound_config_default(gss_bound_config_t *cfg);

/**
 * Design the bounds for a ready controller (uses its Phi, A, T and gains) and a disturbance
 * bound q_kmps2: the design covers |f| <= q_kmps2 (the flight software passes its q_eff, which
 * is q plus the navigation, linearization and fix-age terms: gss_flight.h).
 * @return GSS_OK; GSS_EBADARG (NULL, ctrl not ready, rule out of range); GSS_ECFG_Q (q not
 *         finite or <= 0: a zero bound has no ellipsoid); GSS_ENONFINITE (bad vel_weight/rate
 *         weight); GSS_ENOCONV (a limit did not converge within GSS_BOUND_MAX_STEPS, or its tail
 *         factor eps >= 0.5); GSS_ENOTPD (a limit lost definiteness); matfun statuses.
 */
gss_status_t gss_bound_design(gss_bound_design_t *d, const gss_ctrl_t *ctrl, const gss_bound_config_t *cfg,
                              double q_kmps2, gss_matfun_work_t *work);

/**
 * Switch the rule of the single ellipsoid (the design holds the limits of every rule).
 * Ellipsoids already running keep their state; re-init them for a clean start.
 * @return GSS_OK; GSS_EBADARG (NULL, not ready, rule out of range).
 */
gss_status_t gss_bound_select_rule(gss_bound_design_t *d, gss_bound_rule_t rule);

#endif /* GSS_BOUND_DESIGN_H */
