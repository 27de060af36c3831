/* Unity suite for box keeping: the onboard model's trigonometry (against libm), the plan's
 * bookkeeping of what its thrust does (against the reference's own response), the plan over
 * twenty days, and the flight step with the box law. The model against the plant and the SIL
 * year are in tests/python/test_onboard.py and test_economy.py. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "gss_control.h"
#include "gss_flight.h"
#include "gss_geo.h"
#include "gss_sk.h"
#include "test_util.h"
#include "unity.h"

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void) {}
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

/* 2026-03-20T00:00:00 UTC as JD(TT), and a Greenwich angle (any value: the tests that need the
 * true one are in Python, against the plant). */
#define JD0_TT (2461119.5 + (69.184 / 86400.0))
#define THETA0 3.0

static gss_sk_t sk;

static void test_atan2_against_libm(void)
{
    /* |gss_atan2 - atan2| within 4 ulps of pi (the series' own error is < 1e-19) */
    static const double pts[][2] = { { 0.0, 1.0 },   { 1.0, 0.0 },   { 0.0, -1.0 },      { -1.0, 0.0 },
                                     { 1.0, 1.0 },   { -1.0, -1.0 }, { 1e-300, 1.0 },    { 3.0, -4.0 },
                                     { -0.2, 0.98 }, { 1e5, -1e-5 }, { -7.5, 7.5000001 } };
    size_t k;
    for (k = 0U; k < sizeof pts / sizeof pts[0]; ++k) {
        TEST_ASSERT_DOUBLE_WITHIN(4.0 * DBL_EPSILON * TEST_PI, atan2(pts[k][0], pts[k][1]),
                                  gss_atan2(pts[k][0], pts[k][1]));
    }
    for (k = 0U; k < 2000U; ++k) { /* a spiral through every octant */
        const double a = -TEST_PI + (2.0 * TEST_PI * ((double)k + 0.5) / 2000.0);
        const double rad = 0.01 + (double)k;
        TEST_ASSERT_DOUBLE_WITHIN(4.0 * DBL_EPSILON * TEST_PI, atan2(rad * sin(a), rad * cos(a)),
                                  gss_atan2(rad * sin(a), rad * cos(a)));
    }
    TEST_ASSERT_EQUAL_DOUBLE(0.0, gss_atan2(0.0, 0.0));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, gss_atan2(NAN, 1.0));
}

/* The tracking law's station (45 deg E) and the thrust limit of electric propulsion. */
static void law_at_45(gss_ctrl_config_t *law)
{
    gss_ctrl_config_default(law);
    law->lambda_deg = 45.0;
    law->umax_kmps2 = 1e-7;
}

static void test_model_validation(void)
{
    gss_orbit_model_t m;
    gss_orbit_model_default(&m, JD0_TT, THETA0);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_orbit_model_validate(&m));
    m.degree = 5U;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_BOX, gss_orbit_model_validate(&m));
    gss_orbit_model_default(&m, JD0_TT, THETA0);
    m.c[3][1] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_BOX, gss_orbit_model_validate(&m));
    gss_orbit_model_default(&m, 2300000.0, THETA0); /* 1585: outside the series' range */
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_BOX, gss_orbit_model_validate(&m));
    gss_orbit_model_default(&m, JD0_TT, THETA0);
    m.srp_k_km3ps2 = -1.0;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_BOX, gss_orbit_model_validate(&m));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_orbit_model_validate(NULL));
}

/* The station radius of a field of J2 alone against its closed form: mu/r^2 (1 + 3/2 J2 (R/r)^2)
 * = eps^2 r solved by bisection here (J2 = -C20 unnormalized). */
static void test_station_radius_j2(void)
{
    gss_orbit_model_t m;
    double r;
    double lo = 42160.0;
    double hi = 42170.0;
    int k;
    gss_orbit_model_default(&m, JD0_TT, THETA0);
    {
        const double c20 = m.c[2][0];
        memset(m.c, 0, sizeof m.c);
        memset(m.s, 0, sizeof m.s);
        m.c[0][0] = 1.0;
        m.c[2][0] = c20;
    }
    m.degree = 2U;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_orbit_station_radius(&m, 45.0, &r));
    for (k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        const double ratio = m.radius_km / mid;
        const double f = ((m.gm_km3ps2 / (mid * mid)) * (1.0 - (1.5 * m.c[2][0] * ratio * ratio))) -
                         (m.rate_radps * m.rate_radps * mid);
        if (f > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    /* Newton to 1e-9 km against a bisection to the last bit */
    TEST_ASSERT_DOUBLE_WITHIN(1e-8, 0.5 * (lo + hi), r);
    /* the number: about 0.52 km above the central field's (mu/eps^2)^(1/3) */
    TEST_ASSERT_DOUBLE_WITHIN(0.01, 0.52, r - cbrt(m.gm_km3ps2 / (m.rate_radps * m.rate_radps)));
}

/* The plan's bookkeeping (Gauss's equations, gss_sk.h) against what the reference actually does
 * in a central field: an hour of normal thrust, an hour of tangential thrust. */
static void test_thrust_effect_matches_the_reference(void)
{
    gss_sk_config_t cfg;
    gss_ctrl_config_t law;
    gss_sk_elements_t e0;
    gss_sk_elements_t e1;
    gss_vec3_t r;
    const gss_vec3_t v = { { 0.0, 0.0, 0.0 } };
    const double c = cos(45.0 * TEST_PI / 180.0);
    int k;
    gss_sk_config_default(&cfg, JD0_TT, THETA0);
    cfg.law = GSS_LAW_BOX;
    cfg.model.sun = 0;
    cfg.model.moon = 0;
    cfg.model.srp_k_km3ps2 = 0.0;
    cfg.model.degree = 0U;
    law_at_45(&law);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sk_init(&sk, &cfg, &law));
    r.v[0] = sk.r_station_km[0];
    r.v[1] = sk.r_station_km[1];
    r.v[2] = 0.0;
    gss_sk_start(&sk, &cfg, 0.0, &r, &v);
    gss_sk_elements(&sk, &cfg, 0.0, &sk.ref, &e0);
    for (k = 0; k < 1440; ++k) {
        const double t = 60.0 * (double)k;
        sk.plan_kmps2.v[0] = ((t >= 40000.0) && (t < 43600.0)) ? (-1e-7 * c) : 0.0; /* east at 45 deg */
        sk.plan_kmps2.v[1] = ((t >= 40000.0) && (t < 43600.0)) ? (1e-7 * c) : 0.0;
        sk.plan_kmps2.v[2] = ((t >= 20000.0) && (t < 23600.0)) ? 1e-7 : 0.0; /* north */
        sk.plan_local_kmps2[0] = 0.0;                                        /* the same along radial, east, north */
        sk.plan_local_kmps2[1] = ((t >= 40000.0) && (t < 43600.0)) ? 1e-7 : 0.0;
        sk.plan_local_kmps2[2] = sk.plan_kmps2.v[2];
        gss_sk_advance(&sk, &cfg, t + 60.0, 1UL);
    }
    gss_sk_elements(&sk, &cfg, sk.ref_t_s, &sk.ref, &e1);
    /* first-order theory against the integrated orbit: within 1 % (measured 0.02 % for i,
     * 0.4 % for e and D: the hour of thrust is 15 deg of orbit) */
    TEST_ASSERT_DOUBLE_WITHIN(0.01 * fabs(sk.thrust_effect[4]) + 1e-9, e1.inc[0] - e0.inc[0], sk.thrust_effect[4]);
    TEST_ASSERT_DOUBLE_WITHIN(0.01 * fabs(sk.thrust_effect[5]) + 1e-9, e1.inc[1] - e0.inc[1], sk.thrust_effect[5]);
    TEST_ASSERT_DOUBLE_WITHIN(0.01 * fabs(sk.thrust_effect[3]) + 1e-9, e1.ecc[1] - e0.ecc[1], sk.thrust_effect[3]);
    TEST_ASSERT_DOUBLE_WITHIN(0.01 * fabs(sk.thrust_effect[1]), e1.drift_radps - e0.drift_radps, sk.thrust_effect[1]);
    TEST_ASSERT_DOUBLE_WITHIN(0.01 * fabs(sk.thrust_effect[0]), e1.mean_lon_rad - e0.mean_lon_rad, sk.thrust_effect[0]);
    /* and the thrust did something measurable: dv = 0.36 m/s per arc */
    TEST_ASSERT_TRUE(fabs(sk.thrust_effect[4]) + fabs(sk.thrust_effect[5]) > 1e-4);
}

/* Twenty days of the plan in the onboard model from rest at the station: the reference stays in
 * the box, the plan never exceeds its thrust limit, and each north-south arc changes i by at
 * least 0.985 of its dV / V: arcs centred on the node, of at most +-15 deg (sin(th)/th = 0.9886;
 * a normal thrust proportional to the state would reach pi/4). */
static void test_plan_keeps_the_reference_in_the_box(void)
{
    gss_sk_config_t cfg;
    gss_ctrl_config_t law;
    gss_sk_elements_t el;
    gss_vec3_t r;
    const gss_vec3_t v = { { 0.0, 0.0, 0.0 } };
    double dv_north = 0.0;
    double arc_dv = 0.0;
    double arc_i0[2] = { 0.0, 0.0 };
    double worst_arc = 1.0;
    int in_arc = 0;
    int arcs = 0;
    double max_lon = 0.0;
    double max_lat = 0.0;
    double max_u = 0.0;
    int k;
    gss_sk_config_default(&cfg, JD0_TT, THETA0);
    cfg.law = GSS_LAW_BOX;
    law_at_45(&law);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sk_init(&sk, &cfg, &law));
    /* the field's longitude acceleration at 45 deg E: 1.65e-3 deg/day^2 (the plant measures
     * 1.647e-3 with every force, docs/sil.md) */
    TEST_ASSERT_DOUBLE_WITHIN(0.05e-3, 1.65e-3, sk.lon_accel_radps2 * (180.0 / TEST_PI) * 86400.0 * 86400.0);
    r.v[0] = sk.r_station_km[0];
    r.v[1] = sk.r_station_km[1];
    r.v[2] = 0.0;
    gss_sk_start(&sk, &cfg, 0.0, &r, &v);
    for (k = 0; k < 20 * 1440; ++k) {
        double u;
        gss_sk_plan(&sk, &cfg, 60.0);
        u = sqrt((sk.plan_kmps2.v[0] * sk.plan_kmps2.v[0]) + (sk.plan_kmps2.v[1] * sk.plan_kmps2.v[1]) +
                 (sk.plan_kmps2.v[2] * sk.plan_kmps2.v[2]));
        max_u = (u > max_u) ? u : max_u;
        dv_north += fabs(sk.plan_kmps2.v[2]) * 60.0;
        if ((sk.arc[0].active != 0) && (in_arc == 0)) {
            in_arc = 1;
            arc_dv = 0.0;
            arc_i0[0] = sk.thrust_effect[4];
            arc_i0[1] = sk.thrust_effect[5];
        }
        arc_dv += fabs(sk.plan_kmps2.v[2]) * 60.0;
        gss_sk_advance(&sk, &cfg, 60.0 * (double)(k + 1), 1UL);
        if ((in_arc != 0) && (sk.arc[0].active == 0 || sk.arc[0].t_end_s <= sk.ref_t_s)) {
            const double di = hypot(sk.thrust_effect[4] - arc_i0[0], sk.thrust_effect[5] - arc_i0[1]);
            const double eff = di * (GSS_EARTH_RATE_RADPS * sk.r_s_km) / arc_dv;
            worst_arc = (eff < worst_arc) ? eff : worst_arc;
            ++arcs;
            in_arc = 0;
        }
        gss_sk_elements(&sk, &cfg, sk.ref_t_s, &sk.ref, &el);
        max_lon = (fabs(el.lon_rad) > max_lon) ? fabs(el.lon_rad) : max_lon;
        {
            const double lat = atan2(sk.ref.v[2], hypot(sk.ref.v[0], sk.ref.v[1]));
            max_lat = (fabs(lat) > max_lat) ? fabs(lat) : max_lat;
        }
    }
    TEST_ASSERT_TRUE(max_u <= (sk.plan_umax_kmps2 * (1.0 + 1e-12)));
    TEST_ASSERT_TRUE(max_lon * (180.0 / TEST_PI) < 0.05);
    TEST_ASSERT_TRUE(max_lat * (180.0 / TEST_PI) < 0.05);
    TEST_ASSERT_TRUE(dv_north > 0.0);
    printf("plan, 20 days: max lon %.4f lat %.4f deg, north dV %.4f m/s in %d arcs, worst arc efficiency %.4f\n",
           max_lon * (180.0 / TEST_PI), max_lat * (180.0 / TEST_PI), dv_north * 1e3, arcs, worst_arc);
    TEST_ASSERT_TRUE(arcs >= 2);
    TEST_ASSERT_TRUE(worst_arc >= 0.985);
}

static void box_config(gss_flight_config_t *cfg)
{
    gss_flight_config_default(cfg);
    cfg->sk.law = GSS_LAW_BOX;
    cfg->sk.model.jd0_tt = JD0_TT;
    cfg->sk.model.theta0_rad = THETA0;
    cfg->ctrl.umax_kmps2 = 1e-7;
    cfg->q_kmps2 = 1e-10;
    cfg->max_fix_age_s = 0.0;
    cfg->max_dev_pos_km = 1.0;
    cfg->max_dev_vel_kmps = 1e-3;
}

static gss_flight_t flight;
static gss_flight_t fl; /* EXPECT_BAD_FLIGHT's (test_util.h) */
static gss_matfun_work_t work;

static void test_flight_box_config(void)
{
    gss_flight_config_t cfg;
    gss_flight_config_t bad;
    box_config(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_config_validate(&cfg));
    EXPECT_BAD_FLIGHT(bad.max_fix_age_s = 1.0, GSS_ECFG_FIX_AGE); /* the box law takes current fixes only */
    EXPECT_BAD_FLIGHT(bad.sk.law = (gss_law_t)7, GSS_ECFG_BOX);
    EXPECT_BAD_FLIGHT(bad.sk.box_lon_deg = 0.0, GSS_ECFG_BOX);
    EXPECT_BAD_FLIGHT(bad.sk.plan_fraction = 1.0, GSS_ECFG_BOX);
    /* a box smaller than the plan's footprint (0.0418 deg in longitude, 0.045 in latitude with
     * the defaults) is refused, not flown as if it were the default box */
    EXPECT_BAD_FLIGHT(bad.sk.box_lon_deg = 0.03, GSS_ECFG_BOX);
    EXPECT_BAD_FLIGHT(bad.sk.box_lat_deg = 0.04, GSS_ECFG_BOX);
    EXPECT_BAD_FLIGHT((bad.sk.box_lon_deg = 0.03, bad.sk.ecc_radius = 1.0e-4, bad.sk.box_lat_deg = 0.04), GSS_ECFG_BOX);
    bad = cfg;
    bad.sk.box_lon_deg = 0.03;
    bad.sk.ecc_radius = 1.0e-4; /* 0.0115 + 0.006 + 0.006 = 0.0235 deg: fits */
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_config_validate(&bad));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&flight, &cfg, &work));
    TEST_ASSERT_TRUE(flight.ref_reach_km > 100.0);
    /* the linearization term about a reference up to ref_reach from r_S: ~1e-10 km/s^2 for a
     * 1 km region, far below the paper law's 1.2e-9 for 50 km */
    TEST_ASSERT_TRUE(flight.q_lin_kmps2 > 0.0);
    TEST_ASSERT_TRUE(flight.q_lin_kmps2 < 3e-10);
}

/* The flight step with the box law: the reference starts at the first fix of the bound, the
 * bound is about the reference (centre_z = reference + E^), the command is plan + K E, and a
 * SAFE cycle stops the reference. */
static void test_flight_box_cycles(void)
{
    gss_flight_config_t cfg;
    gss_flight_input_t in;
    gss_flight_output_t out;
    int k;
    box_config(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&flight, &cfg, &work));
    memset(&in, 0, sizeof in);
    in.valid = 1;
    /* 5 km east of the station, at rest: inside the reference's reach, far outside the 1 km region */
    in.r_km = flight.ctrl.model.r_station_km;
    in.r_km.v[0] += -5.0 * sin(45.0 * TEST_PI / 180.0);
    in.r_km.v[1] += 5.0 * cos(45.0 * TEST_PI / 180.0);
    for (k = 0; k < 3; ++k) { /* SAFE exit after 3 usable fixes */
        in.step = k;
        in.t_s = 60.0 * (double)k;
        in.fix_t_s = in.t_s;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_step(&flight, &in, &out));
    }
    TEST_ASSERT_EQUAL_INT(GSS_MODE_NOMINAL, out.mode);
    TEST_ASSERT_EQUAL_INT(1, out.bound_valid);
    TEST_ASSERT_EQUAL_INT(1, flight.sk.ready);
    /* the reference started at this fix: the set's centre is the fix's deviation */
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, in.r_km.v[0] - flight.ctrl.model.r_station_km.v[0], out.center_z.v[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, in.r_km.v[1] - flight.ctrl.model.r_station_km.v[1], out.center_z.v[1]);
    /* E = 0 and no arc during the first day: the command is zero */
    TEST_ASSERT_EQUAL_DOUBLE(0.0, flight.last_plan_kmps2.v[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-20, 0.0, gss_vec3_norm(&out.accel_cmd_kmps2));
    /* a fix 100 m from where the reference is now: the command is K E (no plan yet) */
    in.step = 3;
    in.t_s = 180.0;
    in.fix_t_s = 180.0;
    gss_sk_advance(&flight.sk, &flight.cfg.sk, flight.sk.ref_t_s, 1UL); /* no-op: keeps the reference where it is */
    {
        gss_sk_t ahead = flight.sk;
        size_t i;
        gss_vec6_t e = { { 0.1, 0.0, 0.0, 0.0, 0.0, 0.0 } };
        gss_sk_advance(&ahead, &flight.cfg.sk, 180.0, 1UL);
        for (i = 0U; i < 3U; ++i) {
            in.r_km.v[i] = ahead.ref.v[i] + e.v[i];
            in.v_kmps.v[i] = ahead.ref.v[i + 3U];
        }
        /* 100 m from the set the flight claimed (E = 0 with a 1 m navigation set): the self-check
         * withdraws this cycle's claim; the command is the law's all the same */
        TEST_ASSERT_EQUAL_INT(GSS_EINCONSISTENT, gss_flight_step(&flight, &in, &out));
        TEST_ASSERT_TRUE((out.degraded & GSS_DEG_INCONSISTENT) != 0U);
        TEST_ASSERT_EQUAL_INT(0, out.bound_valid);
        for (i = 0U; i < 3U; ++i) {
            size_t j;
            double ke = 0.0;
            for (j = 0U; j < 6U; ++j) {
                ke += flight.ctrl.k.m[i][j] * e.v[j];
            }
            /* the deviation is formed from ~42164 km vectors: ~1e-11 km of rounding in E */
            TEST_ASSERT_DOUBLE_WITHIN(1e-15, ke, out.accel_cmd_kmps2.v[i]);
        }
    }
    /* thrusters inhibited: SAFE, the reference stops */
    in.step = 4;
    in.t_s = 240.0;
    in.fix_t_s = 240.0;
    in.thrust_inhibited = 1;
    (void)gss_flight_step(&flight, &in, &out);
    TEST_ASSERT_EQUAL_INT(GSS_MODE_SAFE, out.mode);
    TEST_ASSERT_EQUAL_INT(0, flight.sk.ready);
    TEST_ASSERT_EQUAL_INT(0, out.bound_valid);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_atan2_against_libm);
    RUN_TEST(test_model_validation);
    RUN_TEST(test_station_radius_j2);
    RUN_TEST(test_thrust_effect_matches_the_reference);
    RUN_TEST(test_plan_keeps_the_reference_in_the_box);
    RUN_TEST(test_flight_box_config);
    RUN_TEST(test_flight_box_cycles);
    return UNITY_END();
}
