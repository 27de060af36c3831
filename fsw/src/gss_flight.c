/* The flight step; see gss_flight.h. */
#include "gss_flight.h"

#include <float.h>

#include "gss_control.h"
#include "gss_ellipsoid.h"
#include "gss_sk.h"

/* Fix propagation: Taylor terms of phi1 until the remainder is below this (scaled norm) ... */
#define GSS_AGE_REMAINDER_TOL 1e-20
/* ... with at most this many terms (an age with a larger scaled norm is rejected at init). */
#define GSS_AGE_MAX_TERMS 30U
/* ... and this marks a configuration that would need more (GSS_AGE_MAX_TERMS + 1). */
#define GSS_AGE_TERMS_REJECTED 31U
/* Reach of one period: fixed-point iterations, and the margin of the accepted post-fixed point. */
#define GSS_REACH_ITERATIONS 64U
#define GSS_REACH_MARGIN 1.001
/* A cycle spacing within this many ulps of whole periods is rounding, not slack. */
#define GSS_TIME_ROUNDING_ULPS 64.0
/* Box keeping: a bound on the gradient of the perturbations the onboard model predicts (J2
 * 4 (3/2) J2 mu R^2 / r^5 = 7.9e-13, the Moon's and the Sun's tides 2 mu_b / d^3 = 1.7e-13 and
 * 0.8e-13, the tesserals and SRP far below), 1/s^2, with a margin of 2.5. */
#define GSS_PERT_GRADIENT_PS2 3e-12
/* The reference may be this many times the allocated box from r_S (its start transient) plus
 * the radial excursion, km, before the bound stops being guaranteed. */
#define GSS_REF_REACH_BOXES 2.0
#define GSS_REF_REACH_RADIAL_KM 10.0

void gss_flight_config_default(gss_flight_config_t *cfg)
{
    if (cfg != NULL) {
        gss_ctrl_config_default(&cfg->ctrl);
        gss_bound_config_default(&cfg->bound);
        cfg->q_kmps2 = GSS_DEFAULT_Q_KMPS2;
        cfg->nav_pos_err_km = 1e-3;
        cfg->nav_vel_err_kmps = 1e-6;
        cfg->max_dev_pos_km = 50.0;
        cfg->max_dev_vel_kmps = 0.1;
        cfg->max_fix_age_s = cfg->ctrl.period_s;
        cfg->max_propagated_cycles = 10U;
        cfg->safe_exit_good_cycles = 3U;
        gss_sk_config_default(&cfg->sk, 2451545.0, 0.0);
    }
}

static double block_frobenius(const gss_mat36_t *k, size_t col0)
{
    double sum = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        for (j = col0; j < (col0 + 3U); ++j) {
            sum += k->m[i][j] * k->m[i][j];
        }
    }
    return gss_sqrt(sum);
}

/* Sound bound on the linearization error of the point-mass gravity for |X| <= x_max: the
 * Taylor remainder is at most (1/2) sup ||D^2 g|| |X|^2 with ||D^2 g|| <= 6 mu / rho^4 (the
 * third derivative of mu / rho), rho >= r_S - x_max. The rotation terms of eq. (5) are linear. */
static double linearization_bound(double mu_km3ps2, double r_s_km, double x_max_km)
{
    const double rho_min = r_s_km - x_max_km;
    const double rho2 = rho_min * rho_min;
    return (3.0 * mu_km3ps2 * x_max_km * x_max_km) / (rho2 * rho2);
}

/* The same for the error E about a reference within R = ref_reach of r_S (box law): the true
 * acceleration minus the reference's, g(r_ref + E) - g(r_ref) - J(r_S) E, is at most
 * ||J(r_ref) - J(r_S)|| |E| + 3 mu |E|^2 / rho^4 with ||J(r_ref) - J(r_S)|| <= 6 mu R / rho^4
 * (the same third-derivative bound), rho >= r_S - R - x_max; the perturbations the model adds
 * differ between r_ref + E and r_ref by at most GSS_PERT_GRADIENT_PS2 |E|. */
static double lin_bound(const gss_flight_t *f, double x_max_km)
{
    const double mu = f->ctrl.model.mu_km3ps2;
    const double r_s = f->ctrl.model.r_s_km;
    if (f->cfg.sk.law != GSS_LAW_BOX) {
        return linearization_bound(mu, r_s, x_max_km);
    }
    {
        const double reach = f->ref_reach_km;
        const double rho_min = r_s - reach - x_max_km;
        const double rho4 = (rho_min * rho_min) * (rho_min * rho_min);
        return ((((6.0 * mu * reach) / rho4) + GSS_PERT_GRADIENT_PS2) * x_max_km) +
               ((3.0 * mu * x_max_km * x_max_km) / rho4);
    }
}

/* sqrt(tr K H K^T) >= max |K (Z - Z^)| over the ellipsoid E(Z^, H): the command error of
 * flying K Z^ instead of K Z (Frobenius, so an upper bound of the spectral norm). */
static double gain_spread(const gss_mat36_t *k, const gss_mat6_t *h)
{
    double sum = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        gss_vec6_t row;
        for (j = 0U; j < 6U; ++j) {
            row.v[j] = k->m[i][j];
        }
        sum += gss_sym6_quad(h, &row);
    }
    return gss_sqrt((sum > 0.0) ? sum : 0.0);
}

/* Frobenius norm of a 3x3 matrix (bounds its spectral norm). */
static double mat3_frobenius(const gss_mat3_t *a)
{
    double sum = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 3U; ++j) {
            sum += a->m[i][j] * a->m[i][j];
        }
    }
    return gss_sqrt(sum);
}

/* One period's reach from inside the region (|X| <= X0 = max_dev_pos + nav_pos_err,
 * |V| <= V0 = max_dev_vel + nav_vel_err, either at a fix or for every state of a bound that lies
 * inside the region). With |dV/dt| <= a = ||A~|| X* + ||A_|| V* + u_b + q + q_lin(X*) while
 * |X| <= X*, |V| <= V* (eq. 5 about r_S: the remainder of the gravity is q_lin), over s <= T:
 *   |V(s)| <= V0 + T a,   |X(s)| <= X0 + T V0 + T^2 a / 2.
 * A point (X*, V*) mapped strictly inside itself bounds the whole period (first-exit argument):
 * iterate from (X0, V0), add a 0.1 % margin, and check. q_lin is then taken at X*. */
/* One application of the reach map (x, v) -> (X0 + T V0 + T^2 a / 2, V0 + T a). */
static void reach_map(const gss_flight_t *f, double x, double v, double *x_next, double *v_next)
{
    const double t = f->cfg.ctrl.period_s;
    const double x0 = f->cfg.max_dev_pos_km + f->cfg.nav_pos_err_km;
    const double v0 = f->cfg.max_dev_vel_kmps + f->cfg.nav_vel_err_kmps;
    const double acc = (mat3_frobenius(&f->ctrl.model.a_tilde) * x) + (mat3_frobenius(&f->ctrl.model.a_under) * v) +
                       f->u_bound_kmps2 + f->cfg.q_kmps2 + lin_bound(f, x);
    *v_next = v0 + (t * acc);
    *x_next = x0 + (t * v0) + (0.5 * t * t * acc);
}

static gss_status_t reach_region(gss_flight_t *f)
{
    const double r_s = f->ctrl.model.r_s_km;
    const double k_bound = (block_frobenius(&f->ctrl.k, 0U) * f->cfg.max_dev_pos_km) +
                           (block_frobenius(&f->ctrl.k, 3U) * f->cfg.max_dev_vel_kmps);
    double x = f->cfg.max_dev_pos_km + f->cfg.nav_pos_err_km;
    double v = f->cfg.max_dev_vel_kmps + f->cfg.nav_vel_err_kmps;
    double x_next;
    double v_next;
    unsigned int i;
    f->u_bound_kmps2 = (k_bound < f->cfg.ctrl.umax_kmps2) ? k_bound : f->cfg.ctrl.umax_kmps2;
    for (i = 0U; i < GSS_REACH_ITERATIONS; ++i) {
        if (!(x < (0.5 * r_s))) {
            break;
        }
        reach_map(f, x, v, &x, &v);
    }
    x *= GSS_REACH_MARGIN;
    v *= GSS_REACH_MARGIN;
    if (!(x < (0.5 * r_s))) {
        return GSS_ECFG_REGION;
    }
    reach_map(f, x, v, &x_next, &v_next);
    if (!(v_next < v) || !(x_next < x)) { /* mapped strictly inside itself */
        return GSS_ECFG_REGION;
    }
    f->x_reach_km = x;
    f->v_reach_kmps = v;
    f->q_lin_kmps2 = lin_bound(f, x);
    return GSS_OK;
}

/* Scaled norms of A: D A D^-1 with velocities in km per 1/eps (D = diag(1, 1, 1, 1/eps, ...)),
 * norm_1 (largest column sum) and norm_inf (largest row sum). */
static void scaled_norms(const gss_geo_model_t *m, double *norm_1, double *norm_inf)
{
    const double w = m->rate_radps;
    double col[6] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
    double row[6] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
    size_t i;
    size_t j;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            double scale = 1.0;
            if ((i >= 3U) && (j < 3U)) {
                scale = 1.0 / w;
            } else if ((i < 3U) && (j >= 3U)) {
                scale = w;
            } else {
                /* same units: unscaled */
            }
            col[j] += gss_fabs(m->a.m[i][j]) * scale;
            row[i] += gss_fabs(m->a.m[i][j]) * scale;
        }
    }
    *norm_1 = 0.0;
    *norm_inf = 0.0;
    for (i = 0U; i < 6U; ++i) {
        *norm_1 = (col[i] > *norm_1) ? col[i] : *norm_1;
        *norm_inf = (row[i] > *norm_inf) ? row[i] : *norm_inf;
    }
}

/* Taylor terms N of phi1(A a) = sum_n (A a)^n / (n+1)! for ages a <= age_max: the remainder
 * is at most theta^(N+1) / (N+2)! e^theta, theta = age_max ||D A D^-1||_1. 0 when ages are not
 * allowed; GSS_AGE_TERMS_REJECTED when the series needs too many terms. */
static unsigned int age_series_terms(const gss_geo_model_t *m, double age_max)
{
    double norm_1;
    double norm_inf;
    double theta;
    double term;
    unsigned int n;
    scaled_norms(m, &norm_1, &norm_inf);
    theta = age_max * norm_1;
    if (!(theta > 0.0)) {
        return 0U;
    }
    if (!(theta < 1.0)) {
        return GSS_AGE_TERMS_REJECTED;
    }
    term = theta / 2.0; /* theta^(N+1) / (N+2)! at N = 0 */
    for (n = 0U; n < GSS_AGE_MAX_TERMS; ++n) {
        if ((term * 2.72) <= GSS_AGE_REMAINDER_TOL) { /* e^theta < 2.72 for theta < 1 */
            break;
        }
        const unsigned int next = n + 3U;
        term *= theta / (double)next;
    }
    if (n < GSS_AGE_MAX_TERMS) {
        n += 1U; /* terms used */
    } else {
        n = GSS_AGE_TERMS_REJECTED;
    }
    return n;
}

/* The command error an aged fix adds, for any age a <= age_max, as an acceleration bound (it
 * joins q_eff). The fix brought to the cycle (propagate_fix) is z^ = e^{Aa} (Z_f + e) + held
 * command, the truth Z = e^{Aa} Z_f + held command + w, so z^ - Z = e^{Aa} e - w and
 *   |K (z^ - Z)| <= |K e| (already in q_eff) + |K (e^{Aa} - I) e| + |K w|.
 * With the scaling D of scaled_norms, K (e^{Aa} - I) e = (K D^-1)(e^{D A D^-1 a} - I)(D e), and
 * ||e^X - I||_2 <= e^||X||_2 - 1 <= theta / (1 - theta), theta = a sqrt(norm_1 norm_inf) >=
 * a ||D A D^-1||_2 (theta < 1). w is the effect of |f| <= q + q_lin over the age: in
 * E(q_phys^2 a G_a), G_a <= G_T (a <= T), so |K w| <= q_phys sqrt(a tr(K G_T K^T)). Both terms
 * grow with a: evaluated at age_max. */
static gss_status_t age_bound(gss_flight_t *f, double age_max, gss_matfun_work_t *work, double *out)
{
    const gss_geo_model_t *m = &f->ctrl.model;
    const double w = m->rate_radps;
    const double q_phys = f->cfg.q_kmps2 + f->q_lin_kmps2;
    gss_mat6_t bbt;
    gss_mat6_t g_t;
    gss_mat36_t k_scaled;
    double norm_1;
    double norm_inf;
    double theta;
    double de;
    size_t i;
    size_t j;
    gss_status_t st;
    *out = 0.0;
    if (!(age_max > 0.0)) {
        return GSS_OK;
    }
    scaled_norms(m, &norm_1, &norm_inf);
    theta = age_max * gss_sqrt(norm_1 * norm_inf);
    if (!(theta < 1.0)) {
        return GSS_ECFG_FIX_AGE;
    }
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            k_scaled.m[i][j] = f->ctrl.k.m[i][j] * ((j < 3U) ? 1.0 : w);
        }
    }
    de = gss_sqrt((f->cfg.nav_pos_err_km * f->cfg.nav_pos_err_km) +
                  ((f->cfg.nav_vel_err_kmps / w) * (f->cfg.nav_vel_err_kmps / w)));
    gss_mat6_zero(&bbt);
    for (i = 3U; i < 6U; ++i) {
        bbt.m[i][i] = 1.0;
    }
    st = gss_gramian(&m->a, &bbt, f->cfg.ctrl.period_s, &g_t, work);
    if (st != GSS_OK) {
        return st;
    }
    *out = (gss_sqrt((block_frobenius(&k_scaled, 0U) * block_frobenius(&k_scaled, 0U)) +
                     (block_frobenius(&k_scaled, 3U) * block_frobenius(&k_scaled, 3U))) *
            (theta / (1.0 - theta)) * de) +
           (q_phys * gss_sqrt(age_max) * gain_spread(&f->ctrl.k, &g_t));
    return GSS_OK;
}

/* v = phi1(A a) g by Horner: v <- g + a / (n + 1) A v for n = N .. 1. */
static void phi1_apply(const gss_mat6_t *a_mat, double age, unsigned int terms, const gss_vec6_t *g, gss_vec6_t *v)
{
    unsigned int i;
    size_t k;
    *v = *g;
    for (i = 0U; i < terms; ++i) {
        const unsigned int np1 = (terms - i) + 1U; /* n + 1 for n = N .. 1 */
        gss_vec6_t av;
        gss_mat6_mul_vec(a_mat, v, &av);
        for (k = 0U; k < 6U; ++k) {
            v->v[k] = g->v[k] + ((age / (double)np1) * av.v[k]);
        }
    }
}

/* The state a fix z (taken `age` ago) has reached now under the held command u, without the
 * disturbance: e^{A a} z + int_0^a e^{As} ds B u = z + a phi1(A a) (A z + B u). */
static void propagate_fix(const gss_flight_t *f, double age, const gss_vec3_t *u, gss_vec6_t *z)
{
    gss_vec6_t g;
    gss_vec6_t v;
    size_t k;
    gss_mat6_mul_vec(&f->ctrl.model.a, z, &g);
    for (k = 0U; k < 3U; ++k) {
        g.v[k + 3U] += u->v[k];
    }
    phi1_apply(&f->ctrl.model.a, age, f->age_terms, &g, &v);
    for (k = 0U; k < 6U; ++k) {
        z->v[k] += age * v.v[k];
    }
}

/* h <- e^{Aa} h e^{Aa}^T for a diagonal h: sum_j h_jj c_j c_j^T with c_j = e^{Aa} e_j =
 * e_j + a A phi1(A a) e_j, one column at a time (no 6x6 transition on the stack). */
static void move_diagonal_shape(const gss_flight_t *f, double age, gss_mat6_t *h)
{
    double diag[6];
    size_t i;
    size_t j;
    size_t k;
    for (j = 0U; j < 6U; ++j) {
        diag[j] = h->m[j][j];
    }
    gss_mat6_zero(h);
    for (j = 0U; j < 6U; ++j) {
        gss_vec6_t col = { { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 } };
        gss_vec6_t v;
        gss_vec6_t av;
        col.v[j] = 1.0;
        phi1_apply(&f->ctrl.model.a, age, f->age_terms, &col, &v);
        gss_mat6_mul_vec(&f->ctrl.model.a, &v, &av);
        for (i = 0U; i < 6U; ++i) {
            col.v[i] += age * av.v[i];
        }
        for (i = 0U; i < 6U; ++i) {
            for (k = 0U; k < 6U; ++k) {
                h->m[i][k] += diag[j] * col.v[i] * col.v[k];
            }
        }
    }
}

/* The only place the flight code ends a guarantee (the ellipsoid module starts one). */
static void drop_bound(gss_flight_t *f) { f->bound.ready = 0; }

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_flight_config_validate(const gss_flight_config_t *cfg)
{
    gss_status_t st;
    if (cfg == NULL) {
        return GSS_EBADARG;
    }
    st = gss_ctrl_config_validate(&cfg->ctrl);
    if ((st == GSS_OK) && (!gss_isfinite(cfg->q_kmps2) || !(cfg->q_kmps2 > 0.0))) {
        st = GSS_ECFG_Q;
    }
    if ((st == GSS_OK) && (!gss_isfinite(cfg->nav_pos_err_km) || !gss_isfinite(cfg->nav_vel_err_kmps) ||
                           !(cfg->nav_pos_err_km > 0.0) || !(cfg->nav_vel_err_kmps > 0.0))) {
        st = GSS_ECFG_NAV;
    }
    if ((st == GSS_OK) && (!gss_isfinite(cfg->max_dev_pos_km) || !(cfg->max_dev_pos_km > 0.0) ||
                           !gss_isfinite(cfg->max_dev_vel_kmps) || !(cfg->max_dev_vel_kmps > 0.0))) {
        st = GSS_ECFG_REGION;
    }
    if ((st == GSS_OK) && (!gss_isfinite(cfg->max_fix_age_s) || !(cfg->max_fix_age_s >= 0.0) ||
                           !(cfg->max_fix_age_s <= cfg->ctrl.period_s))) {
        st = GSS_ECFG_FIX_AGE;
    }
    if ((st == GSS_OK) &&
        ((cfg->max_propagated_cycles < 1U) || (cfg->max_propagated_cycles > GSS_FLIGHT_MAX_PROPAGATED) ||
         (cfg->safe_exit_good_cycles < 1U))) {
        st = GSS_ECFG_CYCLES;
    }
    if (st == GSS_OK) {
        st = gss_sk_config_validate(&cfg->sk);
    }
    if ((st == GSS_OK) && (cfg->sk.law == GSS_LAW_BOX) && (cfg->max_fix_age_s != 0.0)) {
        st = GSS_ECFG_FIX_AGE; /* the box law takes current fixes only (the header) */
    }
    return st;
}

gss_status_t gss_flight_init(gss_flight_t *f, const gss_flight_config_t *cfg, gss_matfun_work_t *work)
{
    gss_mat6_t eye;
    gss_status_t st;
    size_t k;
    if ((f == NULL) || (cfg == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    f->ready = 0;
    st = gss_flight_config_validate(cfg);
    if (st != GSS_OK) {
        return st;
    }
    f->cfg = *cfg;
    st = gss_ctrl_init(&f->ctrl, &cfg->ctrl, work);
    if (st != GSS_OK) {
        return st;
    }
    if (!(cfg->max_dev_pos_km < (0.5 * f->ctrl.model.r_s_km))) {
        return GSS_ECFG_REGION;
    }
    f->ref_reach_km = 0.0;
    if (cfg->sk.law == GSS_LAW_BOX) {
        st = gss_sk_init(&f->sk, &cfg->sk, cfg->ctrl.lambda_deg, cfg->ctrl.umax_kmps2);
        if (st != GSS_OK) {
            return st;
        }
        f->ref_reach_km = (GSS_REF_REACH_BOXES * f->ctrl.model.r_s_km *
                           ((cfg->sk.box_lon_deg + cfg->sk.box_lat_deg) * (3.14159265358979323846 / 180.0))) +
                          GSS_REF_REACH_RADIAL_KM;
    } else {
        f->sk.ready = 0;
    }
    /* The navigation error enters as the held acceleration K e, the linearization error as
     * its bound over what one period can reach from inside the validity region (see the
     * header). Fix ages need the propagation series. */
    st = reach_region(f);
    if (st != GSS_OK) {
        return st;
    }
    f->age_terms = age_series_terms(&f->ctrl.model, cfg->max_fix_age_s);
    if (f->age_terms == GSS_AGE_TERMS_REJECTED) {
        return GSS_ECFG_FIX_AGE;
    }
    st = age_bound(f, cfg->max_fix_age_s, work, &f->q_age_kmps2);
    if (st != GSS_OK) {
        return st;
    }
    f->q_nav_kmps2 = (block_frobenius(&f->ctrl.k, 0U) * cfg->nav_pos_err_km) +
                     (block_frobenius(&f->ctrl.k, 3U) * cfg->nav_vel_err_kmps);
    /* q_eff summed term by term left to right (not through q_nav: the same sum in another order
     * could differ in the last bit) */
    f->q_eff_kmps2 = cfg->q_kmps2 + (block_frobenius(&f->ctrl.k, 0U) * cfg->nav_pos_err_km) +
                     (block_frobenius(&f->ctrl.k, 3U) * cfg->nav_vel_err_kmps) + f->q_lin_kmps2 + f->q_age_kmps2;
    st = gss_bound_design(&f->design, &f->ctrl, &cfg->bound, f->q_eff_kmps2, work);
    if (st != GSS_OK) {
        return st;
    }
    gss_mat6_identity(&eye);
    st = gss_lyap6(&f->ctrl.a_c, &eye, &f->lyap_p, work);
    if (st != GSS_OK) {
        return st;
    }
    drop_bound(f);
    f->mode = GSS_MODE_SAFE;
    for (k = 0U; k < 3U; ++k) {
        f->last_cmd_kmps2.v[k] = 0.0;
    }
    f->pending_extra_kmps2 = 0.0;
    for (k = 0U; k < 3U; ++k) {
        f->last_plan_kmps2.v[k] = 0.0;
    }
    f->sk.ready = 0;
    f->last_t_s = 0.0;
    f->last_step = -1;
    f->propagated_run = 0U;
    f->good_run = 0U;
    f->steps = 0UL;
    f->saturated_steps = 0UL;
    f->gaps = 0UL;
    f->invalid_fixes = 0UL;
    f->stale_fixes = 0UL;
    f->outside_fixes = 0UL;
    f->time_rejects = 0UL;
    f->propagated_cycles = 0UL;
    f->aged_fixes = 0UL;
    f->timing_restarts = 0UL;
    f->inhibited_cycles = 0UL;
    f->mode_changes = 0UL;
    for (k = 0U; k < GSS_MODE_COUNT; ++k) {
        f->mode_entries[k] = 0UL;
    }
    f->mode_entries[GSS_MODE_SAFE] = 1UL;
    for (k = 0U; k < GSS_STATUS_COUNT; ++k) {
        f->status_counts[k] = 0UL;
    }
    f->ready = 1;
    return GSS_OK;
}

gss_status_t gss_flight_box(const gss_flight_t *f, double box[GSS_BOUND_OUTPUTS], double box_tight[GSS_BOUND_OUTPUTS])
{
    /* The steady state is centred on the station; the geographic box holds for the true
     * geography (gss_bound_widen_geography), as |c| + h after the widening. */
    gss_bound_outputs_t steady;
    gss_status_t st;
    size_t k;
    if ((f == NULL) || (box == NULL) || (box_tight == NULL) || (f->ready != 1)) {
        return GSS_EBADARG;
    }
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        const double quad = gss_sym6_quad(&f->design.limit[f->design.cfg.rule], &f->design.out_dir[k]);
        steady.center[k] = 0.0;
        steady.half_width[k] = gss_sqrt((quad > 0.0) ? quad : 0.0);
        steady.tight_half_width[k] = f->design.tight_support[k];
    }
    st = gss_bound_widen_geography(&f->design, &steady);
    for (k = 0U; (k < GSS_BOUND_OUTPUTS) && (st == GSS_OK); ++k) {
        box[k] = gss_fabs(steady.center[k]) + steady.half_width[k];
        box_tight[k] = gss_fabs(steady.center[k]) + steady.tight_half_width[k];
    }
    return st;
}

/* Zero values (read-only: static storage, no state). */
static const gss_flight_output_t zero_output;

static void clear_output(gss_flight_output_t *out)
{
    *out = zero_output;
    out->mode = GSS_MODE_SAFE;
    out->status = GSS_OK;
}

/* |u - p - K z| (km/s^2): how far a flown command is from the law the bound assumes (p: the
 * box law's plan, which the reference flies too; zero for the paper's law). */
static double command_error(const gss_mat36_t *k, const gss_vec3_t *u, const gss_vec3_t *p, const gss_vec6_t *z)
{
    double sum = 0.0;
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        double kz = p->v[i];
        for (j = 0U; j < 6U; ++j) {
            kz += k->m[i][j] * z->v[j];
        }
        sum += (u->v[i] - kz) * (u->v[i] - kz);
    }
    return gss_sqrt(sum);
}

/* A step difference (> 0) as a double from two 32-bit halves: no 64-bit integer conversion
 * helper (__aeabi_l2d, __floatdidf) is needed on the 32-bit targets. */
static double steps_to_double(long long diff)
{
    const unsigned long long u = (unsigned long long)diff;
    const unsigned long hi = (unsigned long)(u >> 32U);
    const unsigned long lo = (unsigned long)(u & 0xFFFFFFFFULL);
    return ((double)hi * 4294967296.0) + (double)lo;
}

/* A cycle's time: step and time increase by one period per step. 0: rejected (off by more than
 * 1e-3 T); 1: whole periods to rounding; 2: accepted, but off by more than rounding (the
 * guaranteed bound cannot be propagated over a period it does not model: it restarts). */
static int time_check(const gss_flight_t *f, const gss_flight_input_t *in)
{
    int ok = 0;
    if (gss_isfinite(in->t_s) && (in->step >= 0LL) && (in->step > f->last_step)) {
        ok = 1;
    }
    if ((ok != 0) && (f->last_step >= 0LL)) {
        const double period = f->cfg.ctrl.period_s;
        const double elapsed = in->t_s - f->last_t_s;
        const double expected = steps_to_double(in->step - f->last_step) * period;
        const double slack = gss_fabs(elapsed - expected);
        const double rounding =
            GSS_TIME_ROUNDING_ULPS * DBL_EPSILON * (gss_fabs(in->t_s) + gss_fabs(f->last_t_s) + expected);
        if (!(elapsed > 0.0) || !(slack <= (1e-3 * period))) {
            ok = 0;
        } else if (slack > rounding) {
            ok = 2;
        } else {
            /* whole periods */
        }
    }
    return ok;
}

static double vec3_norm_of(const double *x) { return gss_sqrt((x[0] * x[0]) + (x[1] * x[1]) + (x[2] * x[2])); }

/* Classify the fix: GSS_OK (usable, inside the region), GSS_ERANGE (usable, outside),
 * GSS_ENONFINITE (flagged invalid or not finite), GSS_ESTALE (too old, from the future, or taken
 * before the previous cycle: the command held since then is the only one known). A usable fix
 * is brought to the cycle time (propagate_fix) over its age (*age_out); it must be inside the
 * region both when taken and now, and the command held meanwhile within the bound the region's
 * reach assumes. held_since_s: time of the previous accepted cycle (ignored when first). */
static gss_status_t classify_fix(const gss_flight_t *f, const gss_flight_input_t *in, int first, double held_since_s,
                                 gss_vec6_t *z, double *age_out)
{
    gss_status_t st = GSS_ENONFINITE;
    double age = 0.0;
    if (in->valid != 0) {
        st = gss_geo_deviation(&f->ctrl.model, &in->r_km, &in->v_kmps, z);
    }
    if ((st == GSS_OK) && (f->cfg.sk.law == GSS_LAW_BOX)) {
        /* the box law works on the fix's deviation from the reference (one flies: box_advance);
         * a reference beyond its reach of r_S leaves the linearization term: OUTSIDE (the plan
         * alone is flown until it is back) */
        gss_vec3_t d;
        size_t k;
        for (k = 0U; k < 3U; ++k) {
            d.v[k] = f->sk.ref.v[k] - f->ctrl.model.r_station_km.v[k];
            z->v[k] -= d.v[k];
            z->v[k + 3U] -= f->sk.ref.v[k + 3U];
        }
        if (!(gss_vec3_norm(&d) <= f->ref_reach_km)) {
            st = GSS_ERANGE;
        }
    }
    if (st == GSS_OK) {
        age = in->t_s - in->fix_t_s;
        if (!gss_isfinite(in->fix_t_s) || !(age >= 0.0) || (age > f->cfg.max_fix_age_s) ||
            ((first == 0) && (in->fix_t_s < held_since_s))) {
            st = GSS_ESTALE;
        }
    }
    if (st == GSS_OK) {
        if ((vec3_norm_of(&z->v[0]) > f->cfg.max_dev_pos_km) || (vec3_norm_of(&z->v[3]) > f->cfg.max_dev_vel_kmps)) {
            st = GSS_ERANGE;
        } else if (age > 0.0) {
            propagate_fix(f, age, &f->last_cmd_kmps2, z);
            if ((vec3_norm_of(&z->v[0]) > f->cfg.max_dev_pos_km) ||
                (vec3_norm_of(&z->v[3]) > f->cfg.max_dev_vel_kmps) ||
                (gss_vec3_norm(&f->last_cmd_kmps2) > f->u_bound_kmps2)) {
                st = GSS_ERANGE;
            }
        } else {
            /* a fix of this instant */
        }
    } else {
        size_t k;
        for (k = 0U; k < 6U; ++k) {
            z->v[k] = 0.0;
        }
        age = 0.0;
    }
    *age_out = age;
    return st;
}

/* Start the bound from a fix propagated over `age`: Z is in e^{Aa} E_nav (+) E((a/T) Q_d),
 * E_nav the navigation error set (gss_ellipsoid_init_nav's shape) and (a/T) Q_d the disturbance
 * over the age (age_bound). */
static gss_status_t start_bound(gss_flight_t *f, const gss_vec6_t *z, double age)
{
    /* The deviation is r - r_S of two ~r_S vectors: its rounding (a few ulps of r_S) joins the
     * position error, so that a fix at its error bound is inside, not on the rounding's edge. */
    const double e_pos = f->cfg.nav_pos_err_km + (8.0 * DBL_EPSILON * f->ctrl.model.r_s_km);
    const double e_vel = f->cfg.nav_vel_err_kmps * (1.0 + (8.0 * DBL_EPSILON));
    gss_status_t st = gss_ellipsoid_init_nav(&f->bound, &f->design, z, e_pos, e_vel);
    if ((st == GSS_OK) && (age > 0.0)) {
        move_diagonal_shape(f, age, &f->bound.h); /* e^{Aa} E_nav e^{Aa}^T (E_nav is diagonal) */
        st = gss_ellipsoid_init_sum(&f->bound, &f->design, z, &f->bound.h, &f->design.q_d, age / f->cfg.ctrl.period_s);
    }
    return st;
}

/* The whole ellipsoid (hence the true state) inside the validity region: |c_X| + sqrt(tr H_XX)
 * bounds |X| over it (and the same for V). Outside, the linearization term does not cover the
 * coming period. */
static int bound_in_region(const gss_flight_t *f)
{
    const gss_ellipsoid_t *e = &f->bound;
    const double hx = e->h.m[0][0] + e->h.m[1][1] + e->h.m[2][2];
    const double hv = e->h.m[3][3] + e->h.m[4][4] + e->h.m[5][5];
    const double x = vec3_norm_of(&e->center.v[0]) + gss_sqrt((hx > 0.0) ? hx : 0.0);
    const double v = vec3_norm_of(&e->center.v[3]) + gss_sqrt((hv > 0.0) ? hv : 0.0);
    return ((x <= f->cfg.max_dev_pos_km) && (v <= f->cfg.max_dev_vel_kmps)) ? 1 : 0;
}

/* Bring a guaranteed bound from the last cycle to this one: the period after the last cycle
 * (with its pending extra) and each missed period, flown on the held command. Each missed
 * instant's set must lie in the validity region too (the linearization term covers one period
 * from it); *inside = 0 when one does not. Returns the bound-update status; *inflated set when
 * an extra disturbance was absorbed. */
static gss_status_t propagate_bound(gss_flight_t *f, long long missed, int *inflated, int *inside)
{
    gss_status_t st = gss_ellipsoid_predict_extra(&f->bound, &f->design, f->pending_extra_kmps2);
    long long m;
    if (f->pending_extra_kmps2 > 0.0) {
        *inflated = 1;
    }
    *inside = 1;
    for (m = 0LL; (m < missed) && (st == GSS_OK) && (*inside != 0); ++m) {
        if (bound_in_region(f) == 0) {
            *inside = 0;
        } else {
            const double extra = command_error(&f->ctrl.k, &f->last_cmd_kmps2, &f->last_plan_kmps2, &f->bound.center) +
                                 gain_spread(&f->ctrl.k, &f->bound.h);
            st = gss_ellipsoid_predict_extra(&f->bound, &f->design, extra);
            *inflated = 1;
        }
    }
    if ((st == GSS_OK) && (*inside != 0)) {
        *inside = bound_in_region(f);
    }
    return st;
}

static void count_fix(gss_flight_t *f, gss_status_t fix_st)
{
    if (fix_st == GSS_ENONFINITE) {
        ++f->invalid_fixes;
    } else if (fix_st == GSS_ESTALE) {
        ++f->stale_fixes;
    } else if (fix_st == GSS_ERANGE) {
        ++f->outside_fixes;
    } else {
        /* usable and inside the region */
    }
}

/* Mode decision for a cycle whose bound update succeeded. Returns 1 when a command is flown
 * (0: SAFE, zero thrust); *propagated when it uses the propagated centre (then z_cmd holds it). */
static int decide(gss_flight_t *f, gss_status_t fix_st, gss_vec6_t *z_cmd, int *propagated, unsigned int *flags)
{
    int command = 1;
    if (f->mode == GSS_MODE_SAFE) {
        f->good_run = ((fix_st == GSS_OK) || (fix_st == GSS_ERANGE)) ? (f->good_run + 1U) : 0U;
        if (f->good_run < f->cfg.safe_exit_good_cycles) {
            command = 0;
            drop_bound(f);
        }
    } else if ((fix_st == GSS_ENONFINITE) || (fix_st == GSS_ESTALE)) {
        ++f->propagated_run;
        if ((f->bound.ready != 1) || (f->propagated_run > f->cfg.max_propagated_cycles)) {
            command = 0;
            drop_bound(f);
            f->good_run = 0U;
        } else {
            *z_cmd = f->bound.center;
            *propagated = 1;
            ++f->propagated_cycles;
            *flags |= GSS_DEG_PROPAGATED;
        }
    } else {
        /* a usable fix: the caller starts or keeps the bound */
    }
    return command;
}

/* The command for z_cmd, and what the next prediction must absorb: the saturation deficit and,
 * for a propagated command, the spread of K over the bound. */
static gss_status_t fly(gss_flight_t *f, const gss_vec6_t *z_cmd, int propagated, const gss_vec3_t *plan,
                        gss_flight_output_t *out, unsigned int *flags)
{
    /* the box law's plan as a feedforward (the sum is limited to umax, direction kept) */
    const gss_status_t st = gss_ctrl_command_ff(&f->ctrl, z_cmd, (f->cfg.sk.law == GSS_LAW_BOX) ? plan : NULL,
                                                &out->accel_cmd_kmps2, &out->saturated);
    if (st == GSS_OK) {
        if (out->saturated != 0) { /* unsaturated, the command is K z_cmd exactly */
            ++f->saturated_steps;
            *flags |= GSS_DEG_SATURATED;
            f->pending_extra_kmps2 = command_error(&f->ctrl.k, &out->accel_cmd_kmps2, plan, z_cmd);
        }
        if ((propagated != 0) && (f->bound.ready == 1)) {
            f->pending_extra_kmps2 += gain_spread(&f->ctrl.k, &f->bound.h);
        }
    }
    return st;
}

/* Box law: the reference flies the held plan over the elapsed periods (a gap longer than
 * max_propagated_cycles stops it); with none flying, a new one starts at this cycle's fix. */
static void box_advance(gss_flight_t *f, const gss_flight_input_t *in, long long missed)
{
    if ((f->cfg.sk.law == GSS_LAW_BOX) && (f->sk.ready == 1)) {
        if (missed > (long long)f->cfg.max_propagated_cycles) {
            f->sk.ready = 0;
        } else {
            gss_sk_advance(&f->sk, in->t_s, (unsigned long)missed + 1UL);
        }
    }
    if ((f->cfg.sk.law == GSS_LAW_BOX) && (f->sk.ready != 1) && (in->valid != 0) &&
        (gss_all_finite(in->r_km.v, 3U) != 0) && (gss_all_finite(in->v_kmps.v, 3U) != 0)) {
        gss_sk_start(&f->sk, in->t_s, &in->r_km, &in->v_kmps); /* a new reference at this fix */
    }
}

/* Box law: the plan's command over the coming period (zero for the paper's law). Returns 0 when
 * there is no reference to track (a fix outside its reach): no command. */
static int box_plan(gss_flight_t *f, gss_vec3_t *plan)
{
    int command = 1;
    if (f->cfg.sk.law == GSS_LAW_BOX) {
        if (f->sk.ready == 1) {
            gss_sk_plan(&f->sk, f->cfg.ctrl.period_s);
            *plan = f->sk.plan_kmps2;
        } else {
            command = 0;
        }
    }
    return command;
}

/* The guaranteed set's centre as a deviation from r_S: the bound's centre, plus the reference's
 * deviation for the box law (a box-law bound is held only while its reference flies). */
static void box_centre(const gss_flight_t *f, gss_vec6_t *c)
{
    *c = f->bound.center;
    if ((f->cfg.sk.law == GSS_LAW_BOX) && (f->sk.ready == 1)) {
        size_t k;
        for (k = 0U; k < 3U; ++k) {
            c->v[k] += f->sk.ref.v[k] - f->ctrl.model.r_station_km.v[k];
            c->v[k + 3U] += f->sk.ref.v[k + 3U];
        }
    }
}

static void set_mode(gss_flight_t *f, gss_mode_t mode)
{
    if (mode != f->mode) {
        ++f->mode_changes;
        ++f->mode_entries[(size_t)mode];
        f->mode = mode;
    }
}

gss_status_t gss_flight_step(gss_flight_t *f, const gss_flight_input_t *in, gss_flight_output_t *out)
{
    static const gss_vec3_t zero_vec3 = { { 0.0, 0.0, 0.0 } };
    gss_vec6_t z;
    gss_vec6_t z_cmd;
    gss_vec3_t plan;
    gss_status_t fix_st;
    gss_status_t st = GSS_OK;
    unsigned int flags = 0U;
    int inflated = 0;
    int command = 1;
    int propagated = 0;
    int timing;
    double fix_age_s = 0.0;
    long long missed;
    if (out == NULL) {
        return GSS_EBADARG;
    }
    clear_output(out);
    if ((f == NULL) || (in == NULL) || (f->ready != 1)) {
        out->status = GSS_EBADARG;
        return out->status;
    }
    timing = time_check(f, in);
    if (timing == 0) {
        /* Nothing changes: the actuator keeps the last command. */
        ++f->time_rejects;
        ++f->status_counts[GSS_ETIME];
        out->accel_cmd_kmps2 = f->last_cmd_kmps2;
        out->mode = f->mode;
        out->status = GSS_ETIME;
        return out->status;
    }
    missed = (f->last_step >= 0LL) ? (in->step - f->last_step - 1LL) : 0LL;
    box_advance(f, in, missed);
    fix_st = classify_fix(f, in, (f->last_step < 0LL) ? 1 : 0, f->last_t_s, &z, &fix_age_s);
    f->last_step = in->step;
    f->last_t_s = in->t_s;
    ++f->steps;
    count_fix(f, fix_st);
    if ((fix_st == GSS_OK) && (fix_age_s > 0.0)) {
        ++f->aged_fixes;
    }

    /* 1. The bound, if guaranteed, is brought to this cycle over the elapsed periods; a gap
     * longer than max_propagated_cycles drops it (it restarts from a fix). */
    if (missed > 0LL) {
        f->gaps += (unsigned long)missed;
    }
    if (f->bound.ready == 1) {
        if (missed > (long long)f->cfg.max_propagated_cycles) {
            drop_bound(f);
        } else if (timing == 2) {
            drop_bound(f); /* restarts from this cycle's fix, if it has one */
            ++f->timing_restarts;
        } else {
            int inside = 1;
            st = propagate_bound(f, missed, &inflated, &inside);
            if ((st == GSS_OK) && (inside == 0)) {
                drop_bound(f); /* the coming period is not covered: restarts from a fix */
                flags |= GSS_DEG_OUTSIDE;
            }
        }
    }

    /* 2. The mode and the deviation the command uses. */
    z_cmd = z;
    if (st != GSS_OK) {
        /* A numerical fault of the bound update: SAFE. */
        drop_bound(f);
        f->good_run = 0U;
        command = 0;
        set_mode(f, GSS_MODE_SAFE);
    } else if (in->thrust_inhibited != 0) {
        /* The command will not be flown: the law the bound assumes is not flying. */
        ++f->inhibited_cycles;
        drop_bound(f);
        f->good_run = 0U;
        command = 0;
    } else {
        command = decide(f, fix_st, &z_cmd, &propagated, &flags);
    }
    if ((command != 0) && (propagated == 0)) {
        f->propagated_run = 0U;
        if (fix_st == GSS_ERANGE) {
            drop_bound(f); /* not guaranteed outside the region; restarts back inside */
            flags |= GSS_DEG_OUTSIDE;
        } else if (f->bound.ready != 1) {
            st = start_bound(f, &z, fix_age_s);
            inflated = 0;
            flags &= ~GSS_DEG_OUTSIDE;
            if ((st == GSS_OK) && (bound_in_region(f) == 0)) {
                drop_bound(f); /* a fix at the region's edge with its error set */
                flags |= GSS_DEG_OUTSIDE;
            }
        } else {
            /* the propagated bound continues */
        }
    }
    if (inflated != 0) {
        flags |= GSS_DEG_INFLATED;
    }

    /* 3. The command, and what the next prediction must absorb. */
    f->pending_extra_kmps2 = 0.0;
    plan = zero_vec3;
    if ((command != 0) && (st == GSS_OK)) {
        command = box_plan(f, &plan);
    }
    if ((command != 0) && (st == GSS_OK)) {
        st = fly(f, &z_cmd, propagated, &plan, out, &flags);
    }
    if ((command == 0) || (st != GSS_OK)) {
        out->accel_cmd_kmps2 = zero_vec3;
        out->saturated = 0;
        flags = 0U;
        if (st != GSS_OK) {
            drop_bound(f);
            f->good_run = 0U;
        }
        set_mode(f, GSS_MODE_SAFE);
        plan = zero_vec3;
        f->sk.ready = 0; /* the plan is not flown: the reference stops (restarts with its plan zero) */
    } else {
        set_mode(f, (flags != 0U) ? GSS_MODE_DEGRADED : GSS_MODE_NOMINAL);
    }
    f->last_cmd_kmps2 = out->accel_cmd_kmps2;
    f->last_plan_kmps2 = plan;

    /* 4. Outputs: the guaranteed set E(center_z, H), for the box law about the reference. */
    box_centre(f, &out->center_z);
    if (f->bound.ready == 1) {
        const gss_status_t ost = gss_ellipsoid_outputs_at(&f->bound, &f->design, &out->center_z, &out->bounds);
        if ((ost == GSS_OK) && ((flags & GSS_DEG_SATURATED) == 0U) && (f->mode != GSS_MODE_SAFE)) {
            out->bound_valid = 1;
        }
    } else {
        out->center_z = zero_output.center_z;
    }
    out->lyapunov_value = gss_sym6_quad(&f->lyap_p, &z_cmd);
    out->mode = f->mode;
    out->degraded = flags;
    if (st == GSS_OK) {
        st = fix_st;
    }
    out->status = st;
    ++f->status_counts[((size_t)st < GSS_STATUS_COUNT) ? (size_t)st : 0U];
    return st;
}
