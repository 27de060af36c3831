/* GEO model and linearization; see gss_geo.h. */
#include "gss_geo.h"

/* Cube root of c > 0 (finite): exact scaling by powers of 8 into [1, 8), then Newton's
 * iteration, which converges quadratically from 2 on that interval (<= 7 steps to full
 * precision; 40 is a safe bound). */
static double cube_root(double c_in)
{
    double c = c_in;
    double scale = 1.0;
    double x = 2.0;
    int guard;
    int more = 1;
    for (guard = 0; (guard < 400) && (more != 0); ++guard) {
        if (c >= 8.0) {
            c /= 8.0;
            scale *= 2.0;
        } else {
            more = 0;
        }
    }
    more = 1;
    for (guard = 0; (guard < 400) && (more != 0); ++guard) {
        if (c < 1.0) {
            c *= 8.0;
            scale /= 2.0;
        } else {
            more = 0;
        }
    }
    for (guard = 0; guard < 40; ++guard) {
        const double next = ((2.0 * x) + (c / (x * x))) / 3.0;
        if (next == x) {
            break;
        }
        x = next;
    }
    return x * scale;
}

gss_status_t gss_geo_init(gss_geo_model_t *model, double lambda_deg, double mu_km3ps2, double rate_radps)
{
    double s;
    double c;
    double k;
    size_t i;
    size_t j;
    gss_status_t st;
    if (model == NULL) {
        return GSS_EBADARG;
    }
    {
        const gss_geo_model_t zero = { 0 };
        *model = zero;
    }
    if (!gss_isfinite(lambda_deg) || gss_fabs(lambda_deg) > 180.0) {
        return GSS_ECFG_LAMBDA;
    }
    if (!gss_isfinite(mu_km3ps2) || !(mu_km3ps2 > 0.0) || !gss_isfinite(rate_radps) || !(rate_radps > 0.0)) {
        return GSS_ENONFINITE;
    }
    st = gss_sincos_deg(lambda_deg, &s, &c);
    if (st != GSS_OK) {
        return st;
    }
    model->mu_km3ps2 = mu_km3ps2;
    model->rate_radps = rate_radps;
    model->lambda_deg = lambda_deg;
    model->r_s_km = cube_root(mu_km3ps2 / (rate_radps * rate_radps));
    model->r_station_km.v[0] = model->r_s_km * c;
    model->r_station_km.v[1] = model->r_s_km * s;
    model->r_station_km.v[2] = 0.0;

    /* A~ = 3 mu / r_S^5 (r_S r_S^T - r_S^2/3 e_z e_z^T) = 3 eps^2 (u u^T - e_z e_z^T / 3),
     * u = r_S / |r_S| (eq. 7). */
    k = 3.0 * mu_km3ps2 / (model->r_s_km * model->r_s_km * model->r_s_km);
    {
        const double u[3] = { c, s, 0.0 };
        for (i = 0U; i < 3U; ++i) {
            for (j = 0U; j < 3U; ++j) {
                model->a_tilde.m[i][j] = k * u[i] * u[j];
            }
        }
        model->a_tilde.m[2][2] -= k / 3.0;
    }
    /* A_ = -2 [omega x] (Coriolis), eq. (7). */
    gss_mat3_zero(&model->a_under);
    model->a_under.m[0][1] = 2.0 * rate_radps;
    model->a_under.m[1][0] = -2.0 * rate_radps;

    gss_mat6_zero(&model->a);
    for (i = 0U; i < 3U; ++i) {
        model->a.m[i][i + 3U] = 1.0;
        for (j = 0U; j < 3U; ++j) {
            model->a.m[i + 3U][j] = model->a_tilde.m[i][j];
            model->a.m[i + 3U][j + 3U] = model->a_under.m[i][j];
        }
        model->b_t.m[i][i + 3U] = 1.0;
    }
    return GSS_OK;
}

gss_status_t gss_geo_accel(const gss_geo_model_t *model, const gss_vec3_t *r_km, const gss_vec3_t *v_kmps,
                           const gss_vec3_t *u_kmps2, gss_vec3_t *accel_kmps2)
{
    double rho;
    double g;
    const double eps = (model != NULL) ? model->rate_radps : 0.0;
    gss_vec3_t u = { { 0.0, 0.0, 0.0 } };
    if ((model == NULL) || (r_km == NULL) || (v_kmps == NULL) || (accel_kmps2 == NULL)) {
        return GSS_EBADARG;
    }
    accel_kmps2->v[0] = 0.0;
    accel_kmps2->v[1] = 0.0;
    accel_kmps2->v[2] = 0.0;
    if (u_kmps2 != NULL) {
        u = *u_kmps2;
    }
    if (!gss_all_finite(r_km->v, 3U) || !gss_all_finite(v_kmps->v, 3U) || !gss_all_finite(u.v, 3U)) {
        return GSS_ENONFINITE;
    }
    rho = gss_vec3_norm(r_km);
    if (!(rho > 0.0)) {
        return GSS_EBADARG;
    }
    g = model->mu_km3ps2 / (rho * rho * rho);
    accel_kmps2->v[0] = (2.0 * eps * v_kmps->v[1]) + (eps * eps * r_km->v[0]) - (g * r_km->v[0]) + u.v[0];
    accel_kmps2->v[1] = (-2.0 * eps * v_kmps->v[0]) + (eps * eps * r_km->v[1]) - (g * r_km->v[1]) + u.v[1];
    accel_kmps2->v[2] = (-g * r_km->v[2]) + u.v[2];
    return GSS_OK;
}

gss_status_t gss_geo_deviation(const gss_geo_model_t *model, const gss_vec3_t *r_km, const gss_vec3_t *v_kmps,
                               gss_vec6_t *z)
{
    size_t i;
    if ((model == NULL) || (r_km == NULL) || (v_kmps == NULL) || (z == NULL)) {
        return GSS_EBADARG;
    }
    for (i = 0U; i < 6U; ++i) {
        z->v[i] = 0.0;
    }
    if (!gss_all_finite(r_km->v, 3U) || !gss_all_finite(v_kmps->v, 3U)) {
        return GSS_ENONFINITE;
    }
    for (i = 0U; i < 3U; ++i) {
        z->v[i] = r_km->v[i] - model->r_station_km.v[i];
        z->v[i + 3U] = v_kmps->v[i];
    }
    return GSS_OK;
}
