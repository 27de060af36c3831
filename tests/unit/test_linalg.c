/* Unity suite for gss_linalg: scalar helpers, vectors, matrices, Cholesky, Jacobi, dense LU.
 * References: closed forms, libm, and numpy/scipy vectors from tests/ref/gen_vectors.py. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "gss_linalg.h"
#include "ref_vectors.h"
#include "test_util.h"
#include "unity.h"

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void) {}
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

static void test_sincos_deg_matches_libm(void)
{
    double worst = 0.0;
    double deg;
    for (deg = -720.0; deg <= 720.0; deg += 0.37) {
        double s;
        double c;
        const double rad = deg * (TEST_PI / 180.0);
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sincos_deg(deg, &s, &c));
        worst = fmax(worst, fmax(fabs(s - sin(rad)), fabs(c - cos(rad))));
    }
    REPORT("sincos_deg max |err| vs libm", worst);
    /* Both sides are within ~1 ulp (1.1e-16 for |x| <= 1); libm's own argument deg*pi/180
     * carries a rounding of up to ~|deg| * 1e-16 * pi/180 ~ 1.4e-15 at 720 deg. */
    TEST_ASSERT_TRUE(worst < 2.0e-15);
}

static void test_sincos_deg_exact_quadrants(void)
{
    double s;
    double c;
    /* Exact reduction in degrees gives exact zeros and ones at quadrant points. */
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sincos_deg(180.0, &s, &c));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, s);
    TEST_ASSERT_EQUAL_DOUBLE(-1.0, c);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sincos_deg(-90.0, &s, &c));
    TEST_ASSERT_EQUAL_DOUBLE(-1.0, s);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, c);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sincos_deg(45.0, &s, &c));
    TEST_ASSERT_DOUBLE_WITHIN(2.3e-16, sqrt(0.5), s); /* 2 ulp at 0.707 */
    TEST_ASSERT_DOUBLE_WITHIN(2.3e-16, sqrt(0.5), c);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sincos_deg(30.0, &s, &c));
    TEST_ASSERT_DOUBLE_WITHIN(2.3e-16, 0.5, s);
}

static void test_sincos_deg_rejects_bad_input(void)
{
    double s = 1.0;
    double c = 1.0;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_sincos_deg(NAN, &s, &c));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, s);
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_sincos_deg(INFINITY, &s, &c));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_sincos_deg(2.0e6, &s, &c));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_sincos_deg(1.0, NULL, &c));
}

static void test_vector_norms_do_not_overflow(void)
{
    const gss_vec3_t big = { { 3e200, 4e200, 0.0 } };
    const gss_vec3_t tiny = { { 3e-200, 0.0, 4e-200 } };
    const gss_vec6_t v = { { 1.0, 2.0, 2.0, 0.0, 4.0, 0.0 } };
    TEST_ASSERT_DOUBLE_WITHIN(5e200 * 1e-15, 5e200, gss_vec3_norm(&big));
    TEST_ASSERT_DOUBLE_WITHIN(5e-200 * 1e-15, 5e-200, gss_vec3_norm(&tiny));
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, 5.0, gss_vec6_norm(&v));
    TEST_ASSERT_EQUAL_DOUBLE(25.0, gss_vec6_dot(&v, &v));
    TEST_ASSERT_EQUAL_INT(0, gss_all_finite((const double[]){ 1.0, NAN }, 2U));
    TEST_ASSERT_EQUAL_INT(1, gss_all_finite((const double[]){ 1.0, -3.0 }, 2U));
}

static void fill_test_matrix(gss_mat6_t *a, double seed)
{
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            a->m[i][j] = sin(seed * (double)(7U * i + 3U * j + 1U));
        }
    }
}

static void test_mat6_products_and_aliasing(void)
{
    gss_mat6_t a;
    gss_mat6_t b;
    gss_mat6_t c;
    gss_mat6_t at;
    gss_mat6_t ref;
    size_t i;
    size_t j;
    size_t k;
    fill_test_matrix(&a, 0.3);
    fill_test_matrix(&b, 1.1);
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            double sum = 0.0;
            for (k = 0U; k < 6U; ++k) {
                sum += a.m[i][k] * b.m[k][j];
            }
            ref.m[i][j] = sum;
        }
    }
    gss_mat6_mul(&a, &b, &c);
    TEST_ASSERT_TRUE(rel_err_mat(&c.m[0][0], &ref.m[0][0], 6U, 6U, 6U) < 1e-15);
    c = a;
    gss_mat6_mul(&c, &b, &c); /* out aliases the left operand */
    TEST_ASSERT_TRUE(rel_err_mat(&c.m[0][0], &ref.m[0][0], 6U, 6U, 6U) < 1e-15);
    gss_mat6_transpose(&a, &at);
    gss_mat6_transpose(&at, &at);
    TEST_ASSERT_EQUAL_MEMORY(&a, &at, sizeof a);
    gss_sym6_congruence(&a, &b, &c); /* a b a^T, symmetrized */
    TEST_ASSERT_TRUE(gss_sym6_asymmetry(&c) == 0.0);
}

static void test_cholesky_closed_form(void)
{
    /* a = L L^T for a chosen L: the factor must come back. */
    gss_mat6_t l_ref;
    gss_mat6_t a;
    gss_mat6_t l;
    gss_vec6_t x_ref = { { 1.0, -2.0, 3.0, -4.0, 5.0, -6.0 } };
    gss_vec6_t b;
    gss_vec6_t x;
    size_t i;
    size_t j;
    size_t k;
    gss_mat6_zero(&l_ref);
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j <= i; ++j) {
            l_ref.m[i][j] = (i == j) ? 1.0 + (double)i : 0.25 * (double)(i + j) - 1.0;
        }
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            double sum = 0.0;
            for (k = 0U; k < 6U; ++k) {
                sum += l_ref.m[i][k] * l_ref.m[j][k];
            }
            a.m[i][j] = sum;
        }
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_chol6(&a, &l));
    /* cond(a) ~ 1e2: backward-stable factor agrees to ~1e2 eps. */
    TEST_ASSERT_TRUE(rel_err_mat(&l.m[0][0], &l_ref.m[0][0], 6U, 6U, 6U) < 1e-13);
    gss_mat6_mul_vec(&a, &x_ref, &b);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_chol6_solve(&l, &b, &x));
    for (i = 0U; i < 6U; ++i) {
        TEST_ASSERT_DOUBLE_WITHIN(1e-11, x_ref.v[i], x.v[i]);
    }
}

static void test_cholesky_graded_keeps_relative_accuracy(void)
{
    /* a = D (L L^T) D with D = diag(1e-4 .. 1e4): entries span 1e-8 .. 1e8 (km vs km/s
     * shapes). The factor is exactly D L, and Cholesky is invariant under this scaling, so
     * every entry must be accurate relative to its own scale d_i, not to max|a|. */
    gss_mat6_t l_ref;
    gss_mat6_t a;
    gss_mat6_t l;
    double d[6];
    double worst = 0.0;
    size_t i;
    size_t j;
    size_t k;
    gss_mat6_zero(&l_ref);
    for (i = 0U; i < 6U; ++i) {
        d[i] = pow(10.0, -4.0 + 1.6 * (double)i);
        for (j = 0U; j <= i; ++j) {
            l_ref.m[i][j] = (i == j) ? 2.0 : 0.3 * sin((double)(i + 2U * j));
        }
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            double sum = 0.0;
            for (k = 0U; k < 6U; ++k) {
                sum += l_ref.m[i][k] * l_ref.m[j][k];
            }
            a.m[i][j] = d[i] * sum * d[j];
        }
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_chol6(&a, &l));
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j <= i; ++j) {
            worst = fmax(worst, fabs(l.m[i][j] / d[i] - l_ref.m[i][j]));
        }
    }
    REPORT("cholesky graded max |L/d_i - L_ref|", worst);
    TEST_ASSERT_TRUE(worst < 1e-14); /* cond(L L^T) ~ 10: a few eps */
}

static void test_cholesky_rejects_not_pd(void)
{
    gss_mat6_t a;
    gss_mat6_t l;
    gss_mat6_identity(&a);
    a.m[4][4] = -1e-3;
    l.m[0][0] = 7.0;
    TEST_ASSERT_EQUAL_INT(GSS_ENOTPD, gss_chol6(&a, &l));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, l.m[0][0]); /* zeroed on failure */
    /* rank-deficient PSD: v v^T + diag(1,1,1,1,1,0) with v = e_5 direction... singular */
    gss_mat6_identity(&a);
    a.m[5][5] = 1.0;
    a.m[5][4] = 1.0;
    a.m[4][5] = 1.0;
    TEST_ASSERT_EQUAL_INT(GSS_ENOTPD, gss_chol6(&a, &l));
    gss_mat6_identity(&a);
    a.m[3][1] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_chol6(&a, &l));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_chol6(NULL, &l));
}

static void test_jacobi_against_lapack(void)
{
    size_t c;
    for (c = 0U; c < REF_COUNT(REF_SYM); ++c) {
        const ref_sym_t *r = &REF_SYM[c];
        gss_mat6_t a;
        gss_mat6_t v;
        double w[6];
        double norm = 0.0;
        double worst = 0.0;
        double resid = 0.0;
        double ortho = 0.0;
        size_t i;
        size_t j;
        size_t k;
        memcpy(a.m, r->a, sizeof a.m);
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sym6_eig(&a, w, &v));
        for (i = 0U; i < 6U; ++i) {
            norm = fmax(norm, fabs(r->eig[i]));
            worst = fmax(worst, fabs(w[i] - r->eig[i]));
        }
        for (k = 0U; k < 6U; ++k) { /* ||a v_k - w_k v_k|| and ||V^T V - I|| */
            for (i = 0U; i < 6U; ++i) {
                double av = 0.0;
                double vv = 0.0;
                for (j = 0U; j < 6U; ++j) {
                    av += a.m[i][j] * v.m[j][k];
                    vv += v.m[j][i] * v.m[j][k];
                }
                resid = fmax(resid, fabs(av - w[k] * v.m[i][k]));
                ortho = fmax(ortho, fabs(vv - ((i == k) ? 1.0 : 0.0)));
            }
        }
        printf("  jacobi %-22s |dw|/||a|| %.2e  resid/||a|| %.2e  orth %.2e\n", r->name, worst / norm, resid / norm,
               ortho);
        /* Both Jacobi and LAPACK are backward stable: |dw| <= c n eps ||a||, c ~ 10. */
        TEST_ASSERT_TRUE(worst <= 1e-14 * norm);
        TEST_ASSERT_TRUE(resid <= 1e-14 * norm);
        TEST_ASSERT_TRUE(ortho <= 1e-14);
        if (r->logdet != 0.0) {
            /* Relative accuracy of every eigenvalue (incl. 1e-8 ones of the graded case):
             * sum log w_i must equal log det from LAPACK's Cholesky, which is relatively
             * accurate for D M D. 6 eigenvalues x a few eps each. */
            double logsum = 0.0;
            for (i = 0U; i < 6U; ++i) {
                TEST_ASSERT_TRUE(w[i] > 0.0);
                logsum += log(w[i]);
            }
            REPORT("  |sum log w - logdet|", fabs(logsum - r->logdet));
            TEST_ASSERT_DOUBLE_WITHIN(1e-13, r->logdet, logsum);
        }
    }
}

static void test_jacobi_closed_form_and_errors(void)
{
    gss_mat6_t a;
    double w[6];
    size_t i;
    gss_mat6_zero(&a);
    for (i = 0U; i < 6U; ++i) {
        a.m[i][i] = 6.0 - (double)i; /* diagonal: sorted copy, exactly */
    }
    a.m[0][1] = 0.5; /* [[6, .5], [.5, 5]] block: 5.5 +- sqrt(0.5) */
    a.m[1][0] = 0.5;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sym6_eig(&a, w, NULL));
    /* sorted: 1, 2, 3, 4, 5.5 - sqrt(.5), 5.5 + sqrt(.5); untouched ones exactly */
    TEST_ASSERT_EQUAL_DOUBLE(1.0, w[0]);
    TEST_ASSERT_EQUAL_DOUBLE(3.0, w[2]);
    TEST_ASSERT_EQUAL_DOUBLE(4.0, w[3]);
    TEST_ASSERT_DOUBLE_WITHIN(4e-15, 5.5 - sqrt(0.5), w[4]);
    TEST_ASSERT_DOUBLE_WITHIN(4e-15, 5.5 + sqrt(0.5), w[5]);
    a.m[2][2] = INFINITY;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_sym6_eig(&a, w, NULL));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_sym6_eig(&a, NULL, NULL));
}

static void test_dense_solve(void)
{
    static gss_dense_t sys;
    double x_ref[21];
    double a_copy[21][21];
    double worst = 0.0;
    size_t i;
    size_t j;
    sys.n = 21U;
    sys.nrhs = 1U;
    for (i = 0U; i < 21U; ++i) {
        x_ref[i] = cos((double)i);
        for (j = 0U; j < 21U; ++j) {
            /* rows scaled over 1e-8..1e8, as a GEO Kronecker system can be */
            sys.a[i][j] = pow(10.0, (double)i * 0.8 - 8.0) * (sin((double)(i * 21U + j)) + ((i == j) ? 3.0 : 0.0));
            a_copy[i][j] = sys.a[i][j];
        }
    }
    for (i = 0U; i < 21U; ++i) {
        sys.b[i][0] = 0.0;
        for (j = 0U; j < 21U; ++j) {
            sys.b[i][0] += a_copy[i][j] * x_ref[j];
        }
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_dense_solve(&sys));
    for (i = 0U; i < 21U; ++i) {
        worst = fmax(worst, fabs(sys.b[i][0] - x_ref[i]));
    }
    REPORT("dense 21x21 row-graded |x - x_ref|", worst);
    TEST_ASSERT_TRUE(worst < 1e-12); /* equilibrated matrix has cond ~1e2 */

    sys.n = 3U;
    sys.nrhs = 1U;
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 3U; ++j) {
            sys.a[i][j] = (double)(i + j); /* rank 2 */
        }
        sys.b[i][0] = 1.0;
    }
    TEST_ASSERT_EQUAL_INT(GSS_ESINGULAR, gss_dense_solve(&sys));
    sys.n = 22U;
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_dense_solve(&sys));
    sys.n = 2U;
    sys.a[0][0] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_dense_solve(&sys));
}

static void test_status_names(void)
{
    TEST_ASSERT_EQUAL_STRING("ok", gss_status_name(GSS_OK));
    TEST_ASSERT_EQUAL_STRING("bad_tau", gss_status_name(GSS_ECFG_TAU));
    TEST_ASSERT_EQUAL_STRING("unknown", gss_status_name((gss_status_t)99));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_sincos_deg_matches_libm);
    RUN_TEST(test_sincos_deg_exact_quadrants);
    RUN_TEST(test_sincos_deg_rejects_bad_input);
    RUN_TEST(test_vector_norms_do_not_overflow);
    RUN_TEST(test_mat6_products_and_aliasing);
    RUN_TEST(test_cholesky_closed_form);
    RUN_TEST(test_cholesky_graded_keeps_relative_accuracy);
    RUN_TEST(test_cholesky_rejects_not_pd);
    RUN_TEST(test_jacobi_against_lapack);
    RUN_TEST(test_jacobi_closed_form_and_errors);
    RUN_TEST(test_dense_solve);
    RUN_TEST(test_status_names);
    return UNITY_END();
}
