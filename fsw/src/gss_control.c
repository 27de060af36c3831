/* Decomposition control law and closed loops; see gss_control.h. */
#include "gss_control.h"

#include "gss_param_check.h"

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

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_ctrl_config_validate(const gss_ctrl_config_t *cfg)
{
    gss_status_t st = GSS_OK;
    if (cfg == NULL) {
        return GSS_EBADARG;
    }
    GSS_PARAMS_CTRL(GSS_PARAM_CHECK, cfg) /* each field against its declaration (gss_params.h) */
    return st;
}

/* cppcheck-suppress misra-c2012-8.7 ; D2 API used by ground tools and tests */
gss_status_t gss_ctrl_gains(const gss_geo_model_t *model, const double s_per_s[3], double tau_s, double alpha,
                            gss_mat36_t *k)
{
    size_t i;
    size_t j;
    if ((model == NULL) || (s_per_s == NULL) || (k == NULL)) {
        return GSS_EBADARG;
    }
    {
        /* the gains against their declarations (gss_params.h), as gss_ctrl_config_validate */
        gss_status_t st = GSS_OK;
        struct {
            double s_per_s[3];
            double tau_s;
            double alpha;
        } g;
        for (i = 0U; i < 3U; ++i) {
            g.s_per_s[i] = s_per_s[i];
        }
        g.tau_s = tau_s;
        g.alpha = alpha;
        GSS_PARAMS_GAINS(GSS_PARAM_CHECK, &g)
        if (st != GSS_OK) {
            return st;
        }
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

/* Every eigenvalue of A_C in the open left half-plane (eq. 23). @return GSS_OK, GSS_EUNSTABLE or
 * the eigenvalue solver's status. */
static gss_status_t continuous_stable(const gss_mat6_t *a_c, gss_matfun_work_t *work)
{
    gss_matn_t a_cn;
    double re[GSS_MATN_MAX];
    double im[GSS_MATN_MAX];
    size_t i;
    gss_status_t st;
    gss_matn_from_mat6(a_c, &a_cn);
    st = gss_eig(&a_cn, re, im, work);
    for (i = 0U; (i < 6U) && (st == GSS_OK); ++i) {
        if (!(re[i] < 0.0)) {
            st = GSS_EUNSTABLE;
        }
    }
    return st;
}

/* Phi = e^{AT} + Gamma B K; Gamma B = the last three columns of Gamma. */
static void sampled_loop(gss_ctrl_t *ctrl)
{
    size_t i;
    size_t j;
    size_t k;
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
}

gss_status_t gss_ctrl_init(gss_ctrl_t *ctrl, const gss_ctrl_config_t *cfg, gss_matfun_work_t *work)
{
    gss_status_t st;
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
    st = continuous_stable(&ctrl->a_c, work);
    if (st != GSS_OK) {
        return st;
    }
    st = gss_discretize(&ctrl->model.a, cfg->period_s, &ctrl->e_at, &ctrl->int_e_as, work);
    if (st != GSS_OK) {
        return st;
    }
    sampled_loop(ctrl);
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

/* u = ff + K z (ff may be NULL: K z). */
static void feedback(const gss_ctrl_t *ctrl, const gss_vec6_t *z, const gss_vec3_t *ff_kmps2, gss_vec3_t *u)
{
    size_t i;
    size_t j;
    for (i = 0U; i < 3U; ++i) {
        double sum = 0.0;
        for (j = 0U; j < 6U; ++j) {
            sum += ctrl->k.m[i][j] * z->v[j];
        }
        u->v[i] = (ff_kmps2 != NULL) ? (ff_kmps2->v[i] + sum) : sum;
    }
}

gss_status_t gss_ctrl_command_ff(const gss_ctrl_t *ctrl, const gss_vec6_t *z, const gss_vec3_t *ff_kmps2,
                                 gss_vec3_t *accel_cmd_kmps2, int *saturated)
{
    gss_vec3_t u;
    double norm;
    size_t i;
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
    feedback(ctrl, z, ff_kmps2, &u);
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
