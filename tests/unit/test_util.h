/* Helpers shared by the Unity suites: comparisons of whole matrices and eigenvalue sets.
 * Each returns the measured error so a test can both assert and print it. */
#ifndef TEST_UTIL_H
#define TEST_UTIL_H

#include <math.h>
#include <stddef.h>
#include <stdio.h>

/* max_ij |a_ij - b_ij| / max_ij |b_ij| for row-major arrays with row stride `stride`. */
static inline double rel_err_mat(const double *a, const double *b, size_t rows, size_t cols, size_t stride)
{
    double diff = 0.0;
    double scale = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < rows; ++i) {
        for (j = 0U; j < cols; ++j) {
            const double d = fabs(a[i * stride + j] - b[i * stride + j]);
            const double s = fabs(b[i * stride + j]);
            diff = (d > diff) ? d : diff;
            scale = (s > scale) ? s : scale;
        }
    }
    return diff / ((scale > 0.0) ? scale : 1.0);
}

/* Largest distance from each reference eigenvalue to a distinct computed one (greedy
 * nearest matching; adequate for the well-separated or exactly repeated sets used here). */
static inline double eig_set_err(const double *re, const double *im, const double *ref_re, const double *ref_im,
                                 size_t n)
{
    int used[16] = { 0 };
    double worst = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < n; ++i) {
        double best = INFINITY;
        size_t best_j = 0U;
        for (j = 0U; j < n; ++j) {
            if (!used[j]) {
                const double d = hypot(re[j] - ref_re[i], im[j] - ref_im[i]);
                if (d < best) {
                    best = d;
                    best_j = j;
                }
            }
        }
        used[best_j] = 1;
        worst = (best > worst) ? best : worst;
    }
    return worst;
}

#define TEST_PI 3.14159265358979323846

#define REPORT(name, value) printf("  %-40s %.3e\n", (name), (value))

/* A flight configuration with one field changed must fail validation and init with `code`.
 * Uses the caller's locals: cfg (a good gss_flight_config_t), bad (scratch), fl (a gss_flight_t)
 * and work (a gss_matfun_work_t). */
#define EXPECT_BAD_FLIGHT(field_assignment, code)                                                                      \
    do {                                                                                                               \
        bad = cfg;                                                                                                     \
        field_assignment;                                                                                              \
        TEST_ASSERT_EQUAL_INT((code), gss_flight_config_validate(&bad));                                               \
        TEST_ASSERT_EQUAL_INT((code), gss_flight_init(&fl, &bad, &work));                                              \
    } while (0)

#endif /* TEST_UTIL_H */
