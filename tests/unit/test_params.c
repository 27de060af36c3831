/* Unity suite for the parameter declarations (gss_params.h): every declared field is checked by
 * gss_flight_config_validate with its declared status, just outside its declared range and when
 * not finite; the range checks' open and closed ends; and spot checks of ranges fixed outside
 * the declarations (the paper's robustness interval, the circle, the series' epoch range). */
#include <float.h>
#include <math.h>
#include <string.h>

#include "gss_flight.h"
#include "gss_param_check.h"
#include "unity.h"

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void) {}
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

/* A valid configuration that reads every parameter: the box law, current fixes. */
static void base(gss_flight_config_t *cfg)
{
    gss_flight_config_default(cfg);
    cfg->sk.law = GSS_LAW_BOX;
    cfg->max_fix_age_s = 0.0;
}

/* Set one field of a copy of the base to x and validate it. */
static void set_number(double *field, double x) { *field = x; }
static void set_triple(double *field, double x) { field[1] = x; } /* the middle one: each is checked */
static void set_count(unsigned int *field, double x)
{
    /* cppcheck-suppress floatConversionOverflow ; the conversion runs only for x below 2^32 - 1 */
    *field = (x < GSS_PARAM_COUNT_MAX) ? (unsigned int)x : 4294967295U;
}

/* The field (by kind) outside its range must give the entry's status. */
#define EXPECT_OUTSIDE_NUMBER(cfg, field, lo, hi, lo_open, status, flag)                                               \
    {                                                                                                                  \
        gss_flight_config_t c = cfg;                                                                                   \
        set_number(&field, NAN);                                                                                       \
        TEST_ASSERT_EQUAL_INT_MESSAGE(status, gss_flight_config_validate(&cfg), flag " not finite");                   \
        cfg = c;                                                                                                       \
        set_number(&field, (lo_open) ? (lo) : nextafter((lo), -INFINITY));                                             \
        TEST_ASSERT_EQUAL_INT_MESSAGE(status, gss_flight_config_validate(&cfg), flag " below the range");              \
        cfg = c;                                                                                                       \
        if ((hi) < DBL_MAX) {                                                                                          \
            set_number(&field, nextafter((hi), INFINITY));                                                             \
            TEST_ASSERT_EQUAL_INT_MESSAGE(status, gss_flight_config_validate(&cfg), flag " above the range");          \
            cfg = c;                                                                                                   \
        }                                                                                                              \
    }
#define EXPECT_OUTSIDE_TRIPLE(cfg, field, lo, hi, lo_open, status, flag)                                               \
    {                                                                                                                  \
        gss_flight_config_t c = cfg;                                                                                   \
        set_triple(field, NAN);                                                                                        \
        TEST_ASSERT_EQUAL_INT_MESSAGE(status, gss_flight_config_validate(&cfg), flag " not finite");                   \
        cfg = c;                                                                                                       \
        set_triple(field, (lo_open) ? (lo) : nextafter((lo), -INFINITY));                                              \
        TEST_ASSERT_EQUAL_INT_MESSAGE(status, gss_flight_config_validate(&cfg), flag " below the range");              \
        cfg = c;                                                                                                       \
    }
#define EXPECT_OUTSIDE_COUNT(cfg, field, lo, hi, lo_open, status, flag)                                                \
    {                                                                                                                  \
        gss_flight_config_t c = cfg;                                                                                   \
        (void)(lo_open);                                                                                               \
        set_count(&field, (lo) - 1.0);                                                                                 \
        TEST_ASSERT_EQUAL_INT_MESSAGE(status, gss_flight_config_validate(&cfg), flag " below the range");              \
        cfg = c;                                                                                                       \
        if ((hi) < GSS_PARAM_COUNT_MAX) {                                                                              \
            set_count(&field, (hi) + 1.0);                                                                             \
            TEST_ASSERT_EQUAL_INT_MESSAGE(status, gss_flight_config_validate(&cfg), flag " above the range");          \
            cfg = c;                                                                                                   \
        }                                                                                                              \
    }
#define EXPECT_OUTSIDE_RULE(cfg, field, lo, hi, lo_open, status, flag) /* the bound design's (test_bounds) */
#define EXPECT_OUTSIDE_LAW(cfg, field, lo, hi, lo_open, status, flag)  /* below */

#define CHECK_ENTRY(prefix, o, flag, field, kind, unit, lo, hi, lo_open, status, law, help, rule, scenario)            \
    EXPECT_OUTSIDE_##kind(o, o.prefix field, lo, hi, lo_open, status, "--" flag)
#define CHECK_CTRL(...) CHECK_ENTRY(ctrl., __VA_ARGS__)
#define CHECK_TOP(...) CHECK_ENTRY(, __VA_ARGS__)
#define CHECK_BOX(...) CHECK_ENTRY(sk., __VA_ARGS__)
#define CHECK_MODEL(...) CHECK_ENTRY(sk.model., __VA_ARGS__)

static void test_every_declared_field_is_checked_with_its_status(void)
{
    gss_flight_config_t cfg;
    base(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_config_validate(&cfg));
    GSS_PARAMS_CTRL(CHECK_CTRL, cfg)
    GSS_PARAMS_FLIGHT(CHECK_TOP, cfg)
    GSS_PARAMS_MODES(CHECK_TOP, cfg)
    GSS_PARAMS_BOX(CHECK_BOX, cfg)
    GSS_PARAMS_MODEL(CHECK_MODEL, cfg)
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_config_validate(&cfg)); /* every field restored */
}

static void test_the_box_laws_fields_are_read_only_under_it(void)
{
    gss_flight_config_t cfg;
    gss_flight_config_default(&cfg); /* the paper's law */
    cfg.sk.box_lon_deg = 7.0;
    cfg.sk.model.jd0_tt = 0.0;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_config_validate(&cfg));
    cfg.sk.law = (gss_law_t)7;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_BOX, gss_flight_config_validate(&cfg));
}

static void test_range_checks_open_and_closed_ends(void)
{
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_param_check_NUMBER(GSS_OK, 1.0, 1.0, 2.0, 0, GSS_ECFG_Q));
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_Q, gss_param_check_NUMBER(GSS_OK, 1.0, 1.0, 2.0, 1, GSS_ECFG_Q));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_param_check_NUMBER(GSS_OK, 2.0, 1.0, 2.0, 1, GSS_ECFG_Q));
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_Q, gss_param_check_NUMBER(GSS_OK, nextafter(2.0, 3.0), 1.0, 2.0, 0, GSS_ECFG_Q));
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_Q, gss_param_check_NUMBER(GSS_OK, INFINITY, 1.0, DBL_MAX, 0, GSS_ECFG_Q));
    /* a status already set is passed on: the first field out of range names the configuration */
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_NAV, gss_param_check_NUMBER(GSS_ECFG_NAV, NAN, 1.0, 2.0, 0, GSS_ECFG_Q));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_param_check_COUNT(GSS_OK, 1000U, 1.0, 1000.0, 0, GSS_ECFG_CYCLES));
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_CYCLES, gss_param_check_COUNT(GSS_OK, 0U, 1.0, 1000.0, 0, GSS_ECFG_CYCLES));
}

/* Ranges fixed outside the declarations: the paper's robustness claim (alpha in [0.8, 1.2],
 * seed 000 eq. 21), longitude on the circle, the analytic Sun and Moon series' validity
 * (1900..2100: JD 2415020.0 .. 2488070.0), at most GSS_FLIGHT_MAX_PROPAGATED cycles. */
static void test_spot_ranges(void)
{
    gss_flight_config_t cfg;
    base(&cfg);
    cfg.ctrl.alpha = 0.79;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_ALPHA, gss_flight_config_validate(&cfg));
    cfg.ctrl.alpha = 1.2;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_config_validate(&cfg));
    cfg.ctrl.lambda_deg = -180.000001;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_LAMBDA, gss_flight_config_validate(&cfg));
    base(&cfg);
    cfg.sk.model.jd0_tt = 2488070.5; /* 2100-01-01.0 TT plus half a day */
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_BOX, gss_flight_config_validate(&cfg));
    base(&cfg);
    cfg.max_propagated_cycles = GSS_FLIGHT_MAX_PROPAGATED + 1U;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_CYCLES, gss_flight_config_validate(&cfg));
    base(&cfg);
    cfg.sk.plan_fraction = 0.995;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_BOX, gss_flight_config_validate(&cfg));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_every_declared_field_is_checked_with_its_status);
    RUN_TEST(test_the_box_laws_fields_are_read_only_under_it);
    RUN_TEST(test_range_checks_open_and_closed_ends);
    RUN_TEST(test_spot_ranges);
    return UNITY_END();
}
