/* The disturbance budget and the fix-age propagation; see gss_budget.h. */
#include "gss_budget.h"

#include "gss_law.h"
#include "gss_matfun.h"

/* Fix propagation: Taylor terms of phi1 until the remainder is below this (scaled norm) ... */
#define GSS_AGE_REMAINDER_TOL 1e-20
/* ... with at most this many terms (an age with a larger scaled norm is rejected at init). */
#define GSS_AGE_MAX_TERMS 30U
/* ... and this marks a configuration that would need more (GSS_AGE_MAX_TERMS + 1). */
#define GSS_AGE_TERMS_REJECTED 31U
/* Reach of one period: fixed-point iterations, and the margin of the accepted post-fixed point. */
#define GSS_REACH_ITERATIONS 64U
#define GSS_REACH_MARGIN 1.001

double gss_budget_block_frobenius(const gss_mat36_t *k, size_t col0)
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

/* Sound bound on the linearization error for |E| <= x_max about a reference within R =
 * gss_law_ref_reach_km of r_S (R = 0: about r_S itself, the paper's law). The point-mass gravity:
 * the Taylor remainder of g about r_S is at most (1/2) sup ||D^2 g|| |X|^2 with ||D^2 g|| <= 6 mu /
 * rho^4 (the third derivative of mu / rho), rho >= r_S - R - x_max; about a reference, g(r_ref +
 * E) - g(r_ref) - J(r_S) E adds ||J(r_ref) - J(r_S)|| |E| <= 6 mu R / rho^4 |E| (the same
 * third-derivative bound). The perturbations the law's model adds differ between r_ref + E and
 * r_ref by at most G |E| (gss_law_model_gradient_ps2; 0 without a model). The rotation terms of
 * eq. (5) are linear. With R = 0 and G = 0 this is 3 mu x_max^2 / (r_S - x_max)^4 exactly (the
 * first term is +0). */
static double lin_bound(const gss_flight_t *f, double x_max_km)
{
    const double mu = f->ctrl.model.mu_km3ps2;
    const double r_s = f->ctrl.model.r_s_km;
    const double reach = f->ref_reach_km;
    const double rho_min = r_s - reach - x_max_km;
    const double rho4 = (rho_min * rho_min) * (rho_min * rho_min);
    return ((((6.0 * mu * reach) / rho4) + gss_law_model_gradient_ps2(&f->cfg)) * x_max_km) +
           ((3.0 * mu * x_max_km * x_max_km) / rho4);
}

double gss_budget_gain_spread(const gss_mat36_t *k, const gss_mat6_t *h)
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
                       f->u_bound_kmps2 + (f->cfg.q_kmps2 * f->cfg.q_adapt_max) + lin_bound(f, x);
    *v_next = v0 + (t * acc);
    *x_next = x0 + (t * v0) + (0.5 * t * t * acc);
}

static gss_status_t reach_region(gss_flight_t *f)
{
    const double r_s = f->ctrl.model.r_s_km;
    const double k_bound = (gss_budget_block_frobenius(&f->ctrl.k, 0U) * f->cfg.max_dev_pos_km) +
                           (gss_budget_block_frobenius(&f->ctrl.k, 3U) * f->cfg.max_dev_vel_kmps);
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
gss_status_t gss_budget_age_bound(gss_flight_t *f, gss_matfun_work_t *work)
{
    const double age_max = f->cfg.max_fix_age_s;
    double *out = &f->q_age_kmps2;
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
    *out = (gss_sqrt((gss_budget_block_frobenius(&k_scaled, 0U) * gss_budget_block_frobenius(&k_scaled, 0U)) +
                     (gss_budget_block_frobenius(&k_scaled, 3U) * gss_budget_block_frobenius(&k_scaled, 3U))) *
            (theta / (1.0 - theta)) * de) +
           (q_phys * gss_sqrt(age_max) * gss_budget_gain_spread(&f->ctrl.k, &g_t));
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
void gss_budget_propagate_fix(const gss_flight_t *f, double age, const gss_vec3_t *u, gss_vec6_t *z)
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
void gss_budget_move_diagonal_shape(const gss_flight_t *f, double age, gss_mat6_t *h)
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

/* The one-period reach with the command bound and q_lin (reach_region: the navigation error
 * enters as the held acceleration K e, the linearization error as its bound over what one
 * period can reach from inside the region). */
gss_status_t gss_budget_derive_reach(gss_flight_t *f)
{
    gss_status_t st;
    if (!(f->cfg.max_dev_pos_km < (0.5 * f->ctrl.model.r_s_km))) {
        return GSS_ECFG_REGION;
    }
    f->ref_reach_km = gss_law_ref_reach_km(&f->cfg, f->ctrl.model.r_s_km);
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
void gss_budget_derive_q(gss_flight_t *f)
{
    const double pos = gss_budget_block_frobenius(&f->ctrl.k, 0U) * f->cfg.nav_pos_err_km;
    const double vel = gss_budget_block_frobenius(&f->ctrl.k, 3U) * f->cfg.nav_vel_err_kmps;
    f->q_nav_kmps2 = pos + vel;
    f->q_eff_kmps2 = f->cfg.q_kmps2 + pos + vel + f->q_lin_kmps2 + f->q_age_kmps2;
}
