/* Guaranteed error bounds; see gss_bounds.h for the mathematics and each contract. */
#include "gss_bounds.h"

#include <float.h>

/* Relative inflation of Q_d at init (covers the Van Loan computation's rounding) and of
 * each predicted shape (covers the update's own rounding, ~20 flops per entry). */
#define GSS_QD_INFLATE (1.0 + 1e-12)
#define GSS_STEP_INFLATE (1.0 + 1e-14)
/* A limit term is negligible below this fraction of the running total ... */
#define GSS_LIMIT_TERM_TOL 1e-17
/* ... and a forward iteration has converged below this relative change ... */
#define GSS_LIMIT_CHANGE_TOL 1e-14
/* ... for this many consecutive steps (guards against a transient dip). */
#define GSS_LIMIT_CONSECUTIVE 64U
/* Largest tail factor accepted: the limit is inflated by 1 / (1 - eps)^2. */
#define GSS_TAIL_EPS_MAX 0.5
/* A transient whose weighted trace is below 1e-300 of the limit's adds < 1e-150
 * relative to any support: treated as zero (avoids overflow of p). */
#define GSS_TRANSIENT_NEGLIGIBLE 1e-300

void gss_bound_config_default(gss_bound_config_t *cfg)
{
    if (cfg == NULL) {
        return; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    cfg->rule = GSS_BOUND_NORMALIZED;
    cfg->rate_weight_radps = 0.0;
    cfg->vel_weight = GSS_BOUND_DEFAULT_VEL_WEIGHT;
}

static double weighted_trace(const double w[6], const gss_mat6_t *h)
{
    double sum = 0.0;
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        sum += w[i] * h->m[i][i];
    }
    return sum;
}

static int mat6_finite(const gss_mat6_t *a)
{
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        if (!gss_all_finite(a->m[i], 6U)) {
            return 0; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
    }
    return 1;
}

/* out = a * h + b * g (entrywise, symmetric inputs). */
static void combine(double a, const gss_mat6_t *h, double b, const gss_mat6_t *g, gss_mat6_t *out)
{
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = i; j < 6U; ++j) {
            const double v = (a * h->m[i][j]) + (b * g->m[i][j]);
            out->m[i][j] = v;
            out->m[j][i] = v;
        }
    }
}

/* Phi^n by binary powering (n <= GSS_BOUND_MAX_STEPS: at most 21 squarings). */
static void mat6_power(const gss_mat6_t *phi, unsigned long n, gss_mat6_t *out)
{
    gss_mat6_t base;
    gss_mat6_t acc;
    unsigned long rest = n;
    base = *phi;
    gss_mat6_identity(&acc);
    while (rest > 0UL) {
        if ((rest & 1UL) != 0UL) {
            gss_mat6_mul(&acc, &base, &acc);
        }
        rest >>= 1U;
        if (rest > 0UL) {
            gss_mat6_mul(&base, &base, &base);
        }
    }
    *out = acc;
}

/* x = l^-1 g l^-T for lower-triangular l (whitening of g in the metric of l l^T). */
static void whiten(const gss_mat6_t *l, const gss_mat6_t *g, gss_mat6_t *x)
{
    gss_mat6_t y;
    size_t i;
    size_t j;
    size_t k;
    gss_mat6_zero(&y);
    for (j = 0U; j < 6U; ++j) { /* y = l^-1 g, column by column */
        for (i = 0U; i < 6U; ++i) {
            double sum = g->m[i][j];
            for (k = 0U; k < i; ++k) {
                sum -= l->m[i][k] * y.m[k][j];
            }
            y.m[i][j] = sum / l->m[i][i];
        }
    }
    for (i = 0U; i < 6U; ++i) { /* x = y l^-T, i.e. solve l x_row^T = y_row^T */
        for (j = 0U; j < 6U; ++j) {
            double sum = y.m[i][j];
            for (k = 0U; k < j; ++k) {
                sum -= l->m[j][k] * x->m[i][k];
            }
            x->m[i][j] = sum / l->m[j][j];
        }
    }
    gss_sym6_symmetrize(x, x);
}

/* Make the bound of S_n (shape h) a bound of S_inf: h <- h / (1 - eps)^2 with
 * eps^2 = lambda_max(h^-1/2 Phi^n h Phi^nT h^-1/2) (see gss_bounds.h). */
static gss_status_t close_tail(const gss_mat6_t *phi, unsigned long n, gss_mat6_t *h,
                               double *eps_out)
{
    gss_mat6_t phi_n;
    gss_mat6_t g;
    gss_mat6_t l;
    gss_mat6_t x;
    double w[6];
    double eps;
    double scale;
    gss_status_t st = gss_chol6(h, &l);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    mat6_power(phi, n, &phi_n);
    gss_sym6_congruence(&phi_n, h, &g);
    whiten(&l, &g, &x);
    st = gss_sym6_eig(&x, w, NULL);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    eps = gss_sqrt((w[5] > 0.0) ? w[5] : 0.0);
    if (!gss_isfinite(eps) || (eps >= GSS_TAIL_EPS_MAX)) {
        return GSS_ENOCONV; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    scale = 1.0 / ((1.0 - eps) * (1.0 - eps));
    combine(scale, h, 0.0, h, h);
    *eps_out = eps;
    return GSS_OK;
}

/* Turn sum_j D_j / s_j (in shape) into the sound limit: scale by sigma = sum_j s_j, then
 * close the tail after n terms. Returns the tail factor eps. */
static gss_status_t finish_sum(gss_bound_design_t *d, unsigned long n, double sigma,
                               gss_mat6_t *shape, double *eps)
{
    gss_status_t st;
    combine(sigma, shape, 0.0, shape, shape);
    st = close_tail(&d->phi, n, shape, eps);
    if ((st == GSS_OK) && (*eps > d->tail_eps_max)) {
        d->tail_eps_max = *eps;
    }
    return st;
}

/* Consecutive-steps counter of the limit iterations' stopping tests: one more when calm. */
static unsigned int calm_count(unsigned int quiet, int calm)
{
    unsigned int next = 0U;
    if (calm != 0) {
        next = quiet + 1U;
    }
    return next;
}

/* Accumulation-form sums: for each k < count, shapes[k] = sum_j D_j / s_kj and
 * sigma[k] = sum_j s_kj, D_j = Phi^j Q_d Phi^jT, with s_kj = sqrt(dirs[k]^T D_j dirs[k])
 * (direction-tight) or, when dirs is NULL, s_kj = sqrt(sum_i w_i (D_j)_ii). Stops when every
 * newest s_kj is below GSS_LIMIT_TERM_TOL of its sigma for GSS_LIMIT_CONSECUTIVE steps;
 * *steps = terms used. */
static gss_status_t accumulate(const gss_bound_design_t *d, size_t count, const gss_vec6_t *dirs,
                               const double *w, gss_mat6_t *shapes, double *sigma,
                               unsigned long *steps)
{
    gss_mat6_t dj;
    unsigned long j;
    unsigned int quiet = 0U;
    size_t k;
    dj = d->q_d;
    for (k = 0U; k < count; ++k) {
        sigma[k] = 0.0;
        gss_mat6_zero(&shapes[k]);
    }
    for (j = 0UL; j < GSS_BOUND_MAX_STEPS; ++j) {
        int negligible = 1;
        for (k = 0U; k < count; ++k) {
            const double t = (dirs != NULL) ? gss_sym6_quad(&dj, &dirs[k]) : weighted_trace(w, &dj);
            const double s = gss_sqrt((t > 0.0) ? t : 0.0);
            if (s > 0.0) {
                sigma[k] += s;
                combine(1.0, &shapes[k], 1.0 / s, &dj, &shapes[k]);
            }
            if (s > (GSS_LIMIT_TERM_TOL * sigma[k])) {
                negligible = 0;
            }
        }
        quiet = calm_count(quiet, negligible);
        if (quiet >= GSS_LIMIT_CONSECUTIVE) {
            *steps = j + 1UL;
            return GSS_OK; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
        gss_sym6_congruence(&d->phi, &dj, &dj);
        if (!mat6_finite(&dj)) {
            return GSS_ENONFINITE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
    }
    return GSS_ENOCONV;
}

/* Direction-tight family: one limit S_l per output (exact along l up to Cauchy-Schwarz). */
static gss_status_t tight_pass(gss_bound_design_t *d)
{
    double sigma[GSS_BOUND_OUTPUTS];
    size_t k;
    gss_status_t st = accumulate(d, GSS_BOUND_OUTPUTS, d->out_dir, NULL, d->tight_limit, sigma,
                                 &d->tight_steps);
    for (k = 0U; (k < GSS_BOUND_OUTPUTS) && (st == GSS_OK); ++k) {
        double eps;
        st = finish_sum(d, d->tight_steps, sigma[k], &d->tight_limit[k], &eps);
        d->tight_support[k] = sigma[k] / (1.0 - eps);
    }
    return st;
}

/* Accumulation-form limit with s_j = sqrt(sum_i w_i (D_j)_ii). */
static gss_status_t accumulate_limit(gss_bound_design_t *d, const double w[6], gss_mat6_t *limit,
                                     unsigned long *steps)
{
    double sigma;
    double eps;
    gss_status_t st = accumulate(d, 1U, NULL, w, limit, &sigma, steps);
    return (st == GSS_OK) ? finish_sum(d, *steps, sigma, limit, &eps) : st;
}

/* Forward-rule limit: iterate H+ = (1+p) Phi H Phi^T + (1+1/p) Q_d from H = Q_d (which
 * bounds S_1; after K steps H bounds S_{K+1}) with p = sqrt(tr_w Q_d / tr_w Phi H Phi^T). */
static gss_status_t forward_limit(gss_bound_design_t *d, const double w[6], gss_mat6_t *limit,
                                  unsigned long *steps)
{
    gss_mat6_t h;
    gss_mat6_t f;
    const double tq = weighted_trace(w, &d->q_d);
    double eps;
    unsigned long k;
    unsigned int quiet = 0U;
    gss_status_t st;
    h = d->q_d;
    for (k = 0UL; k < GSS_BOUND_MAX_STEPS; ++k) {
        double change = 0.0;
        double p;
        size_t i;
        size_t j;
        gss_sym6_congruence(&d->phi, &h, &f);
        p = gss_sqrt(tq / weighted_trace(w, &f));
        if (!gss_isfinite(p) || !(p > 0.0)) {
            return GSS_ENONFINITE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
        combine(1.0 + p, &f, 1.0 + (1.0 / p), &d->q_d, &f);
        for (i = 0U; i < 6U; ++i) {
            for (j = 0U; j < 6U; ++j) {
                const double rel = gss_fabs(f.m[i][j] - h.m[i][j]) /
                                   gss_sqrt(f.m[i][i] * f.m[j][j]);
                if (rel > change) {
                    change = rel;
                }
            }
        }
        h = f;
        quiet = calm_count(quiet, (change <= GSS_LIMIT_CHANGE_TOL) ? 1 : 0);
        if (quiet >= GSS_LIMIT_CONSECUTIVE) {
            break;
        }
    }
    if (k == GSS_BOUND_MAX_STEPS) {
        return GSS_ENOCONV; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    *steps = k + 1UL;
    *limit = h;
    st = close_tail(&d->phi, *steps + 1UL, limit, &eps);
    if ((st == GSS_OK) && (eps > d->tail_eps_max)) {
        d->tail_eps_max = eps;
    }
    return st;
}

gss_status_t gss_bound_design(gss_bound_design_t *d, const gss_ctrl_t *ctrl,
                              const gss_bound_config_t *cfg, gss_matfun_work_t *work)
{
    gss_mat6_t bbt;
    gss_mat6_t g;
    gss_mat6_t l;
    double s_lam;
    double c_lam;
    double w;
    double q;
    size_t i;
    size_t k;
    gss_status_t st;
    if ((d == NULL) || (ctrl == NULL) || (cfg == NULL) || (work == NULL) || (ctrl->ready != 1) ||
        ((unsigned int)cfg->rule >= (unsigned int)GSS_BOUND_RULES)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    {
        const gss_bound_design_t zero = {0};
        *d = zero;
    }
    q = ctrl->cfg.q_kmps2;
    if (!gss_isfinite(q) || !(q > 0.0)) {
        return GSS_ECFG_Q; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (!gss_isfinite(cfg->vel_weight) || !(cfg->vel_weight > 0.0) ||
        !gss_isfinite(cfg->rate_weight_radps)) {
        return GSS_ENONFINITE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    d->cfg = *cfg;
    d->q_kmps2 = q;
    d->r_s_km = ctrl->model.r_s_km;
    d->period_s = ctrl->cfg.period_s;
    d->phi = ctrl->phi;

    /* Q_d = q^2 T G_T, G_T = int_0^T e^{As} B B^T e^{A^T s} ds (docs/design.md 2.1). */
    gss_mat6_zero(&bbt);
    for (i = 3U; i < 6U; ++i) {
        bbt.m[i][i] = 1.0;
    }
    st = gss_gramian(&ctrl->model.a, &bbt, d->period_s, &g, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    combine(q * q * d->period_s * GSS_QD_INFLATE, &g, 0.0, &g, &d->q_d);
    st = gss_chol6(&d->q_d, &l);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }

    /* Output directions: coordinates, then the linearized geographic errors. */
    st = gss_sincos_deg(ctrl->model.lambda_deg, &s_lam, &c_lam);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    {
        const double deg_per_rad = 57.295779513082320877;
        const double k_ang = deg_per_rad / ctrl->model.r_s_km;
        d->out_dir[GSS_OUT_X].v[0] = 1.0;
        d->out_dir[GSS_OUT_Y].v[1] = 1.0;
        d->out_dir[GSS_OUT_Z].v[2] = 1.0;
        d->out_dir[GSS_OUT_VX].v[3] = 1.0;
        d->out_dir[GSS_OUT_VY].v[4] = 1.0;
        d->out_dir[GSS_OUT_VZ].v[5] = 1.0;
        d->out_dir[GSS_OUT_LON].v[0] = -s_lam * k_ang;
        d->out_dir[GSS_OUT_LON].v[1] = c_lam * k_ang;
        d->out_dir[GSS_OUT_LAT].v[2] = k_ang;
        d->out_dir[GSS_OUT_RADIUS].v[0] = c_lam;
        d->out_dir[GSS_OUT_RADIUS].v[1] = s_lam;
    }

    /* Trace weights of the forward rules. */
    w = cfg->rate_weight_radps;
    if (!(w > 0.0)) {
        w = 0.0;
        for (i = 0U; i < 3U; ++i) {
            const double wi = gss_sqrt(ctrl->cfg.s_per_s[i] / (2.0 * ctrl->cfg.tau_s));
            if (wi > w) {
                w = wi;
            }
        }
    }
    d->cfg.rate_weight_radps = w;
    for (i = 0U; i < 6U; ++i) {
        d->weight[GSS_BOUND_PAPER][i] = 1.0;
        d->weight[GSS_BOUND_SCALED_TRACE][i] = (i < 3U) ? 1.0 : (1.0 / (w * w));
    }

    st = tight_pass(d);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (i = 0U; i < 6U; ++i) {
        const double h = d->tight_support[i];
        d->weight[GSS_BOUND_NORMALIZED][i] = ((i < 3U) ? 1.0 : cfg->vel_weight) / (h * h);
    }
    st = accumulate_limit(d, d->weight[GSS_BOUND_NORMALIZED], &d->limit[GSS_BOUND_NORMALIZED],
                          &d->limit_steps[GSS_BOUND_NORMALIZED]);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = forward_limit(d, d->weight[GSS_BOUND_PAPER], &d->limit[GSS_BOUND_PAPER],
                       &d->limit_steps[GSS_BOUND_PAPER]);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = forward_limit(d, d->weight[GSS_BOUND_SCALED_TRACE], &d->limit[GSS_BOUND_SCALED_TRACE],
                       &d->limit_steps[GSS_BOUND_SCALED_TRACE]);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (k = 0U; k < (size_t)GSS_BOUND_RULES; ++k) {
        st = gss_chol6(&d->limit[k], &l);
        if (st != GSS_OK) {
            return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
        /* Constants of the per-step Minkowski parameter, computed once here. */
        d->qd_trace[k] = weighted_trace(d->weight[k], &d->q_d);
        d->limit_trace[k] = weighted_trace(d->weight[k], &d->limit[k]);
    }
    d->ready = 1;
    return GSS_OK;
}

gss_status_t gss_bound_select_rule(gss_bound_design_t *d, gss_bound_rule_t rule)
{
    if ((d == NULL) || (d->ready != 1) || ((unsigned int)rule >= (unsigned int)GSS_BOUND_RULES)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    d->cfg.rule = rule;
    return GSS_OK;
}

/* ---- per-step ellipsoid ---- */

static gss_status_t check_shape(const gss_mat6_t *h)
{
    return gss_sym6_check_pd(h);
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_ellipsoid_init(gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                const gss_vec6_t *center, const gss_mat6_t *shape)
{
    gss_status_t st;
    size_t i;
    size_t j;
    if ((e == NULL) || (d == NULL) || (center == NULL) || (shape == NULL) || (d->ready != 1) ||
        (shape == &e->transient)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    e->ready = 0;
    if (!gss_all_finite(center->v, 6U)) {
        return GSS_ENONFINITE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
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
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    e->center = *center;
    e->h = e->transient;
    e->steps = 0UL;
    e->ready = 1;
    return GSS_OK;
}

gss_status_t gss_ellipsoid_init_nav(gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                    const gss_vec6_t *z_meas, double pos_err_km,
                                    double vel_err_kmps)
{
    size_t i;
    if (e == NULL) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    e->ready = 0;
    if (!gss_isfinite(pos_err_km) || !gss_isfinite(vel_err_kmps) || !(pos_err_km > 0.0) ||
        !(vel_err_kmps > 0.0)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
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
static gss_status_t transient_plus_limit(const double w[6], const gss_mat6_t *m, const gss_mat6_t *s,
                                         double c, double ts, gss_mat6_t *out)
{
    const double tm = weighted_trace(w, m);
    if (!gss_isfinite(tm) || (tm < 0.0)) {
        return GSS_ENOTPD; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (!(tm > (GSS_TRANSIENT_NEGLIGIBLE * ts))) {
        combine(c * GSS_STEP_INFLATE, s, 0.0, s, out);
    } else {
        const double p = gss_sqrt(ts / tm);
        combine((1.0 + p) * GSS_STEP_INFLATE, m, c * (1.0 + (1.0 / p)) * GSS_STEP_INFLATE, s, out);
    }
    return GSS_OK;
}

gss_status_t gss_ellipsoid_init_sum(gss_ellipsoid_t *e, const gss_bound_design_t *d, const gss_vec6_t *center,
                                    const gss_mat6_t *shape_a, const gss_mat6_t *shape_b, double scale_b)
{
    double tb;
    gss_status_t st;
    if ((e == NULL) || (d == NULL) || (center == NULL) || (shape_a == NULL) || (shape_b == NULL) ||
        (d->ready != 1) || !gss_isfinite(scale_b) || (scale_b < 0.0)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    tb = scale_b * weighted_trace(d->weight[GSS_BOUND_NORMALIZED], shape_b);
    if (!(tb > 0.0)) {
        return gss_ellipsoid_init(e, d, center, shape_a); /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    /* The sum is formed in e->h (shape_a may be e->h itself), then validated by init. */
    st = transient_plus_limit(d->weight[GSS_BOUND_NORMALIZED], shape_a, shape_b, scale_b, tb, &e->h);
    if (st != GSS_OK) {
        e->ready = 0;
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    return gss_ellipsoid_init(e, d, center, &e->h);
}

gss_status_t gss_ellipsoid_predict(gss_ellipsoid_t *e, const gss_bound_design_t *d)
{
    return gss_ellipsoid_predict_extra(e, d, 0.0);
}

gss_status_t gss_ellipsoid_predict_extra(gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                         double extra_kmps2)
{
    gss_status_t st;
    if ((e == NULL) || (d == NULL) || (e->ready != 1) || (d->ready != 1) ||
        !gss_isfinite(extra_kmps2) || (extra_kmps2 < 0.0)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    gss_mat6_mul_vec(&d->phi, &e->center, &e->center);
    gss_sym6_congruence(&d->phi, &e->transient, &e->transient);
    if (extra_kmps2 > 0.0) {
        /* The extra one-step set (extra/q)^2 Q_d joins the transient, which then decays with
         * Phi like the initial uncertainty; the limits keep covering |f| <= q. Every rule does
         * this: the direction-tight family reads the transient whatever the single rule is. */
        const double r2 = (extra_kmps2 / d->q_kmps2) * (extra_kmps2 / d->q_kmps2);
        st = transient_plus_limit(d->weight[GSS_BOUND_NORMALIZED], &e->transient, &d->q_d, r2,
                                  r2 * d->qd_trace[GSS_BOUND_NORMALIZED], &e->transient);
        if (st != GSS_OK) {
            e->ready = 0;
            return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
    }
    if (d->cfg.rule == GSS_BOUND_NORMALIZED) {
        st = transient_plus_limit(d->weight[GSS_BOUND_NORMALIZED], &e->transient,
                                  &d->limit[GSS_BOUND_NORMALIZED], 1.0,
                                  d->limit_trace[GSS_BOUND_NORMALIZED], &e->h);
        if (st != GSS_OK) {
            e->ready = 0;
            return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
    } else {
        const double *w = d->weight[d->cfg.rule];
        gss_mat6_t f;
        double p;
        /* |f| <= q + extra: the one-step set scales with the square of the bound. */
        const double grow = 1.0 + (extra_kmps2 / d->q_kmps2);
        gss_sym6_congruence(&d->phi, &e->h, &f);
        p = gss_sqrt((grow * grow * d->qd_trace[d->cfg.rule]) / weighted_trace(w, &f));
        if (!gss_isfinite(p) || !(p > 0.0)) {
            e->ready = 0;
            return GSS_ENONFINITE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
        combine((1.0 + p) * GSS_STEP_INFLATE, &f, (1.0 + (1.0 / p)) * grow * grow * GSS_STEP_INFLATE,
                &d->q_d, &e->h);
    }
    st = gss_all_finite(e->center.v, 6U) ? check_shape(&e->h) : GSS_ENONFINITE;
    if (st != GSS_OK) {
        e->ready = 0;
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    ++e->steps;
    return GSS_OK;
}

gss_status_t gss_ellipsoid_support(const gss_ellipsoid_t *e, const gss_vec6_t *l,
                                   double *center_proj, double *half_width)
{
    double quad;
    if ((e == NULL) || (l == NULL) || (center_proj == NULL) || (half_width == NULL) || (e->ready != 1)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (!gss_all_finite(l->v, 6U)) {
        return GSS_ENONFINITE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    quad = gss_sym6_quad(&e->h, l);
    *center_proj = gss_vec6_dot(l, &e->center);
    *half_width = gss_sqrt((quad > 0.0) ? quad : 0.0);
    return GSS_OK;
}

/* The rounding of the remainder formulas (a few flops on positive terms) is covered by this. */
#define GSS_GEO_REM_INFLATE (1.0 + 1e-12)
#define GSS_DEG_PER_RAD 57.295779513082320877

gss_status_t gss_bound_geo_remainder(const gss_bound_design_t *d, double radial_km, double along_km,
                                     double normal_km, double rem[3])
{
    double r_s;
    double xm;
    double u;
    double s0;
    if ((d == NULL) || (rem == NULL) || (d->ready != 1) || !gss_isfinite(radial_km) ||
        !gss_isfinite(along_km) || !gss_isfinite(normal_km) || (radial_km < 0.0) ||
        (along_km < 0.0) || (normal_km < 0.0)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    r_s = d->r_s_km;
    xm = gss_sqrt((radial_km * radial_km) + (along_km * along_km) + (normal_km * normal_km));
    if (!(xm < (0.5 * r_s))) {
        return GSS_ERANGE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    u = along_km / (r_s - radial_km);
    s0 = normal_km / (r_s - xm);
    rem[0] = GSS_DEG_PER_RAD * GSS_GEO_REM_INFLATE *
             (((along_km * radial_km) / (r_s * (r_s - radial_km))) + ((u * u * u) / 3.0));
    rem[1] = GSS_DEG_PER_RAD * GSS_GEO_REM_INFLATE *
             (((normal_km * xm) / (r_s * (r_s - xm))) + ((s0 * s0 * s0) / (6.0 * (1.0 - (s0 * s0)))));
    rem[2] = GSS_GEO_REM_INFLATE * ((along_km * along_km) + (normal_km * normal_km)) /
             (2.0 * (r_s - radial_km));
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
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    const gss_status_t st = gss_bound_geo_remainder(d, extent(out, GSS_OUT_RADIUS),
                                                    extent(out, GSS_OUT_LON) * (d->r_s_km / GSS_DEG_PER_RAD),
                                                    extent(out, GSS_OUT_Z), rem);
    if (st != GSS_OK) {
        size_t k;
        for (k = GSS_OUT_LON; k <= GSS_OUT_RADIUS; ++k) {
            out->half_width[k] = DBL_MAX;
            out->tight_half_width[k] = DBL_MAX;
        }
        return GSS_ERANGE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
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

gss_status_t gss_ellipsoid_outputs(const gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                   gss_bound_outputs_t *out)
{
    size_t k;
    if ((e == NULL) || (d == NULL) || (out == NULL) || (e->ready != 1) || (d->ready != 1)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        const double qh = gss_sym6_quad(&e->h, &d->out_dir[k]);
        const double qm = gss_sym6_quad(&e->transient, &d->out_dir[k]);
        const double sm = gss_sqrt((qm > 0.0) ? qm : 0.0);
        out->center[k] = gss_vec6_dot(&d->out_dir[k], &e->center);
        out->half_width[k] = gss_sqrt((qh > 0.0) ? qh : 0.0);
        /* Exact support of E(M) (+) E(S_l) along l; no disturbance before the first step. */
        out->tight_half_width[k] =
            (e->steps > 0UL) ? (sm + d->tight_support[k]) * GSS_STEP_INFLATE : sm;
    }
    return gss_bound_widen_geography(d, out);
}

gss_status_t gss_ellipsoid_tight_shape(const gss_ellipsoid_t *e, const gss_bound_design_t *d,
                                       size_t k, gss_mat6_t *shape)
{
    double qm;
    double qs;
    if ((e == NULL) || (d == NULL) || (shape == NULL) || (k >= GSS_BOUND_OUTPUTS) ||
        (e->ready != 1) || (d->ready != 1)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (e->steps == 0UL) {
        *shape = e->transient;
        return GSS_OK; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    qm = gss_sym6_quad(&e->transient, &d->out_dir[k]);
    qs = gss_sym6_quad(&d->tight_limit[k], &d->out_dir[k]);
    if (!(qm > (GSS_TRANSIENT_NEGLIGIBLE * qs))) {
        combine(GSS_STEP_INFLATE, &d->tight_limit[k], 0.0, &d->tight_limit[k], shape);
    } else {
        const double p = gss_sqrt(qs / qm); /* tight along l: support adds exactly */
        combine((1.0 + p) * GSS_STEP_INFLATE, &e->transient, (1.0 + (1.0 / p)) * GSS_STEP_INFLATE,
                &d->tight_limit[k], shape);
    }
    return GSS_OK;
}

gss_status_t gss_ellipsoid_level(const gss_ellipsoid_t *e, const gss_mat6_t *shape,
                                 const gss_vec6_t *z, double *level)
{
    gss_mat6_t l;
    gss_vec6_t dz;
    gss_vec6_t x;
    size_t i;
    gss_status_t st;
    if ((e == NULL) || (z == NULL) || (level == NULL) || (e->ready != 1)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (!gss_all_finite(z->v, 6U)) {
        return GSS_ENONFINITE; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = gss_chol6((shape != NULL) ? shape : &e->h, &l);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (i = 0U; i < 6U; ++i) {
        dz.v[i] = z->v[i] - e->center.v[i];
    }
    st = gss_chol6_solve(&l, &dz, &x);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    *level = gss_vec6_dot(&dz, &x);
    return gss_isfinite(*level) ? GSS_OK : GSS_ENONFINITE;
}

/* ---- Lyapunov limit set (seed 000, eqs. 29-41) ---- */

static gss_status_t sym6_inverse(const gss_mat6_t *a, gss_mat6_t *inv)
{
    gss_mat6_t l;
    gss_mat6_t r;
    size_t j;
    size_t i;
    gss_status_t st = gss_chol6(a, &l);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (j = 0U; j < 6U; ++j) {
        gss_vec6_t e = {{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
        gss_vec6_t x;
        e.v[j] = 1.0;
        st = gss_chol6_solve(&l, &e, &x);
        if (st != GSS_OK) {
            return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
        for (i = 0U; i < 6U; ++i) {
            r.m[i][j] = x.v[i];
        }
    }
    gss_sym6_symmetrize(&r, inv);
    return GSS_OK;
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_lyap_limit(const gss_mat6_t *a_c, const gss_mat6_t *c, double q_kmps2,
                            int input_b, gss_mat6_t *h_m, double *rho, double *mu,
                            gss_matfun_work_t *work)
{
    gss_mat6_t p;
    gss_mat6_t l;
    gss_mat6_t pinv;
    double wc[6];
    double wp[6];
    double norm_pg;
    double r;
    double m;
    gss_status_t st;
    if ((a_c == NULL) || (c == NULL) || (h_m == NULL) || (rho == NULL) || (mu == NULL) || (work == NULL)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (!gss_isfinite(q_kmps2) || !(q_kmps2 > 0.0)) {
        return GSS_ECFG_Q; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = gss_chol6(c, &l);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = gss_lyap6(a_c, c, &p, work); /* eq. (31) */
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = gss_chol6(&p, &l); /* P > 0 iff A_C Hurwitz (C > 0) */
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = gss_sym6_eig(c, wc, NULL);
    if (st == GSS_OK) {
        st = gss_sym6_eig(&p, wp, NULL);
    }
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    if (input_b != 0) {
        /* ||P B|| = sqrt(lambda_max(B^T P^2 B)); P B = the last three columns of P. */
        gss_mat6_t n;
        double wn[6];
        size_t i;
        size_t j;
        size_t k;
        gss_mat6_zero(&n);
        for (i = 0U; i < 3U; ++i) {
            for (j = 0U; j < 3U; ++j) {
                double sum = 0.0;
                for (k = 0U; k < 6U; ++k) {
                    sum += p.m[k][i + 3U] * p.m[k][j + 3U];
                }
                n.m[i][j] = sum;
            }
        }
        st = gss_sym6_eig(&n, wn, NULL);
        if (st != GSS_OK) {
            return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
        norm_pg = gss_sqrt((wn[5] > 0.0) ? wn[5] : 0.0);
    } else {
        norm_pg = wp[5]; /* ||P|| = lambda_max(P) for P > 0 */
    }
    r = 2.0 * q_kmps2 * norm_pg / wc[0]; /* eq. (35) */
    m = r * r * wp[5];                   /* smallest mu with E_N inside E_M, eqs. (39)-(41) */
    st = sym6_inverse(&p, &pinv);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    combine(m, &pinv, 0.0, &pinv, h_m); /* eq. (38) */
    *rho = r;
    *mu = m;
    return mat6_finite(h_m) ? GSS_OK : GSS_ENONFINITE;
}

/* h_m of the scaled construction for one rate weight w; returns the position trace. */
static gss_status_t lyap_scaled(const gss_mat6_t *a_c, double q, double w, gss_mat6_t *h_m,
                                double *pos_trace, gss_matfun_work_t *work)
{
    gss_mat6_t as;
    gss_mat6_t eye;
    gss_mat6_t hs;
    double sc[6];
    double rho;
    double mu;
    size_t i;
    size_t j;
    gss_status_t st;
    for (i = 0U; i < 6U; ++i) {
        sc[i] = (i < 3U) ? 1.0 : (1.0 / w); /* S = diag(1, 1, 1, 1/w, 1/w, 1/w) */
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            as.m[i][j] = sc[i] * a_c->m[i][j] / sc[j]; /* S A_C S^-1 */
        }
    }
    gss_mat6_identity(&eye);
    /* In scaled coordinates the disturbance is S B f = B f / w: ||P~ S B|| = ||P~ B|| / w. */
    st = gss_lyap_limit(&as, &eye, q / w, 1, &hs, &rho, &mu, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            h_m->m[i][j] = hs.m[i][j] / (sc[i] * sc[j]); /* S^-1 H~ S^-T */
        }
    }
    *pos_trace = h_m->m[0][0] + h_m->m[1][1] + h_m->m[2][2];
    return GSS_OK;
}

gss_status_t gss_lyap_limit_improved(const gss_mat6_t *a_c, double q_kmps2, gss_mat6_t *h_m,
                                     double *rate_weight_out, gss_matfun_work_t *work)
{
    static const double coarse_ratio = 1.333521432163324; /* 10^(1/8) */
    static const double fine_ratio = 1.036632928437698;   /* 10^(1/64) */
    gss_mat6_t h;
    double best_w = 0.0;
    double best = 0.0;
    double w = 1e-7;
    double w_fine;
    int k;
    gss_status_t st;
    int found = 0;
    if ((a_c == NULL) || (h_m == NULL) || (work == NULL)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (k = 0; k <= 48; ++k) { /* 1e-7 .. 1e-1 */
        double tr;
        st = lyap_scaled(a_c, q_kmps2, w, &h, &tr, work);
        if ((st == GSS_ECFG_Q) || (st == GSS_EBADARG)) {
            return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
        }
        if ((st == GSS_OK) && (!found || (tr < best))) {
            best = tr;
            best_w = w;
            *h_m = h;
            found = 1;
        }
        w *= coarse_ratio;
    }
    if (!found) {
        return GSS_ENOTPD; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    w_fine = best_w / coarse_ratio;
    for (k = 0; k <= 16; ++k) { /* +- one coarse step around the best, 1/64 decade */
        double tr;
        st = lyap_scaled(a_c, q_kmps2, w_fine, &h, &tr, work);
        if ((st == GSS_OK) && (tr < best)) {
            best = tr;
            best_w = w_fine;
            *h_m = h;
        }
        w_fine *= fine_ratio;
    }
    if (rate_weight_out != NULL) {
        *rate_weight_out = best_w;
    }
    return GSS_OK;
}
