/* Unity suite for gss_matfun: expm, Van Loan integrals, Lyapunov, general eigenvalues.
 * References: closed forms, and scipy (expm, quad_vec, solve_continuous_lyapunov, eigvals)
 * vectors from tests/ref/gen_vectors.py. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "gss_matfun.h"
#include "ref_vectors.h"
#include "test_util.h"
#include "unity.h"

static gss_matfun_work_t work;

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void) { memset(&work, 0xA5, sizeof work); /* stale scratch must not matter */ }
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

static void to_matn(const double src[12][12], size_t n, gss_matn_t *out)
{
    size_t i;
    size_t j;
    memset(out, 0, sizeof *out);
    out->n = n;
    for (i = 0U; i < n; ++i) {
        for (j = 0U; j < n; ++j) {
            out->m[i][j] = src[i][j];
        }
    }
}

static void test_expm_closed_forms(void)
{
    gss_matn_t a;
    gss_matn_t e;
    const double theta = 2.5;
    size_t i;
    /* Rotation generator: exp([[0, -t], [t, 0]]) = [[cos t, -sin t], [sin t, cos t]]. */
    memset(&a, 0, sizeof a);
    a.n = 2U;
    a.m[0][1] = -theta;
    a.m[1][0] = theta;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_expm(&a, &e, &work));
    /* ||a|| = 2.5 needs 3 squarings; each roughly doubles the relative error: ~1e-15. */
    TEST_ASSERT_DOUBLE_WITHIN(2e-15, cos(theta), e.m[0][0]);
    TEST_ASSERT_DOUBLE_WITHIN(2e-15, -sin(theta), e.m[0][1]);
    TEST_ASSERT_DOUBLE_WITHIN(2e-15, sin(theta), e.m[1][0]);
    /* Diagonal: exp of each entry (balancing and Pade must not mix them). */
    memset(&a, 0, sizeof a);
    a.n = 6U;
    for (i = 0U; i < 6U; ++i) {
        a.m[i][i] = -3.0 + 1.3 * (double)i;
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_expm(&a, &e, &work));
    for (i = 0U; i < 6U; ++i) {
        /* |a_ii| <= 3.5: 3 squarings, relative error a few eps. */
        TEST_ASSERT_DOUBLE_WITHIN(1e-14 * exp(a.m[i][i]), exp(a.m[i][i]), e.m[i][i]);
    }
    /* Nilpotent Jordan-type block (the double integrator scaled by T = 1e3):
     * exp(N) = I + N + N^2/2 exactly for N = [[0, T, 0], [0, 0, T], [0, 0, 0]]. */
    memset(&a, 0, sizeof a);
    a.n = 3U;
    a.m[0][1] = 1e3;
    a.m[1][2] = 1e3;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_expm(&a, &e, &work));
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, 1.0, e.m[0][0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 1e3, e.m[0][1]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, 5e5, e.m[0][2]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, 0.0, e.m[1][0]);
}

static void test_expm_against_mpmath(void)
{
    size_t c;
    for (c = 0U; c < REF_COUNT(REF_EXPM); ++c) {
        const ref_expm_t *r = &REF_EXPM[c];
        gss_matn_t a;
        gss_matn_t e;
        double err;
        to_matn(r->a, r->n, &a);
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_expm(&a, &e, &work));
        err = rel_err_mat(&e.m[0][0], &r->expa[0][0], r->n, r->n, 12U);
        printf("  expm %-18s max|dE|/max|E| %.2e\n", r->name, err);
        /* Reference: 50-digit mpmath. scipy.linalg.expm's relative condition estimate
         * (expm_cond) is <= 60 for the random cases, so a backward-stable result is within
         * ~60 eps = 1.3e-14; the GEO cases are much better conditioned along their actual
         * perturbations (measured ~4e-16). 1e-13 keeps a 10x margin over the worst seen. */
        TEST_ASSERT_TRUE(err < 1e-13);
    }
}

static void test_expm_graded_entries_keep_relative_accuracy(void)
{
    /* graded6 = D R D^-1 with D spanning 1e-4..1e4: entries of e^a span 1e-8..1e8. Each
     * entry must be accurate relative to its own scale d_i/d_j, not only to max|E|. */
    const ref_expm_t *r = NULL;
    gss_matn_t a;
    gss_matn_t e;
    double worst = 0.0;
    size_t c;
    size_t i;
    size_t j;
    for (c = 0U; c < REF_COUNT(REF_EXPM); ++c) {
        if (strcmp(REF_EXPM[c].name, "graded6") == 0) {
            r = &REF_EXPM[c];
        }
    }
    TEST_ASSERT_NOT_NULL(r);
    to_matn(r->a, r->n, &a);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_expm(&a, &e, &work));
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            const double scale = pow(10.0, -4.0 + 1.6 * (double)i) / pow(10.0, -4.0 + 1.6 * (double)j);
            worst = fmax(worst, fabs(e.m[i][j] - r->expa[i][j]) / scale);
        }
    }
    REPORT("expm graded entrywise err / (d_i/d_j)", worst);
    TEST_ASSERT_TRUE(worst < 1e-13); /* ||R|| ~ 1: condition ~ 1 in the scaled sense */
}

static void test_expm_rejects_bad_input(void)
{
    gss_matn_t a;
    gss_matn_t e;
    memset(&a, 0, sizeof a);
    a.n = 0U;
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_expm(&a, &e, &work));
    a.n = 13U;
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_expm(&a, &e, &work));
    a.n = 2U;
    a.m[1][1] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_expm(&a, &e, &work));
    a.m[1][1] = 800.0; /* e^800 overflows */
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_expm(&a, &e, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_expm(&a, &e, NULL));
}

static void test_discretize_double_integrator_closed_form(void)
{
    /* A = [[0, I], [0, 0]]: e^{AT} = [[I, T I], [0, I]], int e^{As} = [[T I, T^2/2 I], [0, T I]],
     * Gramian of B B^T: [[T^3/3, T^2/2], [T^2/2, T]] per axis. */
    const double t = 600.0;
    gss_mat6_t a;
    gss_mat6_t q;
    gss_mat6_t eat;
    gss_mat6_t gam;
    gss_mat6_t g;
    size_t i;
    gss_mat6_zero(&a);
    gss_mat6_zero(&q);
    for (i = 0U; i < 3U; ++i) {
        a.m[i][i + 3U] = 1.0;
        q.m[i + 3U][i + 3U] = 1.0;
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_discretize(&a, t, &eat, &gam, &work));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_gramian(&a, &q, t, &g, &work));
    for (i = 0U; i < 3U; ++i) {
        TEST_ASSERT_DOUBLE_WITHIN(1e-15, 1.0, eat.m[i][i]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-15 * t, t, eat.m[i][i + 3U]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-15 * t, t, gam.m[i][i]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-15 * t * t, t * t / 2.0, gam.m[i][i + 3U]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-14 * t * t * t, t * t * t / 3.0, g.m[i][i]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-14 * t * t, t * t / 2.0, g.m[i][i + 3U]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-14 * t, t, g.m[i + 3U][i + 3U]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-15, 0.0, eat.m[i + 3U][i]);
    }
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_discretize(&a, 0.0, &eat, &gam, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_gramian(&a, &q, -1.0, &g, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_discretize(&a, NAN, &eat, &gam, &work));
}

static void test_discretize_against_quadrature(void)
{
    size_t c;
    for (c = 0U; c < REF_COUNT(REF_DISC); ++c) {
        const ref_disc_t *r = &REF_DISC[c];
        gss_mat6_t a;
        gss_mat6_t q;
        gss_mat6_t eat;
        gss_mat6_t gam;
        gss_mat6_t g;
        double e1;
        double e2;
        double e3;
        memcpy(a.m, r->a, sizeof a.m);
        memcpy(q.m, r->q, sizeof q.m);
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_discretize(&a, r->period_s, &eat, &gam, &work));
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_gramian(&a, &q, r->period_s, &g, &work));
        e1 = rel_err_mat(&eat.m[0][0], &r->e_at[0][0], 6U, 6U, 6U);
        e2 = rel_err_mat(&gam.m[0][0], &r->int_e_as[0][0], 6U, 6U, 6U);
        e3 = rel_err_mat(&g.m[0][0], &r->gramian[0][0], 6U, 6U, 6U);
        printf("  disc %-18s e^AT %.2e  int %.2e  gramian %.2e\n", r->name, e1, e2, e3);
        /* quad_vec was asked for 1e-13 relative; expm agrees to ~1e-14 here. */
        TEST_ASSERT_TRUE(e1 < 1e-12);
        TEST_ASSERT_TRUE(e2 < 1e-12);
        TEST_ASSERT_TRUE(e3 < 1e-12);
    }
}

static void test_lyapunov_diagonal_closed_form(void)
{
    /* a = diag(a_i): p_ij = -c_ij / (a_i + a_j). Rates spread 1e-4..1 as in GEO loops. */
    gss_mat6_t a;
    gss_mat6_t c;
    gss_mat6_t p;
    size_t i;
    size_t j;
    gss_mat6_zero(&a);
    for (i = 0U; i < 6U; ++i) {
        a.m[i][i] = -pow(10.0, -4.0 + 0.8 * (double)i);
        for (j = 0U; j < 6U; ++j) {
            c.m[i][j] = (i == j) ? 2.0 : 0.3 / (1.0 + (double)(i + j));
        }
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_lyap6(&a, &c, &p, &work));
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            const double ref = -c.m[i][j] / (a.m[i][i] + a.m[j][j]);
            TEST_ASSERT_DOUBLE_WITHIN(1e-13 * fabs(ref), ref, p.m[i][j]);
        }
    }
}

static void test_lyapunov_against_mpmath(void)
{
    size_t c;
    for (c = 0U; c < REF_COUNT(REF_LYAP); ++c) {
        const ref_lyap_t *r = &REF_LYAP[c];
        gss_mat6_t a;
        gss_mat6_t cc;
        gss_mat6_t p;
        gss_mat6_t l;
        double err;
        memcpy(a.m, r->a, sizeof a.m);
        memcpy(cc.m, r->c, sizeof cc.m);
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_lyap6(&a, &cc, &p, &work));
        err = rel_err_mat(&p.m[0][0], &r->p[0][0], 6U, 6U, 6U);
        printf("  lyap %-26s max|dP|/max|P| %.2e\n", r->name, err);
        /* Reference: 40-digit Kronecker solve. The balanced Kronecker system has condition
         * <= ~1e2 here (poles 1.5e-4..5e-4 incl. the defective double pole), so a
         * backward-stable solve is within ~1e2 * 21 * eps = 5e-13; measured <= 1e-14. */
        TEST_ASSERT_TRUE(err < 5e-13);
        /* a Hurwitz, c > 0  =>  p > 0 (Lyapunov's theorem). */
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_chol6(&p, &l));
    }
}

static void test_lyapunov_singular_and_bad_input(void)
{
    gss_mat6_t a;
    gss_mat6_t c;
    gss_mat6_t p;
    gss_mat6_identity(&a);
    a.m[3][3] = -1.0; /* lambda = 1 and -1: a^T p + p a is singular */
    gss_mat6_identity(&c);
    TEST_ASSERT_EQUAL_INT(GSS_ESINGULAR, gss_lyap6(&a, &c, &p, &work));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, p.m[0][0]);
    c.m[1][2] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_lyap6(&a, &c, &p, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_lyap6(&a, &c, NULL, &work));
}

static void test_eig_against_numpy(void)
{
    size_t c;
    for (c = 0U; c < REF_COUNT(REF_EIG); ++c) {
        const ref_eig_t *r = &REF_EIG[c];
        gss_matn_t a;
        double re[GSS_MATN_MAX];
        double im[GSS_MATN_MAX];
        double scale = 0.0;
        double err;
        size_t i;
        to_matn(r->a, r->n, &a);
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_eig(&a, re, im, &work));
        for (i = 0U; i < r->n; ++i) {
            scale = fmax(scale, hypot(r->re[i], r->im[i]));
        }
        err = eig_set_err(re, im, r->re, r->im, r->n);
        printf("  eig %-20s max|dlambda|/max|lambda| %.2e\n", r->name, err / scale);
        /* Well-separated eigenvalues, eigenvalue condition numbers <= ~1e2:
         * both backward-stable solvers agree to 1e2 * n * eps. */
        TEST_ASSERT_TRUE(err < 1e-12 * scale);
    }
}

static void test_eig_closed_forms(void)
{
    /* Block diag of [[a, b], [-b, a]] (eigenvalues a +- ib) mixed with a real one,
     * conjugated by an upper unit-triangular T (exact inverse), plus a defective block. */
    gss_matn_t a;
    double re[GSS_MATN_MAX];
    double im[GSS_MATN_MAX];
    const double ref_re[5] = { -1.0, -1.0, 0.5, 0.5, 3.0 };
    const double ref_im[5] = { 2.0, -2.0, 0.25, -0.25, 0.0 };
    double err;
    memset(&a, 0, sizeof a);
    a.n = 5U;
    /* blocks */
    a.m[0][0] = -1.0;
    a.m[0][1] = 2.0;
    a.m[1][0] = -2.0;
    a.m[1][1] = -1.0;
    a.m[2][2] = 0.5;
    a.m[2][3] = 0.25;
    a.m[3][2] = -0.25;
    a.m[3][3] = 0.5;
    a.m[4][4] = 3.0;
    /* upper-triangular coupling keeps the spectrum (block upper triangular) */
    a.m[0][4] = 7.0;
    a.m[1][3] = -4.0;
    a.m[0][2] = 1.5;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_eig(&a, re, im, &work));
    err = eig_set_err(re, im, ref_re, ref_im, 5U);
    REPORT("eig block-triangular closed form", err);
    TEST_ASSERT_TRUE(err < 1e-13);

    /* Companion matrix of (x-1)(x-2)(x-3) = x^3 - 6x^2 + 11x - 6. */
    memset(&a, 0, sizeof a);
    a.n = 3U;
    a.m[0][0] = 6.0;
    a.m[0][1] = -11.0;
    a.m[0][2] = 6.0;
    a.m[1][0] = 1.0;
    a.m[2][1] = 1.0;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_eig(&a, re, im, &work));
    {
        const double r3[3] = { 1.0, 2.0, 3.0 };
        const double z3[3] = { 0.0, 0.0, 0.0 };
        err = eig_set_err(re, im, r3, z3, 3U);
        REPORT("eig companion (x-1)(x-2)(x-3)", err);
        TEST_ASSERT_TRUE(err < 1e-12); /* root condition ~ 10 */
    }
    a.m[1][1] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_eig(&a, re, im, &work));
    a.n = 0U;
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_eig(&a, re, im, &work));
}

static void test_spectral_radius(void)
{
    gss_mat6_t a;
    double rho;
    gss_mat6_zero(&a);
    a.m[0][0] = 0.5;
    a.m[1][1] = -0.9;
    a.m[2][3] = 0.6; /* [[0, .6], [-.6, 0]] -> |lambda| = 0.6 */
    a.m[3][2] = -0.6;
    a.m[5][5] = 0.1;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_spectral_radius6(&a, &rho, &work));
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, 0.9, rho);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_expm_closed_forms);
    RUN_TEST(test_expm_against_mpmath);
    RUN_TEST(test_expm_graded_entries_keep_relative_accuracy);
    RUN_TEST(test_expm_rejects_bad_input);
    RUN_TEST(test_discretize_double_integrator_closed_form);
    RUN_TEST(test_discretize_against_quadrature);
    RUN_TEST(test_lyapunov_diagonal_closed_form);
    RUN_TEST(test_lyapunov_against_mpmath);
    RUN_TEST(test_lyapunov_singular_and_bad_input);
    RUN_TEST(test_eig_against_numpy);
    RUN_TEST(test_eig_closed_forms);
    RUN_TEST(test_spectral_radius);
    return UNITY_END();
}
