/**
 * @file gss_linalg.h
 * @brief Fixed-size linear algebra for the flight software: 3- and 6-vectors, 3x3 and
 *        6x6 matrices, symmetric 6x6 helpers, Cholesky, symmetric eigenvalues (cyclic
 *        Jacobi), a small dense LU solver, and freestanding scalar helpers.
 *
 * Memory: no allocation, no globals; all storage is the caller's. Stack use of each
 * function is at most a few 6x6 temporaries (<= 1 KiB) except gss_dense_solve, which
 * works in place in the caller's gss_dense_t.
 *
 * Aliasing: unless a function says otherwise, an output may be the same object as an
 * input (results are formed in a temporary first).
 *
 * Freestanding: this module uses only compiler builtins for sqrt/fabs/isfinite (compile
 * with -fno-math-errno so sqrt becomes the FPU instruction where the target has one) and
 * needs no libm.
 */
#ifndef GSS_LINALG_H
#define GSS_LINALG_H

#include "gss_design_types.h"

/* ---- scalar helpers (builtins: no libm on targets with a hardware sqrt) ---- */

/** Square root; x must be >= 0 (callers check). */
static inline double gss_sqrt(double x) { return __builtin_sqrt(x); }
/** Absolute value. */
static inline double gss_fabs(double x) { return __builtin_fabs(x); }
/** 1 when x is neither NaN nor infinite, else 0. */
static inline int gss_isfinite(double x) { return __builtin_isfinite(x) ? 1 : 0; }

/** Euclidean norm of x[0..2] without scaling (the validity-region checks: km and km/s, far from
 *  overflow and underflow). */
static inline double gss_norm3(const double *x) { return gss_sqrt((x[0] * x[0]) + (x[1] * x[1]) + (x[2] * x[2])); }

/** 1 when all n values of x are finite (n = 0 gives 1). */
int gss_all_finite(const double *x, size_t n);

/**
 * sin and cos of an angle in degrees, to about 1e-16 absolute for |deg| <= 1e6.
 * Exact quadrant reduction in degrees (so sin(180) is exactly 0), then Taylor series on
 * [-45, 45] deg where the truncation error is below 1e-19. Both outputs required.
 * @return GSS_OK; GSS_EBADARG on NULL or |deg| > 1e6 (beyond that the reduction would
 *         lose accuracy); GSS_ENONFINITE if deg is not finite. Outputs are 0 on failure.
 */
gss_status_t gss_sincos_deg(double deg, double *sin_out, double *cos_out);

/**
 * atan2(y, x) in radians, in [-pi, pi], to a few ulps: the octant reduction to
 * t = min/max in [0, 1], two argument halvings t <- t / (1 + sqrt(1 + t^2)) (|t| <= tan(pi/16)),
 * then the Taylor series of atan to t^27 (omitted term < 1e-19). atan2(0, 0) = 0; a non-finite
 * argument gives 0 (callers check finiteness).
 */
double gss_atan2(double y, double x);

/* ---- 3- and 6-vectors ---- */

/** Euclidean norm, computed with scaling so it neither overflows nor underflows. */
double gss_vec3_norm(const gss_vec3_t *a);
double gss_vec6_dot(const gss_vec6_t *a, const gss_vec6_t *b);
/** Euclidean norm, scaled as gss_vec3_norm. */
double gss_vec6_norm(const gss_vec6_t *a);

/* ---- 3x3 and 6x6 matrices ---- */

void gss_mat3_zero(gss_mat3_t *out);

void gss_mat6_zero(gss_mat6_t *out);
void gss_mat6_identity(gss_mat6_t *out);
/** out = a * b. */
void gss_mat6_mul(const gss_mat6_t *a, const gss_mat6_t *b, gss_mat6_t *out);
/** out = a^T. */
void gss_mat6_transpose(const gss_mat6_t *a, gss_mat6_t *out);
/** out = a * x. */
void gss_mat6_mul_vec(const gss_mat6_t *a, const gss_vec6_t *x, gss_vec6_t *out);
/** Infinity norm max_i sum_j |a_ij|. */
double gss_mat6_norm_inf(const gss_mat6_t *a);
/** Trace. */
double gss_mat6_trace(const gss_mat6_t *a);

/* ---- symmetric 6x6 helpers ---- */

/** out = (a + a^T) / 2. */
void gss_sym6_symmetrize(const gss_mat6_t *a, gss_mat6_t *out);
/** max_ij |a_ij - a_ji| / max(1e-300, max_ij |a_ij|): relative asymmetry, 0 if symmetric. */
double gss_sym6_asymmetry(const gss_mat6_t *a);
/** out = f * h * f^T for symmetric h, symmetrized exactly (propagating ellipsoid shapes).
 *  out may alias h (not f). */
void gss_sym6_congruence(const gss_mat6_t *f, const gss_mat6_t *h, gss_mat6_t *out);
/** l^T h l for symmetric h (upper triangle read); zero components of l cost nothing. */
double gss_sym6_quad(const gss_mat6_t *h, const gss_vec6_t *l);

/**
 * Cholesky factor: a = l * l^T with l lower triangular (upper part of l set to 0).
 * Reads only the lower triangle of a.
 * @return GSS_OK; GSS_EBADARG on NULL; GSS_ENONFINITE if an entry is not finite;
 *         GSS_ENOTPD if a pivot is <= 0 (a not positive definite to working precision);
 *         l is zeroed on failure.
 */
gss_status_t gss_chol6(const gss_mat6_t *a, gss_mat6_t *l);

/**
 * Positive-definiteness check by Cholesky without keeping the factor (the per-step check
 * of the bound updater). Same criterion and statuses as gss_chol6.
 */
gss_status_t gss_sym6_check_pd(const gss_mat6_t *a);

/**
 * Solve (l l^T) x = b with l from gss_chol6. x may alias b.
 * @return GSS_OK; GSS_EBADARG on NULL or a zero diagonal in l.
 */
gss_status_t gss_chol6_solve(const gss_mat6_t *l, const gss_vec6_t *b, gss_vec6_t *x);

/** Maximum number of cyclic Jacobi sweeps before GSS_ENOCONV (6x6 converges in <= 10). */
#define GSS_JACOBI_MAX_SWEEPS 40

/**
 * Eigenvalues (ascending) and optionally eigenvectors of a symmetric 6x6 matrix by the
 * cyclic Jacobi method. Uses the lower and upper triangle as given (call
 * gss_sym6_symmetrize first if a may be slightly asymmetric). A rotation is skipped when
 * |a_pq| <= eps * sqrt(|a_pp a_qq|) (the relative criterion that gives high relative
 * accuracy for scaled positive definite matrices, e.g. entries spread over 1e-8..1e8) or
 * when |a_pq| is below 1e-300 * ||a||; convergence is a sweep with no rotation.
 * @param eigvecs NULL, or columns = unit eigenvectors in the order of eigvals.
 * @return GSS_OK; GSS_EBADARG on NULL; GSS_ENONFINITE; GSS_ENOCONV after
 *         GSS_JACOBI_MAX_SWEEPS sweeps.
 */
gss_status_t gss_sym6_eig(const gss_mat6_t *a, double eigvals[6], gss_mat6_t *eigvecs);

/**
 * Weighted trace sum_i w_i h_ii of a 6x6 matrix (the diagonal weights of a bound rule).
 * Inline: the per-cycle bound update calls it several times a cycle.
 */
static inline double gss_sym6_weighted_trace(const double w[6], const gss_mat6_t *h)
{
    double sum = 0.0;
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        sum += w[i] * h->m[i][i];
    }
    return sum;
}

/**
 * out = a h + b g for symmetric h, g (upper triangle computed, mirrored); out may alias either.
 * Inline for the same reason.
 */
static inline void gss_sym6_combine(double a, const gss_mat6_t *h, double b, const gss_mat6_t *g, gss_mat6_t *out)
{
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = i; j < 6U; ++j) {
            const double v = (a * h->m[i][j]) + (b * g->m[i][j]);
            out->m[i][j] = v;
            out->m[j][i] = v;
        }
    }
}

/** 1 if every entry of a is finite, else 0. */
int gss_mat6_all_finite(const gss_mat6_t *a);

/* ---- small dense linear systems ---- */

/**
 * Solve sys->a X = sys->b in place by Gaussian elimination with row equilibration and
 * partial pivoting. Singular to working precision means a pivot below
 * n * DBL_EPSILON times the largest (equilibrated) entry: the reciprocal condition number is
 * then below ~1e-14 and the result would carry no correct digits.
 * @return GSS_OK (b holds X); GSS_EBADARG for NULL or sizes out of range; GSS_ENONFINITE;
 *         GSS_ESINGULAR.
 */
gss_status_t gss_dense_solve(gss_dense_t *sys);

#endif /* GSS_LINALG_H */
