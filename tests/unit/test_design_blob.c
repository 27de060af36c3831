/* Unity suite for the design blob (gss_flight_design_export / gss_flight_design_load): the
 * CRC against its published check value, the blob's layout, its independence of whatever
 * memory the flight state held, bit-identical cycles after a load (three configurations,
 * under scripted faults), and the refusal of every corrupted, truncated, foreign or edited
 * blob. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gss_flight.h"
#include "unity.h"

static gss_matfun_work_t work;
static gss_flight_t onboard;
static gss_flight_t loaded;
static uint8_t blob[GSS_FLIGHT_DESIGN_BYTES];
static uint8_t blob2[GSS_FLIGHT_DESIGN_BYTES];

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void) {}
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static void put_u32(uint8_t *p, uint32_t v)
{
    size_t i;
    for (i = 0U; i < 4U; ++i) {
        p[i] = (uint8_t)((v >> (8U * i)) & 0xFFU);
    }
}

/* Rewrite the CRC of an edited blob (what a careless or hostile editor would do). */
static void reseal(uint8_t *b)
{
    put_u32(&b[GSS_FLIGHT_DESIGN_BYTES - 4U], gss_crc32(b, GSS_FLIGHT_DESIGN_BYTES - 4U));
}

/* Payload offsets of the first fields (the order of gss_flight.h: the configuration first,
 * gss_ctrl_config_t's lambda, s[3], tau, alpha, period, umax, then the bound rule as a u32). */
#define OFF_LAMBDA 16U
#define OFF_ALPHA (16U + 5U * 8U)
#define OFF_PERIOD (16U + 6U * 8U)
#define OFF_RULE (16U + 8U * 8U)
#define OFF_Q (OFF_RULE + 4U + 2U * 8U)

static void put_f64(uint8_t *p, double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    put_u32(p, (uint32_t)(bits & 0xFFFFFFFFU));
    put_u32(p + 4, (uint32_t)(bits >> 32));
}

/* Where a double's bits first occur in the blob's payload (the value must be there). */
static size_t offset_of(const uint8_t *b, double x)
{
    uint8_t bits[8];
    size_t i;
    put_f64(bits, x);
    for (i = 16U; i + 8U <= GSS_FLIGHT_DESIGN_BYTES - 4U; ++i) {
        if (memcmp(&b[i], bits, 8U) == 0) {
            return i;
        }
    }
    TEST_FAIL_MESSAGE("value not in the blob");
    return 0U;
}

static void test_crc32_check_value(void)
{
    /* The CRC-32/ISO-HDLC check value of "123456789" (Williams' catalogue of CRC parameters;
     * zlib's crc32 gives the same), and the empty string's 0. */
    const uint8_t check[9] = { '1', '2', '3', '4', '5', '6', '7', '8', '9' };
    TEST_ASSERT_EQUAL_HEX32(0xCBF43926U, gss_crc32(check, sizeof check));
    TEST_ASSERT_EQUAL_HEX32(0x00000000U, gss_crc32(check, 0U));
    /* one more published value: CRC-32 of a single 'a' is 0xE8B7BE43 */
    TEST_ASSERT_EQUAL_HEX32(0xE8B7BE43U, gss_crc32((const uint8_t *)"a", 1U));
}

/* The CRC's definition, bit by bit (the reflected polynomial 0xEDB88320): the table-driven
 * library function must agree on any data. */
static uint32_t crc_bitwise(const uint8_t *p, size_t n)
{
    uint32_t crc = 0xFFFFFFFFU;
    size_t i;
    int b;
    for (i = 0U; i < n; ++i) {
        crc ^= p[i];
        for (b = 0; b < 8; ++b) {
            crc = (crc & 1U) ? ((crc >> 1) ^ 0xEDB88320U) : (crc >> 1);
        }
    }
    return ~crc;
}

static void test_crc32_equals_its_bitwise_definition(void)
{
    uint32_t x = 12345U;
    size_t n;
    for (n = 0U; n < sizeof blob; n += 97U) {
        size_t i;
        for (i = 0U; i < n; ++i) {
            x = (x * 1103515245U) + 12345U; /* any bytes will do: a linear congruential stream */
            blob[i] = (uint8_t)(x >> 24);
        }
        TEST_ASSERT_EQUAL_HEX32(crc_bitwise(blob, n), gss_crc32(blob, n));
    }
}

static gss_status_t export_of(const gss_flight_config_t *cfg, uint8_t fill, gss_flight_t *f, uint8_t *b)
{
    size_t len = 0U;
    gss_status_t st;
    memset(f, fill, sizeof *f);
    st = gss_flight_init(f, cfg, &work);
    if (st == GSS_OK) {
        st = gss_flight_design_export(f, b, GSS_FLIGHT_DESIGN_BYTES, &len);
        TEST_ASSERT_EQUAL_UINT32(GSS_FLIGHT_DESIGN_BYTES, (uint32_t)len);
    }
    return st;
}

static void box_config(gss_flight_config_t *cfg)
{
    gss_flight_config_default(cfg);
    cfg->sk.law = GSS_LAW_BOX;
    cfg->max_fix_age_s = 0.0;
    cfg->q_kmps2 = 1.6e-10;
    cfg->ctrl.umax_kmps2 = 1e-7;
}

static void test_layout(void)
{
    gss_flight_config_t cfg;
    gss_flight_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, export_of(&cfg, 0, &onboard, blob));
    TEST_ASSERT_EQUAL_MEMORY("GSSD", blob, 4U);
    TEST_ASSERT_EQUAL_UINT32(GSS_FLIGHT_DESIGN_FORMAT, get_u32(&blob[4]));
    TEST_ASSERT_EQUAL_UINT32((uint32_t)GSS_VERSION_NUMBER, get_u32(&blob[8]));
    TEST_ASSERT_EQUAL_UINT32(GSS_FLIGHT_DESIGN_BYTES - 20U, get_u32(&blob[12]));
    TEST_ASSERT_EQUAL_HEX32(gss_crc32(blob, GSS_FLIGHT_DESIGN_BYTES - 4U),
                            get_u32(&blob[GSS_FLIGHT_DESIGN_BYTES - 4U]));
    /* the configuration's first fields where the header says, as little-endian IEEE doubles */
    {
        uint8_t expect[8];
        put_f64(expect, cfg.ctrl.lambda_deg);
        TEST_ASSERT_EQUAL_MEMORY(expect, &blob[OFF_LAMBDA], 8U);
        put_f64(expect, cfg.ctrl.period_s);
        TEST_ASSERT_EQUAL_MEMORY(expect, &blob[OFF_PERIOD], 8U);
        put_f64(expect, cfg.q_kmps2);
        TEST_ASSERT_EQUAL_MEMORY(expect, &blob[OFF_Q], 8U);
        TEST_ASSERT_EQUAL_UINT32((uint32_t)cfg.bound.rule, get_u32(&blob[OFF_RULE]));
    }
}

/* The blob is a function of the design alone: not of what the memory held before init (an
 * uninitialized field would show here), nor of the cycles flown since. */
static void test_blob_depends_on_the_design_only(void)
{
    gss_flight_config_t cfgs[2];
    size_t c;
    gss_flight_config_default(&cfgs[0]);
    box_config(&cfgs[1]);
    for (c = 0U; c < 2U; ++c) {
        TEST_ASSERT_EQUAL_INT(GSS_OK, export_of(&cfgs[c], 0x00, &onboard, blob));
        TEST_ASSERT_EQUAL_INT(GSS_OK, export_of(&cfgs[c], 0xA5, &loaded, blob2));
        TEST_ASSERT_EQUAL_MEMORY(blob, blob2, GSS_FLIGHT_DESIGN_BYTES);
    }
}

/* A deterministic disturbance of norm q_frac * q (a slowly turning direction). */
static void disturbance(int k, double q, double f[3])
{
    const double a = 0.37 * (double)k;
    const double b = 0.11 * (double)k;
    f[0] = q * cos(a) * cos(b);
    f[1] = q * sin(a) * cos(b);
    f[2] = q * sin(b);
}

/* The sampled linear plant Z+ = e^{AT} Z + int_0^T e^{As} ds B (u + f), with the design's own
 * matrices (the loop is the flight's; faults come from the script). */
static void plant_step(const gss_flight_t *f, double z[6], const gss_vec3_t *u, const double d[3])
{
    double next[6];
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        next[i] = 0.0;
        for (j = 0U; j < 6U; ++j) {
            next[i] += f->ctrl.e_at.m[i][j] * z[j];
        }
        for (j = 0U; j < 3U; ++j) {
            next[i] += f->ctrl.int_e_as.m[i][j + 3U] * (u->v[j] + d[j]);
        }
    }
    memcpy(z, next, sizeof next);
}

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static int same_output(const gss_flight_output_t *a, const gss_flight_output_t *b)
{
    size_t i;
    int same = (a->saturated == b->saturated) && (a->mode == b->mode) && (a->degraded == b->degraded) &&
               (a->status == b->status) && (a->bound_valid == b->bound_valid) &&
               same_bits(a->lyapunov_value, b->lyapunov_value) && same_bits(a->fix_level, b->fix_level) &&
               same_bits(a->q_used_kmps2, b->q_used_kmps2) && (memcmp(&a->shape, &b->shape, sizeof a->shape) == 0);
    for (i = 0U; i < 3U; ++i) {
        same = same && same_bits(a->accel_cmd_kmps2.v[i], b->accel_cmd_kmps2.v[i]);
    }
    for (i = 0U; i < 6U; ++i) {
        same = same && same_bits(a->center_z.v[i], b->center_z.v[i]);
    }
    for (i = 0U; i < GSS_BOUND_OUTPUTS; ++i) {
        same = same && same_bits(a->bounds.center[i], b->bounds.center[i]) &&
               same_bits(a->bounds.half_width[i], b->bounds.half_width[i]) &&
               same_bits(a->bounds.tight_half_width[i], b->bounds.tight_half_width[i]);
    }
    return same;
}

/* What the script reached (the comparison covers it). */
typedef struct {
    unsigned int modes; /* bit per mode seen */
    int guaranteed;     /* cycles with a guaranteed bound */
    int saturated;
    int planned; /* box law: cycles whose command carried the plan's thrust */
} coverage_t;

/* Fly n cycles of a script with every kind of fault (missing fixes, a gap, stale and aged
 * fixes, fixes outside the region, an inhibited cycle, a long outage into SAFE) on both flight
 * states in lockstep, the plant driven by the on-board design's commands, and compare every
 * output of every cycle bit for bit. */
static void fly_both(int n, const double z0[6], coverage_t *cov)
{
    double z[6];
    gss_vec3_t held = { { 0.0, 0.0, 0.0 } };
    int k;
    memcpy(z, z0, sizeof z);
    memset(cov, 0, sizeof *cov);
    for (k = 0; k < n; ++k) {
        double d[3];
        size_t i;
        const int skipped = (k == 60) || (k == 61) || (k == 250);
        if (!skipped) {
            gss_flight_input_t in;
            gss_flight_output_t a;
            gss_flight_output_t b;
            in.step = (long long)k;
            in.t_s = (double)k * onboard.cfg.ctrl.period_s;
            in.fix_t_s = in.t_s;
            if ((onboard.cfg.max_fix_age_s > 0.0) && ((k % 7) == 0)) {
                in.fix_t_s = in.t_s - (0.5 * onboard.cfg.max_fix_age_s);
            }
            if (k == 80) {
                in.fix_t_s = in.t_s - (2.0 * onboard.cfg.ctrl.period_s); /* stale */
            }
            for (i = 0U; i < 3U; ++i) {
                in.r_km.v[i] = onboard.ctrl.model.r_station_km.v[i] + z[i] + (((k >= 100) && (k < 103)) ? 80.0 : 0.0);
                in.v_kmps.v[i] = z[i + 3U];
            }
            in.valid = !(((k >= 40) && (k < 45)) || ((k >= 150) && (k < 165)));
            in.thrust_inhibited = (k == 120);
            memset(&a, 0, sizeof a);
            memset(&b, 0, sizeof b);
            (void)gss_flight_step(&onboard, &in, &a);
            (void)gss_flight_step(&loaded, &in, &b);
            if (!same_output(&a, &b)) {
                char msg[64];
                snprintf(msg, sizeof msg, "cycle %d differs", k);
                TEST_FAIL_MESSAGE(msg);
            }
            held = a.accel_cmd_kmps2;
            cov->modes |= 1U << (unsigned int)a.mode;
            cov->guaranteed += a.bound_valid;
            cov->saturated += a.saturated;
            cov->planned += (onboard.last_plan_kmps2.v[0] != 0.0) || (onboard.last_plan_kmps2.v[1] != 0.0) ||
                            (onboard.last_plan_kmps2.v[2] != 0.0);
        }
        disturbance(k, onboard.cfg.q_kmps2, d);
        plant_step(&onboard, z, &held, d);
    }
}

static void check_identical_cycles(const gss_flight_config_t *cfg, const double z0[6], int n, coverage_t *cov)
{
    TEST_ASSERT_EQUAL_INT(GSS_OK, export_of(cfg, 0x3C, &onboard, blob));
    memset(&loaded, 0xC3, sizeof loaded);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_design_load(&loaded, blob, sizeof blob));
    fly_both(n, z0, cov);
    TEST_ASSERT_EQUAL_UINT32(7U, cov->modes); /* every mode was flown */
    TEST_ASSERT_GREATER_THAN_INT(n / 2, cov->guaranteed);
    /* the counters agree, and the flown state still exports the same design */
    TEST_ASSERT_EQUAL_MEMORY(onboard.status_counts, loaded.status_counts, sizeof onboard.status_counts);
    TEST_ASSERT_EQUAL_MEMORY(onboard.mode_entries, loaded.mode_entries, sizeof onboard.mode_entries);
    TEST_ASSERT_EQUAL_UINT32((uint32_t)onboard.gaps, (uint32_t)loaded.gaps);
    {
        size_t len = 0U;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_design_export(&loaded, blob2, sizeof blob2, &len));
        TEST_ASSERT_EQUAL_MEMORY(blob, blob2, GSS_FLIGHT_DESIGN_BYTES);
    }
}

static void test_loaded_cycles_identical_paper(void)
{
    const double z0[6] = { 1.0, -2.0, 0.5, 1e-4, 0.0, -1e-4 };
    gss_flight_config_t cfg;
    coverage_t cov;
    gss_flight_config_default(&cfg);
    check_identical_cycles(&cfg, z0, 400, &cov);
}

/* Another rule, period and a thrust limit that saturates the start (SATURATED cycles). */
static void test_loaded_cycles_identical_saturating(void)
{
    const double z0[6] = { 30.0, -20.0, 10.0, 1e-3, 0.0, -1e-3 };
    gss_flight_config_t cfg;
    coverage_t cov;
    gss_flight_config_default(&cfg);
    cfg.bound.rule = GSS_BOUND_SCALED_TRACE;
    cfg.ctrl.period_s = 120.0;
    cfg.max_fix_age_s = 90.0;
    cfg.ctrl.umax_kmps2 = 3e-6;
    cfg.ctrl.alpha = 1.2;
    /* The script's aged fixes are today's state dated half an age back: the self-check finds
     * them inconsistent. No raise (the ceiling is q) and a short hold: every self-check path
     * (inconsistent, the ceiling's hold, its end) is flown in both states. */
    cfg.q_adapt_max = 1.0;
    cfg.adapt_window_cycles = 2U;
    check_identical_cycles(&cfg, z0, 400, &cov);
    TEST_ASSERT_GREATER_THAN_INT(0, cov.saturated);
}

/* The box law over three days: the plan averages the elements from the first whole day on and
 * fires from the second (it reads the station, the longitude acceleration and the inclination
 * prediction the blob carries). */
static void test_loaded_cycles_identical_box_law(void)
{
    const double z0[6] = { 0.5, -1.0, 0.2, 1e-5, 0.0, -1e-5 };
    gss_flight_config_t cfg;
    coverage_t cov;
    box_config(&cfg);
    check_identical_cycles(&cfg, z0, 3 * 1440, &cov);
    TEST_ASSERT_GREATER_OR_EQUAL_UINT32(2U, onboard.sk.days);
    TEST_ASSERT_GREATER_THAN_INT(0, cov.planned);
}

static void expect_refused(const uint8_t *b, size_t len, gss_status_t code)
{
    memset(&loaded, 0x5A, sizeof loaded);
    TEST_ASSERT_EQUAL_INT(code, gss_flight_design_load(&loaded, b, len));
    TEST_ASSERT_EQUAL_INT(0, loaded.ready);
    {
        gss_flight_input_t in;
        gss_flight_output_t o;
        memset(&in, 0, sizeof in);
        in.valid = 1;
        TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_step(&loaded, &in, &o));
    }
}

/* Every single-bit error anywhere in the blob is refused (CRC-32 detects all of them), as are
 * a truncated, a longer and an empty blob. */
static void test_corruption_refused(void)
{
    gss_flight_config_t cfg;
    size_t i;
    gss_flight_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, export_of(&cfg, 0, &onboard, blob));
    for (i = 0U; i < GSS_FLIGHT_DESIGN_BYTES; ++i) {
        const uint8_t bit = (uint8_t)(1U << (i % 8U));
        blob[i] ^= bit;
        TEST_ASSERT_EQUAL_INT(GSS_EDESIGN, gss_flight_design_load(&loaded, blob, sizeof blob));
        TEST_ASSERT_EQUAL_INT(0, loaded.ready);
        blob[i] ^= bit;
    }
    expect_refused(blob, sizeof blob - 1U, GSS_EDESIGN);
    expect_refused(blob, 0U, GSS_EDESIGN);
    {
        static uint8_t longer[GSS_FLIGHT_DESIGN_BYTES + 1U];
        memcpy(longer, blob, sizeof blob);
        longer[sizeof blob] = 0U;
        expect_refused(longer, sizeof longer, GSS_EDESIGN);
    }
    memcpy(blob2, blob, sizeof blob);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_design_load(&loaded, blob2, sizeof blob2)); /* intact: loads */
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_design_load(NULL, blob, sizeof blob));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_design_load(&loaded, NULL, sizeof blob));
    TEST_ASSERT_EQUAL_STRING("bad_design", gss_status_name(GSS_EDESIGN));
}

/* Blobs with a valid CRC that this library did not write, or whose content was edited and
 * resealed: another format or library version, a non-finite number, an enum or flag out of
 * range, a configuration out of its ranges, a q the design does not cover. */
static void test_foreign_and_edited_blobs_refused(void)
{
    gss_flight_config_t cfg;
    gss_flight_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, export_of(&cfg, 0, &onboard, blob));

    memcpy(blob2, blob, sizeof blob);
    put_u32(&blob2[4], GSS_FLIGHT_DESIGN_FORMAT + 1U);
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_EDESIGN);

    memcpy(blob2, blob, sizeof blob);
    put_u32(&blob2[8], (uint32_t)GSS_VERSION_NUMBER + 1U); /* a patch release later */
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_EDESIGN);

    memcpy(blob2, blob, sizeof blob);
    blob2[0] = 'X';
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_EDESIGN);

    memcpy(blob2, blob, sizeof blob);
    put_f64(&blob2[GSS_FLIGHT_DESIGN_BYTES - 12U], NAN); /* the last double of the payload */
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_EDESIGN);

    memcpy(blob2, blob, sizeof blob);
    put_u32(&blob2[OFF_RULE], 7U);
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_EDESIGN);

    memcpy(blob2, blob, sizeof blob);
    put_f64(&blob2[OFF_PERIOD], -60.0);
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_ECFG_PERIOD);

    memcpy(blob2, blob, sizeof blob);
    put_f64(&blob2[OFF_ALPHA], 2.0);
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_ECFG_ALPHA);

    /* q raised by 10 %, or by one ulp: in range, but q_eff (derived again) no longer agrees */
    memcpy(blob2, blob, sizeof blob);
    put_f64(&blob2[OFF_Q], 1.1 * cfg.q_kmps2);
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_EDESIGN);
    memcpy(blob2, blob, sizeof blob);
    put_f64(&blob2[OFF_Q], nextafter(cfg.q_kmps2, 1.0));
    reseal(blob2);
    expect_refused(blob2, sizeof blob2, GSS_EDESIGN);
    /* 1e-12 relative on a navigation error, the validity region, a gain, the station radius or
     * the q the bound design covers: the q_eff derived again on load (or the radius the design
     * was made at) no longer agrees, each refused */
    {
        const double derived[] = { cfg.nav_pos_err_km, cfg.max_dev_pos_km, onboard.ctrl.k.m[0][0],
                                   onboard.ctrl.model.r_s_km, onboard.design.q_eff_kmps2 };
        size_t d;
        for (d = 0U; d < sizeof derived / sizeof derived[0]; ++d) {
            memcpy(blob2, blob, sizeof blob);
            put_f64(&blob2[offset_of(blob2, derived[d])], derived[d] * (1.0 + 1e-12));
            reseal(blob2);
            expect_refused(blob2, sizeof blob2, GSS_EDESIGN);
        }
    }
}

static void test_export_arguments(void)
{
    gss_flight_config_t cfg;
    size_t len = 0U;
    gss_flight_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_flight_init(&onboard, &cfg, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_design_export(&onboard, blob, GSS_FLIGHT_DESIGN_BYTES - 1U, &len));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_design_export(NULL, blob, sizeof blob, &len));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_design_export(&onboard, NULL, sizeof blob, &len));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_design_export(&onboard, blob, sizeof blob, NULL));
    cfg.ctrl.period_s = -1.0;
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_PERIOD, gss_flight_init(&onboard, &cfg, &work)); /* not ready now */
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_flight_design_export(&onboard, blob, sizeof blob, &len));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_crc32_check_value);
    RUN_TEST(test_crc32_equals_its_bitwise_definition);
    RUN_TEST(test_layout);
    RUN_TEST(test_blob_depends_on_the_design_only);
    RUN_TEST(test_loaded_cycles_identical_paper);
    RUN_TEST(test_loaded_cycles_identical_saturating);
    RUN_TEST(test_loaded_cycles_identical_box_law);
    RUN_TEST(test_corruption_refused);
    RUN_TEST(test_foreign_and_edited_blobs_refused);
    RUN_TEST(test_export_arguments);
    return UNITY_END();
}
