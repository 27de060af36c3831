/* Unity suite for gss_geo: station point, eq. (7) against closed forms and against a
 * numerical Jacobian of the nonlinear eq. (5). */
#include <float.h>
#include <math.h>
#include <string.h>

#include "gss_geo.h"
#include "test_util.h"
#include "unity.h"

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void) {}
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

static gss_geo_model_t model;

static void test_station_point_is_an_equilibrium(void)
{
    static const double lambdas[] = { -180.0, -97.5, 0.0, 45.0, 135.0, 180.0 };
    size_t c;
    for (c = 0U; c < sizeof lambdas / sizeof lambdas[0]; ++c) {
        const gss_vec3_t zero = { { 0.0, 0.0, 0.0 } };
        gss_vec3_t acc;
        const double lam = lambdas[c] * TEST_PI / 180.0;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_init(&model, lambdas[c], GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS));
        /* r_S from mu/eps^2 = r^3 in closed form (libm cbrt) */
        TEST_ASSERT_DOUBLE_WITHIN(1e-10, cbrt(GSS_MU_EARTH_KM3PS2 / (GSS_EARTH_RATE_RADPS * GSS_EARTH_RATE_RADPS)),
                                  model.r_s_km);
        TEST_ASSERT_DOUBLE_WITHIN(1e-10, model.r_s_km * cos(lam), model.r_station_km.v[0]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-10, model.r_s_km * sin(lam), model.r_station_km.v[1]);
        TEST_ASSERT_EQUAL_DOUBLE(0.0, model.r_station_km.v[2]);
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_accel(&model, &model.r_station_km, &zero, NULL, &acc));
        /* Gravity and centrifugal terms are each mu/r^2 = 2.24e-4 km/s^2 and cancel:
         * the residual is rounding, a few ulp of 2.24e-4 (~5e-20 each). */
        TEST_ASSERT_DOUBLE_WITHIN(1e-18, 0.0, acc.v[0]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-18, 0.0, acc.v[1]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-18, 0.0, acc.v[2]);
    }
    /* The paper's r_S = 42164 km is the same station to within 0.2 km. */
    TEST_ASSERT_DOUBLE_WITHIN(0.2, 42164.0, model.r_s_km);
}

static void test_linearization_closed_form_at_greenwich(void)
{
    /* lambda = 0: r_S = (r, 0, 0), A~ = eps^2 diag(3, 0, -1), A_ = 2 eps [[0,1,0],[-1,0,0],0]. */
    const double eps = GSS_EARTH_RATE_RADPS;
    size_t i;
    size_t j;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_init(&model, 0.0, GSS_MU_EARTH_KM3PS2, eps));
    TEST_ASSERT_DOUBLE_WITHIN(1e-23, 3.0 * eps * eps, model.a_tilde.m[0][0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-23, 0.0, model.a_tilde.m[1][1]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-23, -eps * eps, model.a_tilde.m[2][2]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-23, 0.0, model.a_tilde.m[0][1]);
    TEST_ASSERT_EQUAL_DOUBLE(2.0 * eps, model.a_under.m[0][1]);
    TEST_ASSERT_EQUAL_DOUBLE(-2.0 * eps, model.a_under.m[1][0]);
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 3U; ++j) {
            TEST_ASSERT_EQUAL_DOUBLE((i == j) ? 1.0 : 0.0, model.a.m[i][j + 3U]);
            TEST_ASSERT_EQUAL_DOUBLE(0.0, model.a.m[i][j]);
            TEST_ASSERT_EQUAL_DOUBLE(model.a_tilde.m[i][j], model.a.m[i + 3U][j]);
            TEST_ASSERT_EQUAL_DOUBLE(model.a_under.m[i][j], model.a.m[i + 3U][j + 3U]);
            TEST_ASSERT_EQUAL_DOUBLE((i == j) ? 1.0 : 0.0, model.b_t.m[i][j + 3U]);
            TEST_ASSERT_EQUAL_DOUBLE(0.0, model.b_t.m[i][j]);
        }
    }
}

static void test_linearization_matches_numerical_jacobian(void)
{
    static const double lambdas[] = { -180.0, -97.5, 0.0, 45.0, 135.0, 180.0 };
    /* Central differences: position step 0.25 km, velocity step 1e-3 km/s. Truncation error
     * ~ h^2 |f'''| / 6 with |f'''| ~ 15 mu / r^5 = 4.5e-17: ~5e-19 km/s^2 per km; rounding
     * ~ 4 ulp(2.2e-4) / (2h) ~ 2e-19 (position) and ~5e-17 (velocity, h = 1e-3). The
     * tolerances, 5e-18 (A~ entries are ~8e-9) and 5e-15 (A_ ~1.5e-4), keep a 10x margin. */
    const double h_pos = 0.25;
    const double h_vel = 1e-3;
    size_t c;
    for (c = 0U; c < sizeof lambdas / sizeof lambdas[0]; ++c) {
        double worst_pos = 0.0;
        double worst_vel = 0.0;
        size_t col;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_init(&model, lambdas[c], GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS));
        for (col = 0U; col < 6U; ++col) {
            gss_vec3_t rp = model.r_station_km;
            gss_vec3_t rm = model.r_station_km;
            gss_vec3_t vp = { { 0.0, 0.0, 0.0 } };
            gss_vec3_t vm = { { 0.0, 0.0, 0.0 } };
            gss_vec3_t ap;
            gss_vec3_t am;
            const double h = (col < 3U) ? h_pos : h_vel;
            size_t row;
            if (col < 3U) {
                rp.v[col] += h;
                rm.v[col] -= h;
            } else {
                vp.v[col - 3U] += h;
                vm.v[col - 3U] -= h;
            }
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_accel(&model, &rp, &vp, NULL, &ap));
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_accel(&model, &rm, &vm, NULL, &am));
            for (row = 0U; row < 3U; ++row) {
                const double num = (ap.v[row] - am.v[row]) / (2.0 * h);
                const double err = fabs(num - model.a.m[row + 3U][col]);
                if (col < 3U) {
                    worst_pos = fmax(worst_pos, err);
                } else {
                    worst_vel = fmax(worst_vel, err);
                }
            }
        }
        printf("  lambda %7.1f: |A~ - J| %.2e  |A_ - J| %.2e\n", lambdas[c], worst_pos, worst_vel);
        TEST_ASSERT_TRUE(worst_pos < 5e-18);
        TEST_ASSERT_TRUE(worst_vel < 5e-15);
    }
}

static void test_control_input_enters_as_acceleration(void)
{
    const gss_vec3_t v = { { 0.01, -0.02, 0.003 } };
    const gss_vec3_t u = { { 1e-6, -2e-6, 3e-6 } };
    gss_vec3_t a0;
    gss_vec3_t a1;
    size_t i;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_init(&model, 45.0, GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_accel(&model, &model.r_station_km, &v, NULL, &a0));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_accel(&model, &model.r_station_km, &v, &u, &a1));
    for (i = 0U; i < 3U; ++i) {
        TEST_ASSERT_DOUBLE_WITHIN(1e-19, u.v[i], a1.v[i] - a0.v[i]);
    }
    /* Coriolis: 2 eps (v_y, -v_x, 0) at the equilibrium. */
    TEST_ASSERT_DOUBLE_WITHIN(1e-18, 2.0 * GSS_EARTH_RATE_RADPS * v.v[1], a0.v[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-18, -2.0 * GSS_EARTH_RATE_RADPS * v.v[0], a0.v[1]);
}

static void test_bad_input(void)
{
    const gss_vec3_t zero = { { 0.0, 0.0, 0.0 } };
    const gss_vec3_t bad = { { NAN, 0.0, 0.0 } };
    gss_vec3_t acc;
    gss_vec6_t z;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_LAMBDA, gss_geo_init(&model, 180.5, GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, model.r_s_km); /* zeroed */
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_LAMBDA, gss_geo_init(&model, NAN, GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS));
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_geo_init(&model, 0.0, -1.0, GSS_EARTH_RATE_RADPS));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_geo_init(NULL, 0.0, GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_init(&model, -180.0, GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_geo_accel(&model, &zero, &zero, NULL, &acc));
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_geo_accel(&model, &bad, &zero, NULL, &acc));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, acc.v[0]);
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_geo_deviation(&model, &bad, &zero, &z));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_geo_deviation(&model, &model.r_station_km, &zero, &z));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, z.v[0]);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, z.v[1]);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_station_point_is_an_equilibrium);
    RUN_TEST(test_linearization_closed_form_at_greenwich);
    RUN_TEST(test_linearization_matches_numerical_jacobian);
    RUN_TEST(test_control_input_enters_as_acceleration);
    RUN_TEST(test_bad_input);
    return UNITY_END();
}
