/* Unity suite for gss_flight: input validation, every mode transition, counters, the
 * finiteness of the command under garbage input, and the soundness of the mode-aware bound
 * against an exactly simulated linear plant under dropped, stale and missing fixes.
 *
 * The plant is the sampled linear model itself, Z+ = e^{AT} Z + (int_0^T e^{As} ds) B (u + f),
 * with u the command actually flown (held over missed cycles) and f constant over each period,
 * |f| = q: exactly realizable disturbances, so a containment failure would be a real bug. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gss_flight.h"
#include "gss_control.h"
#include "gss_ellipsoid.h"
#include "test_util.h"
#include "unity.h"

static gss_matfun_work_t work;
static gss_flight_t fl;
static gss_flight_config_t cfg;

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void)
{
    gss_flight_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
}
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

/* Input for step k with the deviation z (km, km/s), a fix `age_s` old. */
static gss_flight_input_t input(long long k, const double z[6], int valid, double age_s)
{
    gss_flight_input_t in;
    size_t i;
    in.step = k;
    in.t_s = (double)k * cfg.ctrl.period_s;
    in.fix_t_s = in.t_s - age_s;
    for (i = 0U; i < 3U; ++i) {
        in.r_km.v[i] = fl.ctrl.model.r_station_km.v[i] + z[i];
        in.v_kmps.v[i] = z[i + 3U];
    }
    in.valid = valid;
    in.thrust_inhibited = 0;
    return in;
}

static gss_status_t step_z(long long k, const double z[6], int valid, double age_s, gss_flight_output_t *o)
{
    const gss_flight_input_t in = input(k, z, valid, age_s);
    return gss_flight_step(&fl, &in, o);
}

static const double z_in[6] = { 1.0, -2.0, 0.5, 1e-4, 0.0, -1e-4 }; /* inside the 50 km region */

/* Phi c: where the bound predicts the next cycle's deviation (a fix there is consistent). */
static void predicted_centre(double z[6])
{
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        z[i] = 0.0;
        for (j = 0U; j < 6U; ++j) {
            z[i] += fl.design.phi.m[i][j] * fl.bound.center.v[j];
        }
    }
}
static const double z_out[6] = { 80.0, 0.0, 0.0, 0.0, 0.0, 0.0 }; /* outside it */

static void assert_finite_command(const gss_flight_output_t *o)
{
    size_t i;
    for (i = 0U; i < 3U; ++i) {
        TEST_ASSERT_TRUE(isfinite(o->accel_cmd_kmps2.v[i]));
    }
}

static double cmd_norm(const gss_flight_output_t *o)
{
    return sqrt(o->accel_cmd_kmps2.v[0] * o->accel_cmd_kmps2.v[0] + o->accel_cmd_kmps2.v[1] * o->accel_cmd_kmps2.v[1] +
                o->accel_cmd_kmps2.v[2] * o->accel_cmd_kmps2.v[2]);
}

/* Leave SAFE with safe_exit_good_cycles usable fixes at steps 0..n-1; returns the next step. */
static long long reach_nominal(void)
{
    gss_flight_output_t o;
    long long k;
    for (k = 0; k < (long long)cfg.safe_exit_good_cycles; ++k) {
        TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k, z_in, 1, 0.0, &o));
    }
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, o.mode);
    return k;
}

static void test_init_is_safe_and_validates_config(void)
{
    gss_flight_config_t bad;
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, fl.mode);
    TEST_ASSERT_EQUAL_UINT32(1U, (uint32_t)fl.mode_entries[GSS_MODE_SAFE]);
    /* q_eff includes the linearization term 3 mu X^2 / (r_S - X)^4 at the reach X* of one
     * period from the 50 km, 0.1 km/s region: at least 50 km + T * 0.1 km/s (coasting), and at
     * most that plus T^2 / 2 times a generous 1e-3 km/s^2 acceleration bound. */
    TEST_ASSERT_TRUE(fl.x_reach_km >= 50.0 + 60.0 * 0.1);
    TEST_ASSERT_TRUE(fl.x_reach_km <= 50.0 + 60.0 * 0.1 + 0.5 * 3600.0 * 1e-3);
    TEST_ASSERT_TRUE(fl.v_reach_kmps >= 0.1);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12 * fl.q_lin_kmps2,
                              3.0 * 398600.4418 * fl.x_reach_km * fl.x_reach_km /
                                  pow(fl.ctrl.model.r_s_km - fl.x_reach_km, 4.0),
                              fl.q_lin_kmps2);
    /* Each bad field has its own code, from validate and from init alike. */
    EXPECT_BAD_FLIGHT(bad.max_fix_age_s = 1.5 * cfg.ctrl.period_s, GSS_ECFG_FIX_AGE); /* older than one period */
    EXPECT_BAD_FLIGHT(bad.max_fix_age_s = NAN, GSS_ECFG_FIX_AGE);
    EXPECT_BAD_FLIGHT(bad.max_fix_age_s = -1.0, GSS_ECFG_FIX_AGE);
    EXPECT_BAD_FLIGHT(bad.max_dev_pos_km = 0.0, GSS_ECFG_REGION);
    EXPECT_BAD_FLIGHT(bad.max_dev_vel_kmps = INFINITY, GSS_ECFG_REGION);
    EXPECT_BAD_FLIGHT(bad.max_propagated_cycles = 0U, GSS_ECFG_CYCLES);
    EXPECT_BAD_FLIGHT(bad.max_propagated_cycles = GSS_FLIGHT_MAX_PROPAGATED + 1U, GSS_ECFG_CYCLES);
    EXPECT_BAD_FLIGHT(bad.safe_exit_good_cycles = 0U, GSS_ECFG_CYCLES);
    EXPECT_BAD_FLIGHT(bad.nav_vel_err_kmps = -1.0, GSS_ECFG_NAV);
    EXPECT_BAD_FLIGHT(bad.nav_pos_err_km = NAN, GSS_ECFG_NAV);
    EXPECT_BAD_FLIGHT(bad.q_kmps2 = 0.0, GSS_ECFG_Q); /* a zero bound has no ellipsoid */
    EXPECT_BAD_FLIGHT(bad.q_kmps2 = NAN, GSS_ECFG_Q);
    EXPECT_BAD_FLIGHT(bad.ctrl.alpha = 2.0, GSS_ECFG_ALPHA);
#undef EXPECT_BAD
    /* Ranges that need the design: a region beyond r_S / 2 passes validate, not init. */
    bad = cfg;
    bad.max_dev_pos_km = 30000.0;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_config_validate(&bad));
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_REGION, gss_flight_init(&fl, &bad, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_config_validate(NULL));
    TEST_ASSERT_EQUAL_INT(0, fl.ready);
}

static void test_bad_arguments(void)
{
    gss_flight_output_t o;
    const gss_flight_input_t in = input(0, z_in, 1, 0.0);
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_step(NULL, &in, &o));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_step(&fl, NULL, &o));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_step(&fl, &in, NULL));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, cmd_norm(&o));
    TEST_ASSERT_EQUAL_UINT32(0U, (uint32_t)fl.steps);
}

/* SAFE -> SAFE while fewer than safe_exit_good_cycles usable fixes; an invalid one restarts
 * the count; SAFE -> NOMINAL at the count, with the bound started from the fix. */
static void test_safe_exit_to_nominal(void)
{
    gss_flight_output_t o;
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(0, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, o.mode);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, cmd_norm(&o));
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, step_z(1, z_in, 0, 0.0, &o)); /* resets the count */
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, o.mode);
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(2, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(3, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, o.mode);
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(4, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, o.mode);
    TEST_ASSERT_EQUAL_UINT(0U, o.degraded);
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
    TEST_ASSERT_TRUE(cmd_norm(&o) > 0.0);
    /* The bound starts from the navigation set around the fix: x within sqrt(2) e_pos. */
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, z_in[0], o.bounds.center[GSS_OUT_X]);
    /* sqrt(2) e_pos, e_pos widened by 8 ulps of r_S for the rounding of r - r_S (7.5e-11 km) */
    TEST_ASSERT_DOUBLE_WITHIN(1e-14, sqrt(2.0) * (cfg.nav_pos_err_km + 8.0 * DBL_EPSILON * fl.ctrl.model.r_s_km),
                              o.bounds.half_width[GSS_OUT_X]);
    TEST_ASSERT_EQUAL_UINT32(1U, (uint32_t)fl.mode_entries[GSS_MODE_NOMINAL]);
    TEST_ASSERT_EQUAL_UINT32(1U, (uint32_t)fl.mode_changes);
}

/* SAFE -> DEGRADED(OUTSIDE) when the fixes that end SAFE lie outside the region; the law is
 * flown, the bound is not guaranteed; back inside -> NOMINAL with a fresh bound. */
static void test_outside_region(void)
{
    gss_flight_output_t o;
    long long k;
    for (k = 0; k < 3; ++k) {
        TEST_ASSERT_EQUAL_INT(GSS_ERANGE, step_z(k, z_out, 1, 0.0, &o));
    }
    TEST_ASSERT_EQUAL_INT(GSS_MODE_DEGRADED, o.mode);
    TEST_ASSERT_EQUAL_UINT(GSS_DEG_OUTSIDE, o.degraded);
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    TEST_ASSERT_TRUE(cmd_norm(&o) > 0.0);
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(3, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, o.mode);
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
    /* NOMINAL -> DEGRADED(OUTSIDE): a velocity beyond the region counts too. */
    {
        double z_fast[6] = { 1.0, 0.0, 0.0, 0.2, 0.0, 0.0 };
        TEST_ASSERT_EQUAL_INT(GSS_ERANGE, step_z(4, z_fast, 1, 0.0, &o));
    }
    TEST_ASSERT_EQUAL_INT(GSS_MODE_DEGRADED, o.mode);
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    TEST_ASSERT_EQUAL_UINT32(4U, (uint32_t)fl.outside_fixes);
    TEST_ASSERT_EQUAL_UINT32(4U, (uint32_t)fl.status_counts[GSS_ERANGE]);
}

/* NOMINAL -> DEGRADED(PROPAGATED) on an invalid, non-finite or stale fix: the command comes
 * from the propagated centre and the bound stays guaranteed; the next usable fix gives
 * DEGRADED(INFLATED) (the propagated command's error was absorbed), then NOMINAL. */
static void test_propagated_then_back(void)
{
    gss_flight_output_t o;
    gss_flight_input_t in;
    long long k = reach_nominal();
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, step_z(k++, z_in, 0, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_DEGRADED, o.mode);
    TEST_ASSERT_EQUAL_UINT(GSS_DEG_PROPAGATED, o.degraded);
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
    TEST_ASSERT_TRUE(cmd_norm(&o) > 0.0);
    in = input(k++, z_in, 1, 0.0);
    in.r_km.v[1] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_flight_step(&fl, &in, &o));
    TEST_ASSERT_TRUE((o.degraded & GSS_DEG_PROPAGATED) != 0U);
    assert_finite_command(&o);
    TEST_ASSERT_EQUAL_INT(GSS_ESTALE, step_z(k++, z_in, 1, 2.0 * cfg.ctrl.period_s, &o)); /* too old */
    TEST_ASSERT_TRUE((o.degraded & GSS_DEG_PROPAGATED) != 0U);
    TEST_ASSERT_EQUAL_INT(GSS_ESTALE, step_z(k++, z_in, 1, -1.0, &o)); /* from the future */
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k++, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_DEGRADED, o.mode);
    TEST_ASSERT_EQUAL_UINT(GSS_DEG_INFLATED, o.degraded);
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k++, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, o.mode);
    TEST_ASSERT_EQUAL_UINT32(4U, (uint32_t)fl.propagated_cycles);
    TEST_ASSERT_EQUAL_UINT32(2U, (uint32_t)fl.invalid_fixes);
    TEST_ASSERT_EQUAL_UINT32(2U, (uint32_t)fl.stale_fixes);
}

/* DEGRADED(PROPAGATED) -> SAFE after more than max_propagated_cycles cycles without a fix. */
static void test_propagated_too_long_goes_safe(void)
{
    gss_flight_output_t o;
    long long k = reach_nominal();
    unsigned int i;
    for (i = 0U; i < cfg.max_propagated_cycles; ++i) {
        (void)step_z(k++, z_in, 0, 0.0, &o);
        TEST_ASSERT_EQUAL_INT(GSS_MODE_DEGRADED, o.mode);
    }
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, step_z(k++, z_in, 0, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, o.mode);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, cmd_norm(&o));
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    TEST_ASSERT_EQUAL_UINT32(2U, (uint32_t)fl.mode_entries[GSS_MODE_SAFE]);
}

/* A gap of missed cycles: the bound is propagated over it (not reset), inflated for the held
 * command; a gap longer than max_propagated_cycles restarts the bound from the fix. */
static void test_gap_propagated_and_long_gap(void)
{
    gss_flight_output_t o;
    gss_flight_output_t ref;
    long long k = reach_nominal();
    unsigned long steps_before;
    memset(&ref, 0, sizeof ref);
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k + 5, z_in, 1, 0.0, &o)); /* 5 missed */
    TEST_ASSERT_EQUAL_INT(GSS_MODE_DEGRADED, o.mode);
    TEST_ASSERT_EQUAL_UINT(GSS_DEG_INFLATED, o.degraded);
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
    TEST_ASSERT_EQUAL_UINT32(5U, (uint32_t)fl.gaps);
    /* Reference: the same six periods without a gap. */
    {
        gss_flight_t saved = fl;
        long long j;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
        j = reach_nominal();
        for (; j <= k + 5; ++j) {
            /* each fix at the predicted centre Phi c: consistent with the set whatever it is (a
             * frozen z_in would move 6 m a period at 1e-4 km/s and be found inconsistent) */
            double z_pred[6];
            predicted_centre(z_pred);
            TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(j, z_pred, 1, 0.0, &ref));
        }
        fl = saved;
    }
    /* The gap's bound is wider: it had no fix for five periods and a held command. */
    TEST_ASSERT_TRUE(o.bounds.half_width[GSS_OUT_X] > ref.bounds.half_width[GSS_OUT_X]);
    steps_before = fl.steps;
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k + 5 + 1 + (long long)cfg.max_propagated_cycles + 1, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_UINT32((uint32_t)steps_before + 1U, (uint32_t)fl.steps);
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, o.mode); /* restarted from the fix */
    /* sqrt(2) e_pos, e_pos widened by 8 ulps of r_S for the rounding of r - r_S (7.5e-11 km) */
    TEST_ASSERT_DOUBLE_WITHIN(1e-14, sqrt(2.0) * (cfg.nav_pos_err_km + 8.0 * DBL_EPSILON * fl.ctrl.model.r_s_km),
                              o.bounds.half_width[GSS_OUT_X]);
}

/* Saturation marks the cycle's bound as not guaranteed; the next prediction absorbs the
 * deficit (DEGRADED(INFLATED), guaranteed again). */
static void test_saturation(void)
{
    gss_flight_output_t o;
    const double z_big[6] = { 40.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
    long long k;
    cfg.ctrl.umax_kmps2 = 1e-7; /* |K z| ~ 4e-6 km/s^2 at 40 km */
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
    for (k = 0; k < 3; ++k) {
        TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k, z_big, 1, 0.0, &o));
    }
    TEST_ASSERT_EQUAL_INT(GSS_MODE_DEGRADED, o.mode);
    TEST_ASSERT_TRUE((o.degraded & GSS_DEG_SATURATED) != 0U);
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12 * 1e-7, 1e-7, cmd_norm(&o));
    TEST_ASSERT_TRUE(fl.pending_extra_kmps2 > 0.0);
    {
        /* The next fix at the predicted centre Phi c (consistent with the set, whatever the
         * saturation did): the prediction absorbed the deficit, guaranteed again. */
        double z_next[6];
        predicted_centre(z_next);
        TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(3, z_next, 1, 0.0, &o));
    }
    TEST_ASSERT_EQUAL_UINT(GSS_DEG_INFLATED, o.degraded & ~GSS_DEG_SATURATED);
    TEST_ASSERT_EQUAL_INT((o.degraded & GSS_DEG_SATURATED) ? 0 : 1, o.bound_valid);
    TEST_ASSERT_TRUE(o.fix_level >= 0.0 && o.fix_level <= 1.0);
    {
        /* a fix 40 km away from where the set is: the self-check withdraws the claim */
        const double z_jump[6] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
        TEST_ASSERT_EQUAL_INT(GSS_EINCONSISTENT, step_z(4, z_jump, 1, 0.0, &o));
        TEST_ASSERT_TRUE((o.degraded & GSS_DEG_INCONSISTENT) != 0U);
        TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
        TEST_ASSERT_TRUE(o.fix_level > 1.0);
        TEST_ASSERT_EQUAL_UINT32(1U, (uint32_t)fl.inconsistent_fixes);
    }
}

/* Time not increasing (same or earlier step, time going back, time not one period per step):
 * GSS_ETIME, nothing changes, the held command is repeated. */
static void test_time_rejects(void)
{
    gss_flight_output_t o;
    gss_flight_output_t last;
    gss_flight_input_t in;
    const long long k = reach_nominal();
    const unsigned long steps = fl.steps;
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k, z_in, 1, 0.0, &last));
    TEST_ASSERT_EQUAL_INT(GSS_ETIME, step_z(k, z_in, 1, 0.0, &o)); /* duplicate */
    TEST_ASSERT_EQUAL_DOUBLE(last.accel_cmd_kmps2.v[0], o.accel_cmd_kmps2.v[0]);
    TEST_ASSERT_EQUAL_INT(GSS_ETIME, step_z(k - 1, z_in, 1, 0.0, &o)); /* older */
    in = input(k + 1, z_in, 1, 0.0);
    in.t_s = in.t_s - cfg.ctrl.period_s; /* time did not move */
    in.fix_t_s = in.t_s;
    TEST_ASSERT_EQUAL_INT(GSS_ETIME, gss_flight_step(&fl, &in, &o));
    in = input(k + 1, z_in, 1, 0.0);
    in.t_s += 0.5 * cfg.ctrl.period_s; /* not one period */
    in.fix_t_s = in.t_s;
    TEST_ASSERT_EQUAL_INT(GSS_ETIME, gss_flight_step(&fl, &in, &o));
    in = input(k + 1, z_in, 1, 0.0);
    in.t_s = INFINITY;
    TEST_ASSERT_EQUAL_INT(GSS_ETIME, gss_flight_step(&fl, &in, &o));
    in = input(-5, z_in, 1, 0.0);
    TEST_ASSERT_EQUAL_INT(GSS_ETIME, gss_flight_step(&fl, &in, &o));
    TEST_ASSERT_EQUAL_UINT32((uint32_t)steps + 1U, (uint32_t)fl.steps);
    TEST_ASSERT_EQUAL_UINT32(6U, (uint32_t)fl.time_rejects);
    TEST_ASSERT_EQUAL_UINT32(6U, (uint32_t)fl.status_counts[GSS_ETIME]);
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k + 1, z_in, 1, 0.0, &o)); /* and it continues */
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, o.mode);
}

/* A numerical fault of the bound update (here a shape corrupted to NaN, as a memory upset
 * would) sends the step to SAFE with zero thrust. */
static void test_bound_fault_goes_safe(void)
{
    gss_flight_output_t o;
    const long long k = reach_nominal();
    fl.bound.h.m[0][0] = NAN;
    fl.bound.transient.m[0][0] = NAN;
    TEST_ASSERT_NOT_EQUAL(GSS_OK, step_z(k, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, o.mode);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, cmd_norm(&o));
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
}

/* Garbage in (random bit patterns, NaN, infinities, huge values, random validity, ages and
 * steps): the command is always finite and bounded by the thrust limit. */
static void test_command_always_finite(void)
{
    uint64_t s = 0x9e3779b97f4a7c15ULL;
    long long k = 0;
    unsigned int n;
    for (n = 0U; n < 20000U; ++n) {
        gss_flight_output_t o;
        gss_flight_input_t in;
        double z[6];
        size_t i;
        for (i = 0U; i < 6U; ++i) {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            switch (s % 6U) {
            case 0U:
                memcpy(&z[i], &s, sizeof z[i]);
                break; /* any bit pattern */
            case 1U:
                z[i] = NAN;
                break;
            case 2U:
                z[i] = ((s & 1U) != 0U) ? (double)INFINITY : -1e300;
                break;
            default:
                z[i] = ((double)(s % 2001U) - 1000.0) * ((i < 3U) ? 0.05 : 1e-4);
                break;
            }
        }
        k += (long long)(1U + ((s >> 8) % 3U)) - ((s % 17U == 0U) ? 3 : 0);
        in = input(k, z, (int)((s >> 3) % 4U != 0U), (s % 11U == 0U) ? 1e9 : 0.0);
        (void)gss_flight_step(&fl, &in, &o);
        assert_finite_command(&o);
        TEST_ASSERT_TRUE(cmd_norm(&o) <= cfg.ctrl.umax_kmps2 * (1.0 + 1e-12));
    }
    TEST_ASSERT_TRUE(fl.mode_changes > 0UL);
}

/* Soundness under faults: whenever bound_valid, the true deviation is in the ellipsoid. */
static void test_bound_sound_under_faults(void)
{
    uint64_t s = 12345U;
    double z[6] = { 3.0, -4.0, 2.0, 2e-4, -1e-4, 0.0 };
    gss_vec3_t u = { { 0.0, 0.0, 0.0 } };
    const double q = cfg.q_kmps2;
    double worst = 0.0;
    double worst_predicted = 0.0;
    unsigned long checked = 0UL;
    long long k;
    for (k = 0; k < 4000; ++k) {
        double znext[6];
        double f[3];
        double zm[6];
        size_t i;
        size_t j;
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        if (s % 20U != 0U) { /* 5 % of the cycles are missed entirely: the command is held */
            gss_flight_output_t o;
            const int drop = (s % 10U == 1U);
            const double age = (s % 20U == 3U) ? 3.0 * cfg.ctrl.period_s : 0.0;
            for (i = 0U; i < 6U; ++i) { /* navigation error, |e_pos| <= e, |e_vel| <= e_v */
                const double sign = (((s >> (i + 5U)) & 1U) != 0U) ? 1.0 : -1.0;
                zm[i] = z[i] + sign * ((i < 3U) ? cfg.nav_pos_err_km : cfg.nav_vel_err_kmps) / sqrt(3.0);
            }
            (void)step_z(k, zm, drop ? 0 : 1, age, &o);
            u = o.accel_cmd_kmps2;
            if (o.bound_valid) {
                gss_vec6_t zt;
                double level;
                for (i = 0U; i < 6U; ++i) {
                    zt.v[i] = z[i];
                }
                TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_level(&fl.bound, NULL, &zt, &level));
                worst = (level > worst) ? level : worst;
                if (fl.bound.steps > 0UL) { /* predicted, not just started from a fix */
                    worst_predicted = (level > worst_predicted) ? level : worst_predicted;
                }
                ++checked;
            }
        }
        /* Plant: |f| = q, direction changing every period. */
        {
            const double a = (double)(s % 6283U) / 1000.0;
            const double b = (double)((s >> 16) % 3141U) / 1000.0;
            f[0] = q * sin(b) * cos(a);
            f[1] = q * sin(b) * sin(a);
            f[2] = q * cos(b);
        }
        for (i = 0U; i < 6U; ++i) {
            double sum = 0.0;
            for (j = 0U; j < 6U; ++j) {
                sum += fl.ctrl.e_at.m[i][j] * z[j];
            }
            for (j = 0U; j < 3U; ++j) {
                sum += fl.ctrl.int_e_as.m[i][j + 3U] * (u.v[j] + f[j]);
            }
            znext[i] = sum;
        }
        memcpy(z, znext, sizeof z);
    }
    printf("flight soundness: %lu guaranteed cycles checked, worst level %.9f (1 at a start from a "
           "worst-case navigation error), worst on predicted bounds %.6f\n",
           checked, worst, worst_predicted);
    TEST_ASSERT_TRUE(checked > 3000UL);
    TEST_ASSERT_TRUE(fl.propagated_cycles > 100UL);
    TEST_ASSERT_TRUE(fl.gaps > 100UL);
    /* level = (Z - c)^T H^-1 (Z - c); 1e-9 covers the rounding of H^-1 (the shapes are already
     * inflated by 1e-12 per step for rounding). */
    TEST_ASSERT_TRUE(worst <= 1.0 + 1e-9);
}

/* One period of the exact sampled plant with the command u flown and the disturbance f. */
static void plant_step(double z[6], const gss_vec3_t *u, const double f[3])
{
    double next[6];
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        double sum = 0.0;
        for (j = 0U; j < 6U; ++j) {
            sum += fl.ctrl.e_at.m[i][j] * z[j];
        }
        for (j = 0U; j < 3U; ++j) {
            sum += fl.ctrl.int_e_as.m[i][j + 3U] * (u->v[j] + f[j]);
        }
        next[i] = sum;
    }
    memcpy(z, next, sizeof next);
}

/* (z - c)^T S^-1 (z - c) for the claimed set E(c, S) of a cycle (out->center_z, out->shape). */
static double claim_level(const gss_flight_output_t *o, const double z[6])
{
    gss_mat6_t l;
    gss_vec6_t d;
    gss_vec6_t x;
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        d.v[i] = z[i] - o->center_z.v[i];
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_chol6(&o->shape, &l));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_chol6_solve(&l, &d, &x));
    return gss_vec6_dot(&d, &x);
}

/* Fly n cycles of the exact plant from z with exact fixes and the constant disturbance f_q q
 * along +y (the flight is told |f| <= q); every guaranteed cycle's claimed set must hold the
 * truth (1e-9: the rounding of S^-1). Returns the guaranteed cycles. */
static unsigned long fly_exact(long long *k, double z[6], double f_q, unsigned long n, unsigned int *flags_seen)
{
    const double f[3] = { 0.0, f_q * cfg.q_kmps2, 0.0 };
    gss_flight_output_t o;
    unsigned long guaranteed = 0UL;
    unsigned long c;
    for (c = 0UL; c < n; ++c) {
        (void)step_z((*k)++, z, 1, 0.0, &o);
        *flags_seen |= o.degraded;
        if (o.bound_valid) {
            ++guaranteed;
            TEST_ASSERT_TRUE(claim_level(&o, z) <= 1.0 + 1e-9);
        }
        plant_step(z, &o.accel_cmd_kmps2, f);
    }
    return guaranteed;
}

/* The self-check against a disturbance six times the declared q, with exact fixes: the first
 * fixes that leave the set are inconsistent (claim withdrawn, restart), q doubles until the set
 * holds (q_used >= 6 q), every claim holds the truth; once the disturbance is gone, q halves
 * back to 1 after a window each. */
static void test_self_check_adapts_q(void)
{
    double z[6] = { 2.0, -1.0, 0.5, 0.0, 0.0, 0.0 };
    unsigned int flags = 0U;
    unsigned long guaranteed;
    long long k;
    cfg.adapt_window_cycles = 30U;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
    k = 0;
    guaranteed = fly_exact(&k, z, 6.0, 900UL, &flags);
    TEST_ASSERT_TRUE(fl.inconsistent_fixes >= 1UL);
    TEST_ASSERT_TRUE(fl.q_scale >= 4.0);
    TEST_ASSERT_TRUE(fl.q_eff_kmps2 + (fl.q_scale - 1.0) * cfg.q_kmps2 >= 6.0 * cfg.q_kmps2);
    TEST_ASSERT_TRUE((flags & GSS_DEG_INCONSISTENT) != 0U);
    TEST_ASSERT_TRUE((flags & GSS_DEG_ADAPTED) != 0U);
    TEST_ASSERT_TRUE(guaranteed > 800UL);
    {
        const unsigned long before = fl.inconsistent_fixes;
        (void)fly_exact(&k, z, 6.0, 300UL, &flags);
        TEST_ASSERT_EQUAL_UINT32((uint32_t)before, (uint32_t)fl.inconsistent_fixes); /* adapted: no more */
    }
    (void)fly_exact(&k, z, 0.0, 600UL, &flags);
    TEST_ASSERT_TRUE(fl.q_lowers >= 1UL);
    TEST_ASSERT_EQUAL_DOUBLE(1.0, fl.q_scale);
}

/* A disturbance above the ceiling (q_adapt_max 2, |f| = 6 q): CEILING, and no cycle the flight
 * calls guaranteed has the truth outside its claim. */
static void test_self_check_ceiling(void)
{
    double z[6] = { 2.0, -1.0, 0.5, 0.0, 0.0, 0.0 };
    unsigned int flags = 0U;
    long long k = 0;
    cfg.q_adapt_max = 2.0;
    cfg.adapt_window_cycles = 30U;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
    (void)fly_exact(&k, z, 6.0, 900UL, &flags);
    TEST_ASSERT_TRUE((flags & GSS_DEG_CEILING) != 0U);
    TEST_ASSERT_EQUAL_DOUBLE(2.0, fl.q_scale);
    TEST_ASSERT_TRUE(fl.inconsistent_fixes > fl.q_raises);
}

/* The claim on a consistent fix is the bound (+) twice the fix's error set: each linear
 * half-width exceeds the bound's own by 2 sqrt(l^T N l) = 2 sqrt(2) e_pos along x. */
static void test_claim_covers_the_band(void)
{
    gss_flight_output_t o;
    gss_bound_outputs_t own;
    gss_vec6_t cz;
    long long k = reach_nominal();
    const double e_pos = cfg.nav_pos_err_km + 8.0 * DBL_EPSILON * fl.ctrl.model.r_s_km;
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k, z_in, 1, 0.0, &o)); /* z_in again: 6 m off, inside */
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
    TEST_ASSERT_TRUE(o.fix_level >= 0.0 && o.fix_level <= 1.0);
    cz = o.center_z;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_outputs_at(&fl.bound, &fl.design, &cz, &own));
    /* two inflations of 1e-14 on each sum: 1e-13 relative */
    TEST_ASSERT_DOUBLE_WITHIN(1e-13 * o.bounds.half_width[GSS_OUT_X],
                              own.half_width[GSS_OUT_X] + 2.0 * sqrt(2.0) * e_pos, o.bounds.half_width[GSS_OUT_X]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-13 * o.bounds.tight_half_width[GSS_OUT_Y],
                              own.tight_half_width[GSS_OUT_Y] + 2.0 * sqrt(2.0) * e_pos,
                              o.bounds.tight_half_width[GSS_OUT_Y]);
}

/* The true longitude error (deg), latitude (deg) and radius error (km) of a deviation z, by the
 * exact geometry (atan2, asin, the norm), independent of the flight's linearization. */
static void true_geography(const double z[6], double g[3])
{
    const gss_vec3_t *rs = &fl.ctrl.model.r_station_km;
    const double r_s = sqrt(rs->v[0] * rs->v[0] + rs->v[1] * rs->v[1] + rs->v[2] * rs->v[2]);
    const double r[3] = { rs->v[0] + z[0], rs->v[1] + z[1], rs->v[2] + z[2] };
    const double rn = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    double dlon = (atan2(r[1], r[0]) - atan2(rs->v[1], rs->v[0])) * 180.0 / TEST_PI;
    g[0] = dlon;
    g[1] = asin(r[2] / rn) * 180.0 / TEST_PI; /* the station is on the equator */
    g[2] = rn - r_s;
}

/* Found by the red team: a fix whose linear projection sat beyond the linear interval by less than
 * the geographic remainder passed the self-check, and the claim (linear interval + remainder about
 * the truth's own projection) missed the truth's radius by 10 m. Far from the station (35 km, 25 km
 * off) the remainder is ~15 m. Exact fixes (the truth is the fix) at t times the predicted set's
 * support point along the radius and the longitude (where the tight family binds before the
 * ellipsoid), t from 0.95 to 1.02; on every cycle called guaranteed, the true longitude,
 * latitude and radius must lie in both families' intervals. */
static void test_claim_holds_the_true_geography_far_from_the_station(void)
{
    static gss_flight_t before;
    static gss_flight_t ahead;
    double z[6] = { -35.0, 0.0, 25.0, 0.0, 0.0, 0.0 };
    const double f0[3] = { 0.0, 0.0, 0.0 };
    const size_t outs[2] = { GSS_OUT_RADIUS, GSS_OUT_LON };
    gss_flight_output_t o;
    long long k = 0;
    unsigned int guaranteed = 0U;
    unsigned int refused = 0U;
    size_t w;
    cfg.max_fix_age_s = 0.0;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
    for (; k < 20; ++k) { /* the exact plant, exact fixes: consistent */
        TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k, z, 1, 0.0, &o));
        plant_step(z, &o.accel_cmd_kmps2, f0);
    }
    before = fl;
    ahead = fl; /* the set the next cycle predicts (no extra: NOMINAL, q_scale 1) */
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_predict(&ahead.bound, &ahead.design));
    for (w = 0U; w < 2U; ++w) {
        const gss_vec6_t *l = &ahead.design.out_dir[outs[w]];
        gss_vec6_t hl;
        int a;
        gss_mat6_mul_vec(&ahead.bound.h, l, &hl);
        for (a = 950; a <= 1020; ++a) {
            const double t = (double)a / 1000.0 / sqrt(gss_vec6_dot(l, &hl));
            double zf[6];
            double g[3];
            size_t i;
            fl = before;
            for (i = 0U; i < 6U; ++i) {
                zf[i] = ahead.bound.center.v[i] + t * hl.v[i];
            }
            (void)step_z(k, zf, 1, 0.0, &o);
            if (!o.bound_valid) {
                ++refused;
                continue;
            }
            ++guaranteed;
            true_geography(zf, g);
            for (i = 0U; i < 3U; ++i) {
                const size_t out = GSS_OUT_LON + i;
                /* 1e-12 relative: the rounding of the true outputs' own evaluation */
                TEST_ASSERT_TRUE(fabs(g[i] - o.bounds.center[out]) <= o.bounds.half_width[out] * (1.0 + 1e-12));
                TEST_ASSERT_TRUE(fabs(g[i] - o.bounds.center[out]) <= o.bounds.tight_half_width[out] * (1.0 + 1e-12));
            }
        }
    }
    TEST_ASSERT_TRUE(guaranteed > 5U && refused > 5U); /* both sides of the edge were flown */
}

static double level_of(const double z[6])
{
    gss_vec6_t zt;
    double level = INFINITY;
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        zt.v[i] = z[i];
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_level(&fl.bound, NULL, &zt, &level));
    return level;
}

/* Targeted: a transient from 40 km, then the actuator holds one command over a gap of
 * max_propagated_cycles missed cycles, then fixes flagged invalid (commands from the propagated
 * centre). The disturbance pushes along the velocity error the held command causes (|f| = q).
 * The true state must stay in the guaranteed bound at every cycle: this is what the gap and
 * propagation inflation (gss_ellipsoid_predict_extra) pays for. */
static void test_bound_sound_over_held_command_gap(void)
{
    double z[6] = { 40.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
    const double q = cfg.q_kmps2;
    gss_vec3_t u = { { 0.0, 0.0, 0.0 } };
    gss_flight_output_t o;
    double worst = 0.0;
    long long k;
    for (k = 0; k < 60; ++k) {
        const double zero[3] = { 0.0, 0.0, 0.0 };
        const int missing = (k >= 20) && (k < 20 + (long long)cfg.max_propagated_cycles);
        const int invalid = (k >= 40) && (k < 40 + (long long)cfg.max_propagated_cycles);
        if (!missing) {
            (void)step_z(k, z, invalid ? 0 : 1, 0.0, &o);
            u = o.accel_cmd_kmps2;
            if (o.bound_valid) {
                const double lv = level_of(z);
                worst = (lv > worst) ? lv : worst;
            }
        }
        {
            /* f along the velocity error of the held command (the direction it grows in). */
            double f[3];
            const double vx = z[3];
            const double vy = z[4];
            const double vn = sqrt(vx * vx + vy * vy);
            f[0] = (vn > 0.0) ? -q * vx / vn : q;
            f[1] = (vn > 0.0) ? -q * vy / vn : 0.0;
            f[2] = 0.0;
            plant_step(z, &u, (k < 20) ? zero : f);
        }
    }
    printf("held-command gap: worst level %.6f\n", worst);
    TEST_ASSERT_EQUAL_UINT32((uint32_t)cfg.max_propagated_cycles, (uint32_t)fl.gaps);
    TEST_ASSERT_TRUE(fl.propagated_cycles >= (unsigned long)cfg.max_propagated_cycles);
    TEST_ASSERT_TRUE(worst <= 1.0 + 1e-9);
}

/* An aged fix is brought to the cycle time before it is used: the command of a fix taken one
 * period ago is K (e^{AT} z_f + int_0^T e^{As} ds B u_held). The reference uses the
 * controller's Pade/Van Loan matrices (gss_discretize), not the flight's Taylor series; 1e-12
 * relative is far above both methods' rounding (~1e-15) and far below the effect of ignoring
 * the age (~1e-2 of the command here). */
static void test_aged_fix_is_propagated(void)
{
    gss_flight_output_t o;
    gss_vec3_t u_held;
    double zp[6];
    size_t i;
    size_t j;
    long long k = reach_nominal();
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k++, z_in, 1, 0.0, &o));
    u_held = o.accel_cmd_kmps2;
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k++, z_in, 1, cfg.ctrl.period_s, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, o.mode);
    TEST_ASSERT_EQUAL_UINT32(1U, (uint32_t)fl.aged_fixes);
    for (i = 0U; i < 6U; ++i) {
        double sum = 0.0;
        for (j = 0U; j < 6U; ++j) {
            sum += fl.ctrl.e_at.m[i][j] * z_in[j];
        }
        for (j = 0U; j < 3U; ++j) {
            sum += fl.ctrl.int_e_as.m[i][j + 3U] * u_held.v[j];
        }
        zp[i] = sum;
    }
    for (i = 0U; i < 3U; ++i) {
        double expect = 0.0;
        double unaged = 0.0;
        for (j = 0U; j < 6U; ++j) {
            expect += fl.ctrl.k.m[i][j] * zp[j];
            unaged += fl.ctrl.k.m[i][j] * z_in[j];
        }
        TEST_ASSERT_DOUBLE_WITHIN(1e-12 * cmd_norm(&o), expect, o.accel_cmd_kmps2.v[i]);
        TEST_ASSERT_TRUE(fabs(expect - unaged) > 1e-4 * cmd_norm(&o)); /* the age matters here */
    }
    /* The age's cost is in q_eff (it grows with max_fix_age_s; zero when ages are refused). */
    TEST_ASSERT_TRUE(fl.q_age_kmps2 > 0.0);
    cfg.max_fix_age_s = 0.0;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, fl.q_age_kmps2);
    TEST_ASSERT_EQUAL_INT(GSS_ESTALE, step_z(0, z_in, 1, 1.0, &o));
}

/* A cycle spacing off whole periods by more than rounding (but within the 1e-3 T accepted)
 * restarts the bound from the cycle's fix: the bound models whole periods only. Rounding-level
 * differences do not. */
static void test_timing_slack_restarts_the_bound(void)
{
    gss_flight_output_t o;
    gss_flight_input_t in;
    long long k = reach_nominal();
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k++, z_in, 1, 0.0, &o));
    TEST_ASSERT_TRUE(fl.bound.steps > 0UL);
    in = input(k++, z_in, 1, 0.0);
    in.t_s *= 1.0 + 4.0 * DBL_EPSILON; /* rounding of t = k T */
    in.fix_t_s = in.t_s;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_step(&fl, &in, &o));
    TEST_ASSERT_EQUAL_UINT32(0U, (uint32_t)fl.timing_restarts);
    TEST_ASSERT_TRUE(fl.bound.steps > 0UL);
    in = input(k++, z_in, 1, 0.0);
    in.t_s += 1e-5 * cfg.ctrl.period_s; /* 0.6 ms late: accepted, not modelled */
    in.fix_t_s = in.t_s;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_step(&fl, &in, &o));
    TEST_ASSERT_EQUAL_UINT32(1U, (uint32_t)fl.timing_restarts);
    TEST_ASSERT_EQUAL_UINT32(0U, (uint32_t)fl.bound.steps); /* started from this fix */
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
    in = input(k++, z_in, 0, 0.0); /* slack again, and no fix: nothing to restart from */
    in.t_s += 2e-5 * cfg.ctrl.period_s;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_flight_step(&fl, &in, &o));
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, o.mode);
}

/* A fix taken before the previous cycle is stale even within max_fix_age_s: the actuator flew
 * an older command before that cycle, which the propagation does not know (found by a red-team
 * run: a cycle 0.06 s early with a one-period-old fix, just out of SAFE, reached level 1.9). */
static void test_fix_before_the_previous_cycle_is_stale(void)
{
    gss_flight_output_t o;
    gss_flight_input_t in;
    long long k = reach_nominal();
    in = input(k++, z_in, 1, 0.0);
    in.t_s -= 0.9e-3 * cfg.ctrl.period_s;    /* early, within the accepted 1e-3 T */
    in.fix_t_s = in.t_s - cfg.ctrl.period_s; /* one period old: before the previous cycle */
    TEST_ASSERT_EQUAL_INT(GSS_ESTALE, gss_flight_step(&fl, &in, &o));
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid); /* the slack dropped the bound, no fix restarts it */
    in = input(k++, z_in, 1, 0.0);
    in.fix_t_s = in.t_s - 0.5 * cfg.ctrl.period_s; /* after the previous cycle: usable */
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_step(&fl, &in, &o));
    TEST_ASSERT_EQUAL_UINT32(1U, (uint32_t)fl.aged_fixes);
}

/* Thrusters inhibited: the command is not flown, so nothing is guaranteed; SAFE, zero thrust,
 * and SAFE is left only after safe_exit_good_cycles usable fixes with thrust enabled. */
static void test_thrust_inhibited_is_safe(void)
{
    gss_flight_output_t o;
    gss_flight_input_t in;
    unsigned int n;
    long long k = reach_nominal();
    in = input(k++, z_in, 1, 0.0);
    in.thrust_inhibited = 1;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_step(&fl, &in, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, o.mode);
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, cmd_norm(&o));
    TEST_ASSERT_EQUAL_UINT32(1U, (uint32_t)fl.inhibited_cycles);
    for (n = 1U; n < cfg.safe_exit_good_cycles; ++n) {
        TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k++, z_in, 1, 0.0, &o));
        TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, o.mode);
        TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k++, z_in, 1, 0.0, &o));
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, o.mode);
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
}

/* The whole guaranteed set must lie in the validity region, not only the fix: a fix 4.8 km
 * off in a 5 km region with a 0.2 km navigation error has states 5.1 km off in its set. */
static void test_bound_set_outside_the_region(void)
{
    const double z_edge[6] = { 4.8, 0.0, 0.0, 0.0, 0.0, 0.0 };
    gss_flight_output_t o;
    long long k;
    memset(&o, 0, sizeof o);
    cfg.max_dev_pos_km = 5.0;
    cfg.nav_pos_err_km = 0.2;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
    {
        /* the steady set at the self-check's ceiling (10 q) would not fit this region */
        double pos_km;
        double pos_ceiling_km;
        TEST_ASSERT_EQUAL_INT(GSS_ECFG_Q, gss_flight_check_fit(&fl, &pos_km, &pos_ceiling_km));
        TEST_ASSERT_TRUE(pos_km <= cfg.max_dev_pos_km && pos_ceiling_km > cfg.max_dev_pos_km);
        cfg.q_adapt_max = 1.0;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&fl, &cfg, &work));
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_check_fit(&fl, &pos_km, &pos_ceiling_km));
    }
    for (k = 0; k < (long long)cfg.safe_exit_good_cycles; ++k) {
        TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k, z_edge, 1, 0.0, &o));
    }
    TEST_ASSERT_EQUAL_INT(GSS_MODE_DEGRADED, o.mode);
    TEST_ASSERT_TRUE((o.degraded & GSS_DEG_OUTSIDE) != 0U);
    TEST_ASSERT_EQUAL_INT(0, o.bound_valid);
    TEST_ASSERT_TRUE(cmd_norm(&o) > 0.0);                       /* the law still flies */
    TEST_ASSERT_EQUAL_INT(GSS_OK, step_z(k, z_in, 1, 0.0, &o)); /* 2.3 km: set inside */
    TEST_ASSERT_EQUAL_INT(1, o.bound_valid);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_init_is_safe_and_validates_config);
    RUN_TEST(test_bad_arguments);
    RUN_TEST(test_safe_exit_to_nominal);
    RUN_TEST(test_outside_region);
    RUN_TEST(test_propagated_then_back);
    RUN_TEST(test_propagated_too_long_goes_safe);
    RUN_TEST(test_gap_propagated_and_long_gap);
    RUN_TEST(test_saturation);
    RUN_TEST(test_time_rejects);
    RUN_TEST(test_bound_fault_goes_safe);
    RUN_TEST(test_command_always_finite);
    RUN_TEST(test_bound_sound_under_faults);
    RUN_TEST(test_bound_sound_over_held_command_gap);
    RUN_TEST(test_aged_fix_is_propagated);
    RUN_TEST(test_timing_slack_restarts_the_bound);
    RUN_TEST(test_fix_before_the_previous_cycle_is_stale);
    RUN_TEST(test_thrust_inhibited_is_safe);
    RUN_TEST(test_bound_set_outside_the_region);
    RUN_TEST(test_self_check_adapts_q);
    RUN_TEST(test_self_check_ceiling);
    RUN_TEST(test_claim_covers_the_band);
    RUN_TEST(test_claim_holds_the_true_geography_far_from_the_station);
    return UNITY_END();
}
