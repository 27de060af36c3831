/* Decomposition control law and closed loops; see gss_control.h. */
#include "gss_control.h"

void gss_ctrl_config_default(gss_ctrl_config_t *cfg)
{
    if (cfg == NULL) {
        return;
    }
    cfg->lambda_deg = 45.0;
    cfg->s_per_s[0] = 5.0e-4;
    cfg->s_per_s[1] = 2.0e-4;
    cfg->s_per_s[2] = 1.5e-4;
    cfg->tau_s = 2.5e3;
    cfg->alpha = 1.0;
    cfg->period_s = GSS_DEFAULT_PERIOD_S;
    cfg->umax_kmps2 = GSS_DEFAULT_UMAX_KMPS2;
}

static gss_status_t validate_law(const double s_per_s[3], double tau_s, double alpha)
{
    size_t i;
    for (i = 0U; i < 3U; ++i) {
        if (!gss_isfinite(s_per_s[i]) || !(s_per_s[i] > 0.0)) {
            return GSS_ECFG_S;
        }
    }
    if (!gss_isfinite(tau_s) || !(tau_s > 0.0)) {
        return GSS_ECFG_TAU;
    }
    if (!gss_isfinite(alpha) || (alpha < GSS_ALPHA_MIN) || (alpha > GSS_ALPHA_MAX)) {
        return GSS_ECFG_ALPHA;
    }
    return GSS_OK;
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_ctrl_config_validate(const gss_ctrl_config_t *cfg)
{
    gss_status_t st;
    if (cfg == NULL) {
        return GSS_EBADARG;
    }
    if (!gss_isfinite(cfg->lambda_deg) || gss_fabs(cfg->lambda_deg) > 180.0) {
        return GSS_ECFG_LAMBDA;
    }
    st = validate_law(cfg->s_per_s, cfg->tau_s, cfg->alpha);
    if (st != GSS_OK) {
        return st;
    }
    if (!gss_isfinite(cfg->period_s) || !(cfg->period_s > 0.0)) {
        return GSS_ECFG_PERIOD;
    }
    if (!gss_isfinite(cfg->umax_kmps2) || !(cfg->umax_kmps2 > 0.0)) {
        return GSS_ECFG_UMAX;
    }
    return GSS_OK;
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_ctrl_gains(const gss_geo_model_t *model, const double s_per_s[3], double tau_s, double alpha,
                            gss_mat36_t *k)
{
    gss_status_t st;
    size_t i;
    size_t j;
    if ((model == NULL) || (s_per_s == NULL) || (k == NULL)) {
        return GSS_EBADARG;
    }
    st = validate_law(s_per_s, tau_s, alpha);
    if (st != GSS_OK) {
        return st;
    }
    /* Eq. (22): K = -[alpha A~ + S/(2 tau), alpha A_ + S + I/(2 tau)]. */
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 3U; ++j) {
            k->m[i][j] = -alpha * model->a_tilde.m[i][j];
            k->m[i][j + 3U] = -alpha * model->a_under.m[i][j];
        }
        k->m[i][i] -= s_per_s[i] / (2.0 * tau_s);
        k->m[i][i + 3U] -= s_per_s[i] + (1.0 / (2.0 * tau_s));
    }
    return GSS_OK;
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
void gss_ctrl_closed_loop(const gss_geo_model_t *model, const gss_mat36_t *k, gss_mat6_t *a_c)
{
    size_t i;
    size_t j;
    *a_c = model->a;
    /* B = [0; I]: B K adds K to the velocity rows. */
    for (i = 0U; i < 3U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            a_c->m[i + 3U][j] += k->m[i][j];
        }
    }
}

gss_status_t gss_ctrl_init(gss_ctrl_t *ctrl, const gss_ctrl_config_t *cfg, gss_matfun_work_t *work)
{
    gss_matn_t a_cn;
    double re[GSS_MATN_MAX];
    double im[GSS_MATN_MAX];
    gss_status_t st;
    size_t i;
    size_t j;
    size_t k;
    if ((ctrl == NULL) || (cfg == NULL) || (work == NULL)) {
        return GSS_EBADARG;
    }
    ctrl->ready = 0;
    st = gss_ctrl_config_validate(cfg);
    if (st != GSS_OK) {
        return st;
    }
    ctrl->cfg = *cfg;
    st = gss_geo_init(&ctrl->model, cfg->lambda_deg, GSS_MU_EARTH_KM3PS2, GSS_EARTH_RATE_RADPS);
    if (st != GSS_OK) {
        return st;
    }
    st = gss_ctrl_gains(&ctrl->model, cfg->s_per_s, cfg->tau_s, cfg->alpha, &ctrl->k);
    if (st != GSS_OK) {
        return st;
    }
    gss_ctrl_closed_loop(&ctrl->model, &ctrl->k, &ctrl->a_c);
    gss_matn_from_mat6(&ctrl->a_c, &a_cn);
    st = gss_eig(&a_cn, re, im, work);
    if (st != GSS_OK) {
        return st;
    }
    for (i = 0U; i < 6U; ++i) {
        if (!(re[i] < 0.0)) {
            return GSS_EUNSTABLE;
        }
    }
    st = gss_discretize(&ctrl->model.a, cfg->period_s, &ctrl->e_at, &ctrl->int_e_as, work);
    if (st != GSS_OK) {
        return st;
    }
    /* Phi = e^{AT} + Gamma B K; Gamma B = the last three columns of Gamma. */
    ctrl->phi = ctrl->e_at;
    for (i = 0U; i < 6U; ++i) {
        for (j = 0U; j < 6U; ++j) {
            double sum = 0.0;
            for (k = 0U; k < 3U; ++k) {
                sum += ctrl->int_e_as.m[i][k + 3U] * ctrl->k.m[k][j];
            }
            ctrl->phi.m[i][j] += sum;
        }
    }
    st = gss_spectral_radius6(&ctrl->phi, &ctrl->spectral_radius, work);
    if (st != GSS_OK) {
        return st;
    }
    if (!(ctrl->spectral_radius < 1.0)) {
        return GSS_EUNSTABLE;
    }
    ctrl->ready = 1;
    return GSS_OK;
}

gss_status_t gss_ctrl_command(const gss_ctrl_t *ctrl, const gss_vec6_t *z, gss_vec3_t *accel_cmd_kmps2, int *saturated)
{
    return gss_ctrl_command_ff(ctrl, z, NULL, accel_cmd_kmps2, saturated);
}

gss_status_t gss_ctrl_command_ff(const gss_ctrl_t *ctrl, const gss_vec6_t *z, const gss_vec3_t *ff_kmps2,
                                 gss_vec3_t *accel_cmd_kmps2, int *saturated)
{
    gss_vec3_t u;
    double norm;
    size_t i;
    size_t j;
    if (accel_cmd_kmps2 != NULL) {
        for (i = 0U; i < 3U; ++i) {
            accel_cmd_kmps2->v[i] = 0.0;
        }
    }
    if (saturated != NULL) {
        *saturated = 0;
    }
    if ((ctrl == NULL) || (z == NULL) || (accel_cmd_kmps2 == NULL) || (saturated == NULL) || (ctrl->ready != 1)) {
        return GSS_EBADARG;
    }
    if (!gss_all_finite(z->v, 6U)) {
        return GSS_ENONFINITE;
    }
    for (i = 0U; i < 3U; ++i) {
        double sum = 0.0;
        for (j = 0U; j < 6U; ++j) {
            sum += ctrl->k.m[i][j] * z->v[j];
        }
        u.v[i] = (ff_kmps2 != NULL) ? (ff_kmps2->v[i] + sum) : sum;
    }
    if (!gss_all_finite(u.v, 3U)) {

        return GSS_ENONFINITE; /* |z| near DBL_MAX overflowed */
    }
    norm = gss_vec3_norm(&u);
    if (norm > ctrl->cfg.umax_kmps2) {
        const double scale = ctrl->cfg.umax_kmps2 / norm;
        for (i = 0U; i < 3U; ++i) {
            u.v[i] *= scale;
        }
        *saturated = 1;
    }
    *accel_cmd_kmps2 = u;
    return GSS_OK;
}
