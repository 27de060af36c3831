/* The SIL plant's compiled core (gss_plant.h). */
#include "gss_plant.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#define NMAX 4
#define DEG2RAD (3.14159265358979323846 / 180.0)

typedef struct {
    int n_int;
    int n_coef;
    double init_jd;
    double len_days;
    const double *coef;
} segment_t;

struct gss_plant {
    double gm, radius;
    int n_max;
    double c[NMAX + 1][NMAX + 1], s[NMAX + 1][NMAX + 1];
    double fac[NMAX + 1][NMAX + 1]; /* (n - m + 2)! / (n - m)! */
    double eps, theta0;
    int sun, moon, srp;
    double gm_sun, gm_moon, srp_k, r_sun, r_earth;
    int chebyshev;
    double jd0; /* TT (analytic) or TDB (Chebyshev) at t = 0 */
    double m[3][3];
    segment_t seg[GSS_PLANT_SEG_COUNT];
    double r_station[3], a_tilde[3][3], a_under[3][3];
    double rtol, atol[6];
    /* integration */
    SUNContext ctx;
    N_Vector y, atol_v;
    void *mem;
    double u[3];
    double h_next; /* the step the controller chose last, s */
    int range_error;
    int64_t evaluations;
};

gss_plant_t *gss_plant_new(void)
{
    gss_plant_t *p = calloc(1, sizeof *p);
    if (p == NULL) {
        return NULL;
    }
    if (SUNContext_Create(NULL, &p->ctx) != 0) {
        free(p);
        return NULL;
    }
    p->y = N_VNew_Serial(6, p->ctx);
    p->atol_v = N_VNew_Serial(6, p->ctx);
    if (p->y == NULL || p->atol_v == NULL) {
        gss_plant_free(p);
        return NULL;
    }
    p->m[0][0] = p->m[1][1] = p->m[2][2] = 1.0;
    p->rtol = 1e-11;
    for (int i = 0; i < 6; i++) {
        p->atol[i] = i < 3 ? 1e-9 : 1e-12;
    }
    return p;
}

void gss_plant_free(gss_plant_t *p)
{
    if (p == NULL) {
        return;
    }
    if (p->mem != NULL) {
        ERKStepFree(&p->mem);
    }
    if (p->y != NULL) {
        N_VDestroy(p->y);
    }
    if (p->atol_v != NULL) {
        N_VDestroy(p->atol_v);
    }
    SUNContext_Free(&p->ctx);
    free(p);
}

static int all_finite(const double *x, int n)
{
    for (int i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

int gss_plant_set_gravity(gss_plant_t *p, double gm_km3ps2, double radius_km, int n_max, const double *c25,
                          const double *s25)
{
    if (p == NULL || c25 == NULL || s25 == NULL || n_max < 0 || n_max > NMAX || !(gm_km3ps2 > 0.0) ||
        !(radius_km > 0.0) || !all_finite(c25, 25) || !all_finite(s25, 25)) {
        return GSS_PLANT_EARG;
    }
    p->gm = gm_km3ps2;
    p->radius = radius_km;
    p->n_max = n_max;
    for (int n = 0; n <= NMAX; n++) {
        for (int m = 0; m <= NMAX; m++) {
            p->c[n][m] = c25[5 * n + m];
            p->s[n][m] = s25[5 * n + m];
            p->fac[n][m] = m <= n ? (double)((n - m + 2) * (n - m + 1)) : 0.0;
        }
    }
    return GSS_PLANT_OK;
}

int gss_plant_set_frame(gss_plant_t *p, double eps_radps, double theta0_rad)
{
    if (p == NULL || !isfinite(eps_radps) || !isfinite(theta0_rad)) {
        return GSS_PLANT_EARG;
    }
    p->eps = eps_radps;
    p->theta0 = theta0_rad;
    return GSS_PLANT_OK;
}

int gss_plant_set_bodies(gss_plant_t *p, int sun, int moon, int srp, double gm_sun_km3ps2, double gm_moon_km3ps2,
                         double srp_k_km3ps2, double r_sun_km, double r_earth_km)
{
    if (p == NULL || !(gm_sun_km3ps2 > 0.0) || !(gm_moon_km3ps2 > 0.0) || !(srp_k_km3ps2 >= 0.0) ||
        !isfinite(srp_k_km3ps2) || !(r_sun_km > 0.0) || !(r_earth_km > 0.0)) {
        return GSS_PLANT_EARG;
    }
    p->sun = sun != 0;
    p->moon = moon != 0;
    p->srp = srp != 0;
    p->gm_sun = gm_sun_km3ps2;
    p->gm_moon = gm_moon_km3ps2;
    p->srp_k = srp_k_km3ps2;
    p->r_sun = r_sun_km;
    p->r_earth = r_earth_km;
    return GSS_PLANT_OK;
}

int gss_plant_use_analytic(gss_plant_t *p, double jd0_tt)
{
    if (p == NULL || !isfinite(jd0_tt)) {
        return GSS_PLANT_EARG;
    }
    p->chebyshev = 0;
    p->jd0 = jd0_tt;
    return GSS_PLANT_OK;
}

int gss_plant_use_chebyshev(gss_plant_t *p, double jd0_tdb, const double *m_icrf_to_mod)
{
    if (p == NULL || m_icrf_to_mod == NULL || !isfinite(jd0_tdb) || !all_finite(m_icrf_to_mod, 9)) {
        return GSS_PLANT_EARG;
    }
    p->chebyshev = 1;
    p->jd0 = jd0_tdb;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            p->m[i][j] = m_icrf_to_mod[3 * i + j];
        }
    }
    return GSS_PLANT_OK;
}

int gss_plant_set_segment(gss_plant_t *p, int which, int n_int, int n_coef, double init_jd, double len_days,
                          const double *coef)
{
    if (p == NULL || coef == NULL || which < 0 || which >= GSS_PLANT_SEG_COUNT || n_int < 1 || n_coef < 2 ||
        !isfinite(init_jd) || !(len_days > 0.0)) {
        return GSS_PLANT_EARG;
    }
    segment_t *s = &p->seg[which];
    s->n_int = n_int;
    s->n_coef = n_coef;
    s->init_jd = init_jd;
    s->len_days = len_days;
    s->coef = coef;
    return GSS_PLANT_OK;
}

int gss_plant_set_linear(gss_plant_t *p, const double *r_station_km, const double *a_tilde, const double *a_under)
{
    if (p == NULL || r_station_km == NULL || a_tilde == NULL || a_under == NULL || !all_finite(r_station_km, 3) ||
        !all_finite(a_tilde, 9) || !all_finite(a_under, 9)) {
        return GSS_PLANT_EARG;
    }
    for (int i = 0; i < 3; i++) {
        p->r_station[i] = r_station_km[i];
        for (int j = 0; j < 3; j++) {
            p->a_tilde[i][j] = a_tilde[3 * i + j];
            p->a_under[i][j] = a_under[3 * i + j];
        }
    }
    return GSS_PLANT_OK;
}

int gss_plant_set_tolerances(gss_plant_t *p, double rtol, const double *atol6)
{
    if (p == NULL || atol6 == NULL || !(rtol > 0.0) || !(rtol < 1.0)) {
        return GSS_PLANT_EARG;
    }
    for (int i = 0; i < 6; i++) {
        if (!(atol6[i] > 0.0) || !isfinite(atol6[i])) {
            return GSS_PLANT_EARG;
        }
    }
    p->rtol = rtol;
    memcpy(p->atol, atol6, sizeof p->atol);
    if (p->mem != NULL) { /* new tolerances: a fresh stepper */
        ERKStepFree(&p->mem);
        p->mem = NULL;
    }
    return GSS_PLANT_OK;
}

/* ---- Forces -------------------------------------------------------------------------- */

/* Earth gravity with the central term (M&G eq. 3.33 with the V/W recursion 3.30-3.31). */
static void gravity(const gss_plant_t *p, const double r[3], double a[3])
{
    double v[NMAX + 3][NMAX + 3];
    double w[NMAX + 3][NMAX + 3];
    const int nmax = p->n_max + 1;
    const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    const double rr = p->radius / r2;
    const double x0 = r[0] * rr;
    const double y0 = r[1] * rr;
    const double z0 = r[2] * rr;
    const double r0 = p->radius * rr;
    memset(v, 0, sizeof v);
    memset(w, 0, sizeof w);
    v[0][0] = p->radius / sqrt(r2);
    for (int m = 0; m <= nmax; m++) {
        if (m > 0) {
            const double vp = v[m - 1][m - 1];
            const double wp = w[m - 1][m - 1];
            v[m][m] = (2 * m - 1) * (x0 * vp - y0 * wp);
            w[m][m] = (2 * m - 1) * (x0 * wp + y0 * vp);
        }
        if (m + 1 <= nmax) {
            v[m + 1][m] = (2 * m + 1) * z0 * v[m][m];
            w[m + 1][m] = (2 * m + 1) * z0 * w[m][m];
        }
        for (int n = m + 2; n <= nmax; n++) {
            v[n][m] = ((2 * n - 1) * z0 * v[n - 1][m] - (n + m - 1) * r0 * v[n - 2][m]) / (n - m);
            w[n][m] = ((2 * n - 1) * z0 * w[n - 1][m] - (n + m - 1) * r0 * w[n - 2][m]) / (n - m);
        }
    }
    double ax = 0.0;
    double ay = 0.0;
    double az = 0.0;
    for (int n = 0; n <= p->n_max; n++) {
        for (int m = 0; m <= n; m++) {
            const double cnm = p->c[n][m];
            const double snm = p->s[n][m];
            if (cnm == 0.0 && snm == 0.0) {
                continue;
            }
            const double *vn = v[n + 1];
            const double *wn = w[n + 1];
            if (m == 0) {
                ax -= cnm * vn[1];
                ay -= cnm * wn[1];
            } else {
                const double fac = p->fac[n][m];
                ax += 0.5 * (-cnm * vn[m + 1] - snm * wn[m + 1] + fac * (cnm * vn[m - 1] + snm * wn[m - 1]));
                ay += 0.5 * (-cnm * wn[m + 1] + snm * vn[m + 1] + fac * (-cnm * wn[m - 1] + snm * vn[m - 1]));
            }
            az += (n - m + 1) * (-cnm * vn[m] - snm * wn[m]);
        }
    }
    const double k = p->gm / (p->radius * p->radius);
    a[0] = k * ax;
    a[1] = k * ay;
    a[2] = k * az;
}

static void ecliptic_to_equatorial(double lon, double lat, double dist, double out[3])
{
    const double eps = 23.43929111 * DEG2RAD; /* obliquity of J2000 */
    const double xe = dist * cos(lon) * cos(lat);
    const double ye = dist * sin(lon) * cos(lat);
    const double ze = dist * sin(lat);
    out[0] = xe;
    out[1] = ye * cos(eps) - ze * sin(eps);
    out[2] = ye * sin(eps) + ze * cos(eps);
}

/* The analytic series, mean equator and equinox of date (sil/forces.py says where they come
 * from; the same equations, so that both plants fly the same bodies). */
static void sun_analytic(double jd_tt, double out[3])
{
    const double tc = (jd_tt - 2451545.0) / 36525.0;
    const double m = (357.5256 + 35999.049 * tc) * DEG2RAD;
    const double lon =
        (282.9400 + 1.3972 * tc) * DEG2RAD + m + ((6892.0 * sin(m) + 72.0 * sin(2 * m)) / 3600.0) * DEG2RAD;
    const double dist = (149.619 - 2.499 * cos(m) - 0.021 * cos(2 * m)) * 1e6;
    ecliptic_to_equatorial(lon, 0.0, dist, out);
}

static void moon_analytic(double jd_tt, double out[3])
{
    const double tc = (jd_tt - 2451545.0) / 36525.0;
    const double l0 = 218.31617 + 481267.88088 * tc;
    const double l = (134.96292 + 477198.86753 * tc) * DEG2RAD;
    const double lp = (357.52543 + 35999.04944 * tc) * DEG2RAD;
    const double f = (93.27283 + 483202.01873 * tc) * DEG2RAD;
    const double d = (297.85027 + 445267.11135 * tc) * DEG2RAD;
    const double lon_arcsec = 22640 * sin(l) + 769 * sin(2 * l) - 4586 * sin(l - 2 * d) + 2370 * sin(2 * d) -
                              668 * sin(lp) - 412 * sin(2 * f) - 212 * sin(2 * l - 2 * d) - 206 * sin(l + lp - 2 * d) +
                              192 * sin(l + 2 * d) - 165 * sin(lp - 2 * d) + 148 * sin(l - lp) - 125 * sin(d) -
                              110 * sin(l + lp) - 55 * sin(2 * f - 2 * d);
    const double lon = (l0 + lon_arcsec / 3600.0) * DEG2RAD;
    const double lat_arcsec =
        18520 * sin(f + lon - l0 * DEG2RAD + ((412 * sin(2 * f) + 541 * sin(lp)) / 3600.0) * DEG2RAD) -
        526 * sin(f - 2 * d) + 44 * sin(l + f - 2 * d) - 31 * sin(-l + f - 2 * d) - 25 * sin(-2 * l + f) -
        23 * sin(lp + f - 2 * d) + 21 * sin(-l + f) + 11 * sin(-lp + f - 2 * d);
    const double lat = lat_arcsec / 3600.0 * DEG2RAD;
    const double dist = 385000.0 - 20905 * cos(l) - 3699 * cos(2 * d - l) - 2956 * cos(2 * d) - 570 * cos(2 * l) +
                        246 * cos(2 * l - 2 * d) - 205 * cos(lp - 2 * d) - 171 * cos(l + 2 * d) -
                        152 * cos(l + lp - 2 * d);
    ecliptic_to_equatorial(lon, lat, dist, out);
}

/* One Chebyshev segment at JD(TDB) jd0 + t/86400 (the two parts kept apart: a single JD near
 * 2.46e6 resolves only ~40 us); out of its range: the range flag and zeros. */
static void segment_eval(gss_plant_t *p, const segment_t *s, double t, double out[3])
{
    out[0] = out[1] = out[2] = 0.0;
    if (s->coef == NULL) {
        p->range_error = 1;
        return;
    }
    const double x = ((p->jd0 - s->init_jd) + t / 86400.0) / s->len_days;
    double idx = floor(x);
    if (!(x >= 0.0) || x > (double)s->n_int) { /* before the first interval, after the last, NaN */
        p->range_error = 1;
        return;
    }
    if (idx == (double)s->n_int) { /* the end point belongs to the last interval */
        idx -= 1.0;
    }
    const int i = (int)idx;
    const double tau = 2.0 * (x - idx) - 1.0;
    const double tau2 = 2.0 * tau;
    for (int c = 0; c < 3; c++) {
        const double *k = s->coef + ((size_t)i * 3 + (size_t)c) * (size_t)s->n_coef;
        double b1 = 0.0; /* Clenshaw */
        double b2 = 0.0;
        for (int j = s->n_coef - 1; j >= 1; j--) {
            const double b0 = k[j] + tau2 * b1 - b2;
            b2 = b1;
            b1 = b0;
        }
        out[c] = k[0] + tau * b1 - b2;
    }
}

/* Sun and Moon, geocentric, in the Greenwich frame at t. */
static void bodies(gss_plant_t *p, double t, double sun[3], double moon[3])
{
    double s0[3];
    double m0[3];
    if (p->chebyshev) {
        double sun_ssb[3];
        double emb_ssb[3];
        double earth_emb[3];
        double moon_emb[3];
        double si[3];
        double mi[3];
        segment_eval(p, &p->seg[GSS_PLANT_SEG_SUN_SSB], t, sun_ssb);
        segment_eval(p, &p->seg[GSS_PLANT_SEG_EMB_SSB], t, emb_ssb);
        segment_eval(p, &p->seg[GSS_PLANT_SEG_EARTH_EMB], t, earth_emb);
        segment_eval(p, &p->seg[GSS_PLANT_SEG_MOON_EMB], t, moon_emb);
        for (int i = 0; i < 3; i++) {
            si[i] = sun_ssb[i] - emb_ssb[i] - earth_emb[i];
            mi[i] = moon_emb[i] - earth_emb[i];
        }
        for (int i = 0; i < 3; i++) {
            s0[i] = p->m[i][0] * si[0] + p->m[i][1] * si[1] + p->m[i][2] * si[2];
            m0[i] = p->m[i][0] * mi[0] + p->m[i][1] * mi[1] + p->m[i][2] * mi[2];
        }
    } else {
        const double jd = p->jd0 + t / 86400.0;
        sun_analytic(jd, s0);
        moon_analytic(jd, m0);
    }
    const double th = p->theta0 + p->eps * t;
    const double c = cos(th);
    const double s = sin(th);
    sun[0] = c * s0[0] + s * s0[1];
    sun[1] = -s * s0[0] + c * s0[1];
    sun[2] = s0[2];
    moon[0] = c * m0[0] + s * m0[1];
    moon[1] = -s * m0[0] + c * m0[1];
    moon[2] = m0[2];
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void third_body(const double r[3], const double rb[3], double gm, double a[3])
{
    const double d[3] = { rb[0] - r[0], rb[1] - r[1], rb[2] - r[2] };
    const double dd = dot3(d, d);
    const double bb = dot3(rb, rb);
    const double kd = gm / (dd * sqrt(dd));
    const double kb = gm / (bb * sqrt(bb));
    for (int i = 0; i < 3; i++) {
        a[i] += kd * d[i] - kb * rb[i];
    }
}

/* Conical shadow (M&G sec. 3.4.2, eq. 3.85-3.87): the visible fraction of the Sun's disc. */
static double shadow(const gss_plant_t *p, const double r[3], const double sun[3])
{
    const double d[3] = { sun[0] - r[0], sun[1] - r[1], sun[2] - r[2] };
    if (dot3(r, d) >= 0.0) {
        return 1.0; /* the Earth's centre 90 deg or more from the Sun's: c >= 90 deg > a + b */
    }
    const double rn = sqrt(dot3(r, r));
    const double dn = sqrt(dot3(d, d));
    if (rn <= p->r_earth) {
        return 0.0; /* inside the Earth (a diverged trajectory): no sunlight */
    }
    const double a = asin(p->r_sun / dn);
    const double b = asin(p->r_earth / rn);
    double cosc = -dot3(r, d) / (rn * dn);
    cosc = cosc > 1.0 ? 1.0 : (cosc < -1.0 ? -1.0 : cosc);
    const double c = acos(cosc);
    if (c >= a + b) {
        return 1.0;
    }
    if (c <= b - a) {
        return 0.0; /* umbra (b > a at any Earth orbit above 1e3 km) */
    }
    if (c <= a - b) {
        return 1.0 - (b * b) / (a * a); /* annular: the Earth inside the Sun's disc */
    }
    const double x = (c * c + a * a - b * b) / (2.0 * c);
    const double y = sqrt(fmax(a * a - x * x, 0.0));
    const double area =
        a * a * acos(fmax(-1.0, fmin(1.0, x / a))) + b * b * acos(fmax(-1.0, fmin(1.0, (c - x) / b))) - c * y;
    return 1.0 - area / (3.14159265358979323846 * a * a);
}

static void accel(gss_plant_t *p, double t, const double y[6], const double u[3], double a[3])
{
    gravity(p, y, a);
    const double e = p->eps;
    const double e2 = e * e;
    a[0] += 2.0 * e * y[4] + e2 * y[0] + u[0];
    a[1] += -2.0 * e * y[3] + e2 * y[1] + u[1];
    a[2] += u[2];
    if (p->sun || p->moon || p->srp) {
        double sun[3];
        double moon[3];
        bodies(p, t, sun, moon);
        if (p->sun) {
            third_body(y, sun, p->gm_sun, a);
        }
        if (p->moon) {
            third_body(y, moon, p->gm_moon, a);
        }
        if (p->srp && p->srp_k > 0.0) {
            const double nu = shadow(p, y, sun);
            if (nu > 0.0) {
                const double d[3] = { sun[0] - y[0], sun[1] - y[1], sun[2] - y[2] };
                const double dd = dot3(d, d);
                const double k = nu * p->srp_k / (dd * sqrt(dd));
                for (int i = 0; i < 3; i++) {
                    a[i] -= k * d[i];
                }
            }
        }
    }
}

/* ---- Integration ----------------------------------------------------------------------- */

static int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void *user)
{
    gss_plant_t *p = user;
    const double *y = N_VGetArrayPointer(yv);
    double *yd = N_VGetArrayPointer(ydot);
    double a[3];
    p->evaluations++;
    accel(p, t, y, p->u, a);
    yd[0] = y[3];
    yd[1] = y[4];
    yd[2] = y[5];
    yd[3] = a[0];
    yd[4] = a[1];
    yd[5] = a[2];
    return all_finite(yd, 6) ? 0 : 1; /* recoverable: the stepper retries with a smaller step */
}

/* The integrator at t0 from p->y: created with its tolerances and table the first time, re-
 * initialized after. @return GSS_PLANT_OK or GSS_PLANT_ESOLVER. */
static int start_stepper(gss_plant_t *p, double t0_s)
{
    if (p->mem != NULL) {
        return ERKStepReInit(p->mem, rhs, t0_s, p->y) == ARK_SUCCESS ? GSS_PLANT_OK : GSS_PLANT_ESOLVER;
    }
    p->mem = ERKStepCreate(rhs, t0_s, p->y, p->ctx);
    if (p->mem == NULL) {
        return GSS_PLANT_ESOLVER;
    }
    memcpy(N_VGetArrayPointer(p->atol_v), p->atol, sizeof p->atol);
    if (ERKStepSVtolerances(p->mem, p->rtol, p->atol_v) != ARK_SUCCESS ||
        ERKStepSetTableNum(p->mem, ARKODE_DORMAND_PRINCE_7_4_5) != ARK_SUCCESS ||
        ERKStepSetUserData(p->mem, p) != ARK_SUCCESS || ERKStepSetMaxNumSteps(p->mem, 100000) != ARK_SUCCESS) {
        return GSS_PLANT_ESOLVER;
    }
    return GSS_PLANT_OK;
}

/* A step's arguments: the plant, finite times and state, a period > 0. */
static int step_args_ok(const gss_plant_t *p, double t0_s, double dt_s, const double *y6, const double *u3)
{
    if (p == NULL || y6 == NULL || u3 == NULL) {
        return 0;
    }
    return isfinite(t0_s) && dt_s > 0.0 && isfinite(dt_s) && all_finite(y6, 6) && all_finite(u3, 3);
}

int gss_plant_step(gss_plant_t *p, double t0_s, double dt_s, double *y6, const double *u3)
{
    if (!step_args_ok(p, t0_s, dt_s, y6, u3)) {
        return GSS_PLANT_EARG;
    }
    double *y = N_VGetArrayPointer(p->y);
    memcpy(y, y6, 6 * sizeof(double));
    memcpy(p->u, u3, sizeof p->u);
    p->range_error = 0;
    if (start_stepper(p, t0_s) != GSS_PLANT_OK) {
        return GSS_PLANT_ESOLVER;
    }
    const double t1 = t0_s + dt_s;
    /* The step the controller chose last as the first guess: ARKODE's own estimate costs extra
     * evaluations. */
    const double h0 = p->h_next > 0.0 && p->h_next < dt_s ? p->h_next : dt_s;
    if (ERKStepSetStopTime(p->mem, t1) != ARK_SUCCESS || ERKStepSetInitStep(p->mem, h0) != ARK_SUCCESS) {
        return GSS_PLANT_ESOLVER;
    }
    sunrealtype tret = t0_s;
    const int flag = ERKStepEvolve(p->mem, t1, p->y, &tret, ARK_NORMAL);
    sunrealtype hcur = 0.0; /* the step the controller would try next */
    if (ERKStepGetCurrentStep(p->mem, &hcur) == ARK_SUCCESS && hcur > 0.0) {
        p->h_next = hcur;
    }
    if (p->range_error) {
        return GSS_PLANT_ERANGE;
    }
    if (flag < 0) {
        return GSS_PLANT_ESOLVER;
    }
    memcpy(y6, y, 6 * sizeof(double));
    return GSS_PLANT_OK;
}

int gss_plant_accel(gss_plant_t *p, double t_s, const double *y6, const double *u3, double *a3, double *f3)
{
    if (p == NULL || y6 == NULL || u3 == NULL || !isfinite(t_s)) {
        return GSS_PLANT_EARG;
    }
    double a[3];
    p->range_error = 0;
    accel(p, t_s, y6, u3, a);
    if (p->range_error) {
        return GSS_PLANT_ERANGE;
    }
    if (a3 != NULL) {
        memcpy(a3, a, sizeof a);
    }
    if (f3 != NULL) {
        const double x[3] = { y6[0] - p->r_station[0], y6[1] - p->r_station[1], y6[2] - p->r_station[2] };
        for (int i = 0; i < 3; i++) {
            f3[i] = a[i] - (dot3(p->a_tilde[i], x) + dot3(p->a_under[i], y6 + 3) + u3[i]);
        }
    }
    return GSS_PLANT_OK;
}

int gss_plant_bodies(gss_plant_t *p, double t_s, const double *r3, double *sun3, double *moon3, double *nu)
{
    if (p == NULL || r3 == NULL || sun3 == NULL || moon3 == NULL || nu == NULL || !isfinite(t_s)) {
        return GSS_PLANT_EARG;
    }
    p->range_error = 0;
    bodies(p, t_s, sun3, moon3);
    *nu = shadow(p, r3, sun3);
    return p->range_error ? GSS_PLANT_ERANGE : GSS_PLANT_OK;
}

int64_t gss_plant_evaluations(const gss_plant_t *p) { return p == NULL ? 0 : p->evaluations; }
