/*
 * Ground-only reference bounds for gss-design (host code: libm allowed, not flight code).
 *
 *  - gss_exact_support: the exact worst case of the sampled-data loop, the support function
 *    of its limit set, h(l) = sum_k h_W((Phi^T)^k l) with h_W(m) = q int_0^T |B^T e^{A^T s} m| ds
 *    (docs/design.md 2.1). The integral is a composite Gauss-Legendre rule, 16 nodes per panel,
 *    panels of at most 10 s (8 to 256 per period): the integrand has kinks where
 *    B^T e^{A^T s} m crosses zero, so short panels, not a higher degree, buy accuracy (the
 *    kink error falls with the square of the panel width). The sum stops when a term is
 *    below 1e-17 of the total for 64 consecutive terms. The accuracy estimate is the change
 *    from half as many panels, a conservative bound on the error of the finer rule.
 *  - gss_eq28_limit: steady state of the paper's continuous ellipsoid ODE, eq. (28), with its
 *    6-D disturbance ball |f| <= q: dH/dt = A_C H + H A_C^T + q [sqrt(6/trH) H + sqrt(trH/6) I].
 *  - gss_lyap_limit, gss_lyap_limit_improved: the continuous Lyapunov limit-set estimate of
 *    seed 000, eqs. (29)-(41), and its scaled variant: compared with the onboard bounds by
 *    gss-design, not flown.
 */
#ifndef GSS_REFERENCE_BOUNDS_H
#define GSS_REFERENCE_BOUNDS_H

#include "gss_bound_design.h"

/** Composite rule: longest panel (s), panel count limits, Gauss-Legendre nodes per panel. */
#define GSS_EXACT_PANEL_S 10.0
#define GSS_EXACT_MIN_PANELS 8U
#define GSS_EXACT_MAX_PANELS 256U
#define GSS_EXACT_PANEL_NODES 16U

/**
 * Exact support along each of the n directions l[k] of the sampled loop (A, Phi, T, q).
 * rel_accuracy receives max_k |h_n - h_n/2| / h_n (n vs n/2 panels), the quadrature error estimate.
 * @return GSS_OK; GSS_ENOCONV if the sum did not converge in GSS_BOUND_MAX_STEPS terms.
 */
gss_status_t gss_exact_support(const gss_mat6_t *a, const gss_mat6_t *phi, double period_s, double q_kmps2,
                               const gss_vec6_t *l, size_t n, double *h, double *rel_accuracy, gss_matfun_work_t *work);

/**
 * Steady state of eq. (28) by the fixed point t = tr H(t), H(t) solving
 * (A_C + c/2 I) H + H (A_C + c/2 I)^T = -q sqrt(t/6) I, c = q sqrt(6/t).
 * @return GSS_OK; GSS_ENOCONV after 1000 iterations; matfun statuses.
 */
gss_status_t gss_eq28_limit(const gss_mat6_t *a_c, double q_kmps2, gss_mat6_t *h, gss_matfun_work_t *work);

/** Where the disturbance of the Lyapunov estimate enters (G of eq. 35). */
typedef enum {
    GSS_LYAP_INPUT_FULL = 0, /**< G = I: the paper's 6-D disturbance */
    GSS_LYAP_INPUT_B = 1     /**< G = B: an acceleration only */
} gss_lyap_input_t;

/**
 * Lyapunov limit-set estimate of seed 000, eqs. (29)-(41), continuous time:
 * A_C^T P + P A_C = -C; rho = 2 q ||P G|| / lambda_min(C) with G = I (the paper's 6-D
 * disturbance, GSS_LYAP_INPUT_FULL) or G = B (acceleration only, GSS_LYAP_INPUT_B); mu* = rho^2 lambda_max(P)
 * (the smallest level set containing the ball |Z| <= rho, whatever the criterion (40)/(41));
 * h_m = mu* P^-1.
 * @return GSS_OK; GSS_EBADARG; GSS_ECFG_Q (q <= 0); GSS_ENOTPD (C or P not PD: A_C not
 *         Hurwitz); GSS_ENOCONV; matfun statuses.
 */
gss_status_t gss_lyap_limit(const gss_mat6_t *a_c, const gss_mat6_t *c, double q_kmps2, gss_lyap_input_t input,
                            gss_mat6_t *h_m, double *rho, double *mu, gss_matfun_work_t *work);

/**
 * Improved Lyapunov estimate: the paper's construction in scaled coordinates Z~ = S Z,
 * S = diag(1, 1, 1, 1/w, 1/w, 1/w) (equivalently C = S^2 and the norm of Z~ in the original
 * coordinates), with the disturbance entering through B, and w chosen on a geometric grid of
 * 8 points per decade over [1e-7, 1e-1] rad/s, refined to 1/64 decade around the best,
 * minimizing the trace of the position block of h_m (65 evaluations).
 * @param rate_weight_out the chosen w (may be NULL).
 * @return as gss_lyap_limit.
 */
gss_status_t gss_lyap_limit_improved(const gss_mat6_t *a_c, double q_kmps2, gss_mat6_t *h_m, double *rate_weight_out,
                                     gss_matfun_work_t *work);

#endif
