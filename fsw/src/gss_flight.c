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

/* What init derives cheaply from the configuration and the controller, in gss_flight_init and
 * again in gss_flight_design_load (a blob does not carry it): the validity region below r_S / 2,
 * the reference's reach (box law: GSS_REF_REACH_BOXES allocated boxes plus the radial
 * excursion), the one-period reach with the command bound and q_lin (reach_region: the
 * navigation error enters as the held acceleration K e, the linearization error as its bound
 * over what one period can reach from inside the region), the fix-age series' terms. */
static gss_status_t derive_reach(gss_flight_t *f)
{
    gss_status_t st;
    if (!(f->cfg.max_dev_pos_km < (0.5 * f->ctrl.model.r_s_km))) {
        return GSS_ECFG_REGION;
    }
    f->ref_reach_km = 0.0;
    if (f->cfg.sk.law == GSS_LAW_BOX) {
        f->ref_reach_km = (GSS_REF_REACH_BOXES * f->ctrl.model.r_s_km *
                           ((f->cfg.sk.box_lon_deg + f->cfg.sk.box_lat_deg) * (3.14159265358979323846 / 180.0))) +
                          GSS_REF_REACH_RADIAL_KM;
    }
    st = reach_region(f);
    if (st != GSS_OK) {
        return st;
    }
    f->age_terms = age_series_terms(&f->ctrl.model, f->cfg.max_fix_age_s);
    return (f->age_terms == GSS_AGE_TERMS_REJECTED) ? GSS_ECFG_FIX_AGE : GSS_OK;
}

/* q_nav = ||K_x||_F e_pos + ||K_v||_F e_vel and q_eff = q + both terms + q_lin + q_age, summed
 * left to right (not through q_nav: the same sum in another order could differ in the last
 * bit). */
static void derive_q(gss_flight_t *f)
{
    const double pos = block_frobenius(&f->ctrl.k, 0U) * f->cfg.nav_pos_err_km;
    const double vel = block_frobenius(&f->ctrl.k, 3U) * f->cfg.nav_vel_err_kmps;
    f->q_nav_kmps2 = pos + vel;
    f->q_eff_kmps2 = f->cfg.q_kmps2 + pos + vel + f->q_lin_kmps2 + f->q_age_kmps2;
}

/* What init leaves besides the design: SAFE, no bound, no reference, no command, every
 * counter zero, ready (gss_flight_init and gss_flight_design_load end here). */
static void start_safe(gss_flight_t *f)
{
    size_t k;
    drop_bound(f);
    f->mode = GSS_MODE_SAFE;
    for (k = 0U; k < 3U; ++k) {
        f->last_cmd_kmps2.v[k] = 0.0;
    }
    f->pending_extra_kmps2 = 0.0;
    for (k = 0U; k < 3U; ++k) {
        f->last_plan_kmps2.v[k] = 0.0;
    }
    gss_sk_reset(&f->sk);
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
}

/* The box-keeping part of the state under the paper's law: its configuration and zeros (the
 * law never reads it; defined so that the design blob is). */
static void sk_unused(gss_sk_t *sk, const gss_sk_config_t *cfg)
{
    size_t k;
    sk->cfg = *cfg;
    for (k = 0U; k < 3U; ++k) {
        sk->r_station_km[k] = 0.0;
    }
    sk->r_s_km = 0.0;
    sk->lambda_rad = 0.0;
    sk->cos_lambda = 0.0;
    sk->sin_lambda = 0.0;
    sk->lon_accel_radps2 = 0.0;
    sk->plan_umax_kmps2 = 0.0;
    sk->incl_dir[0] = 0.0;
    sk->incl_dir[1] = 0.0;
    sk->incl_cross_centre = 0.0;
    gss_sk_reset(sk);
}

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
    st = derive_reach(f);
    if (st != GSS_OK) {
        return st;
    }
    if (cfg->sk.law == GSS_LAW_BOX) {
        st = gss_sk_init(&f->sk, &cfg->sk, cfg->ctrl.lambda_deg, cfg->ctrl.umax_kmps2);
        if (st != GSS_OK) {
            return st;
        }
    } else {
        sk_unused(&f->sk, &cfg->sk);
    }
    st = age_bound(f, cfg->max_fix_age_s, work, &f->q_age_kmps2);
    if (st != GSS_OK) {
        return st;
    }
    derive_q(f);
    st = gss_bound_design(&f->design, &f->ctrl, &cfg->bound, f->q_eff_kmps2, work);
    if (st != GSS_OK) {
        return st;
    }
    gss_mat6_identity(&eye);
    st = gss_lyap6(&f->ctrl.a_c, &eye, &f->lyap_p, work);
    if (st != GSS_OK) {
        return st;
    }
    start_safe(f);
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

/* ---- the design blob (see gss_flight.h) ---- */

/* Header: magic, format, library version, payload length; the CRC follows the payload. */
#define GSS_DESIGN_HEADER_BYTES 16U
#define GSS_DESIGN_CRC_BYTES 4U
#define GSS_DESIGN_PAYLOAD_BYTES (GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_HEADER_BYTES - GSS_DESIGN_CRC_BYTES)
/* The library version the blob names, GSS_VERSION_NUMBER as an unsigned 32-bit value. */
#define GSS_DESIGN_LIBRARY_VERSION                                                                                     \
    (((uint32_t)GSS_VERSION_MAJOR * 10000U) + ((uint32_t)GSS_VERSION_MINOR * 100U) + (uint32_t)GSS_VERSION_PATCH)

/* CRC-32, a byte at a time: entry n of the table is the CRC register after shifting the byte n
 * through the reflected polynomial 0xEDB88320 (eight steps of the bitwise definition; the unit
 * tests check the result against the bitwise form and the published check value). */
uint32_t gss_crc32(const uint8_t *data, size_t len)
{
    static const uint32_t crc_table[256] = {
        0x00000000U, 0x77073096U, 0xEE0E612CU, 0x990951BAU, 0x076DC419U, 0x706AF48FU, 0xE963A535U, 0x9E6495A3U,
        0x0EDB8832U, 0x79DCB8A4U, 0xE0D5E91EU, 0x97D2D988U, 0x09B64C2BU, 0x7EB17CBDU, 0xE7B82D07U, 0x90BF1D91U,
        0x1DB71064U, 0x6AB020F2U, 0xF3B97148U, 0x84BE41DEU, 0x1ADAD47DU, 0x6DDDE4EBU, 0xF4D4B551U, 0x83D385C7U,
        0x136C9856U, 0x646BA8C0U, 0xFD62F97AU, 0x8A65C9ECU, 0x14015C4FU, 0x63066CD9U, 0xFA0F3D63U, 0x8D080DF5U,
        0x3B6E20C8U, 0x4C69105EU, 0xD56041E4U, 0xA2677172U, 0x3C03E4D1U, 0x4B04D447U, 0xD20D85FDU, 0xA50AB56BU,
        0x35B5A8FAU, 0x42B2986CU, 0xDBBBC9D6U, 0xACBCF940U, 0x32D86CE3U, 0x45DF5C75U, 0xDCD60DCFU, 0xABD13D59U,
        0x26D930ACU, 0x51DE003AU, 0xC8D75180U, 0xBFD06116U, 0x21B4F4B5U, 0x56B3C423U, 0xCFBA9599U, 0xB8BDA50FU,
        0x2802B89EU, 0x5F058808U, 0xC60CD9B2U, 0xB10BE924U, 0x2F6F7C87U, 0x58684C11U, 0xC1611DABU, 0xB6662D3DU,
        0x76DC4190U, 0x01DB7106U, 0x98D220BCU, 0xEFD5102AU, 0x71B18589U, 0x06B6B51FU, 0x9FBFE4A5U, 0xE8B8D433U,
        0x7807C9A2U, 0x0F00F934U, 0x9609A88EU, 0xE10E9818U, 0x7F6A0DBBU, 0x086D3D2DU, 0x91646C97U, 0xE6635C01U,
        0x6B6B51F4U, 0x1C6C6162U, 0x856530D8U, 0xF262004EU, 0x6C0695EDU, 0x1B01A57BU, 0x8208F4C1U, 0xF50FC457U,
        0x65B0D9C6U, 0x12B7E950U, 0x8BBEB8EAU, 0xFCB9887CU, 0x62DD1DDFU, 0x15DA2D49U, 0x8CD37CF3U, 0xFBD44C65U,
        0x4DB26158U, 0x3AB551CEU, 0xA3BC0074U, 0xD4BB30E2U, 0x4ADFA541U, 0x3DD895D7U, 0xA4D1C46DU, 0xD3D6F4FBU,
        0x4369E96AU, 0x346ED9FCU, 0xAD678846U, 0xDA60B8D0U, 0x44042D73U, 0x33031DE5U, 0xAA0A4C5FU, 0xDD0D7CC9U,
        0x5005713CU, 0x270241AAU, 0xBE0B1010U, 0xC90C2086U, 0x5768B525U, 0x206F85B3U, 0xB966D409U, 0xCE61E49FU,
        0x5EDEF90EU, 0x29D9C998U, 0xB0D09822U, 0xC7D7A8B4U, 0x59B33D17U, 0x2EB40D81U, 0xB7BD5C3BU, 0xC0BA6CADU,
        0xEDB88320U, 0x9ABFB3B6U, 0x03B6E20CU, 0x74B1D29AU, 0xEAD54739U, 0x9DD277AFU, 0x04DB2615U, 0x73DC1683U,
        0xE3630B12U, 0x94643B84U, 0x0D6D6A3EU, 0x7A6A5AA8U, 0xE40ECF0BU, 0x9309FF9DU, 0x0A00AE27U, 0x7D079EB1U,
        0xF00F9344U, 0x8708A3D2U, 0x1E01F268U, 0x6906C2FEU, 0xF762575DU, 0x806567CBU, 0x196C3671U, 0x6E6B06E7U,
        0xFED41B76U, 0x89D32BE0U, 0x10DA7A5AU, 0x67DD4ACCU, 0xF9B9DF6FU, 0x8EBEEFF9U, 0x17B7BE43U, 0x60B08ED5U,
        0xD6D6A3E8U, 0xA1D1937EU, 0x38D8C2C4U, 0x4FDFF252U, 0xD1BB67F1U, 0xA6BC5767U, 0x3FB506DDU, 0x48B2364BU,
        0xD80D2BDAU, 0xAF0A1B4CU, 0x36034AF6U, 0x41047A60U, 0xDF60EFC3U, 0xA867DF55U, 0x316E8EEFU, 0x4669BE79U,
        0xCB61B38CU, 0xBC66831AU, 0x256FD2A0U, 0x5268E236U, 0xCC0C7795U, 0xBB0B4703U, 0x220216B9U, 0x5505262FU,
        0xC5BA3BBEU, 0xB2BD0B28U, 0x2BB45A92U, 0x5CB36A04U, 0xC2D7FFA7U, 0xB5D0CF31U, 0x2CD99E8BU, 0x5BDEAE1DU,
        0x9B64C2B0U, 0xEC63F226U, 0x756AA39CU, 0x026D930AU, 0x9C0906A9U, 0xEB0E363FU, 0x72076785U, 0x05005713U,
        0x95BF4A82U, 0xE2B87A14U, 0x7BB12BAEU, 0x0CB61B38U, 0x92D28E9BU, 0xE5D5BE0DU, 0x7CDCEFB7U, 0x0BDBDF21U,
        0x86D3D2D4U, 0xF1D4E242U, 0x68DDB3F8U, 0x1FDA836EU, 0x81BE16CDU, 0xF6B9265BU, 0x6FB077E1U, 0x18B74777U,
        0x88085AE6U, 0xFF0F6A70U, 0x66063BCAU, 0x11010B5CU, 0x8F659EFFU, 0xF862AE69U, 0x616BFFD3U, 0x166CCF45U,
        0xA00AE278U, 0xD70DD2EEU, 0x4E048354U, 0x3903B3C2U, 0xA7672661U, 0xD06016F7U, 0x4969474DU, 0x3E6E77DBU,
        0xAED16A4AU, 0xD9D65ADCU, 0x40DF0B66U, 0x37D83BF0U, 0xA9BCAE53U, 0xDEBB9EC5U, 0x47B2CF7FU, 0x30B5FFE9U,
        0xBDBDF21CU, 0xCABAC28AU, 0x53B39330U, 0x24B4A3A6U, 0xBAD03605U, 0xCDD70693U, 0x54DE5729U, 0x23D967BFU,
        0xB3667A2EU, 0xC4614AB8U, 0x5D681B02U, 0x2A6F2B94U, 0xB40BBE37U, 0xC30C8EA1U, 0x5A05DF1BU, 0x2D02EF8DU
    };
    uint32_t crc = 0xFFFFFFFFU;
    size_t i;
    if (data == NULL) {
        return 0U;
    }
    for (i = 0U; i < len; ++i) {
        crc = (crc >> 8U) ^ crc_table[(crc ^ (uint32_t)data[i]) & 0xFFU];
    }
    return crc ^ 0xFFFFFFFFU;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFU);
    p[1] = (uint8_t)((v >> 8U) & 0xFFU);
    p[2] = (uint8_t)((v >> 16U) & 0xFFU);
    p[3] = (uint8_t)((v >> 24U) & 0xFFU);
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8U) | ((uint32_t)p[2] << 16U) | ((uint32_t)p[3] << 24U);
}

/* One walk over the design's fields both writes (save) and reads (load) it, so the two cannot
 * disagree on the order. Load also checks each value: finite numbers, counts and flags in
 * range (bad = 1 otherwise). */
typedef struct {
    uint8_t *out;      /* save: the payload */
    const uint8_t *in; /* load: the payload */
    size_t pos;
    int bad;
} design_codec_t;

/* A double's IEEE 754 bits (C99 6.5.2.3: reading another member reinterprets the bytes; a
 * memcpy would be a call here, the library being built freestanding). */
/* cppcheck-suppress misra-c2012-19.2 ; D5 a double's bits for the blob, in C99 */
typedef union {
    double x;
    uint64_t bits;
} f64_bits_t;

static void codec_f64(design_codec_t *c, double *x)
{
    /* cppcheck-suppress misra-c2012-19.2 ; D5 (the union above) */
    f64_bits_t u;
    if (c->out != NULL) {
        u.x = *x;
        put_u32(&c->out[c->pos], (uint32_t)(u.bits & 0xFFFFFFFFU));
        put_u32(&c->out[c->pos + 4U], (uint32_t)(u.bits >> 32U));
    } else {
        u.bits = (uint64_t)get_u32(&c->in[c->pos]) | ((uint64_t)get_u32(&c->in[c->pos + 4U]) << 32U);
        *x = u.x;
        if (!gss_isfinite(u.x)) {
            c->bad = 1;
        }
    }
    c->pos += 8U;
}

static void codec_f64n(design_codec_t *c, double *x, size_t n)
{
    size_t i;
    for (i = 0U; i < n; ++i) {
        codec_f64(c, &x[i]);
    }
}

/* A count in [0, max]. */
static void codec_uint(design_codec_t *c, unsigned int *x, unsigned int max)
{
    if (c->out != NULL) {
        put_u32(&c->out[c->pos], (uint32_t)*x);
    } else {
        const uint32_t v = get_u32(&c->in[c->pos]);
        if (v > (uint32_t)max) {
            c->bad = 1;
        } else {
            *x = (unsigned int)v;
        }
    }
    c->pos += 4U;
}

/* The narrow types below go through a u32 (the destination is read only when saving: on load
 * it may be uninitialized). */
static void codec_ulong(design_codec_t *c, unsigned long *x)
{
    unsigned int v = 0U;
    if (c->out != NULL) {
        if (*x <= (unsigned long)GSS_BOUND_MAX_STEPS) {
            v = (unsigned int)*x;
        } else {
            c->bad = 1; /* not a value init leaves */
        }
    }
    codec_uint(c, &v, (unsigned int)GSS_BOUND_MAX_STEPS);
    if (c->out == NULL) {
        *x = (unsigned long)v;
    }
}

/* A flag, 0 or 1. */
static void codec_flag(design_codec_t *c, int *x)
{
    unsigned int v = 0U;
    if ((c->out != NULL) && (*x != 0)) {
        v = 1U;
    }
    codec_uint(c, &v, 1U);
    if (c->out == NULL) {
        *x = 0;
        if (v != 0U) {
            *x = 1;
        }
    }
}

static void codec_mat3(design_codec_t *c, gss_mat3_t *m)
{
    size_t i;
    for (i = 0U; i < 3U; ++i) {
        codec_f64n(c, m->m[i], 3U);
    }
}

static void codec_mat6(design_codec_t *c, gss_mat6_t *m)
{
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        codec_f64n(c, m->m[i], 6U);
    }
}

static void codec_ctrl_config(design_codec_t *c, gss_ctrl_config_t *k)
{
    codec_f64(c, &k->lambda_deg);
    codec_f64n(c, k->s_per_s, 3U);
    codec_f64(c, &k->tau_s);
    codec_f64(c, &k->alpha);
    codec_f64(c, &k->period_s);
    codec_f64(c, &k->umax_kmps2);
}

static void codec_bound_config(design_codec_t *c, gss_bound_config_t *b)
{
    unsigned int rule = 0U;
    if (c->out != NULL) {
        rule = (unsigned int)b->rule;
    }
    codec_uint(c, &rule, (unsigned int)GSS_BOUND_RULES - 1U);
    if (c->out == NULL) {
        if (rule == 0U) {
            b->rule = GSS_BOUND_PAPER;
        } else if (rule == 1U) {
            b->rule = GSS_BOUND_SCALED_TRACE;
        } else {
            b->rule = GSS_BOUND_NORMALIZED;
        }
    }
    codec_f64(c, &b->rate_weight_radps);
    codec_f64(c, &b->vel_weight);
}

static void codec_sk_config(design_codec_t *c, gss_sk_config_t *k)
{
    unsigned int law = 0U;
    gss_orbit_model_t *m = &k->model;
    size_t i;
    if ((c->out != NULL) && (k->law == GSS_LAW_BOX)) {
        law = 1U;
    }
    codec_uint(c, &law, 1U);
    if (c->out == NULL) {
        k->law = (law == 1U) ? GSS_LAW_BOX : GSS_LAW_PAPER;
    }
    codec_f64(c, &m->gm_km3ps2);
    codec_f64(c, &m->radius_km);
    codec_uint(c, &m->degree, GSS_FIELD_MAX_DEGREE);
    for (i = 0U; i <= GSS_FIELD_MAX_DEGREE; ++i) {
        codec_f64n(c, m->c[i], GSS_FIELD_MAX_DEGREE + 1U);
        codec_f64n(c, m->s[i], GSS_FIELD_MAX_DEGREE + 1U);
    }
    codec_f64(c, &m->rate_radps);
    codec_f64(c, &m->theta0_rad);
    codec_f64(c, &m->jd0_tt);
    codec_flag(c, &m->sun);
    codec_flag(c, &m->moon);
    codec_f64(c, &m->srp_k_km3ps2);
    codec_f64(c, &k->box_lon_deg);
    codec_f64(c, &k->box_lat_deg);
    codec_f64(c, &k->plan_fraction);
    codec_f64(c, &k->ecc_radius);
    codec_f64(c, &k->ecc_tolerance);
    codec_f64(c, &k->lon_window_deg);
    codec_f64(c, &k->incl_cycle_days);
    codec_f64(c, &k->incl_max_deg);
    codec_f64(c, &k->lon_accel_radps2);
}

/* Every field gss_flight_init sets before start_safe, in one fixed order, except what
 * derive_reach and derive_q compute from the rest (the load calls them). */
static void codec_design(design_codec_t *c, gss_flight_t *f)
{
    gss_flight_config_t *cfg = &f->cfg;
    gss_ctrl_t *k = &f->ctrl;
    gss_bound_design_t *d = &f->design;
    gss_sk_t *sk = &f->sk;
    size_t i;
    codec_ctrl_config(c, &cfg->ctrl);
    codec_bound_config(c, &cfg->bound);
    codec_f64(c, &cfg->q_kmps2);
    codec_f64(c, &cfg->nav_pos_err_km);
    codec_f64(c, &cfg->nav_vel_err_kmps);
    codec_f64(c, &cfg->max_dev_pos_km);
    codec_f64(c, &cfg->max_dev_vel_kmps);
    codec_f64(c, &cfg->max_fix_age_s);
    codec_uint(c, &cfg->max_propagated_cycles, GSS_FLIGHT_MAX_PROPAGATED);
    codec_uint(c, &cfg->safe_exit_good_cycles, 0xFFFFFFFFU);
    codec_sk_config(c, &cfg->sk);
    /* the controller and its model (gss_ctrl_init; its copy of the configuration is cfg.ctrl's) */
    codec_f64(c, &k->model.mu_km3ps2);
    codec_f64(c, &k->model.rate_radps);
    codec_f64(c, &k->model.r_s_km);
    codec_f64(c, &k->model.lambda_deg);
    codec_f64n(c, k->model.r_station_km.v, 3U);
    codec_mat3(c, &k->model.a_tilde);
    codec_mat3(c, &k->model.a_under);
    codec_mat6(c, &k->model.a);
    for (i = 0U; i < 3U; ++i) {
        codec_f64n(c, k->model.b_t.m[i], 6U);
        codec_f64n(c, k->k.m[i], 6U);
    }
    codec_mat6(c, &k->a_c);
    codec_mat6(c, &k->e_at);
    codec_mat6(c, &k->int_e_as);
    codec_mat6(c, &k->phi);
    codec_f64(c, &k->spectral_radius);
    codec_flag(c, &k->ready);
    /* the bound design (gss_bound_design) */
    codec_bound_config(c, &d->cfg);
    codec_f64(c, &d->q_kmps2);
    codec_f64(c, &d->period_s);
    codec_mat6(c, &d->phi);
    codec_mat6(c, &d->q_d);
    for (i = 0U; i < GSS_BOUND_OUTPUTS; ++i) {
        codec_f64n(c, d->out_dir[i].v, 6U);
        codec_mat6(c, &d->tight_limit[i]);
    }
    codec_f64n(c, d->tight_support, GSS_BOUND_OUTPUTS);
    for (i = 0U; i < (size_t)GSS_BOUND_RULES; ++i) {
        codec_f64n(c, d->weight[i], 6U);
        codec_mat6(c, &d->limit[i]);
        codec_ulong(c, &d->limit_steps[i]);
    }
    codec_f64n(c, d->qd_trace, GSS_BOUND_RULES);
    codec_f64n(c, d->limit_trace, GSS_BOUND_RULES);
    codec_ulong(c, &d->tight_steps);
    codec_f64(c, &d->tail_eps_max);
    codec_f64(c, &d->r_s_km);
    codec_flag(c, &d->ready);
    codec_mat6(c, &f->lyap_p);
    /* the fix-age term of q_eff (a Gramian: the other terms are derived again on load) */
    codec_f64(c, &f->q_age_kmps2);
    /* box keeping (gss_sk_init; sk_unused for the paper's law; its configuration is cfg.sk's) */
    codec_f64n(c, sk->r_station_km, 3U);
    codec_f64(c, &sk->r_s_km);
    codec_f64(c, &sk->lambda_rad);
    codec_f64(c, &sk->cos_lambda);
    codec_f64(c, &sk->sin_lambda);
    codec_f64(c, &sk->lon_accel_radps2);
    codec_f64(c, &sk->plan_umax_kmps2);
    codec_f64n(c, sk->incl_dir, 2U);
    codec_f64(c, &sk->incl_cross_centre);
}

gss_status_t gss_flight_design_export(const gss_flight_t *f, uint8_t *blob, size_t cap, size_t *len)
{
    design_codec_t c = { NULL, NULL, 0U, 0 };
    gss_flight_t *src;
    if ((f == NULL) || (blob == NULL) || (len == NULL) || (f->ready != 1) || (cap < (size_t)GSS_FLIGHT_DESIGN_BYTES)) {
        return GSS_EBADARG;
    }
    /* The save walk only reads the fields: one walk serves both directions, so that the order
     * of the fields cannot differ between export and load. */
    /* cppcheck-suppress misra-c2012-11.8 ; D4 the save walk does not write through src */
    src = (gss_flight_t *)f;
    blob[0] = (uint8_t)'G';
    blob[1] = (uint8_t)'S';
    blob[2] = (uint8_t)'S';
    blob[3] = (uint8_t)'D';
    put_u32(&blob[4], GSS_FLIGHT_DESIGN_FORMAT);
    put_u32(&blob[8], GSS_DESIGN_LIBRARY_VERSION);
    put_u32(&blob[12], GSS_DESIGN_PAYLOAD_BYTES);
    c.out = &blob[GSS_DESIGN_HEADER_BYTES];
    codec_design(&c, src);
    if ((c.pos != GSS_DESIGN_PAYLOAD_BYTES) || (c.bad != 0)) {
        return GSS_EBADARG; /* internal: the walk and GSS_FLIGHT_DESIGN_BYTES disagree (a unit test checks) */
    }
    put_u32(&blob[GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_CRC_BYTES],
            gss_crc32(blob, GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_CRC_BYTES));
    *len = GSS_FLIGHT_DESIGN_BYTES;
    return GSS_OK;
}

/* The design's own invariants, beyond its configuration's ranges: the ready flags, rho(Phi)
 * < 1, the bound design made for this configuration and for the q_eff derived again from it
 * (an edit of q, the navigation errors, the region or the gains changes that q_eff), and the
 * fix-age term present exactly when fix ages are allowed. What the design itself computes (Phi,
 * the limit shapes, P) only the CRC protects. */
static int design_consistent(const gss_flight_t *f)
{
    const gss_bound_config_t *b = &f->cfg.bound;
    int ok = 1;
    if ((f->ctrl.ready != 1) || (f->design.ready != 1) || !(f->ctrl.spectral_radius < 1.0) ||
        !(f->ctrl.spectral_radius >= 0.0) || (f->ctrl.model.lambda_deg != f->cfg.ctrl.lambda_deg) ||
        (f->design.cfg.rule != b->rule) || (f->design.cfg.vel_weight != b->vel_weight) ||
        ((b->rate_weight_radps > 0.0) && (f->design.cfg.rate_weight_radps != b->rate_weight_radps)) ||
        (f->design.period_s != f->cfg.ctrl.period_s) || (f->design.r_s_km != f->ctrl.model.r_s_km) ||
        (f->design.q_kmps2 != f->q_eff_kmps2) || !(f->q_age_kmps2 >= 0.0) ||
        ((f->cfg.max_fix_age_s > 0.0) != (f->q_age_kmps2 > 0.0))) {
        ok = 0;
    }
    return ok;
}

gss_status_t gss_flight_design_load(gss_flight_t *f, const uint8_t *blob, size_t len)
{
    design_codec_t c = { NULL, NULL, 0U, 0 };
    gss_status_t st;
    if (f == NULL) {
        return GSS_EBADARG;
    }
    f->ready = 0;
    if (blob == NULL) {
        return GSS_EBADARG;
    }
    if ((len != (size_t)GSS_FLIGHT_DESIGN_BYTES) || (blob[0] != (uint8_t)'G') || (blob[1] != (uint8_t)'S') ||
        (blob[2] != (uint8_t)'S') || (blob[3] != (uint8_t)'D') || (get_u32(&blob[4]) != GSS_FLIGHT_DESIGN_FORMAT) ||
        (get_u32(&blob[8]) != GSS_DESIGN_LIBRARY_VERSION) || (get_u32(&blob[12]) != GSS_DESIGN_PAYLOAD_BYTES) ||
        (get_u32(&blob[GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_CRC_BYTES]) !=
         gss_crc32(blob, GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_CRC_BYTES))) {
        return GSS_EDESIGN;
    }
    c.in = &blob[GSS_DESIGN_HEADER_BYTES];
    codec_design(&c, f);
    if (c.bad != 0) {
        return GSS_EDESIGN;
    }
    f->ctrl.cfg = f->cfg.ctrl; /* the copies init keeps (gss_ctrl_init, gss_sk_init, sk_unused) */
    f->sk.cfg = f->cfg.sk;
    st = gss_flight_config_validate(&f->cfg);
    if (st == GSS_OK) {
        st = derive_reach(f);
    }
    if (st != GSS_OK) {
        return st;
    }
    derive_q(f);
    if (design_consistent(f) == 0) {
        return GSS_EDESIGN;
    }
    start_safe(f);
    return GSS_OK;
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
