/* The flight step; see gss_flight.h. */
#include "gss_flight.h"

void gss_flight_config_default(gss_flight_config_t *cfg)
{
    if (cfg == NULL) {
        return; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    gss_ctrl_config_default(&cfg->ctrl);
    gss_bound_config_default(&cfg->bound);
    cfg->nav_pos_err_km = 1e-3;
    cfg->nav_vel_err_kmps = 1e-6;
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

gss_status_t gss_flight_init(gss_flight_t *f, const gss_flight_config_t *cfg, gss_matfun_work_t *work)
{
    gss_ctrl_config_t ctrl_cfg;
    gss_mat6_t eye;
    gss_status_t st;
    if ((f == NULL) || (cfg == NULL) || (work == NULL)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    f->ready = 0;
    if (!gss_isfinite(cfg->nav_pos_err_km) || !gss_isfinite(cfg->nav_vel_err_kmps) ||
        !(cfg->nav_pos_err_km > 0.0) || !(cfg->nav_vel_err_kmps > 0.0)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    f->cfg = *cfg;
    st = gss_ctrl_init(&f->ctrl, &cfg->ctrl, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    /* The navigation error enters as the held acceleration K e (see the header). */
    f->q_eff_kmps2 = cfg->ctrl.q_kmps2 + block_frobenius(&f->ctrl.k, 0U) * cfg->nav_pos_err_km +
                     block_frobenius(&f->ctrl.k, 3U) * cfg->nav_vel_err_kmps;
    ctrl_cfg = cfg->ctrl;
    ctrl_cfg.q_kmps2 = f->q_eff_kmps2;
    st = gss_ctrl_init(&f->ctrl, &ctrl_cfg, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = gss_bound_design(&f->design, &f->ctrl, &cfg->bound, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    gss_mat6_identity(&eye);
    st = gss_lyap6(&f->ctrl.a_c, &eye, &f->lyap_p, work);
    if (st != GSS_OK) {
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    f->bound.ready = 0;
    f->last_step = -1;
    f->steps = 0UL;
    f->saturated_steps = 0UL;
    f->gaps = 0UL;
    f->invalid_fixes = 0UL;
    f->ready = 1;
    return GSS_OK;
}

gss_status_t gss_flight_box(const gss_flight_t *f, double box[GSS_BOUND_OUTPUTS],
                            double box_tight[GSS_BOUND_OUTPUTS])
{
    size_t k;
    if ((f == NULL) || (box == NULL) || (box_tight == NULL) || (f->ready != 1)) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        const double quad = gss_sym6_quad(&f->design.limit[f->design.cfg.rule], &f->design.out_dir[k]);
        box[k] = gss_sqrt((quad > 0.0) ? quad : 0.0);
        box_tight[k] = f->design.tight_support[k];
    }
    return GSS_OK;
}

static void clear_output(gss_flight_output_t *out)
{
    size_t k;
    for (k = 0U; k < 3U; ++k) {
        out->accel_cmd_kmps2.v[k] = 0.0;
    }
    for (k = 0U; k < GSS_BOUND_OUTPUTS; ++k) {
        out->bounds.center[k] = 0.0;
        out->bounds.half_width[k] = 0.0;
        out->bounds.tight_half_width[k] = 0.0;
    }
    out->saturated = 0;
    out->mode = GSS_MODE_NOMINAL;
    out->status = GSS_OK;
    out->bound_valid = 0;
    out->lyapunov_value = 0.0;
}

gss_status_t gss_flight_step(gss_flight_t *f, long long step, double t_s, const gss_vec3_t *r_km,
                             const gss_vec3_t *v_kmps, int valid, gss_flight_output_t *out)
{
    gss_vec6_t z;
    gss_status_t st;
    if (out == NULL) {
        return GSS_EBADARG; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    clear_output(out);
    if ((f == NULL) || (r_km == NULL) || (v_kmps == NULL) || (f->ready != 1) || (step <= f->last_step) ||
        !gss_isfinite(t_s)) {
        out->status = GSS_EBADARG;
        return out->status; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    st = (valid != 0) ? gss_geo_deviation(&f->ctrl.model, r_km, v_kmps, &z) : GSS_ENONFINITE;
    if (st != GSS_OK) {
        ++f->invalid_fixes;
        out->status = st;
        return st; /* cppcheck-suppress misra-c2012-15.5 ; D1 early return */
    }
    /* Bound: start at the first fix; afterwards one prediction per elapsed period. */
    if ((f->bound.ready != 1) || ((step - f->last_step) > GSS_FLIGHT_MAX_GAP)) {
        st = gss_ellipsoid_init_nav(&f->bound, &f->design, &z, f->cfg.nav_pos_err_km,
                                    f->cfg.nav_vel_err_kmps);
    } else {
        const long long missed = step - f->last_step - 1LL;
        long long k;
        f->gaps += (unsigned long)missed;
        for (k = f->last_step; (k < step) && (st == GSS_OK); ++k) {
            st = gss_ellipsoid_predict(&f->bound, &f->design);
        }
    }
    f->last_step = step;
    ++f->steps;
    if (st == GSS_OK) {
        st = gss_ellipsoid_outputs(&f->bound, &f->design, &out->bounds);
        if (st == GSS_OK) {
            out->bound_valid = 1;
        }
    }
    out->lyapunov_value = gss_sym6_quad(&f->lyap_p, &z);
    {
        const gss_status_t cst = gss_ctrl_command(&f->ctrl, &z, &out->accel_cmd_kmps2, &out->saturated);
        if (cst != GSS_OK) {
            st = cst;
        }
    }
    if (out->saturated != 0) {
        ++f->saturated_steps;
    }
    out->status = st;
    return st;
}
