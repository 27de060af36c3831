/* Unity suite for gss_control: gains (eqs. 17, 18, 22), closed loop (eqs. 19, 23), the
 * sampled-data loop, the thrust limit and configuration validation. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "gss_control.h"
#include "ref_vectors.h"
#include "test_util.h"
#include "unity.h"

static gss_matfun_work_t work;
static gss_ctrl_t ctrl;

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void) { memset(&ctrl, 0, sizeof ctrl); }
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

static void test_closed_loop_matches_paper_matrix_at_alpha_1(void)
{
    /* The matrix printed after eq. (19): per axis i, row 3+i has -s_ii/(2 tau) in column i
     * and -(s_ii + 1/(2 tau)) in column 3+i; rows 0..2 are [0 I]; all else zero. */
    gss_ctrl_config_t cfg;
    double paper[6][6];
    size_t i;
    size_t j;
    gss_ctrl_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_init(&ctrl, &cfg, &work));
    memset(paper, 0, sizeof paper);
    for (i = 0U; i < 3U; ++i) {
        paper[i][i + 3U] = 1.0;
        paper[i + 3U][i] = -0.5 / cfg.tau_s * cfg.s_per_s[i];
        paper[i + 3U][i + 3U] = -(cfg.s_per_s[i] + 0.5 / cfg.tau_s);
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            /* A~ - (A~ + S/2tau) cancels to rounding: a few ulp of s/(2 tau) ~ 1e-7
             * (ulp 1.3e-23) in the position columns, of 7e-4 (ulp 1.1e-19) in the velocity
             * columns. */
            const double tol = (j < 3U) ? 1e-22 : 5e-19;
            TEST_ASSERT_DOUBLE_WITHIN(tol, paper[i][j], ctrl.a_c.m[i][j]);
        }
    }
}

static void test_closed_loop_poles_at_alpha_1(void)
{
    /* Poles -s_ii and -1/(2 tau): -5e-4, -2e-4, -1.5e-4 and -2e-4 three times. */
    gss_ctrl_config_t cfg;
    gss_matn_t a;
    double re[GSS_MATN_MAX];
    double im[GSS_MATN_MAX];
    const double ref_re[6] = { -5e-4, -2e-4, -1.5e-4, -2e-4, -2e-4, -2e-4 };
    const double ref_im[6] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
    double err;
    gss_ctrl_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_init(&ctrl, &cfg, &work));
    gss_matn_from_mat6(&ctrl.a_c, &a);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_eig(&a, re, im, &work));
    err = eig_set_err(re, im, ref_re, ref_im, 6U);
    REPORT("paper poles max |dlambda|, 1/s", err);
    /* Axis 2 has s_22 = 1/(2 tau): a defective double pole, perturbed by rounding to
     * ~sqrt(eps) * |lambda| = 1.5e-8 * 2e-4 = 3e-12. Tolerance 1e-10 (5e-7 relative). */
    TEST_ASSERT_TRUE(err < 1e-10);
}

static void test_closed_loop_hurwitz_over_alpha_range(void)
{
    /* alpha in [0.8, 1.2], several stations: every pole in the open left half plane, and
     * (Lyapunov's theorem, independent of the eigen-solver) A_C^T P + P A_C = -I has P > 0. */
    static const double lambdas[] = { -170.0, 0.0, 45.0, 100.0 };
    double worst_re = -INFINITY;
    size_t c;
    int k;
    for (c = 0U; c < sizeof lambdas / sizeof lambdas[0]; ++c) {
        for (k = 0; k <= 40; ++k) {
            gss_ctrl_config_t cfg;
            gss_matn_t a;
            gss_mat6_t eye;
            gss_mat6_t p;
            gss_mat6_t l;
            double re[GSS_MATN_MAX];
            double im[GSS_MATN_MAX];
            size_t i;
            gss_ctrl_config_default(&cfg);
            cfg.lambda_deg = lambdas[c];
            cfg.alpha = GSS_ALPHA_MIN + (GSS_ALPHA_MAX - GSS_ALPHA_MIN) * (double)k / 40.0;
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_init(&ctrl, &cfg, &work));
            gss_matn_from_mat6(&ctrl.a_c, &a);
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_eig(&a, re, im, &work));
            for (i = 0U; i < 6U; ++i) {
                worst_re = fmax(worst_re, re[i]);
            }
            gss_mat6_identity(&eye);
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_lyap6(&ctrl.a_c, &eye, &p, &work));
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_chol6(&p, &l));
        }
    }
    REPORT("alpha in [0.8,1.2]: max Re(lambda), 1/s", worst_re);
    TEST_ASSERT_TRUE(worst_re < -1e-4);
}

static void test_gain_formula_eq22(void)
{
    /* K from eq. (22) written out independently: K = -[a A~ + S/2tau, a A_ + S + I/2tau]. */
    gss_geo_model_t m;
    gss_mat36_t k;
    const double s[3] = { 3e-4, 4e-4, 6e-4 };
    const double tau = 1800.0;
    const double alpha = 0.85;
    size_t i;
    size_t j;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_init(&m, -60.0, GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_gains(&m, s, tau, alpha, &k));
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 3U; ++j) {
            const double kx = -(alpha * m.a_tilde.m[i][j] + ((i == j) ? s[i] / (2.0 * tau) : 0.0));
            const double kv = -(alpha * m.a_under.m[i][j] + ((i == j) ? s[i] + 1.0 / (2.0 * tau) : 0.0));
            TEST_ASSERT_DOUBLE_WITHIN(1e-22, kx, k.m[i][j]);
            TEST_ASSERT_DOUBLE_WITHIN(1e-19, kv, k.m[i][j + 3U]);
        }
    }
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_ALPHA, gss_ctrl_gains(&m, s, tau, 1.3, &k));
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_TAU, gss_ctrl_gains(&m, s, 0.0, 1.0, &k));
}

static void test_sampled_loop_against_scipy(void)
{
    /* Phi = e^{AT} + (int e^{As} ds) B K from scipy (expm + quad_vec) for several T; the
     * design must accept exactly the periods with rho(Phi) < 1. */
    size_t c;
    for (c = 0U; c < REF_COUNT(REF_PHI); ++c) {
        const ref_phi_t *r = &REF_PHI[c];
        gss_ctrl_config_t cfg;
        gss_status_t st;
        gss_ctrl_config_default(&cfg);
        cfg.period_s = r->period_s;
        st = gss_ctrl_init(&ctrl, &cfg, &work);
        printf("  T = %7.0f s: rho %.15f (scipy %.15f) status %s\n", r->period_s, ctrl.spectral_radius,
               r->spectral_radius, gss_status_name(st));
        /* Phi's entries span 1e-8..1e4; expm and quadrature agree to ~1e-14 relative. The
         * eigenvalues include the defective pair (rho error ~ sqrt(eps) ~ 1e-8 relative). */
        TEST_ASSERT_TRUE(rel_err_mat(&ctrl.phi.m[0][0], &r->phi[0][0], 6U, 6U, 6U) < 1e-12);
        TEST_ASSERT_DOUBLE_WITHIN(1e-7 * r->spectral_radius, r->spectral_radius, ctrl.spectral_radius);
        if (r->spectral_radius < 1.0) {
            TEST_ASSERT_EQUAL_INT(GSS_OK, st);
            TEST_ASSERT_EQUAL_INT(1, ctrl.ready);
        } else {
            TEST_ASSERT_EQUAL_INT(GSS_EUNSTABLE, st);
            TEST_ASSERT_EQUAL_INT(0, ctrl.ready);
        }
    }
}

static void test_sampled_loop_tends_to_continuous_for_small_T(void)
{
    /* As T -> 0, Phi = I + A_C T + O(T^2) (first-order hold error of the ZOH). */
    gss_ctrl_config_t cfg;
    size_t i;
    size_t j;
    double worst = 0.0;
    gss_ctrl_config_default(&cfg);
    cfg.period_s = 1.0;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_init(&ctrl, &cfg, &work));
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            const double lin = ((i == j) ? 1.0 : 0.0) + ctrl.a_c.m[i][j] * cfg.period_s;
            worst = fmax(worst, fabs(ctrl.phi.m[i][j] - lin));
        }
    }
    REPORT("T = 1 s: max |Phi - (I + A_C T)|", worst);
    /* second-order term ~ |A_C|^2 T^2 / 2 <= (1 + 7e-4)^2 * 7e-4 / 2 ~ 4e-4 */
    TEST_ASSERT_TRUE(worst < 1e-3);
}

static void test_command_and_saturation(void)
{
    gss_ctrl_config_t cfg;
    gss_vec6_t z = { { 100.0, 200.0, 300.0, 0.0, 0.0, 0.0 } }; /* paper's Z0 */
    gss_vec3_t u;
    gss_vec3_t u_small;
    int sat = -1;
    double norm;
    size_t i;
    size_t j;
    gss_ctrl_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_init(&ctrl, &cfg, &work));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_command(&ctrl, &z, &u, &sat));
    TEST_ASSERT_EQUAL_INT(0, sat);
    for (i = 0U; i < 3U; ++i) {
        double ref = 0.0;
        for (j = 0U; j < 6U; ++j) {
            ref += ctrl.k.m[i][j] * z.v[j];
        }
        TEST_ASSERT_DOUBLE_WITHIN(1e-20, ref, u.v[i]);
    }
    u_small = u;
    /* A 1000x larger deviation saturates: |U| = umax, same direction. */
    for (i = 0U; i < 6U; ++i) {
        z.v[i] *= 1000.0;
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_command(&ctrl, &z, &u, &sat));
    TEST_ASSERT_EQUAL_INT(1, sat);
    norm = sqrt(u.v[0] * u.v[0] + u.v[1] * u.v[1] + u.v[2] * u.v[2]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-15 * cfg.umax_kmps2, cfg.umax_kmps2, norm);
    {
        const double ns = sqrt(u_small.v[0] * u_small.v[0] + u_small.v[1] * u_small.v[1] + u_small.v[2] * u_small.v[2]);
        for (i = 0U; i < 3U; ++i) {
            TEST_ASSERT_DOUBLE_WITHIN(1e-14, u_small.v[i] / ns, u.v[i] / norm);
        }
    }
    /* Non-finite deviation: status, zero command, never NaN out. */
    z.v[4] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_ctrl_command(&ctrl, &z, &u, &sat));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, u.v[0]);
    TEST_ASSERT_EQUAL_INT(0, sat);
    /* Huge but finite deviation: still a finite command at the limit (|K| < 1 keeps K z
     * finite and the norm is computed with scaling). */
    z.v[4] = 1e308;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_command(&ctrl, &z, &u, &sat));
    TEST_ASSERT_EQUAL_INT(1, sat);
    TEST_ASSERT_TRUE(isfinite(u.v[0]) && isfinite(u.v[1]) && isfinite(u.v[2]));
    norm = sqrt(u.v[0] * u.v[0] + u.v[1] * u.v[1] + u.v[2] * u.v[2]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-15 * cfg.umax_kmps2, cfg.umax_kmps2, norm);
}

static void test_config_validation_names_each_field(void)
{
    gss_ctrl_config_t base;
    gss_ctrl_config_t cfg;
    gss_vec6_t z = { { 1.0, 0.0, 0.0, 0.0, 0.0, 0.0 } };
    gss_vec3_t u;
    int sat;
    gss_ctrl_config_default(&base);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_config_validate(&base));
#define EXPECT_BAD(field_expr, code)                                                                                   \
    do {                                                                                                               \
        cfg = base;                                                                                                    \
        field_expr;                                                                                                    \
        TEST_ASSERT_EQUAL_INT((code), gss_ctrl_config_validate(&cfg));                                                 \
        TEST_ASSERT_EQUAL_INT((code), gss_ctrl_init(&ctrl, &cfg, &work));                                              \
        TEST_ASSERT_EQUAL_INT(0, ctrl.ready);                                                                          \
        TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_ctrl_command(&ctrl, &z, &u, &sat));                                     \
        TEST_ASSERT_EQUAL_DOUBLE(0.0, u.v[0]);                                                                         \
    } while (0)
    EXPECT_BAD(cfg.lambda_deg = 180.01, GSS_ECFG_LAMBDA);
    EXPECT_BAD(cfg.lambda_deg = -181.0, GSS_ECFG_LAMBDA);
    EXPECT_BAD(cfg.lambda_deg = NAN, GSS_ECFG_LAMBDA);
    EXPECT_BAD(cfg.s_per_s[1] = 0.0, GSS_ECFG_S);
    EXPECT_BAD(cfg.s_per_s[2] = -1e-4, GSS_ECFG_S);
    EXPECT_BAD(cfg.s_per_s[0] = INFINITY, GSS_ECFG_S);
    EXPECT_BAD(cfg.tau_s = 0.0, GSS_ECFG_TAU);
    EXPECT_BAD(cfg.tau_s = NAN, GSS_ECFG_TAU);
    EXPECT_BAD(cfg.alpha = 0.79, GSS_ECFG_ALPHA);
    EXPECT_BAD(cfg.alpha = 1.21, GSS_ECFG_ALPHA);
    EXPECT_BAD(cfg.alpha = NAN, GSS_ECFG_ALPHA);
    EXPECT_BAD(cfg.period_s = 0.0, GSS_ECFG_PERIOD);
    EXPECT_BAD(cfg.period_s = -60.0, GSS_ECFG_PERIOD);
    EXPECT_BAD(cfg.period_s = INFINITY, GSS_ECFG_PERIOD);
    EXPECT_BAD(cfg.umax_kmps2 = 0.0, GSS_ECFG_UMAX);
    EXPECT_BAD(cfg.umax_kmps2 = NAN, GSS_ECFG_UMAX);
#undef EXPECT_BAD
    /* Edges that are valid. */
    cfg = base;
    cfg.lambda_deg = -180.0;
    cfg.alpha = GSS_ALPHA_MAX;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_init(&ctrl, &cfg, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_ctrl_init(&ctrl, NULL, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_ctrl_config_validate(NULL));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_closed_loop_matches_paper_matrix_at_alpha_1);
    RUN_TEST(test_closed_loop_poles_at_alpha_1);
    RUN_TEST(test_closed_loop_hurwitz_over_alpha_range);
    RUN_TEST(test_gain_formula_eq22);
    RUN_TEST(test_sampled_loop_against_scipy);
    RUN_TEST(test_sampled_loop_tends_to_continuous_for_small_T);
    RUN_TEST(test_command_and_saturation);
    RUN_TEST(test_config_validation_names_each_field);
    return UNITY_END();
}
