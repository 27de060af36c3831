/* Unity suite for the bounds (gss_bound_design, gss_ellipsoid): soundness of every rule under adversarial disturbances,
 * the updater's formulas, the Lyapunov limit set (eqs. 29-41), projections and bad input.
 *
 * The adversarial simulations use disturbances that are exactly realizable: the
 * acceleration is piecewise constant on GSS_SUB sub-intervals of each period with |f| = q,
 * so w_k = sum_j G_j f_j with G_j = e^{A(T - s_{j+1})} (int_0^h e^{As} ds) B, h = T/GSS_SUB. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gss_ellipsoid.h"
#include "reference_bounds.h"
#include "test_util.h"
#include "unity.h"

#define GSS_SUB 16U
#define STEPS 10000U

static gss_matfun_work_t work;
static gss_ctrl_t ctrl;
static gss_bound_design_t design;
static double g_sub[GSS_SUB][6][3];
static gss_vec6_t adjoint[STEPS]; /* m_k = (Phi^T)^(N-1-k) l for the worst case */

/* cppcheck-suppress unusedFunction ; Unity calls setUp and tearDown around each test */
void setUp(void) {}
/* cppcheck-suppress unusedFunction ; called by Unity */
void tearDown(void) {}

static void design_for(double alpha, double period_s)
{
    gss_ctrl_config_t cfg;
    gss_bound_config_t bcfg;
    gss_mat6_t e_h;
    gss_mat6_t gam_h;
    size_t j;
    gss_ctrl_config_default(&cfg);
    cfg.alpha = alpha;
    cfg.period_s = period_s;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_init(&ctrl, &cfg, &work));
    gss_bound_config_default(&bcfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_bound_design(&design, &ctrl, &bcfg, GSS_DEFAULT_Q_KMPS2, &work));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_discretize(&ctrl.model.a, period_s / (double)GSS_SUB, NULL, &gam_h, &work));
    for (j = 0U; j < GSS_SUB; ++j) {
        const double rest = period_s - period_s * (double)(j + 1U) / (double)GSS_SUB;
        size_t r;
        size_t c;
        size_t k;
        if (rest > 0.0) {
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_discretize(&ctrl.model.a, rest, &e_h, NULL, &work));
        } else {
            gss_mat6_identity(&e_h);
        }
        for (r = 0U; r < 6U; ++r) {
            for (c = 0U; c < 3U; ++c) {
                double sum = 0.0;
                for (k = 0U; k < 6U; ++k) {
                    sum += e_h.m[r][k] * gam_h.m[k][c + 3U]; /* (e^{A rest} Gamma_h) B */
                }
                g_sub[j][r][c] = sum;
            }
        }
    }
}

/* Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG, Knuth's constants). */
static double rnd(unsigned long long *state)
{
    *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*state >> 11) / 4503599627370496.0 - 1.0;
}

enum { DIST_WORST_X, DIST_WORST_LON, DIST_WORST_LAT, DIST_BANG, DIST_CONST, DIST_RANDOM, DIST_COUNT };
static const char *const DIST_NAMES[DIST_COUNT] = { "worst_x",   "worst_lon", "worst_lat",
                                                    "bang_bang", "constant",  "random" };

/* Acceleration on sub-interval j of step k, |f| = q. */
static void disturbance(int kind, size_t k, size_t j, unsigned long long *seed, double q, double f[3])
{
    size_t i;
    double norm = 0.0;
    switch (kind) {
    case DIST_WORST_X:
    case DIST_WORST_LON:
    case DIST_WORST_LAT: {
        /* maximize m_k^T G_j f: f along G_j^T m_k */
        size_t r;
        for (i = 0U; i < 3U; ++i) {
            f[i] = 0.0;
            for (r = 0U; r < 6U; ++r) {
                f[i] += g_sub[j][r][i] * adjoint[k].v[r];
            }
        }
        break;
    }
    case DIST_BANG: {
        const double sign = (((k / 40U) % 2U) == 0U) ? 1.0 : -1.0;
        for (i = 0U; i < 3U; ++i) {
            f[i] = (i == (k / 80U) % 3U) ? sign : 0.0;
        }
        break;
    }
    case DIST_CONST:
        f[0] = 1.0;
        f[1] = -1.0;
        f[2] = 1.0;
        break;
    default:
        for (i = 0U; i < 3U; ++i) {
            f[i] = rnd(seed);
        }
        break;
    }
    for (i = 0U; i < 3U; ++i) {
        norm += f[i] * f[i];
    }
    norm = sqrt(norm);
    for (i = 0U; i < 3U; ++i) {
        f[i] = (norm > 0.0) ? q * f[i] / norm : 0.0;
    }
}

/* One adversarial run: every step the true state must be inside the single ellipsoid of
 * every rule and inside every direction-tight half-width; returns the final ratio
 * l^T Z_N / tight half-width along the targeted output (how close the worst case came). */
static double run_case(int kind, double *worst_level, double *worst_tight)
{
    static gss_bound_design_t by_rule[GSS_BOUND_RULES];
    gss_ellipsoid_t e[GSS_BOUND_RULES];
    gss_bound_outputs_t out;
    gss_vec6_t z = { { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 } };
    unsigned long long seed = 12345ULL;
    const size_t target = (kind == DIST_WORST_LON)   ? (size_t)GSS_OUT_LON
                          : (kind == DIST_WORST_LAT) ? (size_t)GSS_OUT_LAT
                                                     : (size_t)GSS_OUT_X;
    size_t r;
    size_t k;
    size_t i;
    double ratio;
    /* Adjoint directions for the worst case ending at step N = STEPS. */
    adjoint[STEPS - 1U] = design.out_dir[target];
    for (k = STEPS - 1U; k > 0U; --k) {
        gss_mat6_t pt;
        gss_mat6_transpose(&design.phi, &pt);
        gss_mat6_mul_vec(&pt, &adjoint[k], &adjoint[k - 1U]);
    }
    for (r = 0U; r < (size_t)GSS_BOUND_RULES; ++r) {
        by_rule[r] = design;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_bound_select_rule(&by_rule[r], (gss_bound_rule_t)r));
        /* initial set: the true Z_0 = 0 known to 10 m and 1 mm/s */
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_init_nav(&e[r], &by_rule[r], &z, 0.01, 1e-6));
    }
    for (k = 0U; k < STEPS; ++k) {
        gss_vec6_t w = { { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 } };
        size_t j;
        for (j = 0U; j < GSS_SUB; ++j) {
            double f[3];
            disturbance(kind, k, j, &seed, design.q_eff_kmps2, f);
            for (i = 0U; i < 6U; ++i) {
                w.v[i] += g_sub[j][i][0] * f[0] + g_sub[j][i][1] * f[1] + g_sub[j][i][2] * f[2];
            }
        }
        gss_mat6_mul_vec(&design.phi, &z, &z);
        for (i = 0U; i < 6U; ++i) {
            z.v[i] += w.v[i];
        }
        for (r = 0U; r < (size_t)GSS_BOUND_RULES; ++r) {
            double level;
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_predict(&e[r], &by_rule[r]));
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_level(&e[r], NULL, &z, &level));
            *worst_level = fmax(*worst_level, level);
            TEST_ASSERT_TRUE_MESSAGE(level <= 1.0, "state left a single ellipsoid");
        }
        TEST_ASSERT_EQUAL_INT(GSS_OK,
                              gss_ellipsoid_outputs(&e[GSS_BOUND_NORMALIZED], &by_rule[GSS_BOUND_NORMALIZED], &out));
        for (i = 0U; i < GSS_BOUND_OUTPUTS; ++i) {
            const double dev = fabs(gss_vec6_dot(&design.out_dir[i], &z) - out.center[i]);
            const double used = dev / out.tight_half_width[i];
            *worst_tight = fmax(*worst_tight, used);
            TEST_ASSERT_TRUE_MESSAGE(used <= 1.0, "state left a direction-tight bound");
        }
    }
    /* Containment in the materialized tight ellipsoids at the end, too. */
    for (i = 0U; i < GSS_BOUND_OUTPUTS; ++i) {
        gss_mat6_t h;
        double level;
        TEST_ASSERT_EQUAL_INT(
            GSS_OK, gss_ellipsoid_tight_shape(&e[GSS_BOUND_NORMALIZED], &by_rule[GSS_BOUND_NORMALIZED], i, &h));
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_level(&e[GSS_BOUND_NORMALIZED], &h, &z, &level));
        TEST_ASSERT_TRUE(level <= 1.0);
    }
    ratio = gss_vec6_dot(&design.out_dir[target], &z) / out.tight_half_width[target];
    return ratio;
}

static void test_soundness_under_adversarial_disturbances(void)
{
    static const double alphas[3] = { 0.8, 1.0, 1.2 };
    static const double periods[3] = { 10.0, 60.0, 600.0 };
    size_t a;
    size_t t;
    int kind;
    for (a = 0U; a < 3U; ++a) {
        for (t = 0U; t < 3U; ++t) {
            design_for(alphas[a], periods[t]);
            for (kind = 0; kind < DIST_COUNT; ++kind) {
                double worst_level = 0.0;
                double worst_tight = 0.0;
                const double ratio = run_case(kind, &worst_level, &worst_tight);
                printf("  alpha %.1f T %5.0f %-10s max level %.6f  max tight use %.6f", alphas[a], periods[t],
                       DIST_NAMES[kind], worst_level, worst_tight);
                if (kind <= DIST_WORST_LAT) {
                    printf("  reached %.6f of the tight bound", ratio);
                    /* The adversary must actually reach the worst case, or the test proves
                     * little: piecewise-constant f on 16 sub-intervals attains >99% of the
                     * exact support after 10^4 steps (>= 15 slowest time constants). */
                    TEST_ASSERT_TRUE(ratio > 0.99);
                }
                printf("\n");
            }
        }
    }
}

static void test_tight_bounds_match_closed_form(void)
{
    /* One axis at alpha = 1 in continuous time: the worst case of z_i for |f_i| <= q is
     * q int_0^inf g_i = q 2 tau / s_ii (g_i >= 0, docs/design.md 2.1). As T -> 0 the sampled loop
     * tends to it; at T = 10 s the ZOH changes it by ~T s_ii ~ 5e-3 relative at most, and the
     * coupling through the orbital terms (~eps^2/s^2) by ~1e-4. Tolerance 1e-3 relative. */
    const double q = 2e-8;
    const double tau = 2500.0;
    const double s[3] = { 5e-4, 2e-4, 1.5e-4 };
    size_t i;
    design_for(1.0, 10.0);
    for (i = 0U; i < 3U; ++i) {
        const double ref = q * 2.0 * tau / s[i];
        printf("  tight %c: %.6g km vs closed form %.6g km\n", (int)('x' + i), design.tight_support[i], ref);
        TEST_ASSERT_DOUBLE_WITHIN(1e-3 * ref, ref, design.tight_support[i]);
    }
    /* Limits are ordered: tight <= normalized, scaled, paper along every output. */
    for (i = 0U; i < GSS_BOUND_OUTPUTS; ++i) {
        size_t r;
        for (r = 0U; r < (size_t)GSS_BOUND_RULES; ++r) {
            const double h = sqrt(gss_sym6_quad(&design.limit[r], &design.out_dir[i]));
            TEST_ASSERT_TRUE(h >= design.tight_support[i] * (1.0 - 1e-12));
        }
    }
    TEST_ASSERT_TRUE(design.tail_eps_max < 1e-10);
}

static void test_forward_predict_formula(void)
{
    /* One forward step written out: H+ = (1+p) Phi H Phi^T + (1+1/p) Q_d, p from the trace. */
    gss_ellipsoid_t e;
    gss_vec6_t c = { { 1.0, -2.0, 0.5, 1e-4, 0.0, -2e-4 } };
    gss_mat6_t h0;
    gss_mat6_t f;
    size_t i;
    size_t j;
    size_t k;
    size_t m;
    double tf = 0.0;
    double tq = 0.0;
    double p;
    design_for(1.0, 60.0);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_bound_select_rule(&design, GSS_BOUND_PAPER));
    gss_mat6_zero(&h0);
    for (i = 0U; i < 6U; ++i) {
        h0.m[i][i] = (i < 3U) ? 4.0 : 1e-8;
    }
    h0.m[0][3] = h0.m[3][0] = 1e-4;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_init(&e, &design, &c, &h0));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_predict(&e, &design));
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            double sum = 0.0;
            for (k = 0U; k < 6U; ++k) {
                for (m = 0U; m < 6U; ++m) {
                    sum += design.phi.m[i][k] * h0.m[k][m] * design.phi.m[j][m];
                }
            }
            f.m[i][j] = sum;
        }
        tf += f.m[i][i];
        tq += design.q_d.m[i][i];
    }
    p = sqrt(tq / tf);
    for (i = 0U; i < 6U; ++i) {
        double cz = 0.0;
        for (j = 0U; j < 6U; ++j) {
            const double ref = (1.0 + p) * f.m[i][j] + (1.0 + 1.0 / p) * design.q_d.m[i][j];
            /* same formula, other summation order, plus the 1e-14 rounding inflation */
            TEST_ASSERT_DOUBLE_WITHIN(1e-13 * sqrt(fabs(ref * ref)) + 1e-30, ref, e.h.m[i][j]);
            cz += design.phi.m[i][j] * c.v[j];
        }
        TEST_ASSERT_DOUBLE_WITHIN(1e-14 * fabs(cz) + 1e-20, cz, e.center.v[i]);
    }
}

static void test_normalized_converges_to_its_limit(void)
{
    /* The transient M = Phi^k H_0 Phi^kT dies out; h -> the stored limit (times the 1e-14
     * rounding inflation). 3000 steps of 60 s = 50 h >> the slowest time constant (1.9 h). */
    gss_ellipsoid_t e;
    gss_vec6_t c = { { 10.0, -5.0, 2.0, 0.0, 0.0, 0.0 } };
    gss_bound_outputs_t out;
    size_t k;
    design_for(1.0, 60.0);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_init_nav(&e, &design, &c, 1.0, 1e-4));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_outputs(&e, &design, &out));
    /* before any step: the initial set itself, sqrt(2) * 1 km per axis */
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, sqrt(2.0), out.half_width[GSS_OUT_X]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, sqrt(2.0), out.tight_half_width[GSS_OUT_X]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 10.0, out.center[GSS_OUT_X]);
    for (k = 0U; k < 3000U; ++k) {
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_predict(&e, &design));
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_outputs(&e, &design, &out));
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        const double lim = sqrt(gss_sym6_quad(&design.limit[GSS_BOUND_NORMALIZED], &design.out_dir[k]));
        /* Geographic outputs add their nonlinear remainder: at a box of ~0.5 km it is below
         * 2e-5 relative (radius: (b^2 + z^2) / 2 r_S ~ 8 mm on 0.39 km), so 1e-4 bounds it. */
        const double geo = (k >= GSS_OUT_LON) ? 1e-4 : 1e-9;
        TEST_ASSERT_TRUE(out.half_width[k] >= lim * (1.0 - 1e-9));
        TEST_ASSERT_DOUBLE_WITHIN(geo * lim, lim, out.half_width[k]);
        TEST_ASSERT_TRUE(out.tight_half_width[k] >= design.tight_support[k] * (1.0 - 1e-9));
        TEST_ASSERT_DOUBLE_WITHIN(geo * design.tight_support[k], design.tight_support[k], out.tight_half_width[k]);
        TEST_ASSERT_TRUE(out.tight_half_width[k] <= out.half_width[k]);
        TEST_ASSERT_DOUBLE_WITHIN(geo * lim, 0.0, out.center[k]); /* centre decays to 0 */
    }
    TEST_ASSERT_EQUAL_UINT32(3000U, (uint32_t)e.steps);
    /* Projection along a coordinate direction agrees with the output projections (the
     * geographic outputs are widened: see test_geographic_remainder). */
    for (k = 0U; k < GSS_OUT_LON; ++k) {
        double cp;
        double hw;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_support(&e, &design.out_dir[k], &cp, &hw));
        TEST_ASSERT_EQUAL_DOUBLE(out.half_width[k], hw);
        TEST_ASSERT_EQUAL_DOUBLE(out.center[k], cp);
    }
}

static void test_geographic_directions(void)
{
    /* At lambda = 45 deg: dlon = (-dx + dy) / (sqrt 2 r_S) rad, dr = (dx + dy) / sqrt 2. */
    const double deg = 180.0 / TEST_PI;
    design_for(1.0, 60.0);
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, -deg / (sqrt(2.0) * ctrl.model.r_s_km), design.out_dir[GSS_OUT_LON].v[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, deg / (sqrt(2.0) * ctrl.model.r_s_km), design.out_dir[GSS_OUT_LON].v[1]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, deg / ctrl.model.r_s_km, design.out_dir[GSS_OUT_LAT].v[2]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, 1.0 / sqrt(2.0), design.out_dir[GSS_OUT_RADIUS].v[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-15, 1.0 / sqrt(2.0), design.out_dir[GSS_OUT_RADIUS].v[1]);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, design.out_dir[GSS_OUT_RADIUS].v[3]);
}

/* atan and asin of small arguments (|x| <= 0.01 here) by their series to 14 terms: the omitted
 * term is below 1e-58, so these are the functions to rounding. Written out rather than taken
 * from libm because Debian's powerpc libm executes an instruction qemu-ppc rejects. */
static double atan_small(double x)
{
    double sum = 0.0;
    double p = x;
    int k;
    for (k = 0; k < 14; ++k) {
        sum += p / (double)(2 * k + 1);
        p *= -x * x;
    }
    return sum;
}

static double asin_small(double x)
{
    double sum = 0.0;
    double c = 1.0; /* (2k)! / (4^k (k!)^2) */
    double p = x;
    int k;
    for (k = 0; k < 14; ++k) {
        sum += c * p / (double)(2 * k + 1);
        c *= (double)(2 * k + 1) / (double)(2 * k + 2);
        p *= x * x;
    }
    return sum;
}

/* The geographic remainder bounds the true (atan2, asin, norm) minus the linearized value over
 * the whole box, at every corner and edge midpoint and at random interior points (series for
 * atan and asin, libm's sqrt: an independent evaluation), and is not loose by more than 3x. */
static void test_geographic_remainder(void)
{
    static const double boxes[3][3] = { { 50.0, 50.0, 50.0 }, { 0.4, 0.5, 0.7 }, { 10.0, 30.0, 0.0 } };
    const double deg = 180.0 / TEST_PI;
    unsigned long long seed = 99U;
    size_t b;
    design_for(1.0, 60.0);
    for (b = 0U; b < 3U; ++b) {
        double rem[3];
        double worst[3] = { 0.0, 0.0, 0.0 };
        const double r_s = ctrl.model.r_s_km;
        int n;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_bound_geo_remainder(&design, boxes[b][0], boxes[b][1], boxes[b][2], rem));
        for (n = 0; n < 2000; ++n) {
            double p[3];
            size_t i;
            for (i = 0U; i < 3U; ++i) { /* 27 grid points (corners, edges, centre), then random */
                const double frac =
                    (n < 27) ? (double)((n / (int)(i == 0U ? 1 : (i == 1U ? 3 : 9))) % 3) - 1.0 : rnd(&seed);
                p[i] = frac * boxes[b][i];
            }
            {
                const double a = p[0];
                const double t = p[1];
                const double z = p[2];
                const double rn = sqrt((r_s + a) * (r_s + a) + t * t + z * z);
                const double e_lon = fabs(deg * atan_small(t / (r_s + a)) - deg * t / r_s);
                const double e_lat = fabs(deg * asin_small(z / rn) - deg * z / r_s);
                const double e_rad = (rn - r_s) - a;
                TEST_ASSERT_TRUE(e_lon <= rem[0]);
                TEST_ASSERT_TRUE(e_lat <= rem[1]);
                TEST_ASSERT_TRUE(e_rad >= -1e-12 * r_s && e_rad <= rem[2]); /* one-sided */
                worst[0] = (e_lon > worst[0]) ? e_lon : worst[0];
                worst[1] = (e_lat > worst[1]) ? e_lat : worst[1];
                worst[2] = (e_rad > worst[2]) ? e_rad : worst[2];
            }
        }
        printf("  geo remainder box (%g, %g, %g) km: lon %.3e deg (bound %.3e), lat %.3e (%.3e), "
               "radius %.3e km (%.3e)\n",
               boxes[b][0], boxes[b][1], boxes[b][2], worst[0], rem[0], worst[1], rem[1], worst[2], rem[2]);
        for (n = 0; n < 3; ++n) {
            TEST_ASSERT_TRUE((rem[n] == 0.0) || (worst[n] >= rem[n] / 3.0));
        }
    }
    {
        double rem[3];
        TEST_ASSERT_EQUAL_INT(GSS_ERANGE, gss_bound_geo_remainder(&design, 30000.0, 0.0, 0.0, rem));
        TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_bound_geo_remainder(&design, -1.0, 0.0, 0.0, rem));
    }
}

/* An extra acceleration (gap, held or propagated command, saturation deficit) must grow the
 * direction-tight family under every rule: it reads the transient, whatever the single rule is.
 * 20 periods of 50 q from the same start give the same tight half-widths under all three rules,
 * and larger ones than without the extra. */
static void test_tight_family_absorbs_extras_under_every_rule(void)
{
    gss_bound_outputs_t out[GSS_BOUND_RULES];
    gss_bound_outputs_t calm;
    gss_vec6_t c = { { 1.0, 2.0, 0.5, 0.0, 0.0, 0.0 } };
    size_t r;
    size_t k;
    int n;
    memset(&calm, 0, sizeof calm);
    design_for(1.0, 60.0);
    for (r = 0U; r < (size_t)GSS_BOUND_RULES; ++r) {
        gss_ellipsoid_t e;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_bound_select_rule(&design, (gss_bound_rule_t)r));
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_init_nav(&e, &design, &c, 1e-3, 1e-6));
        for (n = 0; n < 20; ++n) {
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_predict_extra(&e, &design, 50.0 * design.q_eff_kmps2));
        }
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_outputs(&e, &design, &out[r]));
        if (r == (size_t)GSS_BOUND_NORMALIZED) {
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_init_nav(&e, &design, &c, 1e-3, 1e-6));
            for (n = 0; n < 20; ++n) {
                TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_predict(&e, &design));
            }
            TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_outputs(&e, &design, &calm));
        }
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_bound_select_rule(&design, GSS_BOUND_NORMALIZED));
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        /* The geographic remainder uses the tighter of both families' extents, so it differs a
         * little between rules (~4e-5 relative here): 1e-3 for those, rounding for the rest. */
        const double ref = out[GSS_BOUND_NORMALIZED].tight_half_width[k];
        const double tol = ((k >= GSS_OUT_LON) ? 1e-3 : 1e-9) * ref;
        TEST_ASSERT_DOUBLE_WITHIN(tol, ref, out[GSS_BOUND_PAPER].tight_half_width[k]);
        TEST_ASSERT_DOUBLE_WITHIN(tol, ref, out[GSS_BOUND_SCALED_TRACE].tight_half_width[k]);
        TEST_ASSERT_TRUE(ref > 2.0 * calm.tight_half_width[k]);
    }
}

static void test_lyapunov_limit_paper(void)
{
    /* eqs. (31)-(41) with C = I: E_N (ball of radius rho) must lie in E_M = {Z^T P Z <= mu*},
     * i.e. H_M - rho^2 I >= 0 (eq. 39), and mu* is the smallest such: lambda_min = 0. */
    gss_mat6_t eye;
    gss_mat6_t h;
    gss_mat6_t diff;
    gss_mat6_t p;
    double w[6];
    double wp[6];
    double rho;
    double mu;
    size_t i;
    design_for(1.0, 60.0);
    gss_mat6_identity(&eye);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_lyap_limit(&ctrl.a_c, &eye, 2e-8, GSS_LYAP_INPUT_FULL, &h, &rho, &mu, &work));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_lyap6(&ctrl.a_c, &eye, &p, &work));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sym6_eig(&p, wp, NULL));
    TEST_ASSERT_DOUBLE_WITHIN(1e-12 * rho, 2.0 * 2e-8 * wp[5] / 1.0, rho); /* eq. (35) */
    TEST_ASSERT_DOUBLE_WITHIN(1e-12 * mu, rho * rho * wp[5], mu);
    diff = h;
    for (i = 0U; i < 6U; ++i) {
        diff.m[i][i] -= rho * rho;
    }
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_sym6_eig(&diff, w, NULL));
    REPORT("lyapunov: lambda_min(H_M - rho^2 I) / rho^2", w[0] / (rho * rho));
    /* H_M = mu P^-1 has lambda_min = mu / lambda_max(P) = rho^2 exactly: rounding only. */
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, 0.0, w[0] / (rho * rho));
    /* The improved choice is sound in continuous time and far smaller than the paper's. */
    {
        gss_mat6_t hi;
        double wr;
        TEST_ASSERT_EQUAL_INT(GSS_OK, gss_lyap_limit_improved(&ctrl.a_c, 2e-8, &hi, &wr, &work));
        printf("  lyapunov x bound: paper %.3e km, improved %.3e km (w = %.3e rad/s)\n", sqrt(h.m[0][0]),
               sqrt(hi.m[0][0]), wr);
        TEST_ASSERT_TRUE(sqrt(hi.m[0][0]) < 1e-5 * sqrt(h.m[0][0]));
        /* and still above the exact worst case of the loop (continuous closed form 0.2 km) */
        TEST_ASSERT_TRUE(sqrt(hi.m[0][0]) > 0.2);
    }
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_Q, gss_lyap_limit(&ctrl.a_c, &eye, 0.0, GSS_LYAP_INPUT_FULL, &h, &rho, &mu, &work));
    eye.m[2][2] = -1.0;
    TEST_ASSERT_EQUAL_INT(GSS_ENOTPD, gss_lyap_limit(&ctrl.a_c, &eye, 2e-8, GSS_LYAP_INPUT_FULL, &h, &rho, &mu, &work));
}

static void test_bad_input_and_loss_of_definiteness(void)
{
    gss_ellipsoid_t e;
    gss_bound_design_t d2;
    gss_bound_config_t bcfg;
    gss_ctrl_config_t cfg;
    gss_vec6_t c = { { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 } };
    gss_mat6_t h;
    double level;
    design_for(1.0, 60.0);
    gss_bound_config_default(&bcfg);
    /* q = 0 (or not finite): no ellipsoid */
    gss_ctrl_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ctrl_init(&ctrl, &cfg, &work));
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_Q, gss_bound_design(&d2, &ctrl, &bcfg, NAN, &work));
    TEST_ASSERT_EQUAL_INT(GSS_ECFG_Q, gss_bound_design(&d2, &ctrl, &bcfg, 0.0, &work));
    TEST_ASSERT_EQUAL_INT(0, d2.ready);
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_ellipsoid_init_nav(&e, &d2, &c, 1.0, 1e-4)); /* not ready */
    bcfg.vel_weight = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_bound_design(&d2, &ctrl, &bcfg, 2e-8, &work));
    bcfg.vel_weight = 0.1;
    bcfg.rule = (gss_bound_rule_t)7;
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_bound_design(&d2, &ctrl, &bcfg, 2e-8, &work));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_bound_select_rule(&design, (gss_bound_rule_t)3));
    /* initial shapes */
    gss_mat6_identity(&h);
    h.m[5][5] = -1.0;
    TEST_ASSERT_EQUAL_INT(GSS_ENOTPD, gss_ellipsoid_init(&e, &design, &c, &h));
    TEST_ASSERT_EQUAL_INT(0, e.ready);
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_ellipsoid_init_nav(&e, &design, &c, 0.0, 1e-4));
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_ellipsoid_init_nav(&e, &design, &c, 1.0, NAN));
    c.v[2] = NAN;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_ellipsoid_init_nav(&e, &design, &c, 1.0, 1e-4));
    c.v[2] = 0.0;
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_ellipsoid_predict(&e, &design)); /* not ready */
    /* containment: centre at level 0, a point on the x semi-axis at level 1 */
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_init_nav(&e, &design, &c, 1.0, 1e-4));
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_level(&e, NULL, &c, &level));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, level);
    c.v[0] = sqrt(2.0);
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_level(&e, NULL, &c, &level));
    TEST_ASSERT_DOUBLE_WITHIN(1e-14, 1.0, level);
    c.v[0] = INFINITY;
    TEST_ASSERT_EQUAL_INT(GSS_ENONFINITE, gss_ellipsoid_level(&e, NULL, &c, &level));
    /* loss of definiteness in flight (e.g. a corrupted state): status, bound invalidated */
    e.transient.m[0][0] = -1e9;
    TEST_ASSERT_EQUAL_INT(GSS_ENOTPD, gss_ellipsoid_predict(&e, &design));
    TEST_ASSERT_EQUAL_INT(0, e.ready);
    TEST_ASSERT_EQUAL_INT(GSS_EBADARG, gss_ellipsoid_predict(&e, &design));
    /* forward rule with a non-finite shape */
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_bound_select_rule(&design, GSS_BOUND_SCALED_TRACE));
    c.v[0] = 0.0;
    TEST_ASSERT_EQUAL_INT(GSS_OK, gss_ellipsoid_init_nav(&e, &design, &c, 1.0, 1e-4));
    e.h.m[1][1] = NAN;
    TEST_ASSERT_NOT_EQUAL(GSS_OK, gss_ellipsoid_predict(&e, &design));
    TEST_ASSERT_EQUAL_INT(0, e.ready);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_tight_bounds_match_closed_form);
    RUN_TEST(test_forward_predict_formula);
    RUN_TEST(test_normalized_converges_to_its_limit);
    RUN_TEST(test_geographic_directions);
    RUN_TEST(test_geographic_remainder);
    RUN_TEST(test_tight_family_absorbs_extras_under_every_rule);
    RUN_TEST(test_lyapunov_limit_paper);
    RUN_TEST(test_bad_input_and_loss_of_definiteness);
    RUN_TEST(test_soundness_under_adversarial_disturbances);
    return UNITY_END();
}
