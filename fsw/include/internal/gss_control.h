/**
 * @file gss_control.h
 * @brief Station-keeping control law by kinematic/dynamic decomposition (seed 000,
 *        eqs. 10-23), its continuous and sampled-data closed loops, and the thrust limit.
 *
 * Law (eq. 22), with alpha modelling uncertain knowledge of A~ and A_ (eq. 21):
 *   U = K Z,  K(alpha) = -[ alpha A~ + S/(2 tau) ,  alpha A_ + S + I/(2 tau) ]
 *   S = diag(s_11, s_22, s_33) [1/s], tau [s]; at alpha = 1 this is eqs. (17)-(18).
 * Closed loop (eqs. 19, 23): A_C(alpha) = A + B K(alpha) with the true A. At alpha = 1 it
 * decouples per axis: z_i'' + (s_ii + 1/(2 tau)) z_i' + s_ii/(2 tau) z_i = 0, poles -s_ii and
 * -1/(2 tau). (With the paper's gains s_22 = 1/(2 tau): a defective double pole.)
 *
 * Sampled data (zero-order hold over T, docs/design.md 2.1): Z_{k+1} = Phi Z_k,
 *   Phi = e^{AT} + (int_0^T e^{As} ds) B K,
 * accepted only if its spectral radius is < 1.
 *
 * Thrust limit: the command is scaled down to |U| = umax when |U| > umax (direction kept)
 * and the saturation flag is raised; a saturated cycle is outside the linear analysis.
 *
 * Units: km, s; U in km/s^2. Memory: gss_ctrl_t is caller-owned (about 2.5 KiB).
 */
#ifndef GSS_CONTROL_H
#define GSS_CONTROL_H

#include "gss_geo.h"
#include "gss_matfun.h"

/** Fill cfg with the paper's scenario (lambda 45 deg, S = 1e-4 diag(5, 2, 1.5), tau 2500 s,
 *  alpha 1), GSS_DEFAULT_PERIOD_S and GSS_DEFAULT_UMAX_KMPS2 (gss_design_types.h). */
void gss_ctrl_config_default(gss_ctrl_config_t *cfg);

/**
 * Validate a configuration (no side effects).
 * @return GSS_OK or the first failing field's code: GSS_ECFG_LAMBDA, GSS_ECFG_S,
 *         GSS_ECFG_TAU, GSS_ECFG_ALPHA, GSS_ECFG_PERIOD, GSS_ECFG_UMAX;
 *         GSS_EBADARG on NULL.
 */
gss_status_t gss_ctrl_config_validate(const gss_ctrl_config_t *cfg);

/**
 * Gain of eq. (22) for the model's A~, A_.
 * @return GSS_OK; GSS_EBADARG; GSS_ECFG_S / GSS_ECFG_TAU / GSS_ECFG_ALPHA as validate.
 */
gss_status_t gss_ctrl_gains(const gss_geo_model_t *model, const double s_per_s[3], double tau_s, double alpha,
                            gss_mat36_t *k);

/** A_C = A + B K (eqs. 19, 23). Cannot fail for valid pointers. */
void gss_ctrl_closed_loop(const gss_geo_model_t *model, const gss_mat36_t *k, gss_mat6_t *a_c);

/**
 * Validate cfg and design the controller: model, K, A_C (checked Hurwitz), Phi and rho(Phi).
 * @return GSS_OK; the validate codes; GSS_EUNSTABLE if A_C is not Hurwitz or
 *         rho(Phi) >= 1 (T too long for these gains); matfun statuses. On failure
 *         ctrl->ready = 0 and the controller refuses to run.
 */
gss_status_t gss_ctrl_init(gss_ctrl_t *ctrl, const gss_ctrl_config_t *cfg, gss_matfun_work_t *work);

/**
 * One command: U = K Z, saturated to umax.
 * @param z deviation state (km, km/s).  @param accel_cmd_kmps2 output command, km/s^2.
 * @param saturated output: 1 if the limit was applied, else 0.
 * @return GSS_OK; GSS_EBADARG (NULL or ctrl not ready); GSS_ENONFINITE (z not finite).
 *         On failure the command is zero and saturated is 0: never a non-finite command.
 */
gss_status_t gss_ctrl_command(const gss_ctrl_t *ctrl, const gss_vec6_t *z, gss_vec3_t *accel_cmd_kmps2, int *saturated);

/**
 * The same with a feedforward: U = ff + K Z, the sum saturated to umax (the box law's plan plus
 * its tracking, gss_flight.h). ff NULL is gss_ctrl_command. Returns as gss_ctrl_command; a
 * non-finite ff gives GSS_ENONFINITE.
 */
gss_status_t gss_ctrl_command_ff(const gss_ctrl_t *ctrl, const gss_vec6_t *z, const gss_vec3_t *ff_kmps2,
                                 gss_vec3_t *accel_cmd_kmps2, int *saturated);

#endif /* GSS_CONTROL_H */
