/**
 * @file gss_matfun.h
 * @brief Matrix functions for design-time (init) computations: balancing, the matrix
 *        exponential, Van Loan's block-exponential integrals, the continuous Lyapunov
 *        equation, and eigenvalues of a general real matrix.
 *
 * These run once at initialization (or on the ground), not in the per-cycle flight step.
 * Their scratch storage is a caller-owned gss_matfun_work_t (about 15 KiB), so the stack
 * use of each call stays small; one work struct may be reused by successive calls but not
 * shared by concurrent ones.
 *
 * Conditioning: GEO models mix km and km/s, so entries span 1e-8..1e3 (and more after
 * multiplying by a control period). Every routine here first balances its matrix with a
 * diagonal similarity by powers of two (exact in binary floating point), which is what
 * keeps the Pade approximant, the QR iteration and the Kronecker solve accurate.
 */
#ifndef GSS_MATFUN_H
#define GSS_MATFUN_H

#include "gss_linalg.h"

/** Copy a 6x6 matrix into a gss_matn_t of order 6. */
void gss_matn_from_mat6(const gss_mat6_t *a, gss_matn_t *out);

/** Bound on balancing sweeps (Parlett-Reinsch converges in a handful for n <= 12). */
#define GSS_BALANCE_MAX_SWEEPS 60

/**
 * Balance a in place: a <- D^-1 a D with D = diag(d), d_i powers of two chosen so that
 * row i and column i have comparable 1-norms (Parlett & Reinsch, 1969). Exact: no
 * rounding. d[0..n-1] receives the scaling. Cannot fail for finite input.
 */
void gss_balance(gss_matn_t *a, double d[GSS_MATN_MAX]);

/**
 * Matrix exponential out = e^a for order n <= 12: balancing, then scaling and squaring
 * with the diagonal [13/13] Pade approximant after scaling to ||a/2^s||_1 <= 5.37, where
 * its relative backward error is below 2^-53 (Higham, SIAM J. Matrix Anal. Appl. 26(4),
 * 2005 — the method behind scipy.linalg.expm, without its lower-degree shortcuts).
 * out may alias a.
 * @return GSS_OK; GSS_EBADARG (NULL, n = 0 or n > 12, work NULL); GSS_ENONFINITE (input
 *         or result, e.g. overflow of e^a); GSS_ESINGULAR (Pade denominator, cannot happen
 *         for ||x|| <= 1/2 but checked).
 */
gss_status_t gss_expm(const gss_matn_t *a, gss_matn_t *out, gss_matfun_work_t *work);

/**
 * Zero-order-hold discretization of dZ/dt = a Z + (input) over period_s (Van Loan 1978):
 * exp([[a, I], [0, 0]] T) = [[e^{aT}, int_0^T e^{as} ds], [0, I]].
 * @param e_at     e^{aT} (NULL allowed if not wanted).
 * @param int_e_as int_0^T e^{as} ds, in s (NULL allowed).
 * @return as gss_expm; GSS_EBADARG also for period_s not finite or <= 0.
 */
gss_status_t gss_discretize(const gss_mat6_t *a, double period_s, gss_mat6_t *e_at, gss_mat6_t *int_e_as,
                            gss_matfun_work_t *work);

/**
 * Gramian g = int_0^T e^{as} q e^{a^T s} ds for a symmetric q, by Van Loan's block
 * exponential: exp([[-a, q], [0, a^T]] T) = [[F11, F12], [0, F22]], g = F22^T F12.
 * The result is symmetrized exactly.
 * @return as gss_discretize.
 */
gss_status_t gss_gramian(const gss_mat6_t *a, const gss_mat6_t *q, double period_s, gss_mat6_t *g,
                         gss_matfun_work_t *work);

/**
 * Continuous Lyapunov equation a^T p + p a = -c for symmetric c, 6x6, by the Kronecker
 * method on the 21 unknowns of the symmetric p, in balanced coordinates
 * (a' = D^-1 a D, p' = D p D, c' = D c D). No eigen-decomposition is used, so a defective
 * a (repeated poles, as with the paper's gains) is handled as well as any other.
 * The residual ||a^T p + p a + c||_inf is checked against
 * 1e-9 (2 ||a||_inf ||p||_inf + ||c||_inf); a larger one is reported as GSS_ESINGULAR.
 * @return GSS_OK; GSS_EBADARG; GSS_ENONFINITE; GSS_ESINGULAR (lambda_i + lambda_j = 0 for
 *         some eigenvalues of a, to working precision). p is zeroed on failure. p is not
 *         checked for definiteness: it is positive definite iff a is Hurwitz (c > 0).
 */
gss_status_t gss_lyap6(const gss_mat6_t *a, const gss_mat6_t *c, gss_mat6_t *p, gss_matfun_work_t *work);

/** Bound on QR iterations per eigenvalue before GSS_ENOCONV. */
#define GSS_QR_MAX_ITER_PER_EIG 40

/**
 * All eigenvalues of a general real matrix of order n <= 12: balancing, Householder
 * reduction to Hessenberg form, then the Francis double-shift QR iteration with
 * deflation and exceptional shifts (Golub & Van Loan, Alg. 7.5.1-7.5.2). Complex pairs
 * are returned as (re, +im), (re, -im) in consecutive entries. Order: as deflated.
 * Accuracy: backward stable; a simple eigenvalue is accurate to about eps ||a||
 * times its condition number, a defective one of multiplicity m to about
 * (eps ||a||)^(1/m) in relative terms (e.g. ~1e-8 for a double pole).
 * @return GSS_OK; GSS_EBADARG; GSS_ENONFINITE; GSS_ENOCONV.
 */
gss_status_t gss_eig(const gss_matn_t *a, double re[GSS_MATN_MAX], double im[GSS_MATN_MAX], gss_matfun_work_t *work);

/**
 * Spectral radius max |lambda_i| of a 6x6 matrix.
 * @return as gss_eig.
 */
gss_status_t gss_spectral_radius6(const gss_mat6_t *a, double *rho, gss_matfun_work_t *work);

#endif /* GSS_MATFUN_H */
