/* The onboard orbit model; see gss_orbit.h. */
#include "gss_orbit.h"

#include "gss_geo.h"
#include "gss_param_check.h"

#define GSS_N1 (GSS_FIELD_MAX_DEGREE + 2U) /* V/W need degree + 1 */
/* Coefficients of each of C and S, as a size. */
#define GSS_FIELD_COEFFS ((size_t)25U)
#define GSS_PI 3.14159265358979323846

/* An unsigned value as a double (a conversion of a value, not of the expression forming it). */
static double udbl(unsigned int x) { return (double)x; }

static double factorial(unsigned int n)
{
    double f = 1.0;
    unsigned int i;
    for (i = 2U; i <= n; ++i) {
        f *= (double)i;
    }
    return f;
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
double gss_orbit_srp_k(double cr, double area_to_mass_m2pkg)
{
    return 1e-3 * GSS_P_SUN_NPM2 * cr * area_to_mass_m2pkg * GSS_AU_KM * GSS_AU_KM;
}

void gss_orbit_model_default(gss_orbit_model_t *m, double jd0_tt, double theta0_rad)
{
    /* Fully normalized EGM96 coefficients (C, S) of degree 2..4, order 0..n (Lemoine et al.,
     * NASA/TP-1998-206861, tide-free), in the order (2,0) (2,1) (2,2) (3,0) ... (4,4). */
    static const double egm96_normalized[12][2] = {
        { -4.84165371736e-04, 0.0 },
        { -1.86987635955e-10, 1.19528012031e-09 },
        { 2.43914352398e-06, -1.40016683654e-06 },
        { 9.57254173792e-07, 0.0 },
        { 2.02998882184e-06, 2.48513158716e-07 },
        { 9.04627768605e-07, -6.19025944205e-07 },
        { 7.21072657057e-07, 1.41435626958e-06 },
        { 5.39873863789e-07, 0.0 },
        { -5.36321616971e-07, -4.73440265853e-07 },
        { 3.50694105785e-07, 6.62671572540e-07 },
        { 9.90771803829e-07, -2.00928369177e-07 },
        { -1.88560802735e-07, 3.08853169333e-07 },
    };
    unsigned int n;
    unsigned int k;
    size_t idx = 0U;
    if (m == NULL) {
        return;
    }
    {
        const gss_orbit_model_t zero = { 0 };
        *m = zero;
    }
    m->gm_km3ps2 = GSS_EGM96_GM_KM3PS2;
    m->radius_km = GSS_EGM96_RADIUS_KM;
    m->degree = GSS_FIELD_MAX_DEGREE;
    m->c[0][0] = 1.0;
    /* unnormalized = normalized * sqrt((2 - delta_m0) (2n + 1) (n - m)! / (n + m)!) */
    for (n = 2U; n <= GSS_FIELD_MAX_DEGREE; ++n) {
        for (k = 0U; k <= n; ++k) {
            const double kd = (k == 0U) ? 1.0 : 2.0;
            const double norm = gss_sqrt((kd * udbl((2U * n) + 1U) * factorial(n - k)) / factorial(n + k));
            m->c[n][k] = egm96_normalized[idx][0] * norm;
            m->s[n][k] = egm96_normalized[idx][1] * norm;
            ++idx;
        }
    }
    m->rate_radps = GSS_EARTH_RATE_RADPS;
    m->theta0_rad = theta0_rad;
    m->jd0_tt = jd0_tt;
    m->sun = 1;
    m->moon = 1;
    m->srp_k_km3ps2 = gss_orbit_srp_k(1.3, 0.02);
}

/* The field: finite coefficients with C_00 = 1, GM, radius and rate finite and > 0, a degree the
 * model has. */
static int field_ok(const gss_orbit_model_t *m)
{
    int ok = 0;
    if (gss_all_finite(&m->c[0][0], GSS_FIELD_COEFFS) && gss_all_finite(&m->s[0][0], GSS_FIELD_COEFFS) &&
        (m->degree <= GSS_FIELD_MAX_DEGREE) && (m->c[0][0] == 1.0)) {
        if (gss_isfinite(m->gm_km3ps2) && (m->gm_km3ps2 > 0.0) && gss_isfinite(m->radius_km) && (m->radius_km > 0.0) &&
            gss_isfinite(m->rate_radps) && (m->rate_radps > 0.0)) {
            ok = 1;
        }
    }
    return ok;
}

gss_status_t gss_orbit_model_validate(const gss_orbit_model_t *m)
{
    gss_status_t st = GSS_OK;
    if (m == NULL) {
        return GSS_EBADARG;
    }
    if ((field_ok(m) == 0) || ((m->sun != 0) && (m->sun != 1)) || ((m->moon != 0) && (m->moon != 1))) {
        st = GSS_ECFG_BOX;
    }
    GSS_PARAMS_MODEL(GSS_PARAM_CHECK, m) /* the epoch, the Greenwich angle, SRP: their declarations */
    return st;
}

/* Earth's field with its central term (M&G eq. 3.33, V/W recursion 3.30-3.31). */
static void gravity(const gss_orbit_model_t *m, const double r[3], double a[3])
{
    double v[GSS_N1][GSS_N1];
    double w[GSS_N1][GSS_N1];
    const unsigned int nmax = m->degree + 1U;
    const double r2 = (r[0] * r[0]) + (r[1] * r[1]) + (r[2] * r[2]);
    const double rr = m->radius_km / r2;
    const double x0 = r[0] * rr;
    const double y0 = r[1] * rr;
    const double z0 = r[2] * rr;
    const double r0 = m->radius_km * rr;
    double ax = 0.0;
    double ay = 0.0;
    double az = 0.0;
    double k;
    unsigned int n;
    unsigned int o;
    for (n = 0U; n < GSS_N1; ++n) {
        for (o = 0U; o < GSS_N1; ++o) {
            v[n][o] = 0.0;
            w[n][o] = 0.0;
        }
    }
    v[0][0] = m->radius_km / gss_sqrt(r2);
    for (o = 0U; o <= nmax; ++o) {
        if (o > 0U) {
            const double f = udbl((2U * o) - 1U);
            const double vp = v[o - 1U][o - 1U];
            const double wp = w[o - 1U][o - 1U];
            v[o][o] = f * ((x0 * vp) - (y0 * wp));
            w[o][o] = f * ((x0 * wp) + (y0 * vp));
        }
        if ((o + 1U) <= nmax) {
            const double f = udbl((2U * o) + 1U);
            v[o + 1U][o] = f * z0 * v[o][o];
            w[o + 1U][o] = f * z0 * w[o][o];
        }
        for (n = o + 2U; n <= nmax; ++n) {
            const double f1 = udbl((2U * n) - 1U);
            const double f2 = udbl((n + o) - 1U);
            const double f3 = udbl(n - o);
            v[n][o] = ((f1 * z0 * v[n - 1U][o]) - (f2 * r0 * v[n - 2U][o])) / f3;
            w[n][o] = ((f1 * z0 * w[n - 1U][o]) - (f2 * r0 * w[n - 2U][o])) / f3;
        }
    }
    for (n = 0U; n <= m->degree; ++n) {
        for (o = 0U; o <= n; ++o) {
            const double cnm = m->c[n][o];
            const double snm = m->s[n][o];
            const double *vn = v[n + 1U];
            const double *wn = w[n + 1U];
            if (o == 0U) {
                ax -= cnm * vn[1];
                ay -= cnm * wn[1];
            } else {
                const double fac = udbl((n - o) + 2U) * udbl((n - o) + 1U); /* (n-m+2)!/(n-m)! */
                ax += 0.5 *
                      (((-cnm * vn[o + 1U]) - (snm * wn[o + 1U])) + (fac * ((cnm * vn[o - 1U]) + (snm * wn[o - 1U]))));
                ay += 0.5 *
                      (((-cnm * wn[o + 1U]) + (snm * vn[o + 1U])) + (fac * ((-cnm * wn[o - 1U]) + (snm * vn[o - 1U]))));
            }
            az += udbl((n - o) + 1U) * ((-cnm * vn[o]) - (snm * wn[o]));
        }
    }
    k = m->gm_km3ps2 / (m->radius_km * m->radius_km);
    a[0] = k * ax;
    a[1] = k * ay;
    a[2] = k * az;
}

static double sin_deg(double deg)
{
    double s;
    double c;
    (void)gss_sincos_deg(deg, &s, &c);
    return s;
}

static double cos_deg(double deg)
{
    double s;
    double c;
    (void)gss_sincos_deg(deg, &s, &c);
    return c;
}

/* An angle in degrees brought into [0, 360): the series' arguments grow by ~4.8e5 deg per
 * century, beyond gss_sincos_deg's exact reduction only after ~2 centuries, but the smaller
 * argument keeps the combinations below accurate to ~1e-13 deg. */
static double wrap_deg(double deg)
{
    const double turns = deg / 360.0;
    const long whole = (long)turns;
    double r = deg - (360.0 * (double)whole);
    if (r < 0.0) {
        r += 360.0;
    }
    return r;
}

/* Ecliptic (J2000 obliquity) longitude, latitude (deg) and distance to equatorial, km. */
static void ecliptic_to_equatorial(double lon_deg, double lat_deg, double dist, double out[3])
{
    static const double obliquity_deg = 23.43929111;
    const double se = sin_deg(obliquity_deg);
    const double ce = cos_deg(obliquity_deg);
    const double clat = cos_deg(lat_deg);
    const double xe = dist * cos_deg(lon_deg) * clat;
    const double ye = dist * sin_deg(lon_deg) * clat;
    const double ze = dist * sin_deg(lat_deg);
    out[0] = xe;
    out[1] = (ye * ce) - (ze * se);
    out[2] = (ye * se) + (ze * ce);
}

/* M&G sec. 3.3.2, eqs. 3.43-3.45 (Sun) and 3.47-3.49 (Moon); tc in Julian centuries (TT) from
 * J2000; the same series as the plant's analytic mode (sil/forces.py). */
static void sun_series(double tc, double out[3])
{
    const double m = wrap_deg(357.5256 + (35999.049 * tc));
    const double lon =
        ((282.9400 + (1.3972 * tc)) + m) + (((6892.0 * sin_deg(m)) + (72.0 * sin_deg(2.0 * m))) / 3600.0);
    const double dist = (149.619 - (2.499 * cos_deg(m)) - (0.021 * cos_deg(2.0 * m))) * 1e6;
    ecliptic_to_equatorial(lon, 0.0, dist, out);
}

/* A term amp * sin (or cos) of k_l l + k_lp l' + k_f F + k_d D (deg) of the Moon's series. */
typedef struct {
    double amp;
    double k[4];
} gss_moon_term_t;

static double moon_sum(const gss_moon_term_t *terms, size_t n, const double arg[4], int use_cos)
{
    double sum = 0.0;
    size_t i;
    for (i = 0U; i < n; ++i) {
        const double a =
            (terms[i].k[0] * arg[0]) + (terms[i].k[1] * arg[1]) + (terms[i].k[2] * arg[2]) + (terms[i].k[3] * arg[3]);
        sum += terms[i].amp * ((use_cos != 0) ? cos_deg(a) : sin_deg(a));
    }
    return sum;
}

static void moon_series(double tc, double out[3])
{
    /* longitude (arcsec, sin), latitude after its main term (arcsec, sin), distance (km, cos) */
    static const gss_moon_term_t lon_terms[14] = {
        { 22640.0, { 1.0, 0.0, 0.0, 0.0 } }, { 769.0, { 2.0, 0.0, 0.0, 0.0 } },   { -4586.0, { 1.0, 0.0, 0.0, -2.0 } },
        { 2370.0, { 0.0, 0.0, 0.0, 2.0 } },  { -668.0, { 0.0, 1.0, 0.0, 0.0 } },  { -412.0, { 0.0, 0.0, 2.0, 0.0 } },
        { -212.0, { 2.0, 0.0, 0.0, -2.0 } }, { -206.0, { 1.0, 1.0, 0.0, -2.0 } }, { 192.0, { 1.0, 0.0, 0.0, 2.0 } },
        { -165.0, { 0.0, 1.0, 0.0, -2.0 } }, { 148.0, { 1.0, -1.0, 0.0, 0.0 } },  { -125.0, { 0.0, 0.0, 0.0, 1.0 } },
        { -110.0, { 1.0, 1.0, 0.0, 0.0 } },  { -55.0, { 0.0, 0.0, 2.0, -2.0 } },
    };
    static const gss_moon_term_t lat_terms[7] = {
        { -526.0, { 0.0, 0.0, 1.0, -2.0 } }, { 44.0, { 1.0, 0.0, 1.0, -2.0 } },  { -31.0, { -1.0, 0.0, 1.0, -2.0 } },
        { -25.0, { -2.0, 0.0, 1.0, 0.0 } },  { -23.0, { 0.0, 1.0, 1.0, -2.0 } }, { 21.0, { -1.0, 0.0, 1.0, 0.0 } },
        { 11.0, { 0.0, -1.0, 1.0, -2.0 } },
    };
    static const gss_moon_term_t dist_terms[8] = {
        { -20905.0, { 1.0, 0.0, 0.0, 0.0 } }, { -3699.0, { -1.0, 0.0, 0.0, 2.0 } }, { -2956.0, { 0.0, 0.0, 0.0, 2.0 } },
        { -570.0, { 2.0, 0.0, 0.0, 0.0 } },   { 246.0, { 2.0, 0.0, 0.0, -2.0 } },   { -205.0, { 0.0, 1.0, 0.0, -2.0 } },
        { -171.0, { 1.0, 0.0, 0.0, 2.0 } },   { -152.0, { 1.0, 1.0, 0.0, -2.0 } },
    };
    const double l0 = wrap_deg(218.31617 + (481267.88088 * tc));
    const double arg[4] = { wrap_deg(134.96292 + (477198.86753 * tc)), wrap_deg(357.52543 + (35999.04944 * tc)),
                            wrap_deg(93.27283 + (483202.01873 * tc)), wrap_deg(297.85027 + (445267.11135 * tc)) };
    const double lon_arcsec = moon_sum(lon_terms, 14U, arg, 0);
    const double lon = l0 + (lon_arcsec / 3600.0);
    const double lat_arcsec =
        (18520.0 *
         sin_deg((arg[2] + (lon - l0)) + (((412.0 * sin_deg(2.0 * arg[2])) + (541.0 * sin_deg(arg[1]))) / 3600.0))) +
        moon_sum(lat_terms, 7U, arg, 0);
    const double dist = 385000.0 + moon_sum(dist_terms, 8U, arg, 1);
    ecliptic_to_equatorial(lon, lat_arcsec / 3600.0, dist, out);
}

void gss_orbit_bodies_inertial(const gss_orbit_model_t *m, double t_s, double sun_km[3], double moon_km[3])
{
    const double tc = ((m->jd0_tt - 2451545.0) + (t_s / 86400.0)) / 36525.0;
    sun_series(tc, sun_km);
    moon_series(tc, moon_km);
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
void gss_orbit_bodies(const gss_orbit_model_t *m, double t_s, double sun_km[3], double moon_km[3])
{
    /* the two parts of the date apart: jd0 - J2000 is exact to ~1e-10 day */
    const double tc = ((m->jd0_tt - 2451545.0) + (t_s / 86400.0)) / 36525.0;
    double s0[3];
    double m0[3];
    double sn;
    double cs;
    /* theta in degrees (the rad -> deg product rounds to ~1e-16 relative: 3e-13 rad after a
     * year) reduced to [0, 360) */
    const double theta_deg = wrap_deg((m->theta0_rad + (m->rate_radps * t_s)) * (180.0 / GSS_PI));
    sun_series(tc, s0);
    moon_series(tc, m0);
    (void)gss_sincos_deg(theta_deg, &sn, &cs);
    sun_km[0] = (cs * s0[0]) + (sn * s0[1]);
    sun_km[1] = (-sn * s0[0]) + (cs * s0[1]);
    sun_km[2] = s0[2];
    moon_km[0] = (cs * m0[0]) + (sn * m0[1]);
    moon_km[1] = (-sn * m0[0]) + (cs * m0[1]);
    moon_km[2] = m0[2];
}

static double dot3(const double a[3], const double b[3]) { return (a[0] * b[0]) + (a[1] * b[1]) + (a[2] * b[2]); }

static void third_body(const double r[3], const double rb[3], double gm, double a[3])
{
    const double d[3] = { rb[0] - r[0], rb[1] - r[1], rb[2] - r[2] };
    const double dd = dot3(d, d);
    const double bb = dot3(rb, rb);
    const double kd = gm / (dd * gss_sqrt(dd));
    const double kb = gm / (bb * gss_sqrt(bb));
    size_t i;
    for (i = 0U; i < 3U; ++i) {
        a[i] += (kd * d[i]) - (kb * rb[i]);
    }
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
double gss_orbit_shadow(const double r_km[3], const double sun_km[3])
{
    /* The conical model of M&G 3.4.2 with the Earth's limb taken as a straight chord across the
     * Sun's disc (the Sun's apparent radius a ~ 0.0047 rad is 3 % of the Earth's b ~ 0.15 at
     * GEO): the visible fraction is 1/2 + (asin s + s sqrt(1 - s^2)) / pi of the chord's offset
     * s = (c - b) / a, here the odd quintic with its exact slope 2/pi at 0 and value 1/2, slope
     * 0 at 1 (within 0.012 of it; the chord, within 0.4 %); a = R_sun / d (small angle,
     * 4e-6 relative). tests/python/test_onboard.py measures it against the plant's exact
     * function. */
    const double d[3] = { sun_km[0] - r_km[0], sun_km[1] - r_km[1], sun_km[2] - r_km[2] };
    const double rd = dot3(r_km, d);
    const double rn2 = dot3(r_km, r_km);
    const double rn = gss_sqrt(rn2);
    const double dn = gss_sqrt(dot3(d, d));
    const double cx[3] = { (r_km[1] * d[2]) - (r_km[2] * d[1]), (r_km[2] * d[0]) - (r_km[0] * d[2]),
                           (r_km[0] * d[1]) - (r_km[1] * d[0]) };
    double a;
    double b;
    double c;
    double x;
    if (rd >= 0.0) {
        return 1.0; /* the Earth's centre 90 deg or more from the Sun's */
    }
    if (rn <= GSS_EGM96_RADIUS_KM) {
        return 0.0;
    }
    a = GSS_R_SUN_KM / dn;
    b = gss_atan2(GSS_EGM96_RADIUS_KM, gss_sqrt(rn2 - (GSS_EGM96_RADIUS_KM * GSS_EGM96_RADIUS_KM)));
    c = gss_atan2(gss_sqrt(dot3(cx, cx)), -rd); /* the angle between the Earth's and the Sun's centres */
    if (c >= (a + b)) {
        return 1.0;
    }
    if (c <= (b - a)) {
        return 0.0; /* umbra (b > a at any Earth orbit above 1e3 km) */
    }
    x = (c - b) / a;
    return 0.5 + (x * (0.63661977236758134 + (x * x * (-0.023239544735162727 - (0.11338022763241865 * x * x)))));
}

/* The acceleration of gss_orbit_accel with the Sun and the Moon (Greenwich, at the time) given. */
static void accel_with_bodies(const gss_orbit_model_t *m, const double sun[3], const double moon[3],
                              const gss_vec6_t *y, const gss_vec3_t *u_kmps2, gss_vec3_t *accel_kmps2,
                              gss_vec3_t *pert_kmps2)
{
    const double e = m->rate_radps;
    const double *r = &y->v[0];
    const double r2 = dot3(r, r);
    const double central = -m->gm_km3ps2 / (r2 * gss_sqrt(r2));
    double g[3];
    double p[3];
    size_t i;
    gravity(m, r, g);
    for (i = 0U; i < 3U; ++i) {
        p[i] = g[i] - (central * r[i]);
    }
    {
        if (m->sun != 0) {
            third_body(r, sun, GSS_GM_SUN_KM3PS2, p);
        }
        if (m->moon != 0) {
            third_body(r, moon, GSS_GM_MOON_KM3PS2, p);
        }
        if (m->srp_k_km3ps2 > 0.0) {
            const double nu = gss_orbit_shadow(r, sun);
            if (nu > 0.0) {
                const double d[3] = { sun[0] - r[0], sun[1] - r[1], sun[2] - r[2] };
                const double dd = dot3(d, d);
                const double k = (nu * m->srp_k_km3ps2) / (dd * gss_sqrt(dd));
                for (i = 0U; i < 3U; ++i) {
                    p[i] -= k * d[i];
                }
            }
        }
    }
    accel_kmps2->v[0] = (central * r[0]) + p[0] + (2.0 * e * y->v[4]) + (e * e * r[0]);
    accel_kmps2->v[1] = (central * r[1]) + p[1] - (2.0 * e * y->v[3]) + (e * e * r[1]);
    accel_kmps2->v[2] = (central * r[2]) + p[2];
    if (u_kmps2 != NULL) {
        for (i = 0U; i < 3U; ++i) {
            accel_kmps2->v[i] += u_kmps2->v[i];
        }
    }
    if (pert_kmps2 != NULL) {
        for (i = 0U; i < 3U; ++i) {
            pert_kmps2->v[i] = p[i];
        }
    }
}

/* The Sun and the Moon at t when the model uses either (zeros otherwise: unused). */
static void bodies_if_used(const gss_orbit_model_t *m, double t_s, double sun[3], double moon[3])
{
    if ((m->sun != 0) || (m->moon != 0) || (m->srp_k_km3ps2 > 0.0)) {
        gss_orbit_bodies(m, t_s, sun, moon);
    } else {
        size_t i;
        for (i = 0U; i < 3U; ++i) {
            sun[i] = 0.0;
            moon[i] = 0.0;
        }
    }
}

void gss_orbit_accel(const gss_orbit_model_t *m, double t_s, const gss_vec6_t *y, const gss_vec3_t *u_kmps2,
                     gss_vec3_t *accel_kmps2, gss_vec3_t *pert_kmps2)
{
    double sun[3];
    double moon[3];
    bodies_if_used(m, t_s, sun, moon);
    accel_with_bodies(m, sun, moon, y, u_kmps2, accel_kmps2, pert_kmps2);
}

/* dy = (v, a(y)) with the bodies of the stage's time */
static void derivative(const gss_orbit_model_t *m, const double sun[3], const double moon[3], const gss_vec6_t *y,
                       const gss_vec3_t *u, gss_vec6_t *dy)
{
    gss_vec3_t a;
    size_t i;
    accel_with_bodies(m, sun, moon, y, u, &a, NULL);
    for (i = 0U; i < 3U; ++i) {
        dy->v[i] = y->v[i + 3U];
        dy->v[i + 3U] = a.v[i];
    }
}

/* out = y + h k */
static void axpy6(const gss_vec6_t *y, double h, const gss_vec6_t *k, gss_vec6_t *out)
{
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        out->v[i] = y->v[i] + (h * k->v[i]);
    }
}

void gss_orbit_rk4(const gss_orbit_model_t *m, double t_s, double dt_s, gss_vec6_t *y, const gss_vec3_t *u_kmps2)
{
    gss_vec6_t k1;
    gss_vec6_t k2;
    gss_vec6_t k3;
    gss_vec6_t k4;
    gss_vec6_t tmp;
    double sun[3]; /* the Sun and the Moon of the stage's time: t, t + dt/2 (two stages), t + dt */
    double moon[3];
    size_t i;
    bodies_if_used(m, t_s, sun, moon);
    derivative(m, sun, moon, y, u_kmps2, &k1);
    axpy6(y, 0.5 * dt_s, &k1, &tmp);
    bodies_if_used(m, t_s + (0.5 * dt_s), sun, moon);
    derivative(m, sun, moon, &tmp, u_kmps2, &k2);
    axpy6(y, 0.5 * dt_s, &k2, &tmp);
    derivative(m, sun, moon, &tmp, u_kmps2, &k3);
    axpy6(y, dt_s, &k3, &tmp);
    bodies_if_used(m, t_s + dt_s, sun, moon);
    derivative(m, sun, moon, &tmp, u_kmps2, &k4);
    for (i = 0U; i < 6U; ++i) {
        y->v[i] += (dt_s / 6.0) * (k1.v[i] + (2.0 * k2.v[i]) + (2.0 * k3.v[i]) + k4.v[i]);
    }
}

gss_status_t gss_orbit_station_radius(const gss_orbit_model_t *m, double lambda_deg, double *r_km)
{
    double s;
    double c;
    double r;
    unsigned int i;
    gss_status_t st;
    if ((m == NULL) || (r_km == NULL)) {
        return GSS_EBADARG;
    }
    *r_km = 0.0;
    if (!gss_isfinite(lambda_deg) || (gss_fabs(lambda_deg) > 180.0)) {
        return GSS_ECFG_LAMBDA;
    }
    st = gss_sincos_deg(lambda_deg, &s, &c);
    if (st != GSS_OK) {
        return st;
    }
    /* start: the central field's radius, (gm / eps^2)^(1/3), by Newton on r^3 = gm / eps^2 */
    r = 42164.0;
    for (i = 0U; i < 50U; ++i) {
        r = ((2.0 * r) + ((m->gm_km3ps2 / (m->rate_radps * m->rate_radps)) / (r * r))) / 3.0;
    }
    /* f(r) = radial field + eps^2 r; f'(r) by a central difference (the field is smooth) */
    for (i = 0U; i < 50U; ++i) {
        const double h = 1e-3;
        double f0;
        double fp;
        double fm;
        double pos[3];
        double g[3];
        pos[0] = r * c;
        pos[1] = r * s;
        pos[2] = 0.0;
        gravity(m, pos, g);
        f0 = (g[0] * c) + (g[1] * s) + (m->rate_radps * m->rate_radps * r);
        pos[0] = (r + h) * c;
        pos[1] = (r + h) * s;
        gravity(m, pos, g);
        fp = (g[0] * c) + (g[1] * s) + (m->rate_radps * m->rate_radps * (r + h));
        pos[0] = (r - h) * c;
        pos[1] = (r - h) * s;
        gravity(m, pos, g);
        fm = (g[0] * c) + (g[1] * s) + (m->rate_radps * m->rate_radps * (r - h));
        {
            const double step = f0 / ((fp - fm) / (2.0 * h));
            r -= step;
            if (gss_fabs(step) < 1e-9) {
                *r_km = r;
                return GSS_OK;
            }
        }
    }
    return GSS_ENOCONV;
}
