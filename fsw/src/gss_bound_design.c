/* Init-time bound design; see gss_bound_design.h for the mathematics and each contract. */
#include "gss_bound_design.h"

/* Relative inflation of Q_d at init (covers the Van Loan computation's rounding). */
#define GSS_QD_INFLATE (1.0 + 1e-12)
/* A limit term is negligible below this fraction of the running total ... */
#define GSS_LIMIT_TERM_TOL 1e-17
/* ... and a forward iteration has converged below this relative change ... */
#define GSS_LIMIT_CHANGE_TOL 1e-14
/* ... for this many consecutive steps (guards against a transient dip). */
#define GSS_LIMIT_CONSECUTIVE 64U
/* Largest tail factor accepted: the limit is inflated by 1 / (1 - eps)^2. */
#define GSS_TAIL_EPS_MAX 0.5

void gss_bound_config_default(gss_bound_config_t *cfg)
{
    if (cfg == NULL) {
        return;
    }
    cfg->rule = GSS_BOUND_NORMALIZED;
    cfg->rate_weight_radps = 0.0;
    cfg->vel_weight = GSS_BOUND_DEFAULT_VEL_WEIGHT;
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
 * eps^2 = lambda_max(h^-1/2 Phi^n h Phi^nT h^-1/2) (see gss_bound_design.h). */
static gss_status_t close_tail(const gss_mat6_t *phi, unsigned long n, gss_mat6_t *h, double *eps_out)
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
        return st;
    }
    mat6_power(phi, n, &phi_n);
    gss_sym6_congruence(&phi_n, h, &g);
    whiten(&l, &g, &x);
    st = gss_sym6_eig(&x, w, NULL);
    if (st != GSS_OK) {
        return st;
    }
    eps = gss_sqrt((w[5] > 0.0) ? w[5] : 0.0);
    if (!gss_isfinite(eps) || (eps >= GSS_TAIL_EPS_MAX)) {
        return GSS_ENOCONV;
    }
    scale = 1.0 / ((1.0 - eps) * (1.0 - eps));
    gss_sym6_combine(scale, h, 0.0, h, h);
    *eps_out = eps;
    return GSS_OK;
}

/* Turn sum_j D_j / s_j (in shape) into the sound limit: scale by sigma = sum_j s_j, then
 * close the tail after n terms. Returns the tail factor eps. */
static gss_status_t finish_sum(gss_bound_design_t *d, unsigned long n, double sigma, gss_mat6_t *shape, double *eps)
{
    gss_status_t st;
    gss_sym6_combine(sigma, shape, 0.0, shape, shape);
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
static gss_status_t accumulate(const gss_bound_design_t *d, size_t count, const gss_vec6_t *dirs, const double *w,
                               gss_mat6_t *shapes, double *sigma, unsigned long *steps)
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
            const double t = (dirs != NULL) ? gss_sym6_quad(&dj, &dirs[k]) : gss_sym6_weighted_trace(w, &dj);
            const double s = gss_sqrt((t > 0.0) ? t : 0.0);
            if (s > 0.0) {
                sigma[k] += s;
                gss_sym6_combine(1.0, &shapes[k], 1.0 / s, &dj, &shapes[k]);
            }
            if (s > (GSS_LIMIT_TERM_TOL * sigma[k])) {
                negligible = 0;
            }
        }
        quiet = calm_count(quiet, negligible);
        if (quiet >= GSS_LIMIT_CONSECUTIVE) {
            *steps = j + 1UL;
            return GSS_OK;
        }
        gss_sym6_congruence(&d->phi, &dj, &dj);
        if (!gss_mat6_all_finite(&dj)) {
            return GSS_ENONFINITE;
        }
    }
    return GSS_ENOCONV;
}

/* Direction-tight family: one limit S_l per output (exact along l up to Cauchy-Schwarz). */
static gss_status_t tight_pass(gss_bound_design_t *d)
{
    double sigma[GSS_BOUND_OUTPUTS];
    size_t k;
    gss_status_t st = accumulate(d, GSS_BOUND_OUTPUTS, d->out_dir, NULL, d->tight_limit, sigma, &d->tight_steps);
    for (k = 0U; (k < GSS_BOUND_OUTPUTS) && (st == GSS_OK); ++k) {
        double eps;
        st = finish_sum(d, d->tight_steps, sigma[k], &d->tight_limit[k], &eps);
        d->tight_support[k] = sigma[k] / (1.0 - eps);
    }
    return st;
}

/* Accumulation-form limit with s_j = sqrt(sum_i w_i (D_j)_ii). */
static gss_status_t accumulate_limit(gss_bound_design_t *d, const double w[6], gss_mat6_t *limit, unsigned long *steps)
{
    double sigma;
    double eps;
    gss_status_t st = accumulate(d, 1U, NULL, w, limit, &sigma, steps);
    return (st == GSS_OK) ? finish_sum(d, *steps, sigma, limit, &eps) : st;
}

/* Forward-rule limit: iterate H+ = (1+p) Phi H Phi^T + (1+1/p) Q_d from H = Q_d (which
 * bounds S_1; after K steps H bounds S_{K+1}) with p = sqrt(tr_w Q_d / tr_w Phi H Phi^T). */
static gss_status_t forward_limit(gss_bound_design_t *d, const double w[6], gss_mat6_t *limit, unsigned long *steps)
{
    gss_mat6_t h;
    gss_mat6_t f;
    const double tq = gss_sym6_weighted_trace(w, &d->q_d);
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
        p = gss_sqrt(tq / gss_sym6_weighted_trace(w, &f));
        if (!gss_isfinite(p) || !(p > 0.0)) {
            return GSS_ENONFINITE;
        }
        gss_sym6_combine(1.0 + p, &f, 1.0 + (1.0 / p), &d->q_d, &f);
        for (i = 0U; i < 6U; ++i) {
            for (j = 0U; j < 6U; ++j) {
                const double rel = gss_fabs(f.m[i][j] - h.m[i][j]) / gss_sqrt(f.m[i][i] * f.m[j][j]);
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
        return GSS_ENOCONV;
    }
    *steps = k + 1UL;
    *limit = h;
    st = close_tail(&d->phi, *steps + 1UL, limit, &eps);
    if ((st == GSS_OK) && (eps > d->tail_eps_max)) {
        d->tail_eps_max = eps;
    }
    return st;
}

gss_status_t gss_bound_design(gss_bound_design_t *d, const gss_ctrl_t *ctrl, const gss_bound_config_t *cfg,
                              double q_kmps2, gss_matfun_work_t *work)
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
        return GSS_EBADARG;
    }
    {
        const gss_bound_design_t zero = { 0 };
        *d = zero;
    }
    q = q_kmps2;
    if (!gss_isfinite(q) || !(q > 0.0)) {
        return GSS_ECFG_Q;
    }
    if (!gss_isfinite(cfg->vel_weight) || !(cfg->vel_weight > 0.0) || !gss_isfinite(cfg->rate_weight_radps)) {
        return GSS_ENONFINITE;
    }
    d->cfg = *cfg;
    d->q_eff_kmps2 = q;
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
        return st;
    }
    gss_sym6_combine(q * q * d->period_s * GSS_QD_INFLATE, &g, 0.0, &g, &d->q_d);
    st = gss_chol6(&d->q_d, &l);
    if (st != GSS_OK) {
        return st;
    }

    /* Output directions: coordinates, then the linearized geographic errors. */
    st = gss_sincos_deg(ctrl->model.lambda_deg, &s_lam, &c_lam);
    if (st != GSS_OK) {
        return st;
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
        return st;
    }
    for (i = 0U; i < 6U; ++i) {
        const double h = d->tight_support[i];
        d->weight[GSS_BOUND_NORMALIZED][i] = ((i < 3U) ? 1.0 : cfg->vel_weight) / (h * h);
    }
    st = accumulate_limit(d, d->weight[GSS_BOUND_NORMALIZED], &d->limit[GSS_BOUND_NORMALIZED],
                          &d->limit_steps[GSS_BOUND_NORMALIZED]);
    if (st != GSS_OK) {
        return st;
    }
    st = forward_limit(d, d->weight[GSS_BOUND_PAPER], &d->limit[GSS_BOUND_PAPER], &d->limit_steps[GSS_BOUND_PAPER]);
    if (st != GSS_OK) {
        return st;
    }
    st = forward_limit(d, d->weight[GSS_BOUND_SCALED_TRACE], &d->limit[GSS_BOUND_SCALED_TRACE],
                       &d->limit_steps[GSS_BOUND_SCALED_TRACE]);
    if (st != GSS_OK) {
        return st;
    }
    for (k = 0U; k < (size_t)GSS_BOUND_RULES; ++k) {
        st = gss_chol6(&d->limit[k], &l);
        if (st != GSS_OK) {
            return st;
        }
        /* Constants of the per-step Minkowski parameter, computed once here. */
        d->qd_trace[k] = gss_sym6_weighted_trace(d->weight[k], &d->q_d);
        d->limit_trace[k] = gss_sym6_weighted_trace(d->weight[k], &d->limit[k]);
    }
    d->ready = 1;
    return GSS_OK;
}

gss_status_t gss_bound_select_rule(gss_bound_design_t *d, gss_bound_rule_t rule)
{
    if ((d == NULL) || (d->ready != 1) || ((unsigned int)rule >= (unsigned int)GSS_BOUND_RULES)) {
        return GSS_EBADARG;
    }
    d->cfg.rule = rule;
    return GSS_OK;
}

/* ---- per-step ellipsoid ---- */
