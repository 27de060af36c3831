/* The per-cycle onboard ellipsoid; see gss_ellipsoid.h and gss_bound_design.h. */
#include "gss_ellipsoid.h"

#include <float.h>

/* Relative inflation of each predicted shape (covers the update's own rounding, ~20 flops
 * per entry). */
#define GSS_STEP_INFLATE (1.0 + 1e-14)
/* A transient whose weighted trace is below 1e-300 of the limit's adds < 1e-150
 * relative to any support: treated as zero (avoids overflow of p). */
#define GSS_TRANSIENT_NEGLIGIBLE 1e-300

static gss_status_t check_shape(const gss_mat6_t *h) { return gss_sym6_check_pd(h); }

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_ellipsoid_init(gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *center,
                                const gss_mat6_t *shape)
{
    gss_status_t st;
    size_t i;
    size_t j;
    if ((e == NULL) || (d == NULL) || (center == NULL) || (shape == NULL) || (d->ready != 1) ||
        (shape == &e->transient)) {
        return GSS_EBADARG;
    }
    e->ready = 0;
    if (!gss_all_finite(center->v, 6U)) {
        return GSS_ENONFINITE;
    }
    /* Symmetrized straight into the state (shape may be e->h): no 6x6 on the stack. */
    for (i = 0U; i < 6U; ++i) {
        for (j = i; j < 6U; ++j) {
            const double v = 0.5 * (shape->m[i][j] + shape->m[j][i]);
            e->transient.m[i][j] = v;
            e->transient.m[j][i] = v;
        }
    }
    st = check_shape(&e->transient);
    if (st != GSS_OK) {
        return st;
    }
    e->center = *center;
    e->h = e->transient;
    e->steps = 0UL;
    e->ready = 1;
    return GSS_OK;
}

gss_status_t gss_ellipsoid_init_nav(gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *z_meas,
                                    double pos_err_km, double vel_err_kmps)
{
    size_t i;
    if (e == NULL) {
        return GSS_EBADARG;
    }
    e->ready = 0;
    if (!gss_isfinite(pos_err_km) || !gss_isfinite(vel_err_kmps) || !(pos_err_km > 0.0) || !(vel_err_kmps > 0.0)) {
        return GSS_EBADARG;
    }
    gss_mat6_zero(&e->h); /* the shape is built in the state: no 6x6 on the stack */
    for (i = 0U; i < 3U; ++i) {
        e->h.m[i][i] = 2.0 * pos_err_km * pos_err_km;
        e->h.m[i + 3U][i + 3U] = 2.0 * vel_err_kmps * vel_err_kmps;
    }
    return gss_ellipsoid_init(e, d, z_meas, &e->h);
}

/* E(m) (+) E(c s) with the weighted-trace p, ts = tr_w (c s) (a negligible transient gives c s
 * itself). A negative or non-finite weighted trace means m lost definiteness: GSS_ENOTPD.
 * out may alias m or s (combine reads each entry of the upper triangle before writing it). */
static gss_status_t transient_plus_limit(const double w[6], const gss_mat6_t *m, const gss_mat6_t *s, double c,
                                         double ts, gss_mat6_t *out)
{
    const double tm = gss_sym6_weighted_trace(w, m);
    if (!gss_isfinite(tm) || (tm < 0.0)) {
        return GSS_ENOTPD;
    }
    if (!(tm > (GSS_TRANSIENT_NEGLIGIBLE * ts))) {
        gss_sym6_combine(c * GSS_STEP_INFLATE, s, 0.0, s, out);
    } else {
        const double p = gss_sqrt(ts / tm);
        gss_sym6_combine((1.0 + p) * GSS_STEP_INFLATE, m, c * (1.0 + (1.0 / p)) * GSS_STEP_INFLATE, s, out);
    }
    return GSS_OK;
}

gss_status_t gss_ellipsoid_predict(gss_ellipsoid_t *e, const gss_bound_design_t *d)
{
    return gss_ellipsoid_predict_extra(e, d, 0.0);
}

gss_status_t gss_ellipsoid_predict_extra(gss_ellipsoid_t *e, const gss_bound_design_t *d, double extra_kmps2)
{
    gss_status_t st;
    if ((e == NULL) || (d == NULL) || (e->ready != 1) || (d->ready != 1) || !gss_isfinite(extra_kmps2) ||
        (extra_kmps2 < 0.0)) {
        return GSS_EBADARG;
    }
    gss_mat6_mul_vec(&d->phi, &e->center, &e->center);
    gss_sym6_congruence(&d->phi, &e->transient, &e->transient);
    if (extra_kmps2 > 0.0) {
        /* The extra one-step set (extra/q)^2 Q_d joins the transient, which then decays with
         * Phi like the initial uncertainty; the limits keep covering |f| <= q. Every rule does
         * this: the direction-tight family reads the transient whatever the single rule is. */
        const double r2 = (extra_kmps2 / d->q_eff_kmps2) * (extra_kmps2 / d->q_eff_kmps2);
        st = transient_plus_limit(d->weight[GSS_BOUND_NORMALIZED], &e->transient, &d->q_d, r2,
                                  r2 * d->qd_trace[GSS_BOUND_NORMALIZED], &e->transient);
        if (st != GSS_OK) {
            e->ready = 0;
            return st;
        }
    }
    if (d->cfg.rule == GSS_BOUND_NORMALIZED) {
        st = transient_plus_limit(d->weight[GSS_BOUND_NORMALIZED], &e->transient, &d->limit[GSS_BOUND_NORMALIZED], 1.0,
                                  d->limit_trace[GSS_BOUND_NORMALIZED], &e->h);
        if (st != GSS_OK) {
            e->ready = 0;
            return st;
        }
    } else {
        const double *w = d->weight[d->cfg.rule];
        gss_mat6_t f;
        double p;
        /* |f| <= q + extra: the one-step set scales with the square of the bound. */
        const double grow = 1.0 + (extra_kmps2 / d->q_eff_kmps2);
        gss_sym6_congruence(&d->phi, &e->h, &f);
        p = gss_sqrt((grow * grow * d->qd_trace[d->cfg.rule]) / gss_sym6_weighted_trace(w, &f));
        if (!gss_isfinite(p) || !(p > 0.0)) {
            e->ready = 0;
            return GSS_ENONFINITE;
        }
        gss_sym6_combine((1.0 + p) * GSS_STEP_INFLATE, &f, (1.0 + (1.0 / p)) * grow * grow * GSS_STEP_INFLATE, &d->q_d,
                         &e->h);
    }
    st = gss_all_finite(e->center.v, 6U) ? check_shape(&e->h) : GSS_ENONFINITE;
    if (st != GSS_OK) {
        e->ready = 0;
        return st;
    }
    ++e->steps;
    return GSS_OK;
}

gss_status_t gss_ellipsoid_support(const gss_ellipsoid_t *e, const gss_vec6_t *l, double *center_proj,
                                   double *half_width)
{
    double quad;
    if ((e == NULL) || (l == NULL) || (center_proj == NULL) || (half_width == NULL) || (e->ready != 1)) {
        return GSS_EBADARG;
    }
    if (!gss_all_finite(l->v, 6U)) {
        return GSS_ENONFINITE;
    }
    quad = gss_sym6_quad(&e->h, l);
    *center_proj = gss_vec6_dot(l, &e->center);
    *half_width = gss_sqrt((quad > 0.0) ? quad : 0.0);
    return GSS_OK;
}

/* The rounding of the remainder formulas (a few flops on positive terms) is covered by this. */
#define GSS_GEO_REM_INFLATE (1.0 + 1e-12)
#define GSS_DEG_PER_RAD 57.295779513082320877

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_bound_geo_remainder(const gss_bound_design_t *d, double radial_km, double along_km, double normal_km,
                                     double rem[3])
{
    double r_s;
    double xm;
    double u;
    double s0;
    if ((d == NULL) || (rem == NULL) || (d->ready != 1) || !gss_isfinite(radial_km) || !gss_isfinite(along_km) ||
        !gss_isfinite(normal_km) || (radial_km < 0.0) || (along_km < 0.0) || (normal_km < 0.0)) {
        return GSS_EBADARG;
    }
    r_s = d->r_s_km;
    xm = gss_sqrt((radial_km * radial_km) + (along_km * along_km) + (normal_km * normal_km));
    if (!(xm < (0.5 * r_s))) {
        return GSS_ERANGE;
    }
    u = along_km / (r_s - radial_km);
    s0 = normal_km / (r_s - xm);
    rem[0] = GSS_DEG_PER_RAD * GSS_GEO_REM_INFLATE *
             (((along_km * radial_km) / (r_s * (r_s - radial_km))) + ((u * u * u) / 3.0));
    rem[1] = GSS_DEG_PER_RAD * GSS_GEO_REM_INFLATE *
             (((normal_km * xm) / (r_s * (r_s - xm))) + ((s0 * s0 * s0) / (6.0 * (1.0 - (s0 * s0)))));
    rem[2] = GSS_GEO_REM_INFLATE * ((along_km * along_km) + (normal_km * normal_km)) / (2.0 * (r_s - radial_km));
    return GSS_OK;
}

/* Extent of output k over both families: |l^T Z| <= |c| + min(h, h_tight). */
static double extent(const gss_bound_outputs_t *out, size_t k)
{
    const double h = out->half_width[k];
    const double ht = out->tight_half_width[k];
    return gss_fabs(out->center[k]) + ((ht < h) ? ht : h);
}

gss_status_t gss_bound_widen_geography(const gss_bound_design_t *d, gss_bound_outputs_t *out)
{
    double rem[3];
    if ((d == NULL) || (out == NULL) || (d->ready != 1)) {
        return GSS_EBADARG;
    }
    const gss_status_t st =
        gss_bound_geo_remainder(d, extent(out, GSS_OUT_RADIUS),
                                extent(out, GSS_OUT_LON) * (d->r_s_km / GSS_DEG_PER_RAD), extent(out, GSS_OUT_Z), rem);
    if (st != GSS_OK) {
        size_t k;
        for (k = GSS_OUT_LON; k <= GSS_OUT_RADIUS; ++k) {
            out->half_width[k] = DBL_MAX;
            out->tight_half_width[k] = DBL_MAX;
        }
        return GSS_ERANGE;
    }
    out->half_width[GSS_OUT_LON] += rem[0];
    out->tight_half_width[GSS_OUT_LON] += rem[0];
    out->half_width[GSS_OUT_LAT] += rem[1];
    out->tight_half_width[GSS_OUT_LAT] += rem[1];
    /* [c - h, c + h + rem]: centre moved up by rem / 2, both half-widths widened by rem / 2. */
    out->center[GSS_OUT_RADIUS] += 0.5 * rem[2];
    out->half_width[GSS_OUT_RADIUS] += 0.5 * rem[2];
    out->tight_half_width[GSS_OUT_RADIUS] += 0.5 * rem[2];
    return GSS_OK;
}

gss_status_t gss_ellipsoid_outputs(const gss_ellipsoid_t *e, const gss_bound_design_t *d, gss_bound_outputs_t *out)
{
    return gss_ellipsoid_outputs_at(e, d, (e != NULL) ? &e->center : NULL, out);
}

gss_status_t gss_ellipsoid_outputs_at(const gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *center,
                                      gss_bound_outputs_t *out)
{
    return gss_ellipsoid_outputs_band(e, d, center, NULL, out);
}

gss_status_t gss_ellipsoid_outputs_band(const gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *center,
                                        const gss_mat6_t *band, gss_bound_outputs_t *out)
{
    const gss_status_t st = gss_ellipsoid_outputs_linear(e, d, center, band, out);
    return (st == GSS_OK) ? gss_bound_widen_geography(d, out) : st;
}

gss_status_t gss_ellipsoid_outputs_linear(const gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                          const gss_vec6_t *center, const gss_mat6_t *band, gss_bound_outputs_t *out)
{
    size_t k;
    if ((e == NULL) || (d == NULL) || (center == NULL) || (out == NULL) || (e->ready != 1) || (d->ready != 1)) {
        return GSS_EBADARG;
    }
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        const double qh = gss_sym6_quad(&e->h, &d->out_dir[k]);
        const double qm = gss_sym6_quad(&e->transient, &d->out_dir[k]);
        const double sm = gss_sqrt((qm > 0.0) ? qm : 0.0);
        out->center[k] = gss_vec6_dot(&d->out_dir[k], center);
        out->half_width[k] = gss_sqrt((qh > 0.0) ? qh : 0.0);
        /* Exact support of E(M) (+) E(S_l) along l; no disturbance before the first step. */
        out->tight_half_width[k] = (e->steps > 0UL) ? (sm + d->tight_support[k]) * GSS_STEP_INFLATE : sm;
        if (band != NULL) { /* supports add over a Minkowski sum: exact for the sum with E(band) */
            const double qb = gss_sym6_quad(band, &d->out_dir[k]);
            const double sb = gss_sqrt((qb > 0.0) ? qb : 0.0) * GSS_STEP_INFLATE;
            out->half_width[k] = (out->half_width[k] + sb) * GSS_STEP_INFLATE;
            out->tight_half_width[k] = (out->tight_half_width[k] + sb) * GSS_STEP_INFLATE;
        }
    }
    return GSS_OK;
}

gss_status_t gss_ellipsoid_shape_sum(const gss_bound_design_t *d, const gss_mat6_t *a, const gss_mat6_t *b,
                                     double scale_b, gss_mat6_t *out)
{
    double tb;
    if ((d == NULL) || (a == NULL) || (b == NULL) || (out == NULL) || (d->ready != 1) || !gss_isfinite(scale_b) ||
        (scale_b < 0.0)) {
        return GSS_EBADARG;
    }
    tb = scale_b * gss_sym6_weighted_trace(d->weight[GSS_BOUND_NORMALIZED], b);
    if (!(tb > 0.0)) {
        *out = *a;
        return GSS_OK;
    }
    return transient_plus_limit(d->weight[GSS_BOUND_NORMALIZED], a, b, scale_b, tb, out);
}

gss_status_t gss_ellipsoid_set_shape(gss_ellipsoid_t *e, const gss_mat6_t *shape)
{
    gss_status_t st;
    if ((e == NULL) || (shape == NULL) || (e->ready != 1) || (shape == &e->transient)) {
        return GSS_EBADARG;
    }
    st = check_shape(shape);
    if (st == GSS_OK) {
        e->transient = *shape;
        e->h = *shape;
    } else {
        e->ready = 0;
    }
    return st;
}

/* Rounding margin of a gauge: the products and sums behind it (~100 flops each, relative). */
#define GSS_GAUGE_ROUNDING (1.0 + 1e-10)
/* The search over beta: a grid of GSS_GAUGE_GRID ratios GSS_GAUGE_RATIO = e^4 apart centred on the
 * weighted-trace choice (a factor e^18 = 6.6e7 either way), then GSS_GAUGE_HALVINGS halvings of
 * the bracket about the best point, in ln(beta) (geometric means: no exp or log needed). */
#define GSS_GAUGE_GRID 10U
#define GSS_GAUGE_RATIO 54.598150033144236
#define GSS_GAUGE_HALVINGS 10U
/* A fix whose upper bound at the weighted-trace beta is at most this is well inside: that bound
 * is its level, no search (most fixes of a nominal flight). */
#define GSS_GAUGE_EARLY 0.9

/* One beta: l = S^-1 d with S = (1 + beta) h + (1 + 1/beta) n; the lower bound
 * l^T d / (h_h(l) + h_n(l)) (any l: the support of the sum at l is the sum of the supports) and
 * the upper bound max(t1, t2 + t3) from d = (1 + beta) h l + (1 + 1/beta) n l + r: the first part
 * has gauge t1 = (1 + beta) sqrt(l^T h l) in E(h), the second t2 = (1 + 1/beta) sqrt(l^T n l) in
 * E(n), the residual t3 = sqrt(r^T n^-1 r) in E(n) (ln: Cholesky factor of n), and
 * t1 E(h) + (t2 + t3) E(n) lies in max(t1, t2 + t3) (E(h) (+) E(n)). Returns the lower bound. */
typedef struct {
    const gss_mat6_t *h;
    const gss_mat6_t *n;
    gss_mat6_t ln;
    const gss_vec6_t *d;
    double lower;
    double upper;
    gss_status_t st;
} gauge_search_t;

static double gauge_at(gauge_search_t *g, double beta)
{
    const double a = 1.0 + beta;
    const double b = 1.0 + (1.0 / beta);
    gss_mat6_t s;
    gss_mat6_t ls;
    gss_vec6_t l;
    gss_vec6_t hl;
    gss_vec6_t nl;
    gss_vec6_t r;
    gss_vec6_t x;
    double lower = 0.0;
    gss_status_t st;
    gss_sym6_combine(a, g->h, b, g->n, &s);
    st = gss_chol6(&s, &ls);
    if (st == GSS_OK) {
        st = gss_chol6_solve(&ls, g->d, &l);
    }
    if (st == GSS_OK) {
        double h1;
        double h2;
        size_t i;
        gss_mat6_mul_vec(g->h, &l, &hl);
        gss_mat6_mul_vec(g->n, &l, &nl);
        h1 = gss_vec6_dot(&l, &hl);
        h2 = gss_vec6_dot(&l, &nl);
        h1 = gss_sqrt((h1 > 0.0) ? h1 : 0.0);
        h2 = gss_sqrt((h2 > 0.0) ? h2 : 0.0);
        for (i = 0U; i < 6U; ++i) {
            r.v[i] = g->d->v[i] - (a * hl.v[i]) - (b * nl.v[i]);
        }
        st = gss_chol6_solve(&g->ln, &r, &x); /* x = n^-1 r */
        if (st == GSS_OK) {
            const double rr = gss_vec6_dot(&r, &x);
            const double t2 = (b * h2) + gss_sqrt((rr > 0.0) ? rr : 0.0);
            const double t1 = a * h1;
            const double upper = ((t1 > t2) ? t1 : t2) * GSS_GAUGE_ROUNDING;
            lower = ((h1 + h2) > 0.0) ? ((gss_vec6_dot(&l, g->d) / (h1 + h2)) / GSS_GAUGE_ROUNDING) : 0.0;
            g->upper = (upper < g->upper) ? upper : g->upper;
            g->lower = (lower > g->lower) ? lower : g->lower;
        }
    }
    if (st != GSS_OK) {
        g->st = st;
    }
    return lower;
}

/* The grid: GSS_GAUGE_GRID values of beta GSS_GAUGE_RATIO apart from beta0 up; the best lower
 * bound's beta and value. */
static double gauge_grid(gauge_search_t *g, double beta0, double *best_beta)
{
    double beta = beta0;
    double best = -1.0;
    size_t k;
    *best_beta = beta0;
    for (k = 0U; (k < GSS_GAUGE_GRID) && (g->st == GSS_OK); ++k) {
        const double lo = gauge_at(g, beta);
        if (lo > best) {
            best = lo;
            *best_beta = beta;
        }
        beta *= GSS_GAUGE_RATIO;
    }
    return best;
}

/* [lo_b, hi_b] about the best beta, halved in ln(beta) by geometric means. */
static void gauge_refine(gauge_search_t *g, double best_beta, double best)
{
    double lo_b = best_beta / GSS_GAUGE_RATIO;
    double hi_b = best_beta * GSS_GAUGE_RATIO;
    double mid = best_beta;
    double f_mid = best;
    size_t k;
    for (k = 0U; (k < GSS_GAUGE_HALVINGS) && (g->st == GSS_OK); ++k) {
        const double q1 = gss_sqrt(lo_b * mid);
        const double q3 = gss_sqrt(mid * hi_b);
        const double f1 = gauge_at(g, q1);
        const double f3 = gauge_at(g, q3);
        if ((f1 >= f_mid) && (f1 >= f3)) {
            hi_b = mid;
            mid = q1;
            f_mid = f1;
        } else if (f3 >= f_mid) {
            lo_b = mid;
            mid = q3;
            f_mid = f3;
        } else {
            lo_b = q1;
            hi_b = q3;
        }
    }
}

/* From the weighted-trace beta0 (enough for a fix well inside), else the grid and its refinement. */
static void gauge_search(gauge_search_t *g, double beta0)
{
    (void)gauge_at(g, beta0);
    if ((g->st == GSS_OK) && (g->upper > GSS_GAUGE_EARLY)) {
        /* the first grid point: beta0 over GSS_GAUGE_RATIO^4.5 */
        const double r4 = GSS_GAUGE_RATIO * GSS_GAUGE_RATIO * GSS_GAUGE_RATIO * GSS_GAUGE_RATIO;
        double best_beta;
        const double best = gauge_grid(g, beta0 / (r4 * gss_sqrt(GSS_GAUGE_RATIO)), &best_beta);
        gauge_refine(g, best_beta, best);
    }
}

gss_status_t gss_ellipsoid_sum_gauge(const gss_mat6_t *h, const gss_mat6_t *n, const gss_vec6_t *d, const double w[6],
                                     double *upper, double *lower)
{
    gauge_search_t g;
    double th;
    double tn;
    if ((h == NULL) || (n == NULL) || (d == NULL) || (w == NULL) || (upper == NULL) || (lower == NULL)) {
        return GSS_EBADARG;
    }
    g.h = h;
    g.n = n;
    g.d = d;
    g.lower = 0.0;
    g.upper = DBL_MAX;
    g.st = gss_all_finite(d->v, 6U) ? gss_chol6(n, &g.ln) : GSS_ENONFINITE;
    th = gss_sym6_weighted_trace(w, h);
    tn = gss_sym6_weighted_trace(w, n);
    if ((g.st == GSS_OK) && !((th > 0.0) && (tn > 0.0) && ((th + tn) < DBL_MAX))) {
        g.st = GSS_ENOTPD; /* (not finite fails the sum's test) */
    }
    if (g.st == GSS_OK) {
        gauge_search(&g, gss_sqrt(tn / th));
    }
    if (g.st == GSS_OK) {
        *upper = g.upper;
        *lower = g.lower;
    }
    return g.st;
}

gss_status_t gss_ellipsoid_tight_shape(const gss_ellipsoid_t *e, const gss_bound_design_t *d, size_t k,
                                       gss_mat6_t *shape)
{
    double qm;
    double qs;
    if ((e == NULL) || (d == NULL) || (shape == NULL) || (k >= GSS_BOUND_OUTPUTS) || (e->ready != 1) ||
        (d->ready != 1)) {
        return GSS_EBADARG;
    }
    if (e->steps == 0UL) {
        *shape = e->transient;
        return GSS_OK;
    }
    qm = gss_sym6_quad(&e->transient, &d->out_dir[k]);
    qs = gss_sym6_quad(&d->tight_limit[k], &d->out_dir[k]);
    if (!(qm > (GSS_TRANSIENT_NEGLIGIBLE * qs))) {
        gss_sym6_combine(GSS_STEP_INFLATE, &d->tight_limit[k], 0.0, &d->tight_limit[k], shape);
    } else {
        const double p = gss_sqrt(qs / qm); /* tight along l: support adds exactly */
        gss_sym6_combine((1.0 + p) * GSS_STEP_INFLATE, &e->transient, (1.0 + (1.0 / p)) * GSS_STEP_INFLATE,
                         &d->tight_limit[k], shape);
    }
    return GSS_OK;
}

gss_status_t gss_ellipsoid_level(const gss_ellipsoid_t *e, const gss_mat6_t *shape, const gss_vec6_t *z, double *level)
{
    gss_mat6_t l;
    gss_vec6_t dz;
    gss_vec6_t x;
    size_t i;
    gss_status_t st;
    if ((e == NULL) || (z == NULL) || (level == NULL) || (e->ready != 1)) {
        return GSS_EBADARG;
    }
    if (!gss_all_finite(z->v, 6U)) {
        return GSS_ENONFINITE;
    }
    st = gss_chol6((shape != NULL) ? shape : &e->h, &l);
    if (st != GSS_OK) {
        return st;
    }
    for (i = 0U; i < 6U; ++i) {
        dz.v[i] = z->v[i] - e->center.v[i];
    }
    st = gss_chol6_solve(&l, &dz, &x);
    if (st != GSS_OK) {
        return st;
    }
    *level = gss_vec6_dot(&dz, &x);
    return gss_isfinite(*level) ? GSS_OK : GSS_ENONFINITE;
}
